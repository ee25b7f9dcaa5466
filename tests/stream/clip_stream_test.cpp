// hanim::stream without a network: a clip encoded and decoded back (plain and keyed modes), the
// keyed search's own error figure against `hanim eval`'s (hanim::compare_motion), and the
// recorder of played poses.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hanim/codec/errors.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/hanim/eval.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/keyed.hpp"
#include "hanim/stream/recorder.hpp"

namespace hanim::stream {
namespace {

const std::string kWalk = std::string(HANIM_SOURCE_DIR) + "/samples/walk.bvh";

// samples/walk.bvh at 30 fps, cut to `seconds`.
MotionFile walk(double seconds) {
  MotionFile m = load_motion(kWalk);
  EXPECT_TRUE(m.ok);
  m.clip = resample(m.clip, 30);
  const std::size_t n = std::min(m.clip.frame_count, std::size_t(seconds * 30));
  m.clip.frame_count = n;
  m.clip.root_translation.resize(n);
  m.clip.rotations.resize(n * m.clip.joint_count());
  if (!m.clip.translations.empty()) m.clip.translations.resize(n * m.clip.joint_count());
  return m;
}

// hanim eval's figures for a decoded stream against the clip it came from, on its skeleton.
MotionError eval_decoded(const MotionFile& src, const std::vector<std::uint8_t>& bytes) {
  const DecodedStream d = decode_stream(bytes);
  EXPECT_TRUE(d.errors.empty());
  Clip on;
  EXPECT_TRUE(clip_on_skeleton(d.clip, src.skeleton, on, d.position_joint, d.translated_joints));
  BvhDocument ref, got;
  std::vector<Diagnostic> ds;
  EXPECT_TRUE(clip_to_bvh(src.clip, src.skeleton, ref, ds));
  EXPECT_TRUE(clip_to_bvh(on, src.skeleton, got, ds));
  MotionError e;
  std::string msg;
  EXPECT_TRUE(compare_motion(ref, got, EvalOptions{}, e, msg)) << msg;
  return e;
}

TEST(ClipStream, RawRoundTripsToFloatPrecision) {
  const MotionFile m = walk(3);
  auto mode = codec::mode_from_name("raw");
  ASSERT_TRUE(mode);
  auto enc = encode_clip(m.clip, *mode);
  ASSERT_TRUE(enc) << codec::code_name(enc.error());
  EXPECT_EQ(enc->definition.channels.size(), m.clip.joint_count() + 1);
  const MotionError e = eval_decoded(m, enc->bytes);
  EXPECT_EQ(e.frames, m.clip.frame_count);
  EXPECT_LT(e.position_mm.max, 0.05);
  EXPECT_LT(e.rotation_deg.max, 0.01);
}

// The clip of one character as decode_stream gives it, field by field (errors aside).
void expect_same_clip(const DecodedStream& a, const DecodedStream& b) {
  EXPECT_EQ(a.clip.joint_names, b.clip.joint_names);
  EXPECT_EQ(a.clip.frame_count, b.clip.frame_count);
  EXPECT_EQ(a.clip.frame_rate, b.clip.frame_rate);
  EXPECT_EQ(a.clip.rotations, b.clip.rotations);
  EXPECT_EQ(a.clip.root_translation, b.clip.root_translation);
  EXPECT_EQ(a.clip.translations, b.clip.translations);
  EXPECT_EQ(a.position_joint, b.position_joint);
  EXPECT_EQ(a.translated_joints, b.translated_joints);
  EXPECT_EQ(a.blocks, b.blocks);
  EXPECT_EQ(a.definitions, b.definitions);
}

// A scene of three characters decoded in one pass: each character is what decode_stream gives
// for it, and what its stream alone decodes to (the bytes of the blocks aside: a scene's packet
// is shared).
TEST(DecodeScene, EachCharacterIsItsStreamAlone) {
  std::vector<std::vector<std::uint8_t>> alone;
  for (const char* f : {"march.bvh", "wave.bvh", "squat.bvh"}) {
    const MotionFile m = load_motion(std::string(HANIM_SOURCE_DIR) + "/samples/" + f);
    ASSERT_TRUE(m.ok) << f;
    auto enc = encode_clip(m.clip, *codec::mode_from_name("keyed"));
    ASSERT_TRUE(enc);
    alone.push_back(enc->bytes);
  }
  auto joined = codec::join_streams(alone);
  ASSERT_TRUE(joined.ok());
  const DecodedScene s = decode_scene(joined->bytes);
  EXPECT_EQ(s.character_count, 3u);
  EXPECT_TRUE(s.errors.empty());
  ASSERT_EQ(s.characters.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    SCOPED_TRACE("character " + std::to_string(c));
    EXPECT_GT(s.characters[c].blocks, 0u);
    expect_same_clip(s.characters[c], decode_stream(joined->bytes, {}, std::uint8_t(c)));
    expect_same_clip(s.characters[c], decode_stream(alone[c]));
  }
  // A stream of one: one character, decode_stream's.
  const DecodedScene one = decode_scene(alone[1]);
  EXPECT_EQ(one.character_count, 1u);
  ASSERT_EQ(one.characters.size(), 1u);
  expect_same_clip(one.characters[0], decode_stream(alone[1]));
}

TEST(DecodeSceneBadInput, DamageIsReportedOnceAndTheOthersPlay) {
  std::vector<std::vector<std::uint8_t>> alone;
  for (const char* f : {"march.bvh", "wave.bvh"}) {
    const MotionFile m = load_motion(std::string(HANIM_SOURCE_DIR) + "/samples/" + f);
    ASSERT_TRUE(m.ok) << f;
    auto enc = encode_clip(m.clip, *codec::mode_from_name("raw"));
    ASSERT_TRUE(enc);
    alone.push_back(enc->bytes);
  }
  auto joined = codec::join_streams(alone);
  ASSERT_TRUE(joined.ok());
  std::vector<std::uint8_t> bytes = joined->bytes;
  bytes[bytes.size() / 2] ^= 0x5a;  // inside a data packet: its CRC fails
  const DecodedScene s = decode_scene(bytes);
  const DecodedStream c0 = decode_stream(bytes, {}, 0);
  ASSERT_FALSE(c0.errors.empty());
  EXPECT_EQ(s.errors.size(), c0.errors.size());
  ASSERT_EQ(s.characters.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    EXPECT_TRUE(s.characters[c].errors.empty());  // the stream's, in s.errors
    expect_same_clip(s.characters[c], decode_stream(bytes, {}, std::uint8_t(c)));
  }
}

// The keyed search promises to measure as `hanim eval` does; both run the same double-precision
// forward kinematics, so the figures agree up to the float rounding of the two decode paths
// (the decoder's quaternions, and the axis-angle and Euler conversions on eval's side).
TEST(KeyedSearch, ItsErrorIsEvalsError) {
  const MotionFile m = walk(4);
  auto mode = codec::mode_from_name("keyed");
  ASSERT_TRUE(mode);
  for (const double tol : {2.0, 10.0, 40.0}) {
    KeyedTargets t;
    t.tolerance_mm = tol;
    auto enc = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
    ASSERT_TRUE(enc) << codec::code_name(enc.error());
    EXPECT_EQ(enc->missed_blocks, 0u);
    EXPECT_LE(enc->max_error_mm, tol);
    EXPECT_GT(enc->max_error_mm, 0.2 * tol);  // the search spends the tolerance
    const MotionError e = eval_decoded(m, enc->bytes);
    EXPECT_NEAR(enc->max_error_mm, e.position_mm.max, 1e-3 + 1e-5 * tol) << "tolerance " << tol;
  }
}

// A joint that never turns gets no channel (drop_still_joints, the default): the definition
// does not name it, a reader leaves it at rest, and the stream still meets its tolerance as
// `hanim eval` measures it, in fewer bytes than with the channel.
TEST(KeyedSearch, LeavesOutAJointThatNeverTurns) {
  MotionFile m = walk(3);
  auto mode = codec::mode_from_name("keyed");
  ASSERT_TRUE(mode);
  const std::size_t nj = m.clip.joint_count(), still = 3;  // l_knee: it has a subtree
  ASSERT_GT(nj, still);
  const std::string name = m.clip.joint_names[still];
  for (std::size_t f = 0; f < m.clip.frame_count; ++f) m.clip.rotations[f * nj + still] = Quat{};
  for (const double tol : {0.5, 20.0}) {
    KeyedTargets t;
    t.tolerance_mm = tol;
    auto dropped = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
    t.drop_still_joints = false;
    auto kept = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
    ASSERT_TRUE(dropped && kept);
    EXPECT_EQ(kept->definition.channels.size(), 1 + nj);  // every joint, and the root's position
    EXPECT_LT(dropped->definition.channels.size(), kept->definition.channels.size());
    for (const codec::Channel& c : dropped->definition.channels) EXPECT_NE(c.name, name);
    EXPECT_LT(dropped->bytes.size(), kept->bytes.size()) << "tolerance " << tol;
    const MotionError e = eval_decoded(m, dropped->bytes);
    EXPECT_LE(e.position_mm.max, tol + 1e-3) << "tolerance " << tol;
    EXPECT_NEAR(dropped->max_error_mm, e.position_mm.max, 1e-3 + 1e-5 * tol);
    EXPECT_EQ(e.frames, m.clip.frame_count);
  }
  // A joint that turns (0.01 rad in every seventh frame, about 5 mm at its reach) keeps its
  // channel at 0.5 mm.
  for (std::size_t f = 0; f < m.clip.frame_count; f += 7)
    m.clip.rotations[f * nj + still] = glm::angleAxis(0.01f, Vec3(1, 0, 0));
  KeyedTargets t;
  t.tolerance_mm = 0.5;
  auto enc = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
  ASSERT_TRUE(enc);
  bool named = false;
  for (const codec::Channel& c : enc->definition.channels) named |= c.name == name;
  EXPECT_TRUE(named);
}

// A joint whose turns move its subtree by little next to the tolerance is left out too
// (leave_out_share), at rest on the reader's side: at 40 mm a knee turning 0.01 rad (about 5 mm at
// its reach) costs no channel, and the stream still meets its tolerance as `hanim eval` measures
// it; at 0.5 mm, or with leave_out_share = 0, the knee keeps its channel.
TEST(KeyedSearch, LeavesOutAJointWhoseTurnsMoveLittle) {
  MotionFile m = walk(3);
  auto mode = codec::mode_from_name("keyed");
  ASSERT_TRUE(mode);
  const std::size_t nj = m.clip.joint_count(), knee = 3;
  const std::string name = m.clip.joint_names[knee];
  for (std::size_t f = 0; f < m.clip.frame_count; ++f)
    m.clip.rotations[f * nj + knee] = glm::angleAxis(f % 7 ? 0.0f : 0.01f, Vec3(1, 0, 0));
  auto names = [&](const EncodedStream& s) {
    bool named = false;
    for (const codec::Channel& c : s.definition.channels) named |= c.name == name;
    return named;
  };
  for (const double tol : {40.0, 0.5}) {
    for (const double share : {0.2, 0.0}) {
      KeyedTargets t;
      t.tolerance_mm = tol;
      t.leave_out_share = share;
      auto enc = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
      ASSERT_TRUE(enc);
      EXPECT_EQ(names(*enc), tol < 1 || share == 0) << tol << " mm, share " << share;
      EXPECT_EQ(enc->missed_blocks, 0u);
      const MotionError e = eval_decoded(m, enc->bytes);
      EXPECT_LE(e.position_mm.max, tol + 1e-3) << tol << " mm, share " << share;
      EXPECT_NEAR(enc->max_error_mm, e.position_mm.max, 1e-3 + 1e-5 * tol);
    }
  }
}

TEST(KeyedSearch, RefusesAClipThatIsNotTheSkeletons) {
  MotionFile m = walk(1);
  auto mode = codec::mode_from_name("keyed");
  ASSERT_TRUE(mode);
  KeyedTargets t;
  t.tolerance_mm = 5;
  m.clip.joint_names[1] += "_renamed";
  auto enc = encode_clip_keyed(m.clip, m.skeleton, *mode, t);
  ASSERT_FALSE(enc);
  EXPECT_EQ(enc.error(), codec::ErrorCode::InvalidArgument);
  t.tolerance_mm = -1;
  EXPECT_FALSE(encode_clip_keyed(walk(1).clip, m.skeleton, *mode, t));
}

// Blocks are coded on several threads, each with its own search state and encoder: the stream is
// byte for byte the one-thread stream (error-bounded and rate-controlled, a padded last block,
// more threads than blocks), and progress reaches every block.
TEST(KeyedSearch, ThreadsWriteTheOneThreadBytes) {
  const MotionFile m = walk(5.4);
  auto mode = codec::mode_from_name("keyed");
  ASSERT_TRUE(mode);
  for (const bool rate : {false, true}) {
    KeyedTargets t;
    (rate ? t.rate_bytes_per_s : t.tolerance_mm) = rate ? 900 : 3;
    std::vector<EncodeProgress> calls;
    KeyedRun one;
    one.threads = 1;
    one.progress = [&](const EncodeProgress& p) { calls.push_back(p); };
    auto base = encode_clip_keyed(m.clip, m.skeleton, *mode, t, one);
    ASSERT_TRUE(base) << codec::code_name(base.error());
    ASSERT_EQ(base->blocks, 6u);
    ASSERT_EQ(calls.size(), 6u);
    for (std::size_t i = 0; i < calls.size(); ++i) {
      EXPECT_EQ(calls[i].blocks_done, i + 1);
      EXPECT_EQ(calls[i].blocks_total, 6u);
    }
    EXPECT_NEAR(calls.back().motion_seconds_done, double(m.clip.frame_count) / 30, 1e-9);
    for (const unsigned threads : {2u, 3u, 8u}) {
      KeyedRun run;
      run.threads = threads;
      EncodeProgress last;
      run.progress = [&](const EncodeProgress& p) {
        EXPECT_GE(p.blocks_done, last.blocks_done);
        last = p;
      };
      auto enc = encode_clip_keyed(m.clip, m.skeleton, *mode, t, run);
      ASSERT_TRUE(enc) << codec::code_name(enc.error());
      EXPECT_EQ(enc->bytes, base->bytes) << threads << " threads, rate " << rate;
      EXPECT_EQ(enc->max_error_mm, base->max_error_mm);
      EXPECT_EQ(enc->missed_blocks, base->missed_blocks);
      EXPECT_EQ(enc->data_sizes.packet_bytes, base->data_sizes.packet_bytes);
      EXPECT_EQ(last.blocks_done, 6u);
    }
  }
}

// Frames added out of a decoded stream, one missing: the gap holds the frame before it.
TEST(PoseRecorder, PlacesFramesByTimestampAndHoldsGaps) {
  const MotionFile m = walk(1);
  auto mode = codec::mode_from_name("raw");
  ASSERT_TRUE(mode);
  auto enc = encode_clip(m.clip, *mode);
  ASSERT_TRUE(enc);
  auto def = std::make_shared<const codec::StreamDefinition>(enc->definition);
  PoseRecorder rec;
  rec.add(Pose{});  // no definition: ignored
  EXPECT_EQ(rec.frames(), 0u);
  std::vector<float> v(3 + 4 * m.clip.joint_count());
  for (std::size_t f = 0; f < 10; ++f) {
    if (f == 5) continue;
    clip_frame_values(m.clip, f, v);
    rec.add(Pose{100 + f, def, v, "raw"});
  }
  ASSERT_EQ(rec.frames(), 10u);
  const Clip& c = rec.clip();
  ASSERT_EQ(c.joint_count(), m.clip.joint_count());
  EXPECT_EQ(c.joint_names[0], channel_name(m.clip.joint_names[0]));
  EXPECT_DOUBLE_EQ(c.frame_rate, 30);
  for (std::size_t f = 0; f < 10; ++f) {
    const std::size_t src = f == 5 ? 4 : f;
    for (std::size_t j = 0; j < c.joint_count(); ++j) {
      const Quat a = c.frame_rotations(f)[j], b = m.clip.frame_rotations(src)[j];
      EXPECT_LT(angle_between(a, b), 1e-3f) << "frame " << f << " joint " << j;
    }
  }
}

}  // namespace
}  // namespace hanim::stream
