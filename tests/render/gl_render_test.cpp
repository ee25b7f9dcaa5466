// Headless rendering through OSMesa: pixels where the math says they must be, lighting rules,
// culling, transparency, textures, overrides, the skeleton overlay, errors, and the sample
// figure against its golden image.
#include <gtest/gtest.h>

#include <cmath>

#include "hanim/hanim/recognize.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::gl;
using test::near;
using test::render;
using test::Rgb;
using test::str;
using test::world_from_file;
using test::world_from_text;

constexpr int kW = 400, kH = 300;
const Rgb kBlue{0, 0, 255}, kRed{255, 0, 0}, kGreen{0, 255, 0};

// Where a model-space point lands in a kW x kH image seen from (0, 0, 5) looking down -Z with
// the default field of view (0.785398 rad vertically, the smaller side).
void project(Vec3 p, int& x, int& y) {
  const double t = std::tan(0.785398 / 2), aspect = double(kW) / kH, d = 5 - p.z;
  x = static_cast<int>(std::floor((p.x / d / (t * aspect) + 1) / 2 * kW));
  y = static_cast<int>(std::floor((1 - p.y / d / t) / 2 * kH));
}

constexpr const char* kRedBox = R"(
  Background { skyColor 0 0 1 }
  Viewpoint { position 0 0 5 }
  Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } } geometry Box { } })";

TEST(GlRender, ContextIsCoreProfile33OrNewer) {
  HANIM_REQUIRE_GL();
  const RendererInfo& info = gl().renderer->info();
  EXPECT_GE(info.major * 10 + info.minor, 33) << info.version;
  EXPECT_FALSE(info.renderer.empty());
}

TEST(GlRender, RedBoxInTheMiddleOnTheBackground) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(kRedBox);
  const Image img = render(t->world, kW, kH);
  ASSERT_EQ(img.width, kW);
  // The headlight shines straight at the front face: N.L = 1, so the colour is the diffuse one.
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 2)) << str(at(img, kW / 2, kH / 2));
  for (auto [x, y] : {std::pair{0, 0}, {kW - 1, 0}, {0, kH - 1}, {kW - 1, kH - 1}})
    EXPECT_TRUE(near(at(img, x, y), kBlue, 0)) << x << "," << y << " " << str(at(img, x, y));
  // The box's edges are where the projection puts them: the front face spans +-1 at z = 1.
  int left, top, right, bottom;
  project({-1, 1, 1}, left, top);
  project({1, -1, 1}, right, bottom);
  EXPECT_TRUE(near(at(img, left + 2, kH / 2), kRed, 2));
  EXPECT_TRUE(near(at(img, left - 2, kH / 2), kBlue, 0));
  EXPECT_TRUE(near(at(img, kW / 2, top + 2), kRed, 2));
  EXPECT_TRUE(near(at(img, kW / 2, top - 2), kBlue, 0));
  EXPECT_TRUE(near(at(img, right - 2, bottom - 2), kRed, 2));
  EXPECT_TRUE(near(at(img, right + 2, bottom + 2), kBlue, 0));
}

TEST(GlRender, OffCentreBoxProjectsWhereExpected) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Transform { translation 1 0.5 0 children
      Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
              geometry Box { size 0.2 0.2 0.2 } } })");
  const Image img = render(t->world, kW, kH);
  int x, y;
  project({1, 0.5f, 0.1f}, x, y);
  EXPECT_TRUE(near(at(img, x, y), kRed, 2)) << x << "," << y << " " << str(at(img, x, y));
  EXPECT_TRUE(near(at(img, kW - 1 - x, y), kBlue, 0));  // mirrored: nothing there
  EXPECT_TRUE(near(at(img, x, kH - 1 - y), kBlue, 0));
}

TEST(GlRender, ViewpointOrientationTurnsTheView) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 0 orientation 0 1 0 1.5707963 }
    Transform { translation -5 0 0 children
      Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
              geometry Box { } } })");
  const Image img = render(t->world, kW, kH);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 2)) << str(at(img, kW / 2, kH / 2));
  EXPECT_TRUE(near(at(img, 0, 0), kBlue, 0));
}

TEST(GlRender, WithoutViewpointFrameBoundsFramesTheGeometry) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Transform { translation 10 20 30 children
      Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
              geometry Box { size 1 3 1 } } })");
  // The default camera is the default Viewpoint's (0 0 10 looking down -Z): the box, behind
  // it, is not seen (grouping_gl_test.cpp has the default Viewpoint's picture).
  const Image unseen = render(t->world, kW, kH);
  for (int y = 0; y < kH; y += 7)
    for (int x = 0; x < kW; x += 7) ASSERT_TRUE(near(at(unseen, x, y), kBlue, 0)) << x << "," << y;
  // frame_bounds (hanim-view's key f, --camera frame) frames it.
  std::vector<Mat4> m;
  compute_transforms(t->world, nullptr, m);
  const Camera framed = frame_bounds(world_bounds(t->world, m), float(kW) / kH);
  const Image img = render(t->world, kW, kH, &framed);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 2));
  int top = -1, bottom = -1;
  for (int y = 0; y < kH; ++y)
    if (!near(at(img, kW / 2, y), kBlue, 0)) {
      if (top < 0) top = y;
      bottom = y;
    }
  EXPECT_GT(bottom - top, kH * 8 / 10) << "the box should fill most of the height";
  EXPECT_TRUE(near(at(img, kW / 2, 0), kBlue, 0));
}

TEST(GlRender, EmissiveWithoutLightsIsExact) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    NavigationInfo { headlight FALSE }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { material Material { diffuseColor 1 1 1 emissiveColor 0 1 0 } }
            geometry Sphere { } }
    Transform { translation 0 -2.5 0 children
      Shape { appearance Appearance { material Material { } } geometry Box { } } })");
  const Image img = render(t->world, kW, kH);
  // No headlight, no lights: only the emissive colour remains; the plain box is black.
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kGreen, 0)) << str(at(img, kW / 2, kH / 2));
  int x, y;
  project({0, -1.5f, 1}, x, y);
  EXPECT_TRUE(near(at(img, x, y + 4), Rgb{0, 0, 0}, 0)) << str(at(img, x, y + 4));
}

TEST(GlRender, PointLightFallsOffAndUnlitShapesAreWhite) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    NavigationInfo { headlight FALSE }
    Viewpoint { position 0 0 5 }
    PointLight { location -1.5 0 3 attenuation 0 0 0.5 }
    Transform { translation -1.5 0 0 children
      Shape { appearance Appearance { material Material { diffuseColor 1 1 1 } }
              geometry Box { size 1 1 1 } } }
    Transform { translation 1.5 0 0 children Shape { geometry Box { size 1 1 1 } } })");
  const Image img = render(t->world, kW, kH);
  int x, y;
  project({-1.5f, 0, 0.5f}, x, y);
  // 2.5 units away, attenuation 1 / (0.5 d^2) = 0.32: grey, not white.
  const Rgb lit = at(img, x, y);
  EXPECT_NEAR(lit.r, 0.32 * 255, 6) << str(lit);
  project({1.5f, 0, 0.5f}, x, y);
  EXPECT_TRUE(near(at(img, x, y), Rgb{255, 255, 255}, 0)) << str(at(img, x, y));
}

TEST(GlRender, SpotLightLightsItsConeOnly) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    NavigationInfo { headlight FALSE }
    Viewpoint { position 0 0 5 }
    SpotLight { location 0 0 3 direction 0 0 -1 beamWidth 0.1 cutOffAngle 0.2 }
    Shape { appearance Appearance { material Material { diffuseColor 1 1 1 } }
            geometry IndexedFaceSet { coord Coordinate { point [ -3 -3 0, 3 -3 0, 3 3 0, -3 3 0 ] }
                                      coordIndex [ 0 1 2 3 ] } })");
  const Image img = render(t->world, kW, kH);
  // Straight below the light: inside the beam, N.L = 1, no attenuation: full white.
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), Rgb{255, 255, 255}, 2)) << str(at(img, kW / 2, kH / 2));
  int x, y;
  project({0.45f, 0, 0}, x, y);  // atan(0.45 / 3) = 0.149: between beam and cut-off
  const Rgb edge = at(img, x, y);
  EXPECT_GT(edge.r, 40);
  EXPECT_LT(edge.r, 215);
  project({1.5f, 0, 0}, x, y);  // atan(1.5 / 3) = 0.46 > the cut-off: dark
  EXPECT_TRUE(near(at(img, x, y), Rgb{0, 0, 0}, 0)) << str(at(img, x, y));
}

TEST(GlRender, SolidBoxesAreCulledFromInsideTwoSidedFacesAreNot) {
  HANIM_REQUIRE_GL();
  Camera inside;
  inside.position = {0, 0, 0};
  auto solid = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
            geometry Box { size 4 4 4 } })");
  Image img = render(solid->world, kW, kH, &inside);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kBlue, 0)) << str(at(img, kW / 2, kH / 2));
  auto open = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
            geometry IndexedFaceSet { solid FALSE
              coord Coordinate { point [ -2 -2 -2, 2 -2 -2, 2 2 -2, -2 2 -2 ] }
              coordIndex [ 0 1 2 3 -1 ] } })");
  img = render(open->world, kW, kH, &inside);
  // Seen from its back and lit from behind: two-sided lighting turns the normal to the viewer.
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), kRed, 2)) << str(at(img, kW / 2, kH / 2));
}

TEST(GlRender, ClockwiseFaceSetIsCulledFromTheRightSide) {
  HANIM_REQUIRE_GL();
  // The quad is clockwise seen from +Z; ccw FALSE makes +Z its front, so it is visible.
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
            geometry IndexedFaceSet { ccw FALSE
              coord Coordinate { point [ -1 -1 0, -1 1 0, 1 1 0, 1 -1 0 ] }
              coordIndex [ 0 1 2 3 -1 ] } })");
  EXPECT_TRUE(near(at(render(t->world, kW, kH), kW / 2, kH / 2), kRed, 2));
  auto ccw = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
            geometry IndexedFaceSet {
              coord Coordinate { point [ -1 -1 0, -1 1 0, 1 1 0, 1 -1 0 ] }
              coordIndex [ 0 1 2 3 -1 ] } })");
  EXPECT_TRUE(near(at(render(ccw->world, kW, kH), kW / 2, kH / 2), kBlue, 0));
}

TEST(GlRender, TransparencyBlendsOverTheBackground) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { material Material { diffuseColor 1 0 0 transparency 0.5 } }
            geometry Box { } })");
  const Rgb c = at(render(t->world, kW, kH), kW / 2, kH / 2);
  EXPECT_TRUE(near(c, Rgb{128, 0, 128}, 3)) << str(c);
}

TEST(GlRender, PixelTextureReplacesTheDiffuseColour) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Background { skyColor 0 0 1 }
    Viewpoint { position 0 0 5 }
    Shape { appearance Appearance { texture PixelTexture { image 2 1 3 0xff0000 0x00ff00 } }
            geometry Box { } })");
  const Image img = render(t->world, kW, kH);
  // The front face maps s across X: texel 0 (red) on the left, texel 1 (green) on the right.
  int x, y;
  project({-0.5f, 0, 1}, x, y);
  EXPECT_TRUE(near(at(img, x, y), kRed, 4)) << str(at(img, x, y));
  project({0.5f, 0, 1}, x, y);
  EXPECT_TRUE(near(at(img, x, y), kGreen, 4)) << str(at(img, x, y));
}

TEST(GlRender, MinifiedTexturesUseTheirMipmaps) {
  HANIM_REQUIRE_GL();
  // A 16x16 red/green checkerboard of single texels (odd-sized levels on the way down are
  // covered by the 6x6 case), on a box far away: each pixel covers many texels, so the renderer
  // samples the small mipmap levels it builds itself. They average to dark yellow; without
  // them the texture would be incomplete (black) or alias to pure red or green.
  for (int n : {16, 6}) {
    std::string image =
        "PixelTexture { image " + std::to_string(n) + " " + std::to_string(n) + " 3";
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) image += (x + y) % 2 ? " 0xff0000" : " 0x00ff00";
    image += " }";
    auto t = world_from_text(R"(
      Background { skyColor 0 0 1 }
      Viewpoint { position 0 0 5 }
      Transform { scale 0.02 0.02 0.02 children
        Shape { appearance Appearance { texture )" +
                             image + R"( } geometry Box { } } })");
    const Image img = render(t->world, kW, kH);
    const Rgb c = at(img, kW / 2, kH / 2);
    EXPECT_TRUE(near(c, Rgb{128, 128, 0}, 24)) << n << "x" << n << ": " << str(c);
  }
}

TEST(GlRender, VertexColoursInterpolate) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(R"(
    Viewpoint { position 0 0 5 }
    Shape { geometry IndexedFaceSet {
      coord Coordinate { point [ -2 -2 0, 2 -2 0, 0 2 0 ] } coordIndex [ 0 1 2 ]
      color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] } } })");
  const Image img = render(t->world, kW, kH);
  int x, y;
  project({0, -2.0f / 3, 0}, x, y);  // the centroid: a third of each
  EXPECT_TRUE(near(at(img, x, y), Rgb{85, 85, 85}, 6)) << str(at(img, x, y));
}

constexpr const char* kJoints = R"(
  Background { skyColor 0 0 1 }
  Viewpoint { position 0 0 5 }
  PROTO Joint [ exposedField SFVec3f translation 0 0 0  exposedField MFNode children [] ] {
    Transform { translation IS translation children IS children } }
  DEF Root Joint { translation 0 1 0 children [
    DEF Arm Joint { translation 1 0 0 children
      Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
              geometry Box { size 0.4 0.4 0.4 } } } ] })";

TEST(GlRender, TransformOverridesMoveAJointsSubtree) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(kJoints);
  const vrml::Node* arm = nullptr;
  for (const WorldNode& n : t->world.nodes)
    if (n.source && n.source->def_name == "Arm") arm = n.source;
  ASSERT_NE(arm, nullptr);
  int rx, ry, mx, my;
  project({1, 1, 0.2f}, rx, ry);
  project({-1, -1, 0.2f}, mx, my);
  Image img = render(t->world, kW, kH);
  EXPECT_TRUE(near(at(img, rx, ry), kRed, 2));
  EXPECT_TRUE(near(at(img, mx, my), kBlue, 0));
  TransformOverrides moved;
  moved[arm] = rigid({}, {-1, -1, 0});
  Renderer& r = *gl().renderer;
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera = r.default_camera(float(kW) / kH);
  p.overrides = &moved;
  ASSERT_TRUE(r.render_image(p, img, 1).ok());
  EXPECT_TRUE(near(at(img, rx, ry), kBlue, 0)) << str(at(img, rx, ry));
  EXPECT_TRUE(near(at(img, mx, my), kRed, 2)) << str(at(img, mx, my));
  // Bounds follow the override too.
  EXPECT_NEAR(r.bounds(&moved).center().x, -1, 1e-5f);
}

TEST(GlRender, SkeletonOverlayDrawsJointsAndBones) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(kRedBox);
  const std::vector<Vec3> joints = {{0, 0, 2}, {1, 0, 2}};
  const std::vector<int> parents = {-1, 0};
  SkeletonOverlay sk;
  sk.positions = joints;
  sk.parents = parents;
  sk.line_color = {0, 1, 0};
  sk.point_color = {1, 1, 1};
  sk.point_size = 7;
  const Image img = render(t->world, kW, kH, nullptr, nullptr, &sk);
  int x, y;
  project({0, 0, 2}, x, y);
  EXPECT_TRUE(near(at(img, x, y), Rgb{255, 255, 255}, 0)) << str(at(img, x, y));
  // The bone is a one-pixel line: look for it within a pixel of its midpoint.
  project({0.5f, 0, 2}, x, y);
  bool found = false;
  for (int dy = -1; dy <= 1; ++dy) found = found || near(at(img, x, y + dy), kGreen, 0);
  EXPECT_TRUE(found) << str(at(img, x, y));
}

TEST(GlRender, RenderingIsDeterministicAndPrepareKeepsTheWorld) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "figure.wrl");
  const Image a = render(t->world, 200, 150);
  Renderer& r = *gl().renderer;
  ASSERT_TRUE(r.prepare(1, 64, 48).ok());
  DrawParams p;
  p.width = 200;
  p.height = 150;
  p.camera = r.default_camera(200.0f / 150);
  Image b;
  ASSERT_TRUE(r.render_image(p, b, 1).ok());
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(GlRender, MultisamplingSmoothsEdgesOnly) {
  HANIM_REQUIRE_GL();
  auto t = world_from_text(kRedBox);
  const Image one = render(t->world, kW, kH, nullptr, nullptr, nullptr, 1);
  const Image four = render(t->world, kW, kH, nullptr, nullptr, nullptr, 4);
  const ImageDifference d = compare_images(one, four, 8);
  EXPECT_GT(d.pixels_over, 0u);                          // edges differ
  EXPECT_LT(d.fraction_over, 0.02);                      // nothing else
  EXPECT_TRUE(near(at(four, kW / 2, kH / 2), kRed, 2));  // the inside is the same
}

TEST(GlRender, Errors) {
  HANIM_REQUIRE_GL();
  Status s;
  auto fresh = Renderer::create(gl().context->resolver(), s);
  ASSERT_TRUE(fresh) << format(s);
  DrawParams p;
  p.width = 10;
  p.height = 10;
  Image img;
  EXPECT_EQ(fresh->render_image(p, img).code, ErrorCode::NotUploaded);
  ASSERT_TRUE(fresh->upload(World()).ok());
  p.width = 0;
  EXPECT_EQ(fresh->render_image(p, img).code, ErrorCode::BadSize);
  p.width = 20000;
  EXPECT_EQ(fresh->draw(p).code, ErrorCode::BadSize);
  fresh.reset();
  auto none = Renderer::create([](const char*) -> GlFunction { return nullptr; }, s);
  EXPECT_FALSE(none);
  EXPECT_EQ(s.code, ErrorCode::GlFunctionMissing);
  EXPECT_NE(s.message.find("gl"), std::string::npos);
}

// A red box on the left, a textured one on the right, a white line between them and a sky with
// two bands: four programs in one frame (the plain surface, the textured one, lines, Background).
constexpr const char* kLeftBox = R"(
  Transform { translation -1.2 0 0 children Shape {
    appearance Appearance { material Material { diffuseColor 1 0 0 specularColor 1 1 1 } }
    geometry Sphere { radius 0.8 } } })";
constexpr const char* kRightBox = R"(
  Transform { translation 1.2 0 0 children Shape {
    appearance Appearance { texture PixelTexture { image 2 1 3 0xff0000 0x00ff00 } }
    geometry Box { size 1.2 1.2 1.2 } } })";
constexpr const char* kLine = R"(
  Shape { geometry IndexedLineSet { coord Coordinate { point [ -0.3 -1 0, 0.3 1 0 ] }
                                    coordIndex [ 0 1 ] } })";
constexpr const char* kSky = R"(
  Viewpoint { position 0 0 5 }
  Background { skyColor [ 0 0 1, 0 0 0.4 ] skyAngle [ 1.5 ] })";

TEST(GlRender, ProgramsAreBuiltAtTheirFirstUse) {
  HANIM_REQUIRE_GL();
  Status s;
  auto fresh = Renderer::create(gl().context->resolver(), s);
  ASSERT_TRUE(fresh) << format(s);
  EXPECT_EQ(fresh->programs_built(), 1);  // the plain surface program, which create checks
  DrawParams p;
  p.width = kW;
  p.height = kH;
  p.camera.position = {0, 0, 5};
  Image img;
  auto plain = world_from_text(std::string(kRedBox) + kLeftBox);
  ASSERT_TRUE(fresh->upload(plain->world).ok());
  ASSERT_TRUE(fresh->render_image(p, img, 1).ok());
  EXPECT_EQ(fresh->programs_built(), 1);
  auto all = world_from_text(std::string(kSky) + kLeftBox + kRightBox + kLine);
  ASSERT_TRUE(fresh->upload(all->world).ok());
  Image first;
  ASSERT_TRUE(fresh->render_image(p, first, 1).ok());
  EXPECT_EQ(fresh->programs_built(), 4);
  ASSERT_TRUE(fresh->build_programs().ok());
  EXPECT_EQ(fresh->programs_built(), 18);
  Image again;
  ASSERT_TRUE(fresh->render_image(p, again, 1).ok());
  EXPECT_EQ(fresh->programs_built(), 18);
  EXPECT_EQ(first.rgba, again.rgba);
  // And as the process's renderer draws it, whose programs other tests built in another order.
  EXPECT_EQ(render(all->world, kW, kH, nullptr, nullptr, nullptr, 1).rgba, first.rgba);
}

// Each shape's program gets the frame's projection, lights and Fog, whichever program drew
// before it: in one frame every shape looks as it does alone.
TEST(GlRender, EachShapeDrawsWithItsOwnProgramInOneFrame) {
  HANIM_REQUIRE_GL();
  for (const char* fog : {"", "Fog { color 1 1 1 visibilityRange 12 }"}) {
    for (const char* light : {"", "PointLight { location 0 2 3 }"}) {
      SCOPED_TRACE(std::string(fog) + light);
      const std::string env = std::string(kSky) + fog + light;
      auto all = world_from_text(env + kLeftBox + kRightBox + kLine);
      auto left = world_from_text(env + kLeftBox);
      auto right = world_from_text(env + kRightBox);
      auto line = world_from_text(env + kLine);
      const Image a = render(all->world, kW, kH, nullptr, nullptr, nullptr, 1);
      const Image l = render(left->world, kW, kH, nullptr, nullptr, nullptr, 1);
      const Image r = render(right->world, kW, kH, nullptr, nullptr, nullptr, 1);
      const Image n = render(line->world, kW, kH, nullptr, nullptr, nullptr, 1);
      int x0, y0, x1, y1;
      project({-0.35f, 1, 0}, x0, y0);
      project({0.35f, -1, 0}, x1, y1);
      int differing = 0, checked = 0;
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          const bool middle = x >= x0 - 2 && x <= x1 + 2;  // the line, and the gap around it
          const Image& alone = middle ? n : x < kW / 2 ? l : r;
          ++checked;
          if (!near(at(a, x, y), at(alone, x, y), 1)) ++differing;
        }
      EXPECT_EQ(differing, 0) << "of " << checked << " pixels";
      // Not a blank picture: the sphere is lit red, the box shows its texels.
      int x, y;
      project({-1.2f, 0, 0.8f}, x, y);
      EXPECT_GT(at(a, x, y).r, 100) << str(at(a, x, y));
      project({1.5f, 0, 0.6f}, x, y);
      EXPECT_GT(at(a, x, y).g, 100) << str(at(a, x, y));
    }
  }
}

TEST(GlRender, SampleFigureMatchesItsGolden) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "figure.wrl");
  test::expect_golden(render(t->world, kW, kH), "figure_400x300");
}

TEST(GlRender, SampleFigureWithSkeletonMatchesItsGolden) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "figure.wrl");
  std::vector<Mat4> m;
  compute_transforms(t->world, nullptr, m);
  const auto humanoids = find_humanoids(*t->parsed.scene);
  ASSERT_EQ(humanoids.size(), 1u);
  const std::vector<Vec3> centres = joint_centers(t->world, m, humanoids[0].joints);
  SkeletonOverlay sk;
  sk.positions = centres;
  sk.parents = humanoids[0].joint_parents;
  Camera framed = frame_bounds(world_bounds(t->world, m), float(kW) / kH);
  test::expect_golden(render(t->world, kW, kH, &framed, nullptr, &sk), "figure_skeleton_400x300");
}

}  // namespace
}  // namespace hanim::render
