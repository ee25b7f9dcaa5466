// The paper's 3-byte polar quantisation: canonical form, rounding to nearest on one 0..2pi scale
// of 256 levels, and the error bound of half a step (360/256/2 degrees) per angle.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
constexpr double kPi = std::numbers::pi;
constexpr double kHalfStep = kPolarStep / 2.0;  // 0.703125 degrees

double circular_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 2.0 * kPi);
  return std::min(d, 2.0 * kPi - d);
}

TEST(codec_Polar, StepIsOneScaleOf256) {
  EXPECT_DOUBLE_EQ(kPolarStep * 180.0 / kPi, 360.0 / 256.0);
  EXPECT_DOUBLE_EQ(kHalfStep * 180.0 / kPi, 360.0 / 256.0 / 2.0);
}

TEST(codec_Polar, ErrorIsAtMostHalfAStepOnRandomRotations) {
  std::mt19937 rng(1998);
  std::normal_distribution<float> axis(0.0f, 1.0f);
  std::uniform_real_distribution<float> angle(-7.0f, 7.0f);  // beyond +-2pi to test wrapping
  double worst[3] = {0, 0, 0};
  for (int i = 0; i < 200000; ++i) {
    const AxisAngle r{axis(rng), axis(rng), axis(rng), angle(rng)};
    const PolarAngles p = polar_angles(r);
    ASSERT_GE(p.theta, 0.0);
    ASSERT_LE(p.theta, kPi);
    ASSERT_GE(p.gamma, 0.0);
    ASSERT_LT(p.gamma, 2.0 * kPi);
    ASSERT_GE(p.angle, 0.0);
    ASSERT_LE(p.angle, kPi);
    const Polar8 q = quantize_polar(r);
    ASSERT_LE(q.theta, 128);
    ASSERT_LE(q.angle, 128);
    const double e[3] = {std::abs(q.theta * kPolarStep - p.theta),
                         circular_difference(q.gamma * kPolarStep, p.gamma),
                         std::abs(q.angle * kPolarStep - p.angle)};
    for (int k = 0; k < 3; ++k) {
      ASSERT_LE(e[k], kHalfStep + 1e-12) << i << " component " << k;
      worst[k] = std::max(worst[k], e[k]);
    }
    // And the decoded rotation is the same rotation within what those angle errors allow:
    // axis error <= sqrt(2) half steps, so the rotation differs by <= (1 + 2 sqrt 2) half steps.
    EXPECT_LE(test::rotation_distance(r, dequantize_polar(q)), 3.9 * kHalfStep) << i;
  }
  for (double w : worst) EXPECT_GT(w, 0.95 * kHalfStep);  // the bound is reached, not loose
}

TEST(codec_Polar, CanonicalForm) {
  // An angle over pi is the same rotation about the opposite axis by 2pi - angle.
  PolarAngles p = polar_angles({0, 0, 1, 1.5f * float(kPi)});
  EXPECT_NEAR(p.theta, kPi, 1e-9);
  EXPECT_NEAR(p.angle, 0.5 * kPi, 1e-6);
  p = polar_angles({0, 2, 0, -1.0f});  // negative angle: flipped axis, unnormalised input
  EXPECT_NEAR(p.theta, kPi / 2, 1e-9);
  EXPECT_NEAR(p.gamma, 1.5 * kPi, 1e-9);
  EXPECT_NEAR(p.angle, 1.0, 1e-7);
  for (const AxisAngle bad :
       {AxisAngle{0, 0, 0, 1}, AxisAngle{NAN, 0, 1, 1}, AxisAngle{0, 0, 1, INFINITY}}) {
    p = polar_angles(bad);
    EXPECT_EQ(p.theta + p.gamma + p.angle, 0.0);
  }
}

TEST(codec_Polar, RoundsToNearestAndWrapsGamma) {
  // gamma just below 2pi rounds to code 256, which is code 0.
  const double g = 2.0 * kPi - 0.2 * kPolarStep;
  EXPECT_EQ(quantize_polar({float(std::cos(g)), float(std::sin(g)), 0, 1}).gamma, 0);
  // theta exactly 64.4 and 64.6 steps.
  for (const double code : {64.4, 64.6}) {
    const double th = code * kPolarStep;
    const Polar8 q = quantize_polar({float(std::sin(th)), 0, float(std::cos(th)), 0.5f});
    EXPECT_EQ(q.theta, static_cast<int>(std::lround(code)));
  }
  EXPECT_EQ(quantize_polar({0, 0, 1, float(kPi)}).angle, 128);
}

TEST(codec_Polar, EveryCodeDecodesToAUnitAxis) {
  for (int t = 0; t < 256; ++t)
    for (int g = 0; g < 256; g += 5) {
      const AxisAngle r = dequantize_polar({std::uint8_t(t), std::uint8_t(g), std::uint8_t(t)});
      EXPECT_NEAR(std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z), 1.0, 1e-6);
      EXPECT_FLOAT_EQ(r.angle, float(t * kPolarStep));
    }
}

TEST(codec_Polar, DecodedCodesQuantiseBackToThemselves) {
  for (int t = 1; t < 128; ++t)  // theta 0 and 128 are the poles, where gamma is arbitrary
    for (int g = 0; g < 256; ++g) {
      const Polar8 q{std::uint8_t(t), std::uint8_t(g), std::uint8_t((t * 7) % 128 + 1)};
      EXPECT_EQ(quantize_polar(dequantize_polar(q)), q) << t << " " << g;
    }
}

TEST(codec_Quaternion, RoundTrip) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::uniform_real_distribution<float> a(0.0f, float(kPi));
  for (int i = 0; i < 1000; ++i) {
    const AxisAngle r{n(rng), n(rng), n(rng), a(rng)};
    const Quaternion q = to_quaternion(r);
    EXPECT_GE(q.w, 0.0);
    EXPECT_LE(test::rotation_distance(r, from_quaternion(q)), 1e-5);
    EXPECT_LE(test::rotation_distance(r, from_quaternion({-q.x, -q.y, -q.z, -q.w})), 1e-5);
  }
  EXPECT_EQ(from_quaternion({0, 0, 0, 0}), AxisAngle{});
  EXPECT_EQ(from_quaternion({0, 0, 0, -2}), AxisAngle{});
}

}  // namespace
