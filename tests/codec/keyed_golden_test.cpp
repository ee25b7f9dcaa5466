// The golden stream of the keyed codings: tests/data/codec/golden_v1_keyed.hms, 2.5 s of the
// 22-joint humanoid plus a moving joint translation (class 4), keyed-quat / keyed-vec, every
// channel within 1e-3 (radians, metres). Decoded from the file and checked against the bound;
// today's encoder must write the same bytes (keyed_spec_test.cpp also decodes the file by
// FORMAT.md 6.2 alone and compares). To regenerate after an intended change:
//   HANIM_UPDATE_GOLDEN=1 ./hanim_codec_tests --gtest_filter='codec_KeyedGolden*'
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kFrames = 75;
constexpr double kTolerance = 1e-3;

StreamDefinition golden_definition() {
  std::vector<Channel> ch = t::humanoid_channels();
  ch.push_back({23, "sacroiliac", ChannelType::SFVec3f, ChannelClass::JointTranslation, {}});
  return make_definition(*mode_from_name("keyed"), {30, 1}, ch).value();
}

// The humanoid's frames, then the translation: a 3 cm bob.
std::vector<float> golden_clip(const StreamDefinition& def) {
  std::vector<Channel> humanoid(def.channels.begin(), def.channels.end() - 1);
  const std::vector<float> body = t::synthetic_clip(humanoid, kFrames, 30.0);
  const std::size_t n = body.size() / kFrames;
  std::vector<float> clip;
  for (std::size_t f = 0; f < kFrames; ++f) {
    clip.insert(clip.end(), body.begin() + f * n, body.begin() + (f + 1) * n);
    const double s = double(f) / 30.0;
    clip.insert(clip.end(), {0.0f, static_cast<float>(0.1 + 0.03 * std::sin(5.0 * s)), 0.02f});
  }
  return clip;
}

Bytes encode(const StreamDefinition& def, const std::vector<float>& clip) {
  auto enc = Encoder::create(def).value();
  EXPECT_EQ(enc.set_tolerances(std::vector<double>(def.channels.size(), kTolerance)),
            ErrorCode::Ok);
  Bytes out;
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f < kFrames; ++f)
    EXPECT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());
  EXPECT_TRUE(enc.flush(out).ok());
  return out;
}

TEST(codec_KeyedGolden, DecodesWithinTheBoundAndEncoderWritesTheSameBytes) {
  const StreamDefinition def = golden_definition();
  const std::vector<float> clip = golden_clip(def);
  const Bytes encoded = encode(def, clip);
  const auto path = std::filesystem::path(HANIM_TEST_DATA) / "codec" / "golden_v1_keyed.hms";
  const char* env = std::getenv("HANIM_UPDATE_GOLDEN");
  if (env && std::string(env) == "1") {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(encoded.data()), std::streamsize(encoded.size()));
    ASSERT_TRUE(out.good());
  }
  std::ifstream in(path, std::ios::binary);
  const Bytes golden{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(golden.empty()) << path << " is missing; run with HANIM_UPDATE_GOLDEN=1";

  const t::Decoded d = t::decode_all(golden);
  ASSERT_TRUE(d.errors.empty());
  ASSERT_EQ(d.definitions.size(), 1u);
  EXPECT_EQ(d.definitions[0], def);
  ASSERT_EQ(d.blocks.size(), 3u);
  EXPECT_EQ(d.blocks[2].frame_count, 15u);
  const std::size_t vpf = values_per_frame(def);
  // Not trivially within the bound: every channel moves by far more than the tolerance over the
  // clip (so no constant or frame-0-repeating output would pass), and every frame of the clip
  // is compared.
  for (std::size_t c = 0; c < def.channels.size(); ++c) {
    const std::size_t o = value_offset(def, c);
    double moved = 0;
    for (std::size_t f = 1; f < kFrames; ++f) {
      const float* a = clip.data() + o;
      const float* b = clip.data() + f * vpf + o;
      if (def.channels[c].type == ChannelType::SFRotation) {
        moved =
            std::max(moved, t::rotation_distance(t::rotation_at({a, 4}), t::rotation_at({b, 4})));
      } else {
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        moved = std::max(moved, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    }
    EXPECT_GT(moved, 20 * kTolerance) << "channel " << c;
  }
  std::size_t compared = 0;
  for (const DecodedBlock& b : d.blocks) {
    ASSERT_EQ(b.values.size(), b.frame_count * vpf);
    for (std::size_t f = 0; f < b.frame_count; ++f) {
      const float* want = clip.data() + (b.first_frame + f) * vpf;
      const float* got = b.values.data() + f * vpf;
      for (std::size_t c = 0; c < def.channels.size(); ++c) {
        const std::size_t o = value_offset(def, c);
        double e;
        if (def.channels[c].type == ChannelType::SFRotation) {
          e = t::rotation_distance(t::rotation_at({want + o, 4}), t::rotation_at({got + o, 4}));
        } else {
          const double dx = want[o] - got[o], dy = want[o + 1] - got[o + 1],
                       dz = want[o + 2] - got[o + 2];
          e = std::sqrt(dx * dx + dy * dy + dz * dz);
        }
        EXPECT_LE(e, kTolerance * 1.001 + 2e-6)
            << "block " << b.first_frame << " f " << f << " ch " << c;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, kFrames * def.channels.size());
  EXPECT_EQ(encoded, golden) << "the keyed encoder no longer writes golden_v1_keyed.hms";
}

}  // namespace
