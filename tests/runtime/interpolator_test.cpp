// The six interpolators of ISO/IEC 14772-1 (6.10, 6.15, 6.31, 6.32, 6.39, 6.40): piecewise
// linear between keys, clamped outside them, repeated keys, the shortest arc for orientations
// and normals, and value counts per key for Coordinate- and NormalInterpolator.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "hanim/runtime/runtime.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::runtime {
namespace {

struct Interp {
  vrml::ParseResult parsed;
  std::unique_ptr<Runtime> rt;
  const vrml::Node* n = nullptr;
  double t = 0;
  explicit Interp(const std::string& node) {
    parsed = vrml::parse_string("#VRML V2.0 utf8\nDEF I " + node + "\n", "i.wrl");
    EXPECT_TRUE(parsed.ok()) << node;
    rt = std::make_unique<Runtime>(*parsed.scene);
    n = parsed.scene->roots()[0];
    rt->advance(t);
  }
  template <class T>
  T at(float f) {
    EXPECT_TRUE(rt->post(n, "set_fraction", vrml::Value(f)));
    rt->advance(t += 1);
    return std::get<T>(*rt->value(n, "value_changed"));
  }
};

TEST(Interpolator, ScalarIsLinearAndClampedOutsideTheKeys) {
  Interp i("ScalarInterpolator { key [0.2 0.6 1] keyValue [10 20 0] }");
  EXPECT_FLOAT_EQ(i.at<float>(-5), 10);
  EXPECT_FLOAT_EQ(i.at<float>(0.2f), 10);
  EXPECT_FLOAT_EQ(i.at<float>(0.4f), 15);
  EXPECT_FLOAT_EQ(i.at<float>(0.6f), 20);
  EXPECT_FLOAT_EQ(i.at<float>(0.8f), 10);
  EXPECT_FLOAT_EQ(i.at<float>(1), 0);
  EXPECT_FLOAT_EQ(i.at<float>(3), 0);
}

TEST(Interpolator, ARepeatedKeyIsAStepToTheValueAfterIt) {
  Interp i("ScalarInterpolator { key [0 0.5 0.5 1] keyValue [0 1 5 6] }");
  EXPECT_FLOAT_EQ(i.at<float>(0.25f), 0.5f);
  EXPECT_FLOAT_EQ(i.at<float>(0.5f), 5);
  EXPECT_FLOAT_EQ(i.at<float>(0.75f), 5.5f);
  Interp first("ScalarInterpolator { key [0 0 1] keyValue [7 8 9] }");
  EXPECT_FLOAT_EQ(first.at<float>(0), 8);
}

TEST(Interpolator, NoKeySendsNothing) {
  Interp i("ScalarInterpolator { }");
  ASSERT_TRUE(i.rt->post(i.n, "set_fraction", vrml::Value(0.5f)));
  i.rt->advance(1);
  EXPECT_TRUE(i.rt->changed().empty());
  EXPECT_FLOAT_EQ(std::get<float>(*i.rt->value(i.n, "value_changed")), 0);
}

TEST(Interpolator, PositionIsLinear) {
  Interp p("PositionInterpolator { key [0 1] keyValue [0 0 0, 2 4 -6] }");
  EXPECT_EQ(p.at<vrml::Vec3f>(0.5f), (vrml::Vec3f{1, 2, -3}));
}

TEST(Interpolator, ColorIsLinearInHsvTheShorterWayRound) {
  // Clause 6.10: linear in HSV. The values are view3dscene's, read off its screenshots of an
  // emissive box at fractions 1/4 and 1/2 (255ths).
  const auto expect = [](const char* keys, float f, vrml::Color want) {
    Interp c(std::string("ColorInterpolator { key [0 1] keyValue [") + keys + "] }");
    const auto got = c.at<vrml::Color>(f);
    EXPECT_NEAR(got.r, want.r, 1e-5) << keys << " at " << f;
    EXPECT_NEAR(got.g, want.g, 1e-5) << keys << " at " << f;
    EXPECT_NEAR(got.b, want.b, 1e-5) << keys << " at " << f;
  };
  // Red (hue 0) to blue (240): through magenta (300), not through green; not the RGB mean.
  expect("1 0 0, 0 0 1", 0.25f, {1, 0, 0.5f});  // view3dscene 255 0 128
  expect("1 0 0, 0 0 1", 0.5f, {1, 0, 1});      // 255 0 255
  // A grey has no hue: it takes the other key's.
  expect("1 1 1, 0 0 1", 0.5f, {0.5f, 0.5f, 1});                      // 128 128 255
  expect("0 0 1, 0.5 0.5 0.5", 0.25f, {0.21875f, 0.21875f, 0.875f});  // 56 56 223
  expect("0 0 0, 0 1 0", 0.25f, {0.1875f, 0.25f, 0.1875f});           // 48 64 48
  // Complementary hues (undefined in the spec): green (120) to magenta (300) through cyan.
  expect("0 1 0, 1 0 1", 0.25f, {0, 1, 0.75f});  // 0 255 191
  expect("0 1 0, 1 0 1", 0.5f, {0, 0.5f, 1});    // 0 128 255
  // The keys themselves come back exactly.
  expect("0.2 0.4 0.6, 0.9 0.1 0.3", 0, {0.2f, 0.4f, 0.6f});
  expect("0.2 0.4 0.6, 0.9 0.1 0.3", 1, {0.9f, 0.1f, 0.3f});
}

TEST(Interpolator, OrientationTakesTheShortestArc) {
  // 0.1 rad to 6.1 rad about Z: the short way is through 0 (-0.183 rad), not through pi.
  Interp i("OrientationInterpolator { key [0 1] keyValue [0 0 1 0.1, 0 0 1 6.1] }");
  const auto r = i.at<vrml::Rotation>(0.5f);
  const double signed_angle = r.angle * (r.z > 0 ? 1 : -1);
  const double want = 0.1 - (0.1 + (2 * M_PI - 6.1)) / 2;  // halfway along the short arc
  double got = std::remainder(signed_angle, 2 * M_PI);
  EXPECT_NEAR(got, want, 1e-4) << r.x << " " << r.y << " " << r.z << " " << r.angle;
  // Different axes: halfway between identity and 90 degrees about X is 45 degrees about X.
  Interp j("OrientationInterpolator { key [0 1] keyValue [0 1 0 0, 1 0 0 1.5707963] }");
  const auto q = j.at<vrml::Rotation>(0.5f);
  EXPECT_NEAR(q.x, 1, 1e-5);
  EXPECT_NEAR(q.angle, 0.7853982, 1e-5);
}

TEST(Interpolator, CoordinatesInterpolatePerPoint) {
  Interp i(
      "CoordinateInterpolator { key [0 1] keyValue [0 0 0, 1 1 1, 2 0 0, 4 2 2] }");  // 2 per key
  const auto v = i.at<std::vector<vrml::Vec3f>>(0.5f);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0], (vrml::Vec3f{1, 0, 0}));
  EXPECT_EQ(v[1], (vrml::Vec3f{2.5f, 1.5f, 1.5f}));
}

TEST(Interpolator, NormalsMoveOnTheUnitSphere) {
  Interp i("NormalInterpolator { key [0 1] keyValue [1 0 0, 0 1 0] }");
  const auto v = i.at<std::vector<vrml::Vec3f>>(0.5f);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NEAR(v[0].x, std::sqrt(0.5), 1e-5);
  EXPECT_NEAR(v[0].y, std::sqrt(0.5), 1e-5);
  EXPECT_NEAR(v[0].z, 0, 1e-6);
}

TEST(Interpolator, AKeyValueThatDoesNotFitTheKeysIsSaidOnceAndInterpolatedAnyway) {
  // 4 keys, 3 colours: interpolator-keys once; the missing value repeats the last.
  Interp c("ColorInterpolator { key [0 0.25 0.5 1] keyValue [1 0 0, 0 1 0, 0 0 1] }");
  EXPECT_EQ(c.at<vrml::Color>(1), (vrml::Color{0, 0, 1}));
  EXPECT_EQ(c.at<vrml::Color>(0), (vrml::Color{1, 0, 0}));
  ASSERT_EQ(c.rt->diagnostics().size(), 1u);
  EXPECT_EQ(c.rt->diagnostics()[0].code, RuntimeCode::InterpolatorKeys);
  EXPECT_NE(c.rt->diagnostics()[0].detail.find("4 key(s), 3 keyValue(s)"), std::string::npos)
      << c.rt->diagnostics()[0].detail;
  EXPECT_EQ(code_name(RuntimeCode::InterpolatorKeys), "interpolator-keys");
  // A Coordinate- or NormalInterpolator needs the same number per key; 2 keys, 3 points is not.
  Interp p("CoordinateInterpolator { key [0 1] keyValue [0 0 0, 1 1 1, 2 2 2] }");
  p.at<std::vector<vrml::Vec3f>>(0.5f);
  ASSERT_EQ(p.rt->diagnostics().size(), 1u);
  EXPECT_EQ(p.rt->diagnostics()[0].code, RuntimeCode::InterpolatorKeys);
  // Counts that fit, and an empty keyValue (filled later by events), say nothing.
  Interp ok("CoordinateInterpolator { key [0 1] keyValue [0 0 0, 1 1 1, 2 2 2, 3 3 3] }");
  ok.at<std::vector<vrml::Vec3f>>(0.5f);
  Interp empty("ScalarInterpolator { key [0 1] }");
  EXPECT_TRUE(empty.rt->post(empty.n, "set_fraction", vrml::Value(0.5f)));
  empty.rt->advance(1);
  EXPECT_TRUE(ok.rt->diagnostics().empty());
  EXPECT_TRUE(empty.rt->diagnostics().empty());
}

TEST(Interpolator, ATimeSensorDrivesOneThroughARoute) {
  vrml::ParseResult parsed = vrml::parse_string(
      "#VRML V2.0 utf8\n"
      "DEF T TimeSensor { loop TRUE cycleInterval 4 }\n"
      "DEF P PositionInterpolator { key [0 1] keyValue [0 0 0, 8 0 0] }\n"
      "DEF X Transform { }\n"
      "ROUTE T.fraction_changed TO P.set_fraction\n"
      "ROUTE P.value_changed TO X.set_translation\n",
      "tp.wrl");
  ASSERT_TRUE(parsed.ok());
  Runtime rt(*parsed.scene);
  const vrml::Node* x = parsed.scene->roots()[2];
  rt.advance(0);
  rt.advance(1);
  EXPECT_EQ(std::get<vrml::Vec3f>(*rt.value(x, "translation")), (vrml::Vec3f{2, 0, 0}));
  rt.advance(3);
  EXPECT_EQ(std::get<vrml::Vec3f>(*rt.value(x, "translation")), (vrml::Vec3f{6, 0, 0}));
}

}  // namespace
}  // namespace hanim::runtime
