#include "gl_loader.hpp"

namespace hanim::render::detail {

bool load_gl(Gl& gl, const ProcResolver& resolver, std::string& missing) {
  if (!resolver) {
    missing = "(no get-proc-address callback)";
    return false;
  }
  // Entry points are cast from the generic function pointer type the resolver returns.
#define HANIM_RENDER_GL_LOAD(type, name)                  \
  gl.name = reinterpret_cast<type>(resolver("gl" #name)); \
  if (!gl.name) {                                         \
    missing = "gl" #name;                                 \
    return false;                                         \
  }
  HANIM_RENDER_GL_FUNCTIONS(HANIM_RENDER_GL_LOAD)
#undef HANIM_RENDER_GL_LOAD
  return true;
}

}  // namespace hanim::render::detail
