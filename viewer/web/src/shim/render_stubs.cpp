// The web build's stand-in renderer (cmake/render.cmake) only: what the desktop's render links
// from libraries the page does not have. Text has no FreeType here, so a Text node draws nothing
// and says so (font-not-found, as for a desktop with no fonts); textures decode with stb as on the
// desktop (its implementation is compiled here, as libstb is on the desktop).
#include <csetjmp>

#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>

#include "hanim/render/text.hpp"

std::jmp_buf hanim_web_png_jmp;

namespace hanim::render {

TextResult build_text(const TextInput&) {
  TextResult r;
  r.diagnostics.push_back(
      {WorldWarningCode::FontNotFound, "no fonts in the web player yet: Text is not drawn"});
  return r;
}

}  // namespace hanim::render
