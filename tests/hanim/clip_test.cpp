// Clip resampling: frame counts, interpolation between source frames, and relabelling of rates
// that only differ by BVH's rounding of Frame Time.
#include <gtest/gtest.h>

#include <cmath>

#include "hanim/hanim/clip.hpp"

namespace hanim {
namespace {

Clip turning(std::size_t frames, double fps) {
  Clip c;
  c.joint_names = {"root", "a"};
  c.joint_parents = {-1, 0};
  c.frame_rate = fps;
  c.frame_count = frames;
  for (std::size_t f = 0; f < frames; ++f) {
    c.root_translation.push_back({float(f), 0, 0});
    c.rotations.push_back(Quat{});
    c.rotations.push_back(quat_from_axis_angle({0, 0, 1}, 0.01f * float(f)));
  }
  return c;
}

TEST(Clip, ResampleKeepsTheSpanAndInterpolates) {
  Clip c = turning(121, 120);  // 1 s at 120 fps
  Clip r = resample(c, 30);
  EXPECT_EQ(r.frame_count, 31u);
  EXPECT_DOUBLE_EQ(r.frame_rate, 30);
  EXPECT_NEAR(r.root_translation[1].x, 4, 1e-5) << "frame 1 at 30 fps is frame 4 at 120";
  EXPECT_NEAR(angle_between(r.frame_rotations(30)[1], c.frame_rotations(120)[1]), 0, 1e-5);
  Clip up = resample(turning(3, 1), 2);  // 0, 1, 2 s -> every 0.5 s
  ASSERT_EQ(up.frame_count, 5u);
  EXPECT_NEAR(up.root_translation[1].x, 0.5, 1e-6);
  EXPECT_NEAR(angle_between(up.frame_rotations(1)[1], quat_from_axis_angle({0, 0, 1}, 0.005f)), 0,
              1e-5);
}

TEST(Clip, RoundedFrameTimeIsTheSameRate) {
  Clip c = turning(240, 1 / 0.0333333);  // 30.00003 fps as a BVH file states it
  Clip r = resample(c, 30);
  EXPECT_EQ(r.frame_count, 240u) << "not resampled: no frame lost at the end";
  EXPECT_DOUBLE_EQ(r.frame_rate, 30);
  EXPECT_EQ(r.rotations, c.rotations);
}

TEST(Clip, EmptyAndInvalid) {
  Clip empty;
  EXPECT_EQ(resample(empty, 30).frame_count, 0u);
  Clip c = turning(5, 10);
  EXPECT_EQ(resample(c, -1).frame_count, 5u);
  EXPECT_EQ(c.find_joint("a"), 1);
  EXPECT_EQ(c.find_joint("b"), -1);
}

}  // namespace
}  // namespace hanim
