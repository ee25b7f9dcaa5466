// The closed set of build_world's warnings: each code's stable name and fixed text.
#include "hanim/core/diagnostics.hpp"
#include "hanim/render/world.hpp"

namespace hanim::render {

namespace {
constexpr core::CodeText<WorldWarningCode> kRows[] = {
    {WorldWarningCode::SkinRepaired, "skin-repaired", "humanoid skin repaired"},
    {WorldWarningCode::SkinTooManyJoints, "skin-too-many-joints",
     "skin has more joints than skinning takes; drawn as the file poses it"},
    {WorldWarningCode::NodeCycle, "node-cycle", "node contains itself; the repeat is not drawn"},
    {WorldWarningCode::UnsupportedNode, "unsupported-node", "node type not drawn yet"},
    {WorldWarningCode::ExternProtoNotLoaded, "externproto-not-loaded",
     "EXTERNPROTO not loaded; drawn as a Transform of its children"},
    {WorldWarningCode::TooManyLights, "too-many-lights",
     "more lights than the renderer takes; the rest are off"},
    {WorldWarningCode::TextureNotLoaded, "texture-not-loaded", "ImageTexture not loaded"},
    {WorldWarningCode::TextureTooLarge, "texture-too-large",
     "texture over its size limit; not loaded"},
    {WorldWarningCode::BadFaces, "bad-faces",
     "faces with bad coordinate indices or under 3 vertices skipped"},
    {WorldWarningCode::BadIndices, "bad-indices",
     "indices out of range ignored (colour, normal, texCoord, or a line's coordinate)"},
    {WorldWarningCode::BadGeometry, "bad-geometry",
     "geometry fields malformed or over budget; what fits is drawn"},
    {WorldWarningCode::FontNotFound, "font-not-found", "no font found; Text not drawn"},
    {WorldWarningCode::GlyphMissing, "glyph-missing",
     "characters in no installed font; drawn as the missing-glyph box"},
    {WorldWarningCode::InvalidUtf8, "invalid-utf8",
     "Text string not valid UTF-8; bad bytes drawn as U+FFFD"},
    {WorldWarningCode::TextOverBudget, "text-over-budget",
     "Text over its glyph or vertex budget; the first glyphs drawn"},
    {WorldWarningCode::BadTextField, "bad-text-field",
     "Text or FontStyle value out of range or unknown; its default used"},
    {WorldWarningCode::MovieNotPlayed, "movie-not-played",
     "MovieTexture not played (no video decoder); the shape is drawn untextured"},
    {WorldWarningCode::BadBackground, "bad-background",
     "Background colours do not fit their angles, or angles out of order or range; repaired"},
    {WorldWarningCode::BadFog, "bad-fog",
     "Fog with an unknown fogType or a negative visibilityRange; repaired"},
    {WorldWarningCode::BadTextureField, "bad-texture-field",
     "texture alphaChannel not AUTO, NONE, TEST or BLENDING; AUTO used"},
    {WorldWarningCode::TextWithoutFreeType, "text-without-freetype",
     "text not drawn: built without FreeType"},
};

constexpr core::CodeTable kCodes(kRows);
static_assert(kCodes.distinct(), "a code, name or text twice in the render warning table");
}  // namespace

std::string_view code_name(WorldWarningCode code) {
  return kCodes.name(code);
}

std::string_view message_text(WorldWarningCode code) {
  return kCodes.text(code);
}

}  // namespace hanim::render
