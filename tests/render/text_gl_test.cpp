// Text drawn through OSMesa: a glyph's stem and counter where the layout puts them, two-sided
// from behind, one world per feature (tests/render/data/text_*.wrl) against its golden, and the
// texture font (TextRendering::Texture) drawn where the outlines are, blended at its edges.
#include <gtest/gtest.h>

#include <cmath>

#include "render_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::near;
using test::render;
using test::Rgb;
using test::str;
using test::world_from_file;
using test::world_from_text;

constexpr int kW = 400, kH = 300;
const Rgb kBlue{0, 0, 255};

// A big unlit white "O" (an Appearance without Material) centred on the origin by justify MIDDLE
// MIDDLE, seen from `z`: red on its ring, the background in its counter (the hole) and outside it.
std::string big_o() {
  return R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { } geometry Text { string "O" fontStyle FontStyle {
      family "SANS" size 4 justify [ "MIDDLE" "MIDDLE" ] } } })";
}

TEST(TextGl, TheRingIsFilledAndTheCounterIsOpen) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(big_o());
  ASSERT_EQ(t->world.shapes.size(), 1u);
  const Bounds& b = t->world.meshes[t->world.shapes[0].mesh].bounds;
  const Image img = render(t->world, kW, kH);
  // Unlit geometry without a Material is white (clause 6.5).
  const Rgb white{255, 255, 255};
  // The glyph's box centre is inside the counter; the middle of its left stroke is ink.
  const float cx = (b.min.x + b.max.x) / 2, cy = (b.min.y + b.max.y) / 2;
  const float left = b.min.x + 0.06f * (b.max.x - b.min.x);
  // Where (x, y, 0) lands seen from (0, 0, 5) with the default field of view (vertical).
  auto pixel = [](float x, float y) {
    const double t = std::tan(0.785398 / 2), aspect = double(kW) / kH;
    return std::pair<int, int>{int(std::floor((x / 5 / (t * aspect) + 1) / 2 * kW)),
                               int(std::floor((1 - y / 5 / t) / 2 * kH))};
  };
  const auto [ix, iy] = pixel(cx, cy);
  const auto [lx, ly] = pixel(left, cy);
  EXPECT_TRUE(near(at(img, ix, iy), kBlue, 0)) << "counter " << str(at(img, ix, iy));
  EXPECT_TRUE(near(at(img, lx, ly), white, 0)) << "stroke " << str(at(img, lx, ly));
  EXPECT_TRUE(near(at(img, 5, 5), kBlue, 0));
}

TEST(TextGl, TextIsTwoSided) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
            geometry Text { string "I" fontStyle FontStyle {
              size 4 justify [ "MIDDLE" "MIDDLE" ] } } })");
  Camera behind;
  behind.position = {0, 0, -5};
  behind.orientation = quat_from_axis_angle({0, 1, 0}, 3.14159265f);
  const Image front = render(t->world, kW, kH), back = render(t->world, kW, kH, &behind);
  // Lit red from either side (the headlight lights the side it sees).
  EXPECT_GT(at(front, kW / 2, kH / 2).r, 150) << str(at(front, kW / 2, kH / 2));
  EXPECT_GT(at(back, kW / 2, kH / 2).r, 150) << str(at(back, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(back, 5, 5), kBlue, 0));
}

TEST(TextGl, TheTextureFontDrawsWhereTheOutlinesDoWithBlendedEdges) {
  HANIM_REQUIRE_GL();
  WorldOptions texture;
  texture.text_rendering = TextRendering::Texture;
  const std::string body = big_o();
  auto o = world_from_text(body), t = world_from_text(body, texture);
  ASSERT_EQ(t->world.shapes.size(), 1u);
  ASSERT_TRUE(t->world.meshes[t->world.shapes[0].mesh].glyph_atlas);
  const Image a = render(o->world, kW, kH), b = render(t->world, kW, kH);
  // The ink's box: not blue (the background) in the picture.
  struct Box {
    int x0 = kW, y0 = kH, x1 = -1, y1 = -1, partial = 0;
  };
  auto box = [](const Image& img) {
    Box r;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const Rgb c = at(img, x, y);
        if (near(c, kBlue, 0)) continue;
        r.x0 = std::min(r.x0, x), r.x1 = std::max(r.x1, x);
        r.y0 = std::min(r.y0, y), r.y1 = std::max(r.y1, y);
        r.partial += !near(c, Rgb{255, 255, 255}, 8);  // between ink and background
      }
    return r;
  };
  const Box ba = box(a), bb = box(b);
  ASSERT_GE(bb.x1, 0) << "the texture font draws nothing";
  // The same glyph at the same place, within a texel of the 20-pixel em (the O is 4 units
  // high, about 180 pixels: 9 pixels a texel) and the half texel of fade around it.
  EXPECT_LE(std::abs(ba.x0 - bb.x0), 14);
  EXPECT_LE(std::abs(ba.x1 - bb.x1), 14);
  EXPECT_LE(std::abs(ba.y0 - bb.y0), 14);
  EXPECT_LE(std::abs(ba.y1 - bb.y1), 14);
  // Magnified bilinear texels fade over several pixels; one-sample outlines have no such edge.
  EXPECT_GT(bb.partial, 4 * ba.partial + 200) << ba.partial << " " << bb.partial;
  // The counter stays open.
  EXPECT_TRUE(near(at(b, kW / 2, kH / 2), kBlue, 0)) << str(at(b, kW / 2, kH / 2));
}

class TextGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(TextGolden, MatchesItsGolden) {
  HANIM_REQUIRE_GL();
  const std::string name = GetParam();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" /
                           (name + ".wrl"));
  for (const WorldWarning& w : t->world.warnings) ADD_FAILURE() << "warning: " << w.message;
  ASSERT_GE(t->world.shapes.size(), 1u);
  test::expect_golden(render(t->world, kW, kH), name + "_400x300");
}

INSTANTIATE_TEST_SUITE_P(Worlds, TextGolden,
                         ::testing::Values("text_plain", "text_sans_bold", "text_typewriter_italic",
                                           "text_justify_middle", "text_justify_end",
                                           "text_vertical", "text_right_to_left",
                                           "text_length_max_extent", "text_texture", "text_utf8"));

}  // namespace
}  // namespace hanim::render
