// Text (ISO/IEC 14772-1 clause 6.47) and FontStyle (clause 6.20) as a triangle mesh: glyph
// outlines from FreeType, fonts found through fontconfig, flattened and triangulated once per
// (font face, glyph) in em units and cached, then placed, scaled and justified per Text node.
// No GL and no scene graph here: unit-testable. The mesh is flat in the XY plane at z = 0,
// normals +Z, two-sided (solid FALSE), with the spec's texture coordinates when asked.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hanim/render/mesh.hpp"
#include "hanim/render/world.hpp"

namespace hanim::render {

// A set of fonts and the glyph outlines already built from them. Thread-safe: builds that share
// one lock it while they run. Owns its fontconfig configuration, FreeType library and faces; the
// glyph cache grows with the distinct glyphs used, and past 65,536 glyphs is emptied before the
// next build (memory stays bounded; the glyphs then used are built again).
class TextFonts {
 public:
  // The system's fonts, through fontconfig's own configuration (fonts.conf).
  TextFonts();
  // Only the font files in `dirs`, with no fontconfig configuration (no aliases): for tests. A
  // directory that does not exist or holds no font is no error; building text then finds no
  // font (WorldWarningCode::FontNotFound).
  explicit TextFonts(std::span<const std::string> dirs);
  ~TextFonts();
  TextFonts(const TextFonts&) = delete;
  TextFonts& operator=(const TextFonts&) = delete;

  // The process-wide system set build_text uses by default, made on first use (fontconfig's
  // start-up is most of a cold first Text).
  static TextFonts& system();
  // Forgets the system set's faces and glyphs and its fontconfig state (the next use starts
  // cold): for memory, and for measuring a cold start. Not while another thread builds text.
  static void reset_system();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  friend struct TextBuild;
};

// FontStyle fields (clause 6.20). Spans point into the caller's arrays for the call; an empty
// family or justify takes the field's default (SERIF; BEGIN then FIRST).
struct FontStyleInput {
  std::span<const std::string> family;   // SERIF, SANS, TYPEWRITER or a font family: first found
  std::string style = "PLAIN";           // PLAIN, BOLD, ITALIC, BOLDITALIC
  float size = 1;                        // the em height in local units; > 0
  float spacing = 1;                     // lines are size * spacing apart; >= 0
  std::span<const std::string> justify;  // major, then minor: FIRST, BEGIN, MIDDLE, END
  bool horizontal = true, left_to_right = true, top_to_bottom = true;
};

// Text fields (clause 6.47).
struct TextInput {
  std::span<const std::string> strings;  // UTF-8, one line each
  std::span<const float> length;         // per line, in local units; missing or 0: natural
  float max_extent = 0;                  // 0: no limit
  FontStyleInput font_style;
  // Budget: glyphs placed (spaces included) and mesh vertices each at most this; the rest of the
  // line and the later lines are not drawn (TextOverBudget).
  std::size_t max_vertices = kDefaultMaxGeometryVertices;
  bool texture_coordinates = true;  // false: MeshData::texcoords left empty (no texture)
  TextFonts* fonts = nullptr;       // null: TextFonts::system()
  // Texture (only without texture_coordinates; with them, Outline): a quad per glyph, its
  // bitmap in MeshData::glyph_atlas, laid out as below with the hinted advances of the
  // kTextTexturePixels-pixel glyphs (whole pixels of the em). Each quad is the glyph's bitmap
  // and half a texel around it, so that bilinear filtering fades the edge out. Needs FreeType's
  // smooth rasteriser (the web player's FreeType leaves it out: there glyphs would draw nothing).
  TextRendering rendering = TextRendering::Outline;
};

// What was wrong with the input or the fonts; the mesh holds what could still be drawn. Codes:
// FontNotFound (nothing drawn), GlyphMissing (drawn as the font's missing-glyph box),
// InvalidUtf8 (bad bytes drawn as U+FFFD), TextOverBudget, BadTextField (a field out of range or
// an unknown family / style / justify value: its default used), and in builds without FreeType
// (HANIM_RENDER_HAS_TEXT 0) only TextWithoutFreeType, for any non-empty Text, with an empty mesh.
struct TextDiagnostic {
  WorldWarningCode code{};
  std::string message;  // for a person, without the node's name (the caller adds where)
};

struct TextResult {
  MeshData mesh;  // empty indices: nothing to draw (an empty string, a missing font)
  std::vector<TextDiagnostic> diagnostics;
  std::vector<std::string> font_files;  // the font files glyphs came from, first the primary
  std::size_t glyphs = 0;               // glyphs placed (spaces included)
};

// Lays out and builds the Text. Layout, in local units with s = size:
// - horizontal: a line's glyphs advance by their advance widths (+X, or -X when leftToRight is
//   FALSE); line i's baseline is i * s * spacing below the first (above when topToBottom is
//   FALSE). Vertical (horizontal FALSE): glyphs stack in cells of the font's line height, each
//   centred on its column (down, or up when topToBottom is FALSE); column i is i * s * spacing
//   right of the first (left when leftToRight is FALSE).
// - length[i] > 0 scales line i along its direction to that length; then, when the longest line
//   is longer than maxExtent > 0, all lines are scaled along it to fit.
// - justify (tables 6.2-6.5): major BEGIN/FIRST puts each line's start edge at 0, MIDDLE its
//   centre, END its end edge; minor FIRST puts the first baseline (vertical: the first column's
//   start edge) at 0, BEGIN the block's start edge, MIDDLE its centre, END its end edge. A line's
//   edges across its direction are the font's ascender and descender (vertical: its centre
//   +-s/2); along it, its advances.
// - texture coordinates (clause 6.47): (x, y) minus the first line's start, over s.
// Characters no face has are drawn as the primary face's missing-glyph box; C0 controls and DEL
// are skipped.
[[nodiscard]] TextResult build_text(const TextInput& in);

// One glyph's outline as built and cached, in em units (the font's units_per_EM = 1) with the
// glyph's origin at (0, 0): for tests of the triangulation. Empty when there is no font.
struct GlyphOutline {
  std::vector<vrml::Vec2f> points;     // triangle mesh vertices
  std::vector<std::uint32_t> indices;  // 3 per triangle, counterclockwise
  double outline_area = 0;             // of the flattened contours: outer areas less their holes'
  float advance = 0;                   // horizontal advance
  std::string font_file;
  bool found = false;  // the face maps the character to a glyph (else: its missing-glyph box)
};
[[nodiscard]] GlyphOutline glyph_outline(char32_t c, const std::string& family = "SERIF",
                                         const std::string& style = "PLAIN",
                                         TextFonts* fonts = nullptr);

}  // namespace hanim::render
