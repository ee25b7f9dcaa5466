// LOD, Billboard, Switch, Collision and the default camera drawn through OSMesa: the renderer
// chooses LOD levels and turns Billboards from DrawParams::camera at every draw (one upload,
// several cameras), and one small world per feature (tests/render/data/) matches its golden.
#include <gtest/gtest.h>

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
const Rgb kBlue{0, 0, 255}, kRed{255, 0, 0}, kGreen{0, 255, 0};

// Unlit (emissive only) shapes, so that colours come through exactly.
const char* kLodWorld = R"(
    Background { skyColor 0 0 1 }
    LOD { range [ 5 ] level [
      Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
              geometry Box { } }
      Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 0 1 0 } }
              geometry Box { } } ] })";

Image draw_from(Vec3 position, float fov = 0.785398f) {
  Renderer& r = *test::gl().renderer;
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera.position = position;
  p.camera.field_of_view = fov;
  Image out;
  EXPECT_TRUE(r.render_image(p, out, 1).ok());
  return out;
}

TEST(GroupingGl, LodLevelFollowsTheCameraAtEveryDraw) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(kLodWorld);
  ASSERT_TRUE(test::gl().renderer->upload(t->world).ok());
  // One upload; the camera alone moves the LOD across its range.
  EXPECT_TRUE(near(at(draw_from({0, 0, 4}), kW / 2, kH / 2), kRed, 1));
  EXPECT_TRUE(near(at(draw_from({0, 0, 6}), kW / 2, kH / 2), kGreen, 1));
  EXPECT_TRUE(near(at(draw_from({0, 0, 4.9f}), kW / 2, kH / 2), kRed, 1));
  EXPECT_TRUE(near(at(draw_from({0, 0, 30}, 0.2f), kW / 2, kH / 2), kGreen, 1));
  // The level not drawn is not drawn at all: from 6 m no red pixel anywhere.
  const Image far = draw_from({0, 0, 6});
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) ASSERT_FALSE(near(at(far, x, y), kRed, 60)) << x << "," << y;
}

TEST(GroupingGl, BillboardTurnsWithTheCamera) {
  HANIM_REQUIRE_GL();
  // A red quad 2 wide in the Billboard's XY plane, green on the far side of a thin slab: from
  // any side about Y the viewer sees red, never green.
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Billboard { children [
      Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
              geometry Box { size 2 2 0.01 } }
      Transform { translation 0 0 -0.1 children
        Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 0 1 0 } }
                geometry Box { size 2.2 2.2 0.01 } } } ] })");
  ASSERT_TRUE(test::gl().renderer->upload(t->world).ok());
  Renderer& r = *test::gl().renderer;
  for (float angle : {0.0f, 1.0f, 2.0f, 3.14159f, -1.3f}) {
    DrawParams p;
    p.width = kW;
    p.height = kH;
    p.camera.orientation = quat_from_axis_angle({0, 1, 0}, angle);
    p.camera.position = rotate(p.camera.orientation, Vec3{0, 0, 6});
    Image img;
    ASSERT_TRUE(r.render_image(p, img, 1).ok());
    EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 1))
        << "angle " << angle << ": " << str(at(img, kW / 2, kH / 2));
    // Square-on: half its width (1 unit at 6 m) is 150 / 6 / tan(pi / 8) = 60 pixels; turned
    // 1 radian away it would be 33.
    const int half = static_cast<int>(kH / 2 * (1.0f / 6.0f) / 0.41421f);
    EXPECT_TRUE(near(at(img, kW / 2 + half - 4, kH / 2), kRed, 1)) << "angle " << angle;
    EXPECT_TRUE(near(at(img, kW / 2 - half + 4, kH / 2), kRed, 1)) << "angle " << angle;
  }
}

TEST(GroupingGl, NoViewpointIsSeenFromTheDefaultViewpoint) {
  HANIM_REQUIRE_GL();
  // A unit box at the origin and nothing else: from 0 0 10 with fieldOfView pi/4 its front face
  // (at 9 m) spans 2 / (2 * 9 * tan(pi/8)) = 27% of the height, centred; a camera framing the
  // world would fill most of the picture.
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
            geometry Box { } })");
  const Image img = render(t->world, kW, kH);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 1));
  const int half = static_cast<int>(kH * 0.268f / 2);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2 - half + 3), kRed, 1));
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2 - half - 3), kBlue, 1));
  EXPECT_TRUE(near(at(img, kW / 2 + half + 3, kH / 2), kBlue, 1));
}

TEST(GroupingGl, NearPlaneIsHalfTheAvatarSize) {
  HANIM_REQUIRE_GL();
  // The box's front face 0.2 m before the viewer: inside the default near plane (0.125 m)? No:
  // visible. With avatarSize 1 the near plane is at 0.5 m and it is clipped away.
  const std::string body = R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 1.2 }
    Shape { appearance Appearance { material Material { diffuseColor 0 0 0 emissiveColor 1 0 0 } }
            geometry Box { } })";
  auto seen = world_from_text(body);
  EXPECT_TRUE(near(at(render(seen->world, kW, kH), kW / 2, kH / 2), kRed, 1));
  auto clipped = world_from_text(body + "\nNavigationInfo { avatarSize [ 1 ] }");
  const Image img = render(clipped->world, kW, kH);
  // The front face is cut; through the hole, the inside of the box is culled (back faces):
  // the background shows.
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kBlue, 1)) << str(at(img, kW / 2, kH / 2));
  // visibilityLimit 1.1: the far plane cuts the box, which is 0.2..2.2 m away; its front face
  // still shows.
  auto limited = world_from_text(body + "\nNavigationInfo { visibilityLimit 1.1 }");
  EXPECT_TRUE(near(at(render(limited->world, kW, kH), kW / 2, kH / 2), kRed, 1));
  auto too_near = world_from_text(body + "\nNavigationInfo { visibilityLimit 0.15 }");
  EXPECT_TRUE(near(at(render(too_near->world, kW, kH), kW / 2, kH / 2), kBlue, 1));
}

class GroupingGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(GroupingGolden, MatchesItsGolden) {
  HANIM_REQUIRE_GL();
  const std::string name = GetParam();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" /
                           (name + ".wrl"));
  for (const WorldWarning& w : t->world.warnings) ADD_FAILURE() << "warning: " << w.message;
  test::expect_golden(render(t->world, kW, kH), name + "_400x300");
}

INSTANTIATE_TEST_SUITE_P(Worlds, GroupingGolden,
                         ::testing::Values("lod_distance_near", "lod_distance_far", "billboard_y",
                                           "billboard_screen", "switch", "collision_proxy",
                                           "no_viewpoint"));

}  // namespace
}  // namespace hanim::render
