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

TEST(Interpolator, PositionAndColorAreLinear) {
  Interp p("PositionInterpolator { key [0 1] keyValue [0 0 0, 2 4 -6] }");
  EXPECT_EQ(p.at<vrml::Vec3f>(0.5f), (vrml::Vec3f{1, 2, -3}));
  Interp c("ColorInterpolator { key [0 1] keyValue [1 0 0, 0 0 1] }");
  const auto col = c.at<vrml::Color>(0.25f);
  EXPECT_FLOAT_EQ(col.r, 0.75f);
  EXPECT_FLOAT_EQ(col.g, 0);
  EXPECT_FLOAT_EQ(col.b, 0.25f);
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
