// text.hpp for builds without FreeType and fontconfig (HANIM_RENDER_TEXT=OFF, e.g. the web):
// every Text builds an empty mesh with the warning TextWithoutFreeType, glyph_outline finds no
// font. The layout and triangulation code needs FreeType's outlines, so nothing else is kept.
#include "hanim/render/text.hpp"

namespace hanim::render {

struct TextFonts::Impl {};

TextFonts::TextFonts() : impl_(std::make_unique<Impl>()) {}
TextFonts::TextFonts(std::span<const std::string>) : impl_(std::make_unique<Impl>()) {}
TextFonts::~TextFonts() = default;

TextFonts& TextFonts::system() {
  static TextFonts fonts;  // holds nothing: no lock needed beyond the static's own
  return fonts;
}

void TextFonts::reset_system() {}

TextResult build_text(const TextInput& in) {
  TextResult r;
  std::size_t characters = 0;
  for (const std::string& s : in.strings) characters += s.size();
  if (characters > 0)
    r.diagnostics.push_back(
        {WorldWarningCode::TextWithoutFreeType, std::to_string(in.strings.size()) + " string(s)"});
  return r;
}

GlyphOutline glyph_outline(char32_t, const std::string&, const std::string&, TextFonts*) {
  return {};
}

}  // namespace hanim::render
