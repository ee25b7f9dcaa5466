// webgl_proc_resolver(): HANIM_RENDER_GL_FUNCTIONS as a table of emscripten's own GLES3 functions
// (compiled in emscripten builds only; render/CMakeLists.txt).
#include "hanim/render/webgl.hpp"

#include <cstring>

#include "gl_loader.hpp"

namespace hanim::render {

namespace {

struct Entry {
  const char* name;
  GlFunction function;
};

// The static_cast checks that GLES3/gl3.h's prototype has the table's type.
#define HANIM_RENDER_GL_ENTRY(type, name) \
  {"gl" #name, reinterpret_cast<GlFunction>(static_cast<type>(&::gl##name))},
const Entry kEntries[] = {HANIM_RENDER_GL_FUNCTIONS(HANIM_RENDER_GL_ENTRY)};
#undef HANIM_RENDER_GL_ENTRY

}  // namespace

ProcResolver webgl_proc_resolver() {
  return [](const char* name) -> GlFunction {
    if (!name) return nullptr;
    for (const Entry& e : kEntries)
      if (std::strcmp(e.name, name) == 0) return e.function;
    return nullptr;
  };
}

}  // namespace hanim::render
