// The visual nodes of issue 14 item 9 that had no golden of their own: PointSet and
// IndexedLineSet with colours, PixelTexture (RGB and intensity), MovieTexture (not played: drawn
// with its Material, one movie-not-played warning); line width and point size in pixels. Each small
// world in tests/render/data/ matches tests/golden/<world>_400x300.png, and gives exactly the
// warnings listed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "render_test_util.hpp"

namespace hanim::render {
namespace {

constexpr int kW = 400, kH = 300;

struct Case {
  const char* world;
  std::vector<WorldWarningCode> warnings;
};

class VisualNodeGolden : public ::testing::TestWithParam<Case> {};

TEST_P(VisualNodeGolden, MatchesItsGolden) {
  HANIM_REQUIRE_GL();
  const Case& c = GetParam();
  auto t = test::world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" /
                                 "data" / (std::string(c.world) + ".wrl"));
  std::vector<WorldWarningCode> got;
  for (const WorldWarning& w : t->world.warnings) got.push_back(w.code);
  EXPECT_EQ(got, c.warnings);
  test::expect_golden(test::render(t->world, kW, kH), std::string(c.world) + "_400x300");
}

INSTANTIATE_TEST_SUITE_P(
    Worlds, VisualNodeGolden,
    ::testing::Values(Case{"point_set_colors", {}}, Case{"indexed_line_set_colors", {}},
                      Case{"pixel_texture", {}},
                      Case{"movie_texture", {WorldWarningCode::MovieNotPlayed}}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.world); });

// Pixels in column x (row y) that are not the background, the picture's corner.
int column_count(const Image& img, int x, int y0, int y1) {
  const test::Rgb bg = test::at(img, 0, 0);
  int n = 0;
  for (int y = y0; y < y1; ++y) n += !test::near(test::at(img, x, y), bg, 8);
  return n;
}
int row_count(const Image& img, int y, int x0, int x1) {
  const test::Rgb bg = test::at(img, 0, 0);
  int n = 0;
  for (int x = x0; x < x1; ++x) n += !test::near(test::at(img, x, y), bg, 8);
  return n;
}

// DrawParams::line_width and point_size are pixels on screen (lines.vert widens each segment
// across its minor axis, as GL does wide lines, and makes each point a square): a horizontal, a
// vertical and a slanted (x-major) line, and one point, crossed by a row or column of pixels.
TEST(LineWidth, IsPixelsAcrossEachLineAndPoint) {
  HANIM_REQUIRE_GL();
  auto t = test::world_from_text(R"(
    Background { skyColor 0 0 0 }
    Viewpoint { position 0 0 10 }
    Shape { geometry IndexedLineSet {
      coord Coordinate { point [-3 2 0, 3 2 0, 4 -3 0, 4 3 0, -3 -0.5 0, 3 -2 0] }
      coordIndex [0 1 -1 2 3 -1 4 5 -1] } }
    Shape { geometry PointSet { coord Coordinate { point [-4.5 -3 0] } } })");
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera = r.default_camera(float(kW) / kH);
  for (const float width : {1.0f, 2.0f, 5.0f}) {
    SCOPED_TRACE("width " + std::to_string(width));
    p.line_width = p.point_size = width;
    Image img;
    ASSERT_TRUE(r.render_image(p, img, 1).ok());
    const int w = static_cast<int>(width);
    EXPECT_EQ(column_count(img, 200, 0, 100), w);   // the horizontal line at y = 2
    EXPECT_EQ(row_count(img, 150, 300, kW), w);     // the vertical line at x = 4
    EXPECT_EQ(column_count(img, 200, 120, kH), w);  // the slanted one, crossed at its middle
    int point = 0;                                  // the point's square, alone in its corner
    for (int y = 250; y < kH; ++y) point += row_count(img, y, 0, 60);
    EXPECT_EQ(point, w * w);
  }
  p.line_width = p.point_size = 0.25f;  // below the spec's minimum of one pixel
  Image img;
  ASSERT_TRUE(r.render_image(p, img, 1).ok());
  EXPECT_EQ(column_count(img, 200, 0, 100), 1);
}

// A segment from in front of the eye to behind it is cut at the near plane, not widened along a
// direction from a point behind the eye: it stays a line as wide as asked, down to the picture's
// edge.
TEST(LineWidth, SegmentThroughTheEyePlaneIsCutThere) {
  HANIM_REQUIRE_GL();
  auto t = test::world_from_text(R"(
    Background { skyColor 0 0 0 }
    Viewpoint { position 0 0 10 }
    Shape { geometry IndexedLineSet {
      coord Coordinate { point [1 -1 0, 1 -1 20] } coordIndex [0 1] } })");
  const Image img = test::render(t->world, kW, kH);
  int rows = 0;
  for (int y = 0; y < kH; ++y) {
    const int n = row_count(img, y, 0, kW);
    if (n) ++rows;
    EXPECT_LE(n, 4) << "row " << y;
  }
  EXPECT_GT(rows, 100);  // from the far end to the bottom edge
  EXPECT_GT(row_count(img, kH - 1, 0, kW), 0);
}

// The alphaChannel extension (docs/NODES.md, TextureAlpha): a 2 x 1 PixelTexture, left texel
// opaque red, right texel red at alpha 0x40, on an unlit quad over a black background. AUTO
// (VRML97) blends the right half; TEST discards it and draws the left half opaque; NONE draws both
// opaque; BLENDING blends as AUTO does. An unknown value warns and is AUTO.
TEST(AlphaChannel, TestNoneBlendingAndAuto) {
  HANIM_REQUIRE_GL();
  struct Mode {
    const char* field;
    test::Rgb right;
    std::vector<WorldWarningCode> warnings;
  };
  const test::Rgb black{0, 0, 0}, red{255, 0, 0}, blended{64, 0, 0};
  const Mode modes[] = {
      {"", blended, {}},
      {"alphaChannel \"AUTO\"", blended, {}},
      {"alphaChannel \"TEST\"", black, {}},
      {"alphaChannel \"NONE\"", red, {}},
      {"alphaChannel \"BLENDING\"", blended, {}},
      {"alphaChannel \"SOMETIMES\"", blended, {WorldWarningCode::BadTextureField}}};
  for (const Mode& m : modes) {
    SCOPED_TRACE(m.field);
    auto t = test::world_from_text(std::string(R"(
      Background { skyColor 0 0 0 }
      Viewpoint { position 0 0 5 }
      Shape {
        appearance Appearance {
          texture PixelTexture { image 2 1 4 0xFF0000FF 0xFF000040 repeatS FALSE )") +
                                   m.field + R"( } }
        geometry IndexedFaceSet {
          coord Coordinate { point [-2 -1 0, 2 -1 0, 2 1 0, -2 1 0] }
          coordIndex [0 1 2 3]
          texCoord TextureCoordinate { point [0 0, 1 0, 1 1, 0 1] } } })");
    std::vector<WorldWarningCode> got;
    for (const WorldWarning& w : t->world.warnings) got.push_back(w.code);
    EXPECT_EQ(got, m.warnings);
    const Image img = test::render(t->world, kW, kH);
    // The quad spans x 200 +- 2 / (5 tan(pi/8)) * 150 = 200 +- 145: texel centres at +- 72.
    const test::Rgb left = test::at(img, 200 - 72, 150), right = test::at(img, 200 + 72, 150);
    EXPECT_TRUE(test::near(left, red, 2)) << test::str(left);
    EXPECT_TRUE(test::near(right, m.right, 3)) << test::str(right);
  }
}

}  // namespace
}  // namespace hanim::render
