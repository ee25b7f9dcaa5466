// The project's sample clips (samples/*.bvh) as streams, for the viewer core's scene tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "hanim/codec/format.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/clip_stream.hpp"

namespace hanim::test {

inline const std::string kSamples = std::string(HANIM_SOURCE_DIR) + "/samples/";

// samples/BVH encoded in the raw mode; empty (and a test failure) when that fails.
inline std::vector<std::uint8_t> raw_stream(const std::string& bvh) {
  MotionFile m = load_motion(kSamples + bvh);
  EXPECT_TRUE(m.ok) << bvh;
  auto enc = stream::encode_clip(m.clip, *codec::mode_from_name("raw"));
  EXPECT_TRUE(enc);
  return enc ? enc->bytes : std::vector<std::uint8_t>{};
}

}  // namespace hanim::test
