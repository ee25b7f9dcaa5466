// Background, Fog, the lighting model's terms and TextureTransform (clauses 6.5, 6.19, 4.14,
// 6.53) drawn through OSMesa: pixels against the spec's equations computed here on the CPU, the
// Background's and Fog's coordinate systems, panorama faces the way up the spec says, bad input
// repaired with a warning, and one small world per feature (tests/render/data/bg_*.wrl, fog_*,
// light_*, headlight_off, texture_transform) against its golden image.
#include <gtest/gtest.h>

#include <algorithm>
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
constexpr float kPi = 3.14159265f;

std::filesystem::path data(const std::string& name) {
  return std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" / name;
}

Rgb rgb(Vec3 c) {
  auto q = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255)); };
  return {q(c.x), q(c.y), q(c.z)};
}

// The view ray through the centre of pixel (x, y) of a kW x kH picture (model space).
Vec3 ray(const Camera& c, int x, int y) {
  const float t = std::tan(c.field_of_view / 2), half = kH / 2.0f;
  const Vec3 eye{(x + 0.5f - kW / 2.0f) / half * t, (half - y - 0.5f) / half * t, -1};
  return normalize(rotate(c.orientation, eye));
}

Camera viewpoint_camera(const World& w) {
  std::vector<Mat4> m;
  compute_transforms(w, nullptr, m);
  return default_camera(w, m, float(kW) / kH);
}

// Clause 6.5 for a ray in the Background's space: sky by the angle from +Y, the ground in front
// of it by the angle from -Y up to its last angle. `edge`: how close the ray is to a hard edge.
Vec3 spec_background(const BackgroundData& b, Vec3 d, float* edge = nullptr) {
  const float from_top = std::acos(std::clamp(d.y, -1.0f, 1.0f)), from_bottom = kPi - from_top;
  auto band = [](const std::vector<Vec3>& c, const std::vector<float>& a, float angle) {
    for (std::size_t i = 1; i < c.size(); ++i)
      if (angle <= a[i - 1]) {
        const float a0 = i > 1 ? a[i - 2] : 0, span = a[i - 1] - a0;
        const float t = span > 0 ? (angle - a0) / span : 1;
        return c[i - 1] * (1 - t) + c[i] * t;
      }
    return c.back();
  };
  if (edge) *edge = b.ground_angle.empty() ? 10 : std::fabs(from_bottom - b.ground_angle.back());
  if (!b.ground_angle.empty() && from_bottom <= b.ground_angle.back())
    return band(b.ground_color, b.ground_angle, from_bottom);
  return band(b.sky_color, b.sky_angle, from_top);
}

// Every 37th pixel of the picture that shows the Background is the spec's colour for its ray.
void expect_background_as_spec(const World& w, const Image& img, const Camera& camera) {
  int checked = 0;
  for (int y = 3; y < kH; y += 37)
    for (int x = 5; x < kW; x += 37) {
      float edge = 0;
      const Vec3 d = ray(camera, x, y);
      const Rgb want = rgb(spec_background(w.backdrop, d, &edge));
      if (edge < 0.01f) continue;  // the ground's rim: a hard edge, a pixel either way
      if (std::fabs(d.x) < 0.2f && std::fabs(d.y - ray(camera, kW / 2, kH / 2).y) < 0.1f)
        continue;  // where a box may stand in front
      ++checked;
      EXPECT_TRUE(near(at(img, x, y), want, 3))
          << x << "," << y << " " << str(at(img, x, y)) << " want " << str(want);
    }
  EXPECT_GT(checked, 50);
}

TEST(EnvironmentGl, SkyGradientFollowsTheAngleFromStraightUp) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("bg_sky_gradient.wrl"));
  ASSERT_TRUE(t->world.backdrop.needs_drawing());
  const Camera c = viewpoint_camera(t->world);
  const Image img = render(t->world, kW, kH);
  expect_background_as_spec(t->world, img, c);
  // Just above the box: 1.0708 rad from the zenith, 7 % of the way from red to green.
  EXPECT_TRUE(
      near(at(img, kW / 2, 60), rgb(spec_background(t->world.backdrop, ray(c, kW / 2, 60))), 3));
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), Rgb{255, 255, 255}, 1));  // the box in front
}

TEST(EnvironmentGl, GroundIsInFrontOfTheSkyUpToItsLastAngle) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("bg_ground.wrl"));
  const Camera c = viewpoint_camera(t->world);
  const Image img = render(t->world, kW, kH);
  expect_background_as_spec(t->world, img, c);
  // Somewhere on the picture the ground ends below the horizon and the sky shows under it.
  int sky_below_horizon = 0;
  for (int y = 0; y < kH; ++y)
    if (ray(c, kW / 2, y).y < -0.05f && near(at(img, kW / 2, y), rgb({0.2f, 0.4f, 0.8f}), 2))
      ++sky_below_horizon;
  EXPECT_GT(sky_below_horizon, 10);
}

TEST(EnvironmentGl, BackgroundTurnsWithItsTransformButNeverMoves) {
  HANIM_REQUIRE_GL();
  const char* sky = "Background { skyColor [ 1 0 0, 0 0 1 ] skyAngle [ 1.5708 ] }";
  auto plain = world_from_text(sky);
  // Upside down, far away and scaled: only the rotation counts.
  auto turned = world_from_text(std::string("Transform { rotation 0 0 1 3.14159265 translation 0 "
                                            "1000 0 scale 5 5 5 children ") +
                                sky + " }");
  Camera c;  // at (0 0 10) looking down -Z, field of view 0.785
  Image a = render(plain->world, kW, kH, &c), b = render(turned->world, kW, kH, &c);
  // Red (zenith) fades to blue at the horizon, then blue below: the top row is reddish.
  EXPECT_GT(at(a, kW / 2, 0).r, 40) << str(at(a, kW / 2, 0));
  EXPECT_TRUE(near(at(a, kW / 2, kH - 1), Rgb{0, 0, 255}, 1)) << str(at(a, kW / 2, kH - 1));
  EXPECT_TRUE(near(at(b, kW / 2, 0), Rgb{0, 0, 255}, 1)) << str(at(b, kW / 2, 0));
  EXPECT_GT(at(b, kW / 2, kH - 1).r, 40) << str(at(b, kW / 2, kH - 1));
  // The camera moving far does not move the Background.
  Camera moved = c;
  moved.position = {300, -50, 77};
  const Image m = render(plain->world, kW, kH, &moved);
  const ImageDifference d = compare_images(a, m, 1);
  EXPECT_EQ(d.fraction_over, 0.0) << d.max_abs;
}

// Looking straight at each face of the panorama cube: its image shown the way up clause 6.5
// says (top-left quadrant red, top-right green, bottom-left blue, bottom-right the face's own).
TEST(EnvironmentGl, PanoramaFacesAreTheRightWayUp) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("bg_panorama.wrl"));
  for (const WorldWarning& w : t->world.warnings) ADD_FAILURE() << w.message;
  for (int f = 0; f < 6; ++f) EXPECT_GE(t->world.backdrop.panorama[f], 0) << f;
  struct Face {
    const char* name;
    Quat orientation;
    Rgb own;
  };
  const Face faces[] = {
      {"front", Quat{}, {255, 255, 255}},
      {"back", quat_from_axis_angle({0, 1, 0}, kPi), {255, 255, 0}},
      {"left", quat_from_axis_angle({0, 1, 0}, kPi / 2), {0, 255, 255}},
      {"right", quat_from_axis_angle({0, 1, 0}, -kPi / 2), {255, 0, 255}},
      {"top", quat_from_axis_angle({1, 0, 0}, kPi / 2), {128, 128, 128}},    // +Z up
      {"bottom", quat_from_axis_angle({1, 0, 0}, -kPi / 2), {255, 128, 0}},  // -Z up
  };
  for (const Face& face : faces) {
    Camera c;
    c.orientation = face.orientation;
    c.field_of_view = 1.2f;
    const Image img = render(t->world, kW, kH, &c);
    // Quadrant centres: 0.5 of the way from the face's centre to its edges.
    const int dx = int(0.5f / std::tan(0.6f) * kH / 2), l = kW / 2 - dx, r = kW / 2 + dx,
              top = kH / 2 - dx, bottom = kH / 2 + dx;
    const Rgb top_left = std::string(face.name) == "front"
                             ? rgb(spec_background(t->world.backdrop, ray(c, l, top)))
                             : Rgb{255, 0, 0};  // the front's is clear: the sky shows
    EXPECT_TRUE(near(at(img, l, top), top_left, 3)) << face.name << " " << str(at(img, l, top));
    EXPECT_TRUE(near(at(img, r, top), Rgb{0, 255, 0}, 3)) << face.name;
    EXPECT_TRUE(near(at(img, l, bottom), Rgb{0, 0, 255}, 3)) << face.name;
    EXPECT_TRUE(near(at(img, r, bottom), face.own, 3))
        << face.name << " " << str(at(img, r, bottom));
  }
}

TEST(EnvironmentGl, PanoramaFacesKeepTheTextureLimits) {
  WorldOptions options;
  options.textures.max_dimension = 4;  // the faces are 8 x 8
  auto t = world_from_file(data("bg_panorama.wrl"), options);
  const World& w = t->world;
  ASSERT_EQ(w.warnings.size(), 6u);
  for (const WorldWarning& warning : w.warnings) {
    EXPECT_EQ(warning.code, WorldWarningCode::TextureTooLarge);
    EXPECT_NE(warning.detail.find("Url '"), std::string::npos) << warning.detail;
  }
  for (int face : w.backdrop.panorama) EXPECT_EQ(face, -1);
  EXPECT_TRUE(w.textures.empty());
  EXPECT_TRUE(w.backdrop.needs_drawing());  // the sky and ground are still drawn
}

TEST(EnvironmentGl, BadBackgroundIsRepairedAndWarned) {
  auto t = world_from_text(R"(
    Background { skyColor [ 0 0 1, 1 0 0, 0 1 0, 1 1 1 ] skyAngle [ 1.2, 0.5 ]
                 groundColor [ 0 0 0, 1 1 1 ] groundAngle [ 0.5, 2.5 ]
                 frontUrl "missing.png" })");
  const World& w = t->world;
  ASSERT_EQ(w.warnings.size(), 2u);
  EXPECT_EQ(w.warnings[0].code, WorldWarningCode::BadBackground);
  EXPECT_NE(w.warnings[0].detail.find("skyAngle decreasing"), std::string::npos)
      << w.warnings[0].detail;
  EXPECT_NE(w.warnings[0].detail.find("4 skyColor for 2 skyAngle"), std::string::npos);
  EXPECT_NE(w.warnings[0].detail.find("groundAngle outside [0, pi/2]"), std::string::npos);
  EXPECT_NE(w.warnings[0].detail.find("2 groundColor for 2 groundAngle"), std::string::npos);
  EXPECT_EQ(w.warnings[1].code, WorldWarningCode::TextureNotLoaded);
  EXPECT_NE(w.warnings[1].detail.find("frontUrl 'missing.png'"), std::string::npos)
      << w.warnings[1].detail;
  ASSERT_EQ(w.backdrop.sky_color.size(), 3u);  // the fourth colour has no angle
  EXPECT_EQ(w.backdrop.sky_angle, (std::vector<float>{1.2f, 1.2f}));
  EXPECT_EQ(w.backdrop.ground_angle, (std::vector<float>{0.5f}));
  EXPECT_EQ(w.backdrop.panorama[BackgroundData::Front], -1);
  EXPECT_TRUE(w.backdrop.needs_drawing());
  // Too few colours: the angles without one are ignored.
  auto few = world_from_text("Background { skyColor [ 0 0 1 ] skyAngle [ 1, 2 ] }");
  ASSERT_EQ(few->world.warnings.size(), 1u);
  EXPECT_EQ(few->world.warnings[0].code, WorldWarningCode::BadBackground);
  EXPECT_TRUE(few->world.backdrop.sky_angle.empty());
  EXPECT_FALSE(few->world.backdrop.needs_drawing());  // one colour: the clear colour is the sky
  // The rest is still drawn.
  HANIM_REQUIRE_GL();
  Camera c;
  const Image img = render(w, kW, kH, &c);
  EXPECT_TRUE(near(at(img, kW / 2, 0), rgb(spec_background(w.backdrop, ray(c, kW / 2, 0))), 3))
      << str(at(img, kW / 2, 0));
}

// Eye distance and pixel of the point (x, 0, z) seen by a camera at (0 0 10) looking down -Z
// (field of view 0.785398).
struct Probe {
  int px, py;
  float distance;
};
Probe probe(float x, float y, float z) {
  const float f = kH / 2.0f / std::tan(0.785398f / 2), depth = 10 - z;
  return {int(std::lround(kW / 2.0f + x / depth * f - 0.5f)),
          int(std::lround(kH / 2.0f - y / depth * f - 0.5f)),
          std::sqrt(x * x + y * y + depth * depth)};
}

TEST(EnvironmentGl, FogBlendsByEyeDistance) {
  HANIM_REQUIRE_GL();
  for (const char* name : {"fog_linear", "fog_exponential"}) {
    const bool linear = std::string(name) == "fog_linear";
    auto t = world_from_file(data(std::string(name) + ".wrl"));
    EXPECT_EQ(t->world.fog.type, linear ? FogData::Type::Linear : FogData::Type::Exponential);
    const Image img = render(t->world, kW, kH);
    // The front face centres of the boxes at x -1, 0, 2 (z 7, 4, 1).
    for (const auto& [x, z] : {std::pair{-1.0f, 7.0f}, {0.0f, 4.0f}, {2.0f, 1.0f}}) {
      const Probe p = probe(x, 0, z);
      const float range = 10, d = p.distance;
      const float f0 = linear ? (range - d) / range : std::exp(-d / (range - d));
      const Rgb want = rgb(Vec3{1, 1, 1} * (1 - f0) + Vec3{1, 0, 0} * f0);
      EXPECT_TRUE(near(at(img, p.px, p.py), want, 3))
          << name << " d " << d << ": " << str(at(img, p.px, p.py)) << " want " << str(want);
    }
    EXPECT_TRUE(near(at(img, 2, 2), Rgb{0, 0, 77}, 1)) << "the Background is not fogged";
  }
}

TEST(EnvironmentGl, FogRangeIsInTheFogsCoordinateSystem) {
  HANIM_REQUIRE_GL();
  const std::string boxes = R"(
    NavigationInfo { headlight FALSE }
    Viewpoint { position 0 0 10 }
    Shape { appearance Appearance { material Material { emissiveColor 1 0 0 } }
            geometry Box { } })";
  auto scaled =
      world_from_text("Transform { scale 2 2 2 children Fog { visibilityRange 6 } }" + boxes);
  auto plain = world_from_text("Fog { visibilityRange 12 }" + boxes);
  auto none = world_from_text(boxes);
  Camera c;
  const Image a = render(scaled->world, kW, kH, &c), b = render(plain->world, kW, kH, &c),
              n = render(none->world, kW, kH, &c);
  EXPECT_EQ(compare_images(a, b, 1).fraction_over, 0.0);
  const Probe p = probe(0, 0, 1);  // 9 m away: f0 = 3 / 12
  EXPECT_TRUE(near(at(a, p.px, p.py), rgb({1, 0.75f, 0.75f}), 3)) << str(at(a, p.px, p.py));
  EXPECT_TRUE(near(at(n, p.px, p.py), Rgb{255, 0, 0}, 1));
}

TEST(EnvironmentGl, TheFirstBackgroundAndFogAreBound) {
  auto t = world_from_text(R"(
    Transform { rotation 0 1 0 1 children [
      Background { skyColor [ 1 0 0, 0 1 0 ] skyAngle [ 1 ] }
      Fog { color 0 1 0 fogType "EXPONENTIAL" visibilityRange 20 } ] }
    Background { skyColor 0 0 1 }
    Fog { visibilityRange 5 })");
  const World& w = t->world;
  EXPECT_TRUE(w.warnings.empty());
  ASSERT_TRUE(w.backdrop.present);
  EXPECT_EQ(w.backdrop.node, 0);
  EXPECT_EQ(w.backdrop.sky_color.size(), 2u);
  EXPECT_EQ(w.background, Vec3(1, 0, 0));  // the clear colour: skyColor[0]
  EXPECT_EQ(w.fog.node, 0);
  EXPECT_EQ(w.fog.type, FogData::Type::Exponential);
  EXPECT_EQ(w.fog.visibility_range, 20.0f);
  EXPECT_EQ(w.fog.color, Vec3(0, 1, 0));
}

TEST(EnvironmentGl, BadFogIsRepairedAndWarned) {
  auto t = world_from_text("Fog { fogType \"FOGGY\" visibilityRange -3 } Fog { }");
  ASSERT_EQ(t->world.warnings.size(), 2u);
  EXPECT_EQ(t->world.warnings[0].code, WorldWarningCode::BadFog);
  EXPECT_NE(t->world.warnings[0].detail.find("'FOGGY'"), std::string::npos);
  EXPECT_EQ(t->world.warnings[1].code, WorldWarningCode::BadFog);
  EXPECT_EQ(t->world.fog.type, FogData::Type::Linear);
  EXPECT_EQ(t->world.fog.visibility_range, 0.0f);
}

// The point of the plane z = 0 under the centre of pixel (px, py), seen as probe() sees.
Vec3 on_plane(int px, int py) {
  const float f = kH / 2.0f / std::tan(0.785398f / 2);
  return {(px + 0.5f - kW / 2.0f) / f * 10, (kH / 2.0f - py - 0.5f) / f * 10, 0};
}

// Lighting (4.14.4) on the white plane z = 0 of the light_*.wrl worlds, seen from (0 0 10):
// `spec` gives the grey level at distance r from the plane's centre; probes every 5th pixel
// along a row just below the middle, out to r = 2.9 m.
void expect_plane(const Image& img, const char* name, float (*spec)(float r)) {
  for (int px = kW / 2; px < kW; px += 5) {
    const Vec3 p = on_plane(px, kH / 2 + 1);
    const float r = std::hypot(p.x, p.y);
    if (r > 2.9f) break;
    const float v = spec(r);
    if (std::isnan(v)) continue;  // at an edge
    const Rgb want = rgb({v, v, v});
    EXPECT_TRUE(near(at(img, px, kH / 2 + 1), want, 2))
        << name << " r " << r << ": " << str(at(img, px, kH / 2 + 1)) << " want " << str(want);
  }
}

TEST(EnvironmentGl, SpotLightBeamWidthAndCutOff) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("light_spot.wrl"));
  expect_plane(render(t->world, kW, kH), "spot", [](float r) {
    const float angle = std::atan(r / 5), cos = std::cos(angle);
    if (std::fabs(angle - 0.4f) < 0.01f) return NAN;
    const float spot = angle >= 0.4f ? 0 : angle <= 0.2f ? 1 : (angle - 0.4f) / (0.2f - 0.4f);
    return spot * cos;
  });
}

TEST(EnvironmentGl, PointLightAttenuationIsClampedToOne) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("light_point_attenuation.wrl"));
  expect_plane(render(t->world, kW, kH), "attenuation", [](float r) {
    const float d = std::sqrt(r * r + 1);
    return 1 / std::max(0.25f * d * d, 1.0f) / d;  // times N.L = 1 / d
  });
}

TEST(EnvironmentGl, NoLightBeyondTheRadiusNotEvenAmbient) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("light_radius.wrl"));
  const Image img = render(t->world, kW, kH);
  expect_plane(img, "radius", [](float r) {
    const float d = std::sqrt(r * r + 1);
    if (std::fabs(d - 2) < 0.05f) return NAN;
    return d > 2 ? 0.0f : 1.0f;  // inside: ambient 1 + diffuse, clamped
  });
  // A light in a scaled Transform: location, radius and distance all in its own units.
  auto scaled = world_from_text(R"(
    NavigationInfo { headlight FALSE }
    Background { skyColor 0 0 0.3 }
    Viewpoint { position 0 0 10 }
    Transform { scale 2 2 2 children
      PointLight { location 0 0 0.5 radius 1 ambientIntensity 1 attenuation 0 0 1 } }
    Shape {
      appearance Appearance { material Material { diffuseColor 1 1 1 ambientIntensity 0 } }
      geometry IndexedFaceSet { coord Coordinate { point [ -3 -3 0, 3 -3 0, 3 3 0, -3 3 0 ] }
                                coordIndex [ 0 1 2 3 -1 ] } })");
  expect_plane(render(scaled->world, kW, kH), "scaled radius", [](float r) {
    const float d = std::sqrt(r * r + 1);  // metres; light units: d / 2
    if (std::fabs(d - 2) < 0.05f) return NAN;
    return d > 2 ? 0.0f : 1 / std::max(d * d / 4, 1.0f) / d;
  });
}

TEST(EnvironmentGl, AmbientTermOfEachLight) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("light_ambient.wrl"));
  const Image img = render(t->world, kW, kH);
  const Probe left = probe(-1.5f, 0, 0.05f), right = probe(1.5f, 0, 0.05f);
  EXPECT_TRUE(near(at(img, left.px, left.py), Rgb{0, 0, 0}, 1)) << str(at(img, left.px, left.py));
  const Rgb want = rgb(Vec3{0.5f * 0.6f} * Vec3{1, 0.5f, 0.25f} * Vec3{1, 1, 0.5f});
  EXPECT_TRUE(near(at(img, right.px, right.py), want, 2))
      << str(at(img, right.px, right.py)) << " want " << str(want);
}

TEST(EnvironmentGl, DirectionalLightLightsItsSiblingsOnly) {
  HANIM_REQUIRE_GL();
  auto t = world_from_file(data("light_directional_scope.wrl"));
  const Image img = render(t->world, kW, kH);
  const Probe left = probe(-1.5f, 0, 0.05f), right = probe(1.5f, 0, 0.05f);
  EXPECT_TRUE(near(at(img, left.px, left.py), Rgb{255, 255, 0}, 2))
      << str(at(img, left.px, left.py));
  EXPECT_TRUE(near(at(img, right.px, right.py), Rgb{0, 255, 0}, 2))
      << str(at(img, right.px, right.py));
}

TEST(EnvironmentGl, HeadlightIsWhiteAlongTheViewWithoutAmbient) {
  HANIM_REQUIRE_GL();
  auto off = world_from_file(data("headlight_off.wrl"));
  EXPECT_FALSE(off->world.headlight);
  Image img = render(off->world, kW, kH);
  for (const auto& [x, y] : {std::pair{kW / 2, kH / 2}, {kW / 2 + 60, kH / 2 + 40}})
    EXPECT_TRUE(near(at(img, x, y), Rgb{102, 0, 0}, 1)) << str(at(img, x, y));
  // Headlight on: the sphere's middle faces it (N.L = 1); a Material ambientIntensity of 1 adds
  // nothing, as the headlight's ambientIntensity is 0.
  auto on = world_from_text(R"(
    Viewpoint { position 0 0 6 }
    Shape { appearance Appearance { material Material {
              diffuseColor 0.5 0.5 0.5 emissiveColor 0.4 0 0 ambientIntensity 1 } }
            geometry Sphere { radius 1.5 } })");
  img = render(on->world, kW, kH);
  EXPECT_TRUE(near(at(img, kW / 2, kH / 2), rgb({0.9f, 0.5f, 0.5f}), 2))
      << str(at(img, kW / 2, kH / 2));
}

TEST(EnvironmentGl, SpecularExponentIsShininessTimes128) {
  HANIM_REQUIRE_GL();
  // shininess 0: exponent 0, the highlight is the whole specularColor wherever N.L > 0.
  auto t = world_from_text(R"(
    NavigationInfo { headlight FALSE }
    Viewpoint { position 0 0 10 }
    DirectionalLight { direction 1 0 -1 }
    Shape {
      appearance Appearance { material Material {
        diffuseColor 0 0 0 ambientIntensity 0 specularColor 0 0.5 0 shininess 0 } }
      geometry IndexedFaceSet { coord Coordinate { point [ -3 -3 0, 3 -3 0, 3 3 0, -3 3 0 ] }
                                coordIndex [ 0 1 2 3 -1 ] } })");
  const Image img = render(t->world, kW, kH);
  for (const auto& [x, y] : {std::pair{kW / 2, kH / 2}, {kW / 2 - 80, kH / 2 + 60}})
    EXPECT_TRUE(near(at(img, x, y), Rgb{0, 128, 0}, 1)) << str(at(img, x, y));
}

// The square of texture_transform.wrl spans texture coordinates 0..1 over x, y -2..2 (z 0):
// each pixel shows the texture where its coordinates land after the transform.
TEST(EnvironmentGl, TextureTransformAppliesTranslationThenRotationThenScale) {
  auto t = world_from_file(data("texture_transform.wrl"));
  ASSERT_EQ(t->world.shapes.size(), 1u);
  const glm::mat3 m = t->world.shapes[0].texture_matrix;
  // Tc' = -C x S x R x C x T x Tc: C (0.3 0.1), R 0.5 rad, S (1.5 0.8), T (0.2 0.1).
  auto spec = [](float s, float tt) {
    const float x = s + 0.2f + 0.3f, y = tt + 0.1f + 0.1f;  // T, then C
    const float rx = std::cos(0.5f) * x - std::sin(0.5f) * y,
                ry = std::sin(0.5f) * x + std::cos(0.5f) * y;  // R
    return std::pair{1.5f * rx - 0.3f, 0.8f * ry - 0.1f};      // S, then -C
  };
  for (const auto& [s, tt] : {std::pair{0.0f, 0.0f}, {1.0f, 0.0f}, {0.3f, 0.9f}, {1.0f, 1.0f}}) {
    const glm::vec3 got = m * glm::vec3(s, tt, 1);
    const auto [ws, wt] = spec(s, tt);
    EXPECT_NEAR(got.x, ws, 1e-5f) << s << "," << tt;
    EXPECT_NEAR(got.y, wt, 1e-5f) << s << "," << tt;
  }
  HANIM_REQUIRE_GL();
  const Image img = render(t->world, kW, kH);
  // The texture bilinear and repeating, as GL filters it (magnified: no mipmaps).
  const Vec3 texels[2][2] = {{{1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {1, 1, 1}}};  // [t][s]
  auto sample = [&](float s, float tt) {
    const float u = s * 2 - 0.5f, v = tt * 2 - 0.5f;
    const float u0 = std::floor(u), v0 = std::floor(v), fu = u - u0, fv = v - v0;
    auto texel = [&](float a, float b) {
      return texels[((int(b) % 2) + 2) % 2][((int(a) % 2) + 2) % 2];
    };
    return (texel(u0, v0) * (1 - fu) + texel(u0 + 1, v0) * fu) * (1 - fv) +
           (texel(u0, v0 + 1) * (1 - fu) + texel(u0 + 1, v0 + 1) * fu) * fv;
  };
  int checked = 0;
  for (int py = 0; py < kH; py += 7)
    for (int px = 0; px < kW; px += 7) {
      const Vec3 p = on_plane(px, py);
      const float s = (p.x + 2) / 4, tt = (p.y + 2) / 4;  // the square's own coordinates
      if (s < 0.02f || s > 0.98f || tt < 0.02f || tt > 0.98f) continue;
      const glm::vec3 moved = m * glm::vec3(s, tt, 1);
      const Rgb want = rgb(sample(moved.x, moved.y));
      ++checked;
      EXPECT_TRUE(near(at(img, px, py), want, 3))
          << px << "," << py << " tc " << s << "," << tt << " -> " << moved.x << "," << moved.y
          << ": " << str(at(img, px, py)) << " want " << str(want);
    }
  EXPECT_GT(checked, 300);
  // Without a TextureTransform the matrix is the identity.
  auto plain = world_from_text(R"(Shape { appearance Appearance {
      texture PixelTexture { image 1 1 3 0xff0000 } } geometry Box { } })");
  ASSERT_EQ(plain->world.shapes.size(), 1u);
  EXPECT_EQ(plain->world.shapes[0].texture_matrix, glm::mat3(1.0f));
}

class EnvironmentGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(EnvironmentGolden, MatchesItsGolden) {
  HANIM_REQUIRE_GL();
  const std::string name = GetParam();
  auto t = world_from_file(data(name + ".wrl"));
  for (const WorldWarning& w : t->world.warnings) ADD_FAILURE() << "warning: " << w.message;
  test::expect_golden(render(t->world, kW, kH), name + "_400x300");
}

INSTANTIATE_TEST_SUITE_P(Worlds, EnvironmentGolden,
                         ::testing::Values("bg_sky_gradient", "bg_ground", "bg_panorama",
                                           "fog_linear", "fog_exponential", "light_spot",
                                           "light_point_attenuation", "light_radius",
                                           "light_ambient", "light_directional_scope",
                                           "headlight_off", "texture_transform"));

}  // namespace
}  // namespace hanim::render
