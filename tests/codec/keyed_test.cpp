// The keyed codings (0x40 keyed-quat, 0x41 keyed-vec): every frame within the channel's stated
// tolerance, constant channels almost free, blocks independent (any block decodes alone), short
// blocks padded, quaternion output, and the definition rules for joint translations.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <thread>
#include <vector>

#include "../../codec/src/keyed.hpp"  // private: the two builds of the segment decoder
#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

StreamDefinition keyed_definition(std::uint16_t frames = 30) {
  Mode m = *mode_from_name("keyed");
  m.frames_per_block = frames;
  return make_definition(m, {30, 1}, t::humanoid_channels()).value();
}

double geodesic(const float* a, const float* b) {
  const Quaternion p = to_quaternion({a[0], a[1], a[2], a[3]});
  const Quaternion q = to_quaternion({b[0], b[1], b[2], b[3]});
  const double d = std::fabs(p.x * q.x + p.y * q.y + p.z * q.z + p.w * q.w);
  return 2.0 * std::acos(std::min(1.0, d));
}

// Largest error per channel kind over a decoded stream against the source frames.
struct MaxError {
  double rotation = 0, position = 0;
};
MaxError max_error(const StreamDefinition& def, const std::vector<float>& clip,
                   const t::Decoded& d) {
  MaxError e;
  const std::size_t vpf = values_per_frame(def);
  for (const DecodedBlock& b : d.blocks)
    for (std::size_t f = 0; f < b.frame_count; ++f) {
      const float* ref = clip.data() + (b.first_frame + f) * vpf;
      const float* got = b.values.data() + f * vpf;
      for (std::size_t c = 0; c < def.channels.size(); ++c) {
        const std::size_t o = value_offset(def, c);
        if (def.channels[c].type == ChannelType::SFRotation) {
          e.rotation = std::max(e.rotation, geodesic(ref + o, got + o));
        } else {
          const double dx = ref[o] - got[o], dy = ref[o + 1] - got[o + 1],
                       dz = ref[o + 2] - got[o + 2];
          e.position = std::max(e.position, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
      }
    }
  return e;
}

Bytes encode(const StreamDefinition& def, const std::vector<float>& clip, double rot_tol,
             double pos_tol, std::size_t* data_bytes = nullptr) {
  auto enc = Encoder::create(def).value();
  std::vector<double> tol;
  for (const Channel& c : def.channels)
    tol.push_back(c.type == ChannelType::SFRotation ? rot_tol : pos_tol);
  EXPECT_EQ(enc.set_tolerances(tol), ErrorCode::Ok);
  Bytes out;
  enc.write_definition(out);
  std::size_t data = 0;
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f * vpf < clip.size(); ++f) {
    auto s = enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out);
    EXPECT_TRUE(s.ok());
    data += s->packet_bytes;
  }
  data += enc.flush(out)->packet_bytes;
  if (data_bytes) *data_bytes = data;
  return out;
}

class codec_KeyedTolerance : public ::testing::TestWithParam<double> {};

TEST_P(codec_KeyedTolerance, EveryFrameWithinTheBound) {
  const double tol = GetParam();
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 95, 30.0);  // 3 blocks and a short one
  std::size_t bytes = 0;
  const Bytes stream = encode(def, clip, tol, tol, &bytes);
  const t::Decoded d = t::decode_all(stream);
  ASSERT_TRUE(d.errors.empty());
  ASSERT_EQ(d.blocks.size(), 4u);
  EXPECT_EQ(d.blocks.back().frame_count, 5u);
  const MaxError e = max_error(def, clip, d);
  // float32 output rounding aside, the bound holds.
  EXPECT_LE(e.rotation, tol * 1.001 + 2e-6);
  EXPECT_LE(e.position, tol * 1.001 + 2e-6);
  EXPECT_GT(bytes, 0u);
}

INSTANTIATE_TEST_SUITE_P(Bounds, codec_KeyedTolerance,
                         ::testing::Values(1e-5, 1e-4, 1e-3, 1e-2, 0.05, 0.3));

TEST(codec_Keyed, CoarserToleranceCostsFewerBytes) {
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 300, 30.0);
  std::size_t previous = SIZE_MAX;
  for (double tol : {1e-5, 1e-4, 1e-3, 1e-2, 1e-1}) {
    std::size_t bytes = 0;
    encode(def, clip, tol, tol, &bytes);
    EXPECT_LT(bytes, previous) << tol;
    previous = bytes;
  }
}

TEST(codec_Keyed, ConstantChannelsCostAlmostNothing) {
  const StreamDefinition def = keyed_definition();
  std::vector<float> clip = t::synthetic_clip(def.channels, 30, 30.0);
  const std::size_t vpf = values_per_frame(def);
  for (std::size_t f = 1; f < 30; ++f)
    std::copy(clip.begin(), clip.begin() + vpf, clip.begin() + f * vpf);  // a still pose
  std::size_t still = 0;
  encode(def, clip, 1e-3, 1e-3, &still);
  // 23 channels: a step change, a constant flag and the first key each, plus 32 header bytes.
  EXPECT_LT(still, 32u + 23u * 6u);
}

TEST(codec_Keyed, EveryBlockDecodesAlone) {
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 90, 30.0);
  const Bytes stream = encode(def, clip, 1e-3, 1e-3);
  const auto spans = t::packet_spans(stream);
  ASSERT_EQ(spans.size(), 4u);
  const t::Decoded all = t::decode_all(stream);
  for (std::size_t b = 1; b < spans.size(); ++b) {
    Bytes one(stream.begin() + spans[0].offset, stream.begin() + spans[0].offset + spans[0].size);
    one.insert(one.end(), stream.begin() + spans[b].offset,
               stream.begin() + spans[b].offset + spans[b].size);
    const t::Decoded d = t::decode_all(one);
    ASSERT_EQ(d.blocks.size(), 1u);
    EXPECT_EQ(d.blocks[0].values, all.blocks[b - 1].values);
  }
}

// Long blocks (4 s) decode alone and within the bound, including a channel with one sudden jump
// (its residual is coded as an exception instead of widening every field of the block).
TEST(codec_Keyed, LongBlocksWithOutliersStayWithinTheBound) {
  const StreamDefinition def = keyed_definition(120);
  std::vector<float> clip = t::synthetic_clip(def.channels, 300, 30.0);
  const std::size_t vpf = values_per_frame(def);
  const std::size_t elbow = value_offset(def, 5);
  for (std::size_t f = 150; f < 300; ++f) clip[f * vpf + elbow + 3] += 1.0f;  // a 57 degree jump
  for (const double tol : {1e-4, 1e-3, 1e-2}) {
    const Bytes stream = encode(def, clip, tol, tol);
    const t::Decoded d = t::decode_all(stream);
    ASSERT_TRUE(d.errors.empty());
    ASSERT_EQ(d.blocks.size(), 3u);
    EXPECT_EQ(d.blocks.back().frame_count, 60u);
    const MaxError e = max_error(def, clip, d);
    EXPECT_LE(e.rotation, tol * 1.001 + 2e-6) << tol;
    EXPECT_LE(e.position, tol * 1.001 + 2e-6) << tol;
    const auto spans = t::packet_spans(stream);
    Bytes second(stream.begin() + spans[0].offset, stream.begin() + spans[0].size);
    second.insert(second.end(), stream.begin() + spans[2].offset,
                  stream.begin() + spans[2].offset + spans[2].size);
    const t::Decoded alone = t::decode_all(second);
    ASSERT_EQ(alone.blocks.size(), 1u);
    EXPECT_EQ(alone.blocks[0].values, d.blocks[1].values);
  }
}

TEST(codec_Keyed, QuaternionOutputMatchesAxisAngle) {
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 30, 30.0);
  const Bytes stream = encode(def, clip, 1e-3, 1e-3);
  const t::Decoded aa = t::decode_all(stream);
  Decoder dq;
  dq.set_rotation_output(RotationOutput::Quaternion);
  dq.push(stream);
  dq.finish();
  t::Decoded q;
  t::collect(dq, q);
  ASSERT_EQ(q.blocks.size(), 1u);
  const std::size_t vpf = values_per_frame(def);
  for (std::size_t f = 0; f < 30; ++f)
    for (std::size_t c = 1; c < def.channels.size(); ++c) {
      const std::size_t o = value_offset(def, c) + f * vpf;
      const float* v = q.blocks[0].values.data() + o;
      const AxisAngle r = from_quaternion({v[0], v[1], v[2], v[3]});
      const float back[4] = {r.x, r.y, r.z, r.angle};
      EXPECT_LT(geodesic(back, aa.blocks[0].values.data() + o), 1e-5);
    }
}

TEST(codec_Keyed, TrialBlockIsWhatEncodeBlockWrites) {
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 30, 30.0);
  auto enc = Encoder::create(def).value();
  auto trial = enc.trial_block(clip);
  ASSERT_TRUE(trial.ok());
  EXPECT_EQ(enc.next_frame(), 0u);
  Bytes out;
  enc.write_definition(out);
  const auto sizes = enc.encode_block(clip, out);
  ASSERT_TRUE(sizes.ok());
  EXPECT_EQ(sizes->packet_bytes, trial->sizes.packet_bytes);
  const t::Decoded d = t::decode_all(out);
  ASSERT_EQ(d.blocks.size(), 1u);
  EXPECT_EQ(d.blocks[0].values, trial->decoded.values);
}

// The encoder remembers each channel's coding between calls (a cache shared by copies of the
// encoder). trial_block is const: concurrent calls, on one encoder or on copies, must give what
// one call alone gives (a call that finds the cache busy codes without it).
TEST(codec_Keyed, ConcurrentTrialsGiveWhatOneTrialGives) {
  const StreamDefinition def = keyed_definition();
  const auto clip = t::synthetic_clip(def.channels, 60, 30.0);
  const std::size_t half = clip.size() / 2;
  const std::span<const float> a(clip.data(), half), b(clip.data() + half, half);
  std::vector<BlockTrial> want;
  for (const double tol : {1e-3, 1e-2}) {
    auto fresh = Encoder::create(def).value();
    ASSERT_EQ(fresh.set_tolerances(std::vector<double>(def.channels.size(), tol)), ErrorCode::Ok);
    for (const auto frames : {a, b}) want.push_back(fresh.trial_block(frames).value());
  }
  auto enc = Encoder::create(def).value();
  ASSERT_EQ(enc.set_tolerances(std::vector<double>(def.channels.size(), 1e-3)), ErrorCode::Ok);
  auto coarse = enc;  // a copy: shares the cache
  ASSERT_EQ(coarse.set_tolerances(std::vector<double>(def.channels.size(), 1e-2)), ErrorCode::Ok);
  std::atomic<int> wrong{0};
  auto run = [&](const Encoder& e, std::size_t first) {
    for (int i = 0; i < 40; ++i) {
      const std::size_t w = first + std::size_t(i % 2);
      const auto got = e.trial_block(w % 2 == 0 ? a : b);
      if (!got || got->sizes.packet_bytes != want[w].sizes.packet_bytes ||
          got->decoded.values != want[w].decoded.values)
        ++wrong;
    }
  };
  std::thread t1(run, std::cref(enc), 0), t2(run, std::cref(enc), 0), t3(run, std::cref(coarse), 2);
  t1.join(), t2.join(), t3.join();
  EXPECT_EQ(wrong.load(), 0);
}

TEST(codec_Keyed, JointTranslationOnlyWithKeyedVectors) {
  StreamDefinition def = keyed_definition();
  def.channels.push_back({99, "sacroiliac", ChannelType::SFVec3f, ChannelClass::JointTranslation,
                          Compression::KeyedVec});
  EXPECT_EQ(validate_definition(def), ErrorCode::Ok);
  def.channels.back().compression = Compression::Float32NodesCubic;
  EXPECT_EQ(validate_definition(def), ErrorCode::BadDefinition);
  def.channels.back().compression = Compression::KeyedQuat;
  EXPECT_EQ(validate_definition(def), ErrorCode::BadDefinition);
  def.channels.pop_back();
  def.channels[1].compression = Compression::KeyedVec;  // a rotation as a vector
  EXPECT_EQ(validate_definition(def), ErrorCode::BadDefinition);
}

TEST(codec_Keyed, SetTolerancesChecksItsInput) {
  auto enc = Encoder::create(keyed_definition()).value();
  std::vector<double> tol(enc.definition().channels.size(), 1e-3);
  EXPECT_EQ(enc.set_tolerances(tol), ErrorCode::Ok);
  tol[3] = 0;
  EXPECT_EQ(enc.set_tolerances(tol), ErrorCode::InvalidArgument);
  tol[3] = std::nan("");
  EXPECT_EQ(enc.set_tolerances(tol), ErrorCode::InvalidArgument);
  tol.pop_back();
  EXPECT_EQ(enc.set_tolerances(tol), ErrorCode::InvalidArgument);
}

}  // namespace

// The steps are a table built at compile time (powers of two by repeated halving and doubling):
// each must be the 2^(q/4 - 40) that std::ldexp gives, which the goldens were decoded with.
TEST(codec_Keyed, StepsAreTwoToTheQuarterIndexLessForty) {
  const double quarter_octaves[4] = {1.0, 1.189207115002721, 1.4142135623730951, 1.681792830507429};
  for (int q = 0; q < 256; ++q)
    EXPECT_EQ(detail::keyed_step(q), std::ldexp(quarter_octaves[q & 3], (q >> 2) - 40)) << q;
}

// decode_keyed_segment() runs an AVX2 + BMI2 build of the decoder where the processor has them;
// it must compute the same floats as the baseline build (no FMA, same operations), or streams
// would decode differently from one machine to the next. Whole segments and cut ones (bad
// blocks: the same verdict). On a processor without AVX2 both are the baseline build.
TEST(codec_Keyed, FastDecoderBuildGivesTheBaselineFloats) {
  for (const std::uint16_t frames : {30, 120}) {
    const StreamDefinition def = keyed_definition(frames);
    const std::vector<float> clip = t::synthetic_clip(def.channels, 2 * std::size_t(frames), 30.0);
    const std::size_t vpf = values_per_frame(def);
    std::vector<detail::KeyedChannel> channels;
    for (std::size_t c = 0; c < def.channels.size(); ++c)
      channels.push_back({def.channels[c].type == ChannelType::SFRotation, value_offset(def, c)});
    for (const double tol : {1e-5, 1e-3, 1e-1}) {
      const Bytes stream = encode(def, clip, tol, tol);
      const auto spans = t::packet_spans(stream);
      ASSERT_GE(spans.size(), 3u);
      for (std::size_t i = 1; i < spans.size(); ++i) {
        const std::span<const std::uint8_t> payload(
            stream.data() + spans[i].offset + kPacketHeaderBytes,
            spans[i].size - kPacketHeaderBytes);
        const std::size_t count = payload[10] | std::size_t(payload[11]) << 8;
        const auto segment = payload.subspan(kBlockHeaderBytes);
        for (const std::size_t cut : {segment.size(), segment.size() - 1, segment.size() / 2}) {
          for (const bool quaternions : {false, true}) {
            SCOPED_TRACE(::testing::Message() << frames << " frames, tolerance " << tol
                                              << ", packet " << i << ", " << cut << " bytes");
            detail::KeyedScratch s1, s2;
            std::vector<float> fast(frames * vpf, -7.0f), base(frames * vpf, -7.0f);
            const bool ok_fast =
                detail::decode_keyed_segment(channels, segment.first(cut), frames, count,
                                             fast.data(), vpf, quaternions, s1, kFormatVersion);
            const bool ok_base = detail::decode_keyed_segment_baseline(
                channels, segment.first(cut), frames, count, base.data(), vpf, quaternions, s2,
                kFormatVersion);
            ASSERT_EQ(ok_fast, ok_base);
            if (cut == segment.size()) {
              EXPECT_TRUE(ok_fast);
            }
            EXPECT_EQ(std::memcmp(fast.data(), base.data(), fast.size() * sizeof(float)), 0);
          }
        }
      }
    }
  }
}

// A short (padded) block decodes only the keys its real frames need: its frames must be the
// first frames of the same segment decoded whole, for every frame count, both builds, both
// outputs.
TEST(codec_Keyed, ShortBlockGivesTheFirstFramesOfTheWholeBlock) {
  for (const std::uint16_t frames : {30, 120}) {
    const StreamDefinition def = keyed_definition(frames);
    const std::vector<float> clip = t::synthetic_clip(def.channels, std::size_t(frames), 30.0);
    const std::size_t vpf = values_per_frame(def);
    std::vector<detail::KeyedChannel> channels;
    for (std::size_t c = 0; c < def.channels.size(); ++c)
      channels.push_back({def.channels[c].type == ChannelType::SFRotation, value_offset(def, c)});
    for (const double tol : {1e-5, 1e-3, 1e-1}) {
      const Bytes stream = encode(def, clip, tol, tol);
      const auto spans = t::packet_spans(stream);
      ASSERT_EQ(spans.size(), 2u);
      const auto segment =
          std::span(stream).subspan(spans[1].offset + kPacketHeaderBytes + kBlockHeaderBytes,
                                    spans[1].size - kPacketHeaderBytes - kBlockHeaderBytes);
      for (const bool quaternions : {false, true}) {
        detail::KeyedScratch s0;
        std::vector<float> whole(frames * vpf, -7.0f);
        ASSERT_TRUE(detail::decode_keyed_segment(channels, segment, frames, frames, whole.data(),
                                                 vpf, quaternions, s0, kFormatVersion));
        for (std::size_t count = 1; count < frames; ++count) {
          SCOPED_TRACE(::testing::Message()
                       << frames << " frames, tolerance " << tol << ", " << count << " decoded");
          detail::KeyedScratch s1, s2;
          std::vector<float> fast(count * vpf, -7.0f), base(count * vpf, -7.0f);
          ASSERT_TRUE(detail::decode_keyed_segment(channels, segment, frames, count, fast.data(),
                                                   vpf, quaternions, s1, kFormatVersion));
          ASSERT_TRUE(detail::decode_keyed_segment_baseline(
              channels, segment, frames, count, base.data(), vpf, quaternions, s2, kFormatVersion));
          EXPECT_EQ(std::memcmp(fast.data(), whole.data(), fast.size() * sizeof(float)), 0);
          EXPECT_EQ(std::memcmp(base.data(), whole.data(), base.size() * sizeof(float)), 0);
        }
      }
    }
  }
}

// FORMAT.md 6.2.3 step 4: a key integer beyond +-2^30 makes a bad block. One keyed vector
// (version 4's segment written here bit by bit): key 0 = 2^30 - 5 in 31-bit fields, key 1 =
// key 0 + r with 31-bit residual fields (wide enough that the decoder must check the range):
// r = 5 is the largest accepted, 6 is refused.
TEST(codec_Keyed, KeyIntegersBeyondTwoToThirtyAreABadBlock) {
  auto segment = [](std::int64_t r) {
    Bytes out;
    std::uint64_t acc = 0;
    int fill = 0;
    auto put = [&](std::uint64_t v, int bits) {
      for (int b = 0; b < bits; ++b) {
        acc |= ((v >> b) & 1) << fill;
        if (++fill == 8) out.push_back(std::uint8_t(acc)), acc = 0, fill = 0;
      }
    };
    auto zz = [](std::int64_t v) { return (std::uint64_t(v) << 1) ^ std::uint64_t(v >> 63); };
    put(100, 8), put(0, 4);  // qv, wv: every step 100
    put(1, 4);               // wk
    put(31, 5), put(0, 3);   // rb, rs (version 4): residual widths 31
    put(1, 1);               // K = 2
    for (int c = 0; c < 3; ++c) put(31, 5);
    for (int c = 0; c < 3; ++c) put(zz(c == 1 ? (1 << 30) - 5 : 0), 31);
    put(0, 1);  // no exceptions
    for (int c = 0; c < 3; ++c) put(zz(c == 1 ? r : 0), 31);
    if (fill > 0) out.push_back(std::uint8_t(acc));
    return out;
  };
  const std::vector<detail::KeyedChannel> channels = {{false, 0}};
  for (const bool fast : {true, false}) {
    auto decodes = [&](std::int64_t r) {
      detail::KeyedScratch s;
      std::vector<float> out(30 * 3);
      const Bytes seg = segment(r);
      return fast ? detail::decode_keyed_segment(channels, seg, 30, 30, out.data(), 3, true, s,
                                                 kFormatVersion)
                  : detail::decode_keyed_segment_baseline(channels, seg, 30, 30, out.data(), 3,
                                                          true, s, kFormatVersion);
    };
    EXPECT_TRUE(decodes(0));
    EXPECT_TRUE(decodes(5));
    EXPECT_FALSE(decodes(6));
    EXPECT_TRUE(decodes(-(std::int64_t(1) << 30)));  // the most negative 31-bit residual
  }
}
