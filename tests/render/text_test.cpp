// Text and FontStyle meshes (text.hpp), no GL: glyph triangulation against the outline's area,
// layout measured by the bounds of the built mesh (justify major and minor, spacing, size,
// length, maxExtent, leftToRight, topToBottom, horizontal FALSE), texture coordinates, UTF-8
// and font fallback, bad input, the budget, Text in a World, and the texture font
// (TextRendering::Texture: quads, atlas, whole-pixel advances).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "hanim/render/text.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

constexpr float kEps = 1e-4f;

bool has_code(const TextResult& r, WorldWarningCode code) {
  for (const TextDiagnostic& d : r.diagnostics)
    if (d.code == code) return true;
  return false;
}

std::string codes(const TextResult& r) {
  std::string s;
  for (const TextDiagnostic& d : r.diagnostics)
    s += std::string(code_name(d.code)) + ": " + d.message + "\n";
  return s;
}

// Builds strings in a FontStyle; the spans point into this object.
struct Text {
  std::vector<std::string> strings;
  std::vector<std::string> family{"SANS"};
  std::vector<std::string> justify;
  std::vector<float> length;
  TextInput in;

  explicit Text(std::vector<std::string> s) : strings(std::move(s)) {}
  TextResult build() {
    in.strings = strings;
    in.font_style.family = family;
    in.font_style.justify = justify;
    in.length = length;
    return build_text(in);
  }
};

Bounds bounds_of(std::vector<std::string> strings, std::vector<std::string> justify = {},
                 void (*set)(TextInput&) = nullptr) {
  Text t(std::move(strings));
  t.justify = std::move(justify);
  if (set) set(t.in);
  const TextResult r = t.build();
  EXPECT_TRUE(r.diagnostics.empty()) << codes(r);
  return r.mesh.bounds;
}

float advance(char32_t c, const char* family = "SANS") {
  return glyph_outline(c, family).advance;
}

double triangle_area(const std::vector<vrml::Vec2f>& p, const std::vector<std::uint32_t>& idx,
                     double* most_negative) {
  double sum = 0;
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const vrml::Vec2f a = p[idx[t]], b = p[idx[t + 1]], c = p[idx[t + 2]];
    const double area =
        ((double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x)) / 2;
    if (most_negative) *most_negative = std::min(*most_negative, area);
    sum += area;
  }
  return sum;
}

// ---------------------------------------------------------------- glyphs

// Every printable ASCII glyph of the three families in the four styles: the triangles cover
// exactly the outline (area of the outers less the holes; overlap or a missed hole changes the
// sum), all wound counterclockwise (front faces +Z).
TEST(TextGlyphs, TrianglesCoverEachOutlineExactly) {
  for (const char* family : {"SERIF", "SANS", "TYPEWRITER"})
    for (const char* style : {"PLAIN", "BOLD", "ITALIC", "BOLDITALIC"})
      for (char32_t c = 0x21; c < 0x7F; ++c) {
        const GlyphOutline g = glyph_outline(c, family, style);
        SCOPED_TRACE(std::string(family) + " " + style + " '" + char(c) + "' " + g.font_file);
        ASSERT_TRUE(g.found);
        ASSERT_FALSE(g.indices.empty());
        EXPECT_GT(g.advance, 0);
        double worst = 0;
        const double area = triangle_area(g.points, g.indices, &worst);
        EXPECT_GT(g.outline_area, 0);
        EXPECT_NEAR(area, g.outline_area, 1e-4 * std::max(1.0, g.outline_area) + 1e-6);
        EXPECT_GE(worst, -1e-7) << "a triangle wound clockwise";
      }
}

TEST(TextGlyphs, HolesAreLeftOpen) {
  // 'O' and 'B' have holes: their filled area is well under their outer contour's. The outer
  // of 'O' alone would be about its bounding box times pi / 4.
  for (char32_t c : {U'O', U'B', U'8', U'@', U'%'}) {
    const GlyphOutline g = glyph_outline(c, "SANS");
    float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
    for (const auto& p : g.points)
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
    EXPECT_LT(g.outline_area, 0.6 * (x1 - x0) * (y1 - y0)) << char(c);
  }
  // Latin-1 and Greek with their accents and holes.
  for (char32_t c : {U'Ö', U'Å', U'Θ', U'Φ', U'ß', U'€'}) {
    const GlyphOutline g = glyph_outline(c, "SERIF");
    ASSERT_TRUE(g.found) << unsigned(c);
    EXPECT_NEAR(triangle_area(g.points, g.indices, nullptr), g.outline_area, 1e-4);
  }
}

TEST(TextGlyphs, FamiliesAndStylesPickDifferentFaces) {
  const std::string serif = glyph_outline('a', "SERIF").font_file,
                    sans = glyph_outline('a', "SANS").font_file,
                    mono = glyph_outline('a', "TYPEWRITER").font_file,
                    bold = glyph_outline('a', "SANS", "BOLD").font_file,
                    italic = glyph_outline('a', "SANS", "ITALIC").font_file;
  EXPECT_NE(serif, sans);
  EXPECT_NE(sans, mono);
  EXPECT_NE(sans, bold);
  EXPECT_NE(sans, italic);
  EXPECT_NE(bold, italic);
  // TYPEWRITER is monospaced.
  EXPECT_FLOAT_EQ(advance('i', "TYPEWRITER"), advance('W', "TYPEWRITER"));
  EXPECT_LT(advance('i', "SANS"), advance('W', "SANS"));
}

// ---------------------------------------------------------------- layout

TEST(TextLayout, OneLineSitsOnTheBaselineFromTheOrigin) {
  Text t({"HI"});
  const TextResult r = t.build();
  ASSERT_TRUE(r.diagnostics.empty()) << codes(r);
  const MeshData& m = r.mesh;
  ASSERT_FALSE(m.indices.empty());
  EXPECT_FALSE(m.solid) << "Text is two-sided";
  EXPECT_EQ(r.glyphs, 2u);
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (const Vec3& n : m.normals) EXPECT_EQ(n.z, 1.0f);
  for (const Vec3& p : m.positions) EXPECT_EQ(p.z, 0.0f);
  // 'H' and 'I' stand on the baseline, start just right of x = 0 (their left bearing), and
  // end before the pen's end.
  EXPECT_NEAR(m.bounds.min.y, 0, kEps);
  EXPECT_GT(m.bounds.max.y, 0.6f);  // cap height, about 0.73 em
  EXPECT_LT(m.bounds.max.y, 0.8f);
  EXPECT_GT(m.bounds.min.x, 0);
  EXPECT_LT(m.bounds.min.x, 0.15f);
  const float pen = advance('H') + advance('I');
  EXPECT_LT(m.bounds.max.x, pen);
  EXPECT_GT(m.bounds.max.x, pen - 0.15f);
}

TEST(TextLayout, SizeScalesEverything) {
  const Bounds one = bounds_of({"Ab", "c"});
  const Bounds two = bounds_of({"Ab", "c"}, {}, [](TextInput& in) { in.font_style.size = 2.5f; });
  EXPECT_NEAR(two.min.x, 2.5f * one.min.x, kEps);
  EXPECT_NEAR(two.max.x, 2.5f * one.max.x, kEps);
  EXPECT_NEAR(two.min.y, 2.5f * one.min.y, kEps);
  EXPECT_NEAR(two.max.y, 2.5f * one.max.y, kEps);
}

TEST(TextLayout, MajorJustifyBeginMiddleEnd) {
  const float pen = advance('A') + advance('B');
  const Bounds begin = bounds_of({"AB"}, {"BEGIN"});
  const Bounds first = bounds_of({"AB"}, {"FIRST"});
  const Bounds middle = bounds_of({"AB"}, {"MIDDLE"});
  const Bounds end = bounds_of({"AB"}, {"END"});
  EXPECT_NEAR(first.min.x, begin.min.x, kEps);
  EXPECT_NEAR(middle.min.x, begin.min.x - pen / 2, kEps);
  EXPECT_NEAR(middle.max.x, begin.max.x - pen / 2, kEps);
  EXPECT_NEAR(end.min.x, begin.min.x - pen, kEps);
  EXPECT_NEAR(end.max.x, begin.max.x - pen, kEps);
  // Major justification moves lines along X only.
  EXPECT_NEAR(end.min.y, begin.min.y, kEps);
  EXPECT_NEAR(end.max.y, begin.max.y, kEps);
  // Each line on its own: "A" and "AB" END-justified both end at x = 0 (less B's and A's right
  // bearings): the two lines' right ends agree to within a bearing.
  const Bounds a = bounds_of({"A"}, {"END"});
  EXPECT_NEAR(a.max.x, end.max.x, 0.15f);
  EXPECT_LT(a.max.x, 0);
}

// Two one-glyph lines "I" / "I": 'I' stands on its baseline, so the mesh's lowest point is the
// last line's baseline and its highest the first line's cap height.
struct TwoLines {
  float cap = 0;  // height of 'I'
  float ascent = 0, descent = 0;
  TwoLines() {
    const Bounds b = bounds_of({"I"});
    cap = b.max.y;
    // The font's ascender and descender from BEGIN and END minor justification of one line.
    ascent = cap - bounds_of({"I"}, {"BEGIN", "BEGIN"}).max.y;
    descent = bounds_of({"I"}, {"BEGIN", "END"}).min.y;
  }
};

TEST(TextLayout, MinorJustifyFirstBeginMiddleEnd) {
  const TwoLines f;
  EXPECT_GT(f.ascent, 0.7f);   // DejaVu: 0.928 em
  EXPECT_GT(f.descent, 0.1f);  // DejaVu: 0.236 em
  auto spaced = [](TextInput& in) { in.font_style.spacing = 2; };
  const Bounds first = bounds_of({"I", "I"}, {"BEGIN", "FIRST"}, spaced);
  EXPECT_NEAR(first.max.y, f.cap, kEps);  // first baseline at y = 0
  EXPECT_NEAR(first.min.y, -2, kEps);     // the second 2 (size x spacing) below
  const Bounds begin = bounds_of({"I", "I"}, {"BEGIN", "BEGIN"}, spaced);
  EXPECT_NEAR(begin.max.y, f.cap - f.ascent, kEps);  // the first line's top at y = 0
  const Bounds end = bounds_of({"I", "I"}, {"BEGIN", "END"}, spaced);
  EXPECT_NEAR(end.min.y, f.descent, kEps);  // the last line's bottom at y = 0
  const Bounds middle = bounds_of({"I", "I"}, {"BEGIN", "MIDDLE"}, spaced);
  // The block, from the first line's ascender to the last's descender, centred on y = 0.
  EXPECT_NEAR(middle.max.y - f.cap + f.ascent, -(middle.min.y - f.descent), kEps);
  // Only Y moves.
  EXPECT_NEAR(middle.min.x, first.min.x, kEps);
}

TEST(TextLayout, EmptyJustifyAndOneValueDefaultToBeginFirst) {
  const Bounds none = bounds_of({"I", "I"});
  const Bounds one = bounds_of({"I", "I"}, {"BEGIN"});
  const Bounds both = bounds_of({"I", "I"}, {"BEGIN", "FIRST"});
  EXPECT_NEAR(none.max.y, both.max.y, kEps);
  EXPECT_NEAR(one.max.y, both.max.y, kEps);
  EXPECT_NEAR(none.min.x, both.min.x, kEps);
}

TEST(TextLayout, SpacingSetsTheDistanceBetweenBaselines) {
  for (float spacing : {0.0f, 0.5f, 1.0f, 3.0f}) {
    Text t({"I", "I", "I"});
    t.in.font_style.spacing = spacing;
    t.in.font_style.size = 2;
    const TextResult r = t.build();
    const float cap = 2 * bounds_of({"I"}).max.y;
    EXPECT_NEAR(r.mesh.bounds.max.y, cap, kEps) << spacing;
    EXPECT_NEAR(r.mesh.bounds.min.y, -2 * 2 * spacing, kEps) << spacing;
  }
}

TEST(TextLayout, TopToBottomFalseStacksLinesUpwards) {
  const float cap = bounds_of({"I"}).max.y;
  const Bounds b = bounds_of({"I", "I"}, {}, [](TextInput& in) {
    in.font_style.top_to_bottom = false;
    in.font_style.spacing = 1.5f;
  });
  EXPECT_NEAR(b.min.y, 0, kEps);
  EXPECT_NEAR(b.max.y, 1.5f + cap, kEps);
}

TEST(TextLayout, LeftToRightFalseRunsAlongMinusX) {
  const float pen = advance('A') + advance('B');
  const Bounds ltr = bounds_of({"AB"});
  const Bounds rtl =
      bounds_of({"AB"}, {}, [](TextInput& in) { in.font_style.left_to_right = false; });
  // BEGIN is now the right edge: the line spans [-pen, 0].
  EXPECT_LT(rtl.max.x, 0);
  EXPECT_GT(rtl.min.x, -pen);
  EXPECT_NEAR(rtl.max.x - rtl.min.x, ltr.max.x - ltr.min.x, 0.2f);
  // The first character is at the right end: "A" alone ends where "AB" does.
  const Bounds a = bounds_of({"A"}, {}, [](TextInput& in) { in.font_style.left_to_right = false; });
  EXPECT_NEAR(a.max.x, rtl.max.x, kEps);
  // END puts the left edge at 0.
  const Bounds end =
      bounds_of({"AB"}, {"END"}, [](TextInput& in) { in.font_style.left_to_right = false; });
  EXPECT_NEAR(end.min.x, rtl.min.x + pen, kEps);
}

TEST(TextLayout, LengthStretchesAndSqueezesEachLine) {
  const float pen = advance('A') + advance('B') + advance('C');
  const Bounds natural = bounds_of({"ABC", "ABC"});
  for (float len : {1.0f, 6.0f}) {
    Text t({"ABC", "ABC"});
    t.length = {len};  // the second line's length is missing: natural
    const TextResult r = t.build();
    ASSERT_TRUE(r.diagnostics.empty()) << codes(r);
    // The first line's vertices scaled by len / pen along X; Y unchanged.
    const float k = len / pen;
    EXPECT_NEAR(r.mesh.bounds.min.y, natural.min.y, kEps);
    EXPECT_NEAR(r.mesh.bounds.max.y, natural.max.y, kEps);
    if (k > 1) {
      EXPECT_NEAR(r.mesh.bounds.max.x, natural.max.x * k, 1e-3f) << len;
    } else {
      EXPECT_NEAR(r.mesh.bounds.min.x, natural.min.x * k, 1e-3f) << len;
      EXPECT_NEAR(r.mesh.bounds.max.x, natural.max.x, 1e-3f) << "the second line is natural";
    }
  }
  // A length of 0 is the natural length.
  Text t({"ABC"});
  t.length = {0};
  EXPECT_NEAR(t.build().mesh.bounds.max.x, natural.max.x, kEps);
}

TEST(TextLayout, MaxExtentCompressesAllLinesOnlyWhenTheLongestIsLonger) {
  const float pen_long = advance('A') * 4, pen_short = advance('A');
  const Bounds natural = bounds_of({"AAAA", "A"});
  {
    Text t({"AAAA", "A"});
    t.in.max_extent = 1;
    const TextResult r = t.build();
    ASSERT_TRUE(r.diagnostics.empty()) << codes(r);
    const float k = 1 / pen_long;
    EXPECT_NEAR(r.mesh.bounds.max.x, natural.max.x * k, 1e-3f);
    EXPECT_LE(r.mesh.bounds.max.x, 1.0f);
    EXPECT_NEAR(r.mesh.bounds.min.y, natural.min.y, kEps);
    (void)pen_short;
  }
  {
    Text t({"AAAA", "A"});
    t.in.max_extent = pen_long + 0.5f;  // longer than the longest line: no change
    EXPECT_NEAR(t.build().mesh.bounds.max.x, natural.max.x, kEps);
  }
  {
    // maxExtent applies to lengths given: a line stretched to 10 is compressed back to 2.
    Text t({"A"});
    t.length = {10};
    t.in.max_extent = 2;
    const TextResult r = t.build();
    const Bounds one = bounds_of({"A"});
    EXPECT_NEAR(r.mesh.bounds.max.x, one.max.x * 2 / pen_short, 1e-3f);
  }
}

TEST(TextLayout, VerticalColumnsRunDownAndRight) {
  const TwoLines f;
  const float cell = f.ascent + f.descent;
  const Bounds b =
      bounds_of({"II", "I"}, {}, [](TextInput& in) { in.font_style.horizontal = false; });
  // Column 1: the first 'I' in the top cell (its top at y = 0), the second below; 'I' is
  // centred on its column.
  EXPECT_NEAR(b.max.y, f.cap - f.ascent, kEps);
  EXPECT_NEAR(b.min.y, -cell - f.ascent, kEps);
  // Minor FIRST: the first column's left edge (its centre less size / 2) at x = 0, the second
  // column one size x spacing to the right.
  const GlyphOutline i = glyph_outline('I', "SANS");
  float ink0 = 1e9f, ink1 = -1e9f;
  for (const auto& p : i.points) ink0 = std::min(ink0, p.x), ink1 = std::max(ink1, p.x);
  EXPECT_NEAR(b.min.x, 0.5f - i.advance / 2 + ink0, kEps);
  EXPECT_NEAR(b.max.x, 1.5f - i.advance / 2 + ink1, kEps);
  // MIDDLE / MIDDLE centres the block on the origin both ways.
  const Bounds mid = bounds_of({"II", "II"}, {"MIDDLE", "MIDDLE"},
                               [](TextInput& in) { in.font_style.horizontal = false; });
  EXPECT_NEAR(mid.min.x + mid.max.x, 0, 0.05f);
  // The block's cells span [-cell, cell]; the ink inside them is not centred exactly.
  EXPECT_LT(mid.max.y, cell);
  EXPECT_GT(mid.min.y, -cell);
}

TEST(TextLayout, VerticalTopToBottomFalseAndLeftToRightFalse) {
  const TwoLines f;
  const float cell = f.ascent + f.descent;
  const Bounds up = bounds_of({"II"}, {}, [](TextInput& in) {
    in.font_style.horizontal = false;
    in.font_style.top_to_bottom = false;
  });
  // Cells from y = 0 up: the first 'I' on the baseline at descent, the second a cell higher.
  EXPECT_NEAR(up.min.y, f.descent, kEps);
  EXPECT_NEAR(up.max.y, cell + f.descent + f.cap, kEps);
  const Bounds left = bounds_of({"I", "I"}, {}, [](TextInput& in) {
    in.font_style.horizontal = false;
    in.font_style.left_to_right = false;
  });
  // Minor FIRST with leftToRight FALSE: the first column's right edge at 0, the next to the left.
  EXPECT_LT(left.max.x, 0);
  EXPECT_GT(left.min.x, -2);
  EXPECT_LT(left.min.x, -1);
  // length applies along the column.
  const Bounds longer =
      bounds_of({"II"}, {}, [](TextInput& in) { in.font_style.horizontal = false; });
  Text t({"II"});
  t.in.font_style.horizontal = false;
  t.length = {4 * cell};
  const Bounds stretched = t.build().mesh.bounds;
  EXPECT_NEAR(stretched.min.y, longer.min.y * 2, 1e-3f);
  EXPECT_NEAR(stretched.min.x, longer.min.x, kEps);
}

TEST(TextLayout, TextureCoordinatesAreLocalOverSizeFromTheFirstLine) {
  Text t({"Hi", "there"});
  t.in.font_style.size = 2;
  t.justify = {"MIDDLE", "BEGIN"};
  const TextResult r = t.build();
  const MeshData& m = r.mesh;
  ASSERT_EQ(m.texcoords.size(), m.positions.size());
  // The first line's start: x = -(its pen extent) / 2, y = -ascent (BEGIN).
  const float pen = 2 * (advance('H') + advance('i'));
  const TwoLines f;
  for (std::size_t v = 0; v < m.positions.size(); v += 7) {
    EXPECT_NEAR(m.texcoords[v].x, (m.positions[v].x + pen / 2) / 2, 1e-4f);
    EXPECT_NEAR(m.texcoords[v].y, (m.positions[v].y + 2 * f.ascent) / 2, 1e-4f);
  }
  t.in.texture_coordinates = false;
  EXPECT_TRUE(t.build().mesh.texcoords.empty());
}

// ---------------------------------------------------------------- UTF-8, fonts, bad input

TEST(TextInputs, Utf8IsDecoded) {
  // "é" (2 bytes), "€" (3), "😀" (4): one glyph each.
  Text t({"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80"});
  const TextResult r = t.build();
  EXPECT_EQ(r.glyphs, 3u);
  EXPECT_FALSE(has_code(r, WorldWarningCode::InvalidUtf8)) << codes(r);
}

TEST(TextInputs, InvalidUtf8IsReplacedAndTheRestDrawn) {
  const std::string cases[] = {
      "A\xFF"
      "B",  // a byte that never starts a character
      "A\xC3"
      "B",  // a lead byte without its continuation
      "A\xE0\x80\xAF"
      "B",  // overlong
      "A\xED\xA0\x80"
      "B",  // a surrogate
      "A\xF4\x90\x80\x80"
      "B",  // past U+10FFFF
      "A\x80"
      "B",  // a lone continuation byte
  };
  for (const std::string& s : cases) {
    Text t({s});
    const TextResult r = t.build();
    EXPECT_TRUE(has_code(r, WorldWarningCode::InvalidUtf8)) << codes(r);
    EXPECT_EQ(r.glyphs, 3u) << "A, U+FFFD, B: " << codes(r);
    // 'B' is drawn after the replacement.
    EXPECT_GT(r.mesh.bounds.max.x, advance('A') + advance(0xFFFD)) << codes(r);
  }
  // A string cut inside a character: the cut character is one U+FFFD.
  Text cut({"AB\xE3\x81"});
  const TextResult r = cut.build();
  EXPECT_TRUE(has_code(r, WorldWarningCode::InvalidUtf8));
  EXPECT_EQ(r.glyphs, 3u);
}

TEST(TextInputs, MissingCharactersFallBackToAnotherFont) {
  // U+2605 BLACK STAR: in DejaVu Sans, not in DejaVu Serif.
  Text t({"a\xE2\x98\x85"});
  t.family = {"SERIF"};
  const TextResult r = t.build();
  EXPECT_TRUE(r.diagnostics.empty()) << codes(r);
  ASSERT_EQ(r.font_files.size(), 2u);
  EXPECT_NE(r.font_files[0], r.font_files[1]);
  EXPECT_TRUE(glyph_outline(0x2605, "SERIF").found);
  // Japanese: no DejaVu face has it; scripts/deps.sh installs fonts-vlgothic for it.
  Text ja({"\xE3\x81\x93\xE3\x82\x8C\xE3\x81\xAF"});  // これは
  const TextResult j = ja.build();
  EXPECT_TRUE(j.diagnostics.empty()) << codes(j);
  EXPECT_EQ(j.glyphs, 3u);
  ASSERT_EQ(j.font_files.size(), 2u);
}

TEST(TextInputs, CharactersInNoFontWarnAndDrawTheMissingGlyphBox) {
  Text t(
      {"A\xF4\x8F\xBF\xBD"
       "B"});  // U+10FFFD: private use, in no font
  const TextResult r = t.build();
  ASSERT_TRUE(has_code(r, WorldWarningCode::GlyphMissing)) << codes(r);
  EXPECT_NE(r.diagnostics[0].message.find("U+10FFFD"), std::string::npos) << codes(r);
  EXPECT_EQ(r.glyphs, 3u);
  // The box is drawn between A and B.
  const Bounds ab = bounds_of({"AB"});
  EXPECT_GT(r.mesh.bounds.max.x, ab.max.x + 0.2f);
  EXPECT_FALSE(glyph_outline(0x10FFFD, "SANS").found);
}

TEST(TextInputs, ControlCharactersAreSkipped) {
  Text t({"A\tB\n"});
  const TextResult r = t.build();
  EXPECT_TRUE(r.diagnostics.empty()) << codes(r);
  EXPECT_EQ(r.glyphs, 2u);
}

TEST(TextInputs, UnknownFamilyFallsBackToSerifWithAWarning) {
  Text t({"Abc"});
  t.family = {"NoSuchFamilyAtAll", "AlsoNotAFont"};
  const TextResult r = t.build();
  EXPECT_TRUE(has_code(r, WorldWarningCode::BadTextField)) << codes(r);
  ASSERT_FALSE(r.font_files.empty());
  EXPECT_EQ(r.font_files[0], glyph_outline('A', "SERIF").font_file);
  EXPECT_FALSE(r.mesh.indices.empty());
  // The first family found wins, with no warning: an unknown name before SANS is passed over.
  Text u({"Abc"});
  u.family = {"NoSuchFamilyAtAll", "SANS"};
  const TextResult s = u.build();
  EXPECT_TRUE(s.diagnostics.empty()) << codes(s);
  EXPECT_EQ(s.font_files[0], glyph_outline('A', "SANS").font_file);
  // A real family name is taken as it is.
  Text d({"Abc"});
  d.family = {"DejaVu Sans Mono"};
  const TextResult m = d.build();
  EXPECT_TRUE(m.diagnostics.empty()) << codes(m);
  EXPECT_EQ(m.font_files[0], glyph_outline('A', "TYPEWRITER").font_file);
}

TEST(TextInputs, OutOfRangeFieldsWarnAndTakeTheirDefaults) {
  const Bounds normal = bounds_of({"Ab", "c"});
  for (float size : {0.0f, -2.0f, NAN, INFINITY}) {
    Text t({"Ab", "c"});
    t.in.font_style.size = size;
    const TextResult r = t.build();
    EXPECT_TRUE(has_code(r, WorldWarningCode::BadTextField)) << size;
    EXPECT_NEAR(r.mesh.bounds.max.x, normal.max.x, kEps) << "size 1 used";
    EXPECT_NEAR(r.mesh.bounds.min.y, normal.min.y, kEps) << "size 1 used";
  }
  auto warns = [](void (*set)(Text&)) {
    Text t({"Ab", "c"});
    set(t);
    const TextResult r = t.build();
    EXPECT_FALSE(r.mesh.indices.empty());
    return has_code(r, WorldWarningCode::BadTextField);
  };
  EXPECT_TRUE(warns([](Text& t) { t.in.font_style.spacing = -1; }));
  EXPECT_TRUE(warns([](Text& t) { t.in.font_style.style = "WOBBLY"; }));
  EXPECT_TRUE(warns([](Text& t) { t.justify = {"LEFT"}; }));
  EXPECT_TRUE(warns([](Text& t) { t.justify = {"BEGIN", "TOP"}; }));
  EXPECT_TRUE(warns([](Text& t) { t.in.max_extent = -1; }));
  EXPECT_TRUE(warns([](Text& t) { t.length = {-3}; }));
  EXPECT_FALSE(warns([](Text& t) { t.in.font_style.spacing = 0; }));
}

TEST(TextInputs, NoFontAtAllIsAWarningNotACrash) {
  const std::vector<std::string> dirs{"/nonexistent/fonts"};
  TextFonts none(dirs);
  Text t({"Abc"});
  t.in.fonts = &none;
  const TextResult r = t.build();
  EXPECT_TRUE(has_code(r, WorldWarningCode::FontNotFound)) << codes(r);
  EXPECT_TRUE(r.mesh.indices.empty());
  EXPECT_FALSE(glyph_outline('A', "SERIF", "PLAIN", &none).found);
  // A set of only one directory's fonts, without fontconfig's configuration, still draws.
  const std::vector<std::string> dejavu{"/usr/share/fonts/truetype/dejavu"};
  TextFonts own(dejavu);
  t.in.fonts = &own;
  const TextResult o = t.build();
  EXPECT_FALSE(has_code(o, WorldWarningCode::FontNotFound)) << codes(o);
  EXPECT_FALSE(o.mesh.indices.empty());
}

TEST(TextInputs, AHugeStringIsCutAtTheBudget) {
  Text t({std::string(2'000'000, 'A'), "second line"});
  t.in.max_vertices = 10'000;
  const TextResult r = t.build();
  ASSERT_TRUE(has_code(r, WorldWarningCode::TextOverBudget)) << codes(r);
  EXPECT_LE(r.mesh.positions.size(), 10'000u);
  EXPECT_GT(r.mesh.positions.size(), 9'000u);  // as many as fit
  EXPECT_GT(r.glyphs, 100u);
  EXPECT_LT(r.mesh.bounds.min.y, 0.01f) << "only the first line";
  // Spaces cost no vertices but count as glyphs.
  Text spaces({std::string(50'000, ' ')});
  spaces.in.max_vertices = 1000;
  const TextResult s = spaces.build();
  EXPECT_TRUE(has_code(s, WorldWarningCode::TextOverBudget));
  EXPECT_EQ(s.glyphs, 1000u);
}

TEST(TextInputs, EmptyStringsDrawNothingButKeepTheirLine) {
  Text t({""});
  EXPECT_TRUE(t.build().mesh.indices.empty());
  const Bounds b = bounds_of({"", "I"});
  EXPECT_NEAR(b.min.y, -1, kEps) << "the second line's baseline";
}

// ---------------------------------------------------------------- in a World

TEST(TextWorld, TextIsDrawnWithItsFontStyleAndWarnings) {
  auto t = test::world_from_text(R"(
    Shape { geometry Text { string [ "ab" "c" ] fontStyle FontStyle { size 2 justify "MIDDLE" } } }
    Shape { geometry Text { string "x" fontStyle FontStyle { family "NoSuchFamily" size -1 } } })");
  ASSERT_EQ(t->world.shapes.size(), 2u);
  const MeshData& m = t->world.meshes[t->world.shapes[0].mesh];
  EXPECT_FALSE(m.solid);
  EXPECT_NEAR(m.bounds.min.x + m.bounds.max.x, 0, 0.2f) << "MIDDLE";
  EXPECT_GT(m.bounds.max.y, 1.2f) << "size 2";
  int bad = 0;
  for (const WorldWarning& w : t->world.warnings) {
    EXPECT_NE(w.code, WorldWarningCode::UnsupportedNode) << w.message;
    if (w.code == WorldWarningCode::BadTextField) {
      ++bad;
      EXPECT_NE(w.message.find("Text"), std::string::npos) << w.message;
    }
  }
  EXPECT_EQ(bad, 2) << "family and size";
  EXPECT_EQ(code_name(WorldWarningCode::BadTextField), "bad-text-field");
  EXPECT_EQ(code_name(WorldWarningCode::FontNotFound), "font-not-found");
  EXPECT_EQ(code_name(WorldWarningCode::GlyphMissing), "glyph-missing");
  EXPECT_EQ(code_name(WorldWarningCode::InvalidUtf8), "invalid-utf8");
  EXPECT_EQ(code_name(WorldWarningCode::TextOverBudget), "text-over-budget");
}

TEST(TextWorld, ProtoFieldsReachTheFontStyleAndUseSharesTheMesh) {
  auto t = test::world_from_text(R"(
    PROTO Label [ field MFString s "hi" field SFFloat size 1 ] {
      Shape { geometry Text { string IS s fontStyle FontStyle { size IS size } } }
    }
    Label { s "big" size 3 }
    Label { s "small" size 0.5 }
    Transform { children DEF T Shape { geometry Text { string "shared" } } }
    Transform { translation 0 2 0 children USE T })");
  ASSERT_EQ(t->world.shapes.size(), 4u);
  const MeshData& big = t->world.meshes[t->world.shapes[0].mesh];
  const MeshData& small = t->world.meshes[t->world.shapes[1].mesh];
  EXPECT_GT(big.bounds.max.y, 2.0f);
  EXPECT_LT(small.bounds.max.y, 0.5f);
  EXPECT_EQ(t->world.shapes[2].mesh, t->world.shapes[3].mesh);
  EXPECT_TRUE(t->world.warnings.empty()) << t->world.warnings[0].message;
}

TEST(TextWorld, TextureCoordinatesOnlyWithATexture) {
  auto t = test::world_from_text(R"(
    Shape { appearance Appearance { texture PixelTexture { image 1 1 3 0xFF0000 } }
            geometry Text { string "t" } }
    Shape { geometry Text { string "u" } })");
  ASSERT_EQ(t->world.shapes.size(), 2u);
  EXPECT_FALSE(t->world.meshes[t->world.shapes[0].mesh].texcoords.empty());
  EXPECT_TRUE(t->world.meshes[t->world.shapes[1].mesh].texcoords.empty());
}

TEST(TextWorld, TheGeometryBudgetBoundsText) {
  WorldOptions o;
  o.max_geometry_vertices = 500;
  auto t = test::world_from_text(
      "Shape { geometry Text { string \"" + std::string(5000, 'W') + "\" } }", o);
  ASSERT_EQ(t->world.shapes.size(), 1u);
  EXPECT_LE(t->world.meshes[t->world.shapes[0].mesh].positions.size(), 500u);
  bool over = false;
  for (const WorldWarning& w : t->world.warnings)
    over |= w.code == WorldWarningCode::TextOverBudget;
  EXPECT_TRUE(over);
}

// ---------------------------------------------------------------- texture font

TextResult texture_text(Text& t) {
  t.in.texture_coordinates = false;
  t.in.rendering = TextRendering::Texture;
  return t.build();
}

TEST(TextTexture, OneQuadPerInkedGlyphIntoItsAtlas) {
  Text t({"Hi H"});
  const TextResult r = texture_text(t);
  ASSERT_TRUE(r.diagnostics.empty()) << codes(r);
  const MeshData& m = r.mesh;
  ASSERT_TRUE(m.glyph_atlas);
  EXPECT_EQ(r.glyphs, 4u);
  // Three quads (the space has no ink), four vertices and two triangles each.
  ASSERT_EQ(m.positions.size(), 12u);
  ASSERT_EQ(m.indices.size(), 18u);
  ASSERT_EQ(m.texcoords.size(), m.positions.size());
  EXPECT_FALSE(m.solid);
  for (const vrml::Vec2f& c : m.texcoords) {
    EXPECT_GT(c.x, 0);
    EXPECT_LT(c.x, 1);
    EXPECT_GT(c.y, 0);
    EXPECT_LT(c.y, 1);
  }
  // Both H quads sample the same texels: the atlas holds each glyph once.
  for (int v = 0; v < 4; ++v) {
    EXPECT_EQ(m.texcoords[v].x, m.texcoords[8 + v].x);
    EXPECT_EQ(m.texcoords[v].y, m.texcoords[8 + v].y);
  }
  // White, with coverage in alpha: some texels fully covered, the border clear.
  const Image& a = *m.glyph_atlas;
  int opaque = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::uint8_t* p = a.pixel(x, y);
      EXPECT_EQ(p[0], 255);
      if (x == 0 || y == 0 || x == a.width - 1 || y == a.height - 1) {
        EXPECT_EQ(p[3], 0);
      }
      opaque += p[3] == 255;
    }
  EXPECT_GT(opaque, 20);
}

TEST(TextTexture, QuadsAreTheBitmapsWithHalfATexelAroundOnWholePixelAdvances) {
  Text t({"HH"});
  const TextResult r = texture_text(t);
  const MeshData& m = r.mesh;
  ASSERT_EQ(m.positions.size(), 8u);
  const float px = 1.0f / kTextTexturePixels;  // size 1
  // The second H is the first moved by the hinted advance, a whole number of pixels.
  const float step = m.positions[4].x - m.positions[0].x;
  EXPECT_NEAR(step / px, std::round(step / px), 1e-3f) << step / px;
  EXPECT_NEAR(step, advance('H'), px) << "close to the outline's advance";
  // Each quad's corners lie half a pixel off the pixel grid from the glyph's origin; the
  // bottom edge of an H is the baseline less half a pixel.
  for (const Vec3& p : m.positions) {
    const float gx = p.x / px - 0.5f, gy = p.y / px - 0.5f;
    EXPECT_NEAR(gx, std::round(gx), 1e-3f) << p.x;
    EXPECT_NEAR(gy, std::round(gy), 1e-3f) << p.y;
  }
  EXPECT_NEAR(m.bounds.min.y, -0.5f * px, 1e-5f);
  EXPECT_GT(m.bounds.max.y, 0.6f);
  EXPECT_LT(m.bounds.max.y, 0.8f);
}

TEST(TextTexture, LayoutAgreesWithTheOutlines) {
  // Justification, lines and size are laid out as for outlines; only the advances differ
  // (hinted to whole pixels of a 20-pixel em), so the boxes agree within a pixel a glyph.
  Text o({"Wide line", "ab"}), q({"Wide line", "ab"});
  o.justify = q.justify = {"MIDDLE", "MIDDLE"};
  o.in.font_style.size = q.in.font_style.size = 3;
  o.in.texture_coordinates = false;
  const TextResult ro = o.build(), rq = texture_text(q);
  const float tol = 9 * 3.0f / kTextTexturePixels;
  EXPECT_NEAR(ro.mesh.bounds.min.x, rq.mesh.bounds.min.x, tol);
  EXPECT_NEAR(ro.mesh.bounds.max.x, rq.mesh.bounds.max.x, tol);
  EXPECT_NEAR(ro.mesh.bounds.min.y, rq.mesh.bounds.min.y, 2 * 3.0f / kTextTexturePixels);
  EXPECT_NEAR(ro.mesh.bounds.max.y, rq.mesh.bounds.max.y, 2 * 3.0f / kTextTexturePixels);
  EXPECT_FALSE(ro.mesh.glyph_atlas);
}

TEST(TextTexture, ATexturedAppearanceKeepsTheOutlinesAndTheSpecsCoordinates) {
  Text t({"t"});
  t.in.rendering = TextRendering::Texture;
  t.in.texture_coordinates = true;
  const TextResult r = t.build();
  EXPECT_FALSE(r.mesh.glyph_atlas);
  EXPECT_GT(r.mesh.positions.size(), 4u) << "outline triangles";

  WorldOptions wo;
  wo.text_rendering = TextRendering::Texture;
  auto w = test::world_from_text(R"(
    Shape { appearance Appearance { texture PixelTexture { image 1 1 3 0xFF0000 } }
            geometry Text { string "t" } }
    Shape { geometry Text { string "u" } })",
                                 wo);
  ASSERT_EQ(w->world.shapes.size(), 2u);
  EXPECT_FALSE(w->world.meshes[w->world.shapes[0].mesh].glyph_atlas);
  EXPECT_TRUE(w->world.meshes[w->world.shapes[1].mesh].glyph_atlas);
}

TEST(TextTexture, TheBudgetCountsQuads) {
  Text t({std::string(300, 'W')});
  t.in.max_vertices = 100;
  const TextResult r = texture_text(t);
  EXPECT_TRUE(has_code(r, WorldWarningCode::TextOverBudget)) << codes(r);
  EXPECT_LE(r.mesh.positions.size(), 100u);
  EXPECT_EQ(r.mesh.positions.size(), 4 * r.glyphs);
}

}  // namespace
}  // namespace hanim::render
