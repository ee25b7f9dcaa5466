// The clamped cubic spline the decoder rebuilds frames with: exact at the nodes, zero slope at
// the first and last node, C2 inside.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hanim/codec/spline.hpp"

namespace {

using hanim::codec::ClampedSpline;
using hanim::codec::ErrorCode;

const std::vector<double> kPaper30 = {0, 2, 5, 8, 11, 14, 18, 21, 24, 27, 29};

std::vector<double> wave(const std::vector<double>& t) {
  std::vector<double> y;
  for (double x : t) y.push_back(std::sin(0.3 * x) + 0.2 * std::cos(1.1 * x));
  return y;
}

TEST(codec_ClampedSpline, PassesExactlyThroughTheNodes) {
  const auto y = wave(kPaper30);
  const auto s = ClampedSpline::fit(kPaper30, y);
  ASSERT_TRUE(s.ok());
  for (std::size_t k = 0; k < kPaper30.size(); ++k) EXPECT_EQ(s->value(kPaper30[k]), y[k]) << k;
}

TEST(codec_ClampedSpline, ZeroSlopeAtBothEnds) {
  for (const auto& t : {kPaper30, std::vector<double>{0, 2, 5, 9, 12, 14},
                        std::vector<double>{0, 2, 3, 5}, std::vector<double>{0, 1}}) {
    const auto s = ClampedSpline::fit(t, wave(t));
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s->slope(t.front()), 0.0, 1e-12);
    EXPECT_NEAR(s->slope(t.back()), 0.0, 1e-12);
    // The curve itself, not just the formula: one-sided differences vanish too.
    const double e = 1e-6;
    EXPECT_NEAR((s->value(t.front() + e) - s->value(t.front())) / e, 0.0, 1e-5);
    EXPECT_NEAR((s->value(t.back()) - s->value(t.back() - e)) / e, 0.0, 1e-5);
  }
}

TEST(codec_ClampedSpline, SmoothAcrossInteriorNodes) {
  const auto s = ClampedSpline::fit(kPaper30, wave(kPaper30));
  ASSERT_TRUE(s.ok());
  const double e = 1e-5;
  for (std::size_t k = 1; k + 1 < kPaper30.size(); ++k) {
    const double t = kPaper30[k];
    EXPECT_NEAR(s->slope(t - e), s->slope(t + e), 1e-4) << k;  // C1
    const double left = (s->slope(t - e) - s->slope(t - 2 * e)) / e;
    const double right = (s->slope(t + 2 * e) - s->slope(t + e)) / e;
    EXPECT_NEAR(left, right, 1e-3) << k;  // C2
  }
}

TEST(codec_ClampedSpline, SpecialCases) {
  const std::vector<double> t1 = {3}, y1 = {1.5};
  const auto c = ClampedSpline::fit(t1, y1);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->value(-10), 1.5);
  EXPECT_EQ(c->slope(3), 0.0);
  // Two nodes: the cubic with zero end slopes (smoothstep).
  const std::vector<double> t2 = {0, 1}, y2 = {0, 1};
  const auto h = ClampedSpline::fit(t2, y2);
  ASSERT_TRUE(h.ok());
  for (double x = 0; x <= 1.0; x += 0.125) EXPECT_NEAR(h->value(x), x * x * (3 - 2 * x), 1e-12);
  // A constant stays constant.
  const std::vector<double> yc(kPaper30.size(), 0.25);
  const auto k = ClampedSpline::fit(kPaper30, yc);
  for (double x = 0; x <= 29; x += 0.5) EXPECT_NEAR(k->value(x), 0.25, 1e-15);
  // Outside the nodes: the end values.
  EXPECT_EQ(h->value(-1), 0.0);
  EXPECT_EQ(h->value(2), 1.0);
}

TEST(codec_ClampedSpline, RejectsBadInput) {
  const std::vector<double> empty;
  EXPECT_EQ(ClampedSpline::fit(empty, empty).error(), ErrorCode::InvalidArgument);
  const std::vector<double> t = {0, 1, 1}, y = {0, 1, 2};
  EXPECT_EQ(ClampedSpline::fit(t, y).error(), ErrorCode::InvalidArgument);
  const std::vector<double> t2 = {0, 1}, y3 = {0, 1, 2};
  EXPECT_EQ(ClampedSpline::fit(t2, y3).error(), ErrorCode::InvalidArgument);
  const std::vector<double> yn = {0, NAN};
  EXPECT_EQ(ClampedSpline::fit(t2, yn).error(), ErrorCode::InvalidArgument);
}

}  // namespace
