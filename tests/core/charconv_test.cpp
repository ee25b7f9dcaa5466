// core::from_chars / core::to_chars (fast_float and fmt) must give exactly what libstdc++'s
// std::from_chars / std::to_chars give, bytes and bits, including where fast_float 3.9 and fmt
// 9.1 differ from the standard on their own: out-of-range values (fast_float returns infinity or
// zero and no error) and the fixed/scientific choice (fmt writes "100000", std "1e+05").
#include "hanim/core/charconv.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

namespace hanim::core {
namespace {

template <typename F>
std::string ours(F v) {
  char b[64];
  const auto r = to_chars(b, b + sizeof b, v);
  EXPECT_EQ(r.ec, std::errc());
  return std::string(b, r.ptr);
}

template <typename F>
std::string standard(F v) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

template <typename F>
void expect_same_reading(const std::string& text) {
  F a = F(-7), b = F(-7);  // both unchanged on an error
  const char* first = text.data();
  const char* last = first + text.size();
  const auto x = std::from_chars(first, last, a);
  const auto y = from_chars(first, last, b);
  EXPECT_EQ(x.ec, y.ec) << text;
  EXPECT_EQ(x.ptr - first, y.ptr - first) << text;
  EXPECT_EQ(std::signbit(a), std::signbit(b)) << text;
  if (std::isnan(a))
    EXPECT_TRUE(std::isnan(b)) << text;
  else
    EXPECT_EQ(a, b) << text;
}

TEST(CoreCharconv, WritesWhatStdToCharsWrites) {
  // The layout cases: the shorter of fixed and scientific, fixed on a tie, two-digit exponents,
  // exact integers in fixed form (2^60; 123456789.f is 123456792), signed zero, the extremes.
  for (double d : {0.0,
                   -0.0,
                   1.0,
                   -1.5,
                   0.1,
                   1e4,
                   1e5,
                   123456.0,
                   1e-4,
                   1e-5,
                   1.5e-7,
                   1e15,
                   1e16,
                   1e20,
                   1e21,
                   1e22,
                   1e100,
                   1e-100,
                   1152921504606846976.0,
                   123456789012345680.0,
                   5e-324,
                   2.2250738585072014e-308,
                   std::numeric_limits<double>::max(),
                   std::numeric_limits<double>::lowest()})
    EXPECT_EQ(ours(d), standard(d));
  for (float f : {0.0f, -0.0f, 0.3f, 100000.0f, 1e10f, 123456789.0f, 16777216.0f, 4294967296.0f,
                  1e-45f, 1.17549435e-38f, 3e38f, std::numeric_limits<float>::max()})
    EXPECT_EQ(ours(f), standard(f));
  EXPECT_EQ(ours(123456789.0f), "123456792");
  EXPECT_EQ(ours(1e5), "1e+05");
  EXPECT_EQ(ours(1e-5), "1e-05");
  EXPECT_EQ(ours(1e4), "10000");
}

TEST(CoreCharconv, RandomBitsWriteAndReadBackAsStd) {
  std::mt19937_64 rng(14772);
  for (int i = 0; i < 300000; ++i) {
    const double d = std::bit_cast<double>(rng());
    const float f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    const std::string td = standard(d), tf = standard(f);
    ASSERT_EQ(ours(d), td) << std::hex << std::bit_cast<std::uint64_t>(d);
    ASSERT_EQ(ours(f), tf) << std::hex << std::bit_cast<std::uint32_t>(f);
    double rd = 0;
    float rf = 0;
    ASSERT_EQ(from_chars(td.data(), td.data() + td.size(), rd).ec, std::errc());
    ASSERT_EQ(from_chars(tf.data(), tf.data() + tf.size(), rf).ec, std::errc());
    if (!std::isnan(d)) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(rd), std::bit_cast<std::uint64_t>(d));
    }
    if (!std::isnan(f)) {
      ASSERT_EQ(std::bit_cast<std::uint32_t>(rf), std::bit_cast<std::uint32_t>(f));
    }
  }
  // Small integers and powers of two: every layout boundary.
  for (int i = 0; i < (1 << 17); ++i) {
    ASSERT_EQ(ours(static_cast<float>(i)), standard(static_cast<float>(i)));
    ASSERT_EQ(ours(static_cast<double>(i) * 1e10), standard(static_cast<double>(i) * 1e10));
  }
  for (int k = -1074; k < 1024; ++k)
    ASSERT_EQ(ours(std::ldexp(3.0, k)), standard(std::ldexp(3.0, k)));
  for (int k = -149; k < 128; ++k)
    ASSERT_EQ(ours(std::ldexp(1.0f, k)), standard(std::ldexp(1.0f, k)));
}

TEST(CoreCharconv, NonFiniteAndShortBuffers) {
  EXPECT_EQ(ours(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(ours(-std::numeric_limits<float>::infinity()), "-inf");
  EXPECT_EQ(ours(std::numeric_limits<double>::quiet_NaN()),
            standard(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(ours(-std::numeric_limits<float>::quiet_NaN()),
            standard(-std::numeric_limits<float>::quiet_NaN()));
  char b[4];
  const auto r = to_chars(b, b + sizeof b, 0.125);  // "0.125" needs 5
  EXPECT_EQ(r.ec, std::errc::value_too_large);
  EXPECT_EQ(r.ptr, b + sizeof b);
  char big[32];  // the documented size that always suffices
  EXPECT_EQ(to_chars(big, big + sizeof big, -2.2250738585072014e-308).ec, std::errc());
}

TEST(CoreCharconv, ReadsWhatStdFromCharsReads) {
  // Out of range (fast_float alone: infinity or zero, no error), subnormals (in range), literals,
  // the forms VRML and BVH numbers take, and what from_chars refuses ('+', hex, empty).
  for (const char* t : {"1e400",
                        "-1e400",
                        "1e-400",
                        "-1e-400",
                        "0e999",
                        "0.0e-999",
                        "1e-320",
                        "1e-50",
                        "1e-46",
                        "1e-45",
                        "3.5e38",
                        "3.4028235e38",
                        "1.7976931348623159e308",
                        "inf",
                        "-inf",
                        "INFINITY",
                        "nan",
                        "-nan",
                        "nan(123)",
                        "infx",
                        ".5",
                        "1.",
                        "-.5e1",
                        "1e5",
                        "-0",
                        "0",
                        "+1",
                        "0x10",
                        "1e",
                        "1e+",
                        "e5",
                        ".",
                        "-",
                        "",
                        " 1",
                        "12abc",
                        "0.000000000000000000000000000000000001e-400",
                        "1.5e-50",
                        "123456789012345678901234567890"}) {
    SCOPED_TRACE(t);
    expect_same_reading<double>(t);
    expect_same_reading<float>(t);
  }
}

}  // namespace
}  // namespace hanim::core
