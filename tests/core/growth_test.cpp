// core::reserve_touched: capacity doubles (at least to the size asked), contents and size stay.
#include "hanim/core/growth.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>
#include <vector>

namespace hanim::core {
namespace {

TEST(ReserveTouched, DoublesAndKeepsTheContents) {
  std::vector<std::uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 7u);
  v.shrink_to_fit();
  const std::size_t cap = v.capacity();
  reserve_touched(v, v.size() + 1);
  EXPECT_EQ(v.size(), 1000u);
  EXPECT_GE(v.capacity(), 2 * cap);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], 7u + i);
  // Room already: nothing moves.
  const std::uint32_t* data = v.data();
  reserve_touched(v, v.capacity());
  EXPECT_EQ(v.data(), data);
  // A jump past double: exactly what was asked, at least.
  reserve_touched(v, 10 * v.capacity());
  EXPECT_GE(v.capacity(), 10 * 2 * cap);
  EXPECT_EQ(v.size(), 1000u);
  EXPECT_EQ(v.back(), 1006u);
}

TEST(ReserveTouched, DoublingStopsAtTheLimit) {
  std::vector<float> v(100);
  v.shrink_to_fit();
  reserve_touched(v, 101, 150);
  EXPECT_GE(v.capacity(), 150u);
  EXPECT_LT(v.capacity(), 200u);
  // The size asked wins over the limit.
  reserve_touched(v, 400, 150);
  EXPECT_GE(v.capacity(), 400u);
  EXPECT_EQ(v.size(), 100u);
}

TEST(ReserveTouched, AnEmptyVectorGetsWhatIsAsked) {
  std::vector<double> v;
  reserve_touched(v, 5);
  EXPECT_TRUE(v.empty());
  EXPECT_GE(v.capacity(), 5u);
}

}  // namespace
}  // namespace hanim::core
