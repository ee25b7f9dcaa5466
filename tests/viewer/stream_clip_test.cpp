// hanim-view's stream URL update (viewer/view/stream_clip.hpp): the clip it keeps while a live
// stream arrives equals the whole received clip converted at once, as hanim-view did on every
// frame before, and each update converts only what arrived since the last one.
#include "stream_clip.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/vrml/parser.hpp"
#include "live_poses.hpp"

namespace hanim::view {
namespace {

const std::string kSamples = std::string(HANIM_SOURCE_DIR) + "/samples";

Skeleton figure_skeleton() {
  vrml::ParseResult parsed = vrml::parse_file(kSamples + "/figure.wrl");
  EXPECT_TRUE(parsed.scene);
  if (!parsed.scene) return {};
  std::vector<SkeletonResult> all = build_skeletons(*parsed.scene);
  EXPECT_FALSE(all.empty());
  if (all.empty()) return {};
  EXPECT_TRUE(all[0].ok);
  return std::move(all[0].skeleton);
}

struct Walk {
  Clip clip;
  BvhSkeleton skeleton;
};

Walk walk() {
  MotionFile m = load_motion(kSamples + "/walk.bvh");
  EXPECT_TRUE(m.ok);
  return {resample(m.clip, 30), m.skeleton};  // as `hanim serve --live` does
}

// What hanim-view did before on every frame with new data: the whole received clip onto the
// humanoid again.
Clip whole_clip(const StreamReception& r, const Skeleton& target) {
  const BvhSkeleton bs = bvh_skeleton_of(target);
  Clip on;
  EXPECT_TRUE(stream::clip_on_skeleton(r.recorder().clip(), bs, on, r.recorder().position_joint(),
                                       r.recorder().translated_joints()));
  RetargetResult rr = retarget(bs, on, target);
  EXPECT_TRUE(rr.ok);
  return rr.clip;
}

// Bit for bit: the same floats, frame for frame.
template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_same_clip(const Clip& got, const Clip& want, const std::string& where) {
  SCOPED_TRACE(where);
  EXPECT_EQ(got.name, want.name);
  EXPECT_EQ(got.joint_names, want.joint_names);
  EXPECT_EQ(got.joint_parents, want.joint_parents);
  EXPECT_EQ(got.frame_rate, want.frame_rate);
  ASSERT_EQ(got.frame_count, want.frame_count);
  const std::size_t nj = want.joint_count();
  for (std::size_t f = 0; f < want.frame_count; ++f) {
    ASSERT_EQ(std::memcmp(&got.root_translation[f], &want.root_translation[f], sizeof(Vec3)), 0)
        << "root translation of frame " << f;
    ASSERT_EQ(std::memcmp(got.frame_rotations(f), want.frame_rotations(f), nj * sizeof(Quat)), 0)
        << "rotations of frame " << f;
  }
  EXPECT_TRUE(same_bytes(got.root_translation, want.root_translation));
  EXPECT_TRUE(same_bytes(got.rotations, want.rotations));
  EXPECT_TRUE(same_bytes(got.translations, want.translations));
}

class StreamClipTest : public ::testing::Test {
 protected:
  void SetUp() override {
    target = figure_skeleton();
    w = walk();
    ASSERT_GT(target.joint_count(), 0u);
    ASSERT_GT(w.clip.frame_count, 0u);
  }
  // Adds poses as StreamFeed's thread does, then updates as a frame drawn does.
  bool feed_and_update(const std::vector<stream::Pose>& poses) {
    {
      std::lock_guard<std::mutex> lock(mu);
      for (const stream::Pose& p : poses) reception.add(p);
    }
    return builder->update(reception, mu, clip, streaming);
  }
  Skeleton target;
  Walk w;
  std::mutex mu;
  StreamReception reception;
  std::unique_ptr<StreamClipBuilder> builder;
  Clip clip;
  bool streaming = false;
};

TEST_F(StreamClipTest, LiveStreamFrameForFrameAsTheWholeClip) {
  for (const char* rep : {"paper30", "paper6", "raw"}) {
    SCOPED_TRACE(rep);
    reception = {};
    builder = std::make_unique<StreamClipBuilder>(target);
    clip = {};
    test::LivePoses live(w.clip, w.skeleton, rep);
    ASSERT_TRUE(live.ok());
    EXPECT_FALSE(builder->update(reception, mu, clip, streaming)) << "nothing received yet";
    for (int block = 0; block < 25; ++block) {
      std::vector<stream::Pose> poses;
      ASSERT_TRUE(live.next_block(poses));
      ASSERT_TRUE(feed_and_update(poses));
      EXPECT_TRUE(streaming);
      expect_same_clip(clip, whole_clip(reception, target), "block " + std::to_string(block));
      EXPECT_FALSE(builder->update(reception, mu, clip, streaming)) << "no new frames";
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      reception.finish();
    }
    EXPECT_TRUE(builder->update(reception, mu, clip, streaming)) << "the end is news";
    EXPECT_FALSE(streaming);
    expect_same_clip(clip, whole_clip(reception, target), "ended");
    EXPECT_FALSE(builder->update(reception, mu, clip, streaming));
  }
}

// A representation switch (a new definition with other compressions), a lost block (the gap
// holds the frame before it), a frame placed again, and translations that start mid-stream
// (the recorder then zeroes them in every frame before): all as the whole clip converts them.
TEST_F(StreamClipTest, SwitchGapRewriteAndLateTranslationsAsTheWholeClip) {
  builder = std::make_unique<StreamClipBuilder>(target);
  test::LivePoses paper(w.clip, w.skeleton, "paper30"), raw(w.clip, w.skeleton, "raw");
  std::vector<std::vector<stream::Pose>> paper_blocks, raw_blocks;
  for (int b = 0; b < 12; ++b) {
    paper_blocks.emplace_back();
    raw_blocks.emplace_back();
    ASSERT_TRUE(paper.next_block(paper_blocks.back()));
    ASSERT_TRUE(raw.next_block(raw_blocks.back()));
  }
  auto check = [&](const std::string& where) {
    expect_same_clip(clip, whole_clip(reception, target), where);
  };
  ASSERT_TRUE(feed_and_update(paper_blocks[0]));
  check("paper30");
  ASSERT_TRUE(feed_and_update(raw_blocks[1]));
  check("switched to raw");
  ASSERT_TRUE(feed_and_update(raw_blocks[3]));  // block 2 lost
  check("after a gap");
  EXPECT_EQ(clip.frame_count, 4 * raw_blocks[0].size());
  // Frames of the gap arriving late, and one frame placed twice: the clip grows as well, so
  // the update sees news.
  std::vector<stream::Pose> late = paper_blocks[2];
  late.push_back(paper_blocks[1][5]);
  late.insert(late.end(), paper_blocks[4].begin(), paper_blocks[4].end());
  ASSERT_TRUE(feed_and_update(late));
  check("late frames");
  EXPECT_LT(builder->last_converted(), clip.frame_count);
  // Translations of one joint, from a definition that carries them (class 4), from block 5 on.
  auto def = std::make_shared<codec::StreamDefinition>(*raw_blocks[5][0].def);
  codec::Channel t;
  t.id = std::uint16_t(def->channels.size() + 1);
  t.name = "l_knee";
  t.type = codec::ChannelType::SFVec3f;
  t.channel_class = codec::ChannelClass::JointTranslation;
  def->channels.push_back(t);
  def->id = 7;
  std::vector<stream::Pose> translated;
  for (std::size_t b = 5; b < 7; ++b)
    for (stream::Pose p : raw_blocks[b]) {
      p.def = def;
      const float k = float(p.frame % 30) / 30;
      p.values.insert(p.values.end(), {0.01f * k, -0.42f, 0.02f});
      translated.push_back(std::move(p));
    }
  ASSERT_TRUE(feed_and_update(translated));
  ASSERT_FALSE(clip.translations.empty());
  check("translations from block 5");
  EXPECT_EQ(builder->last_converted(), clip.frame_count) << "every frame changes then";
  ASSERT_TRUE(feed_and_update(raw_blocks[7]));  // back to a definition without them
  check("translations no longer sent");
  ASSERT_TRUE(feed_and_update(paper_blocks[8]));
  check("paper30 again");
  EXPECT_EQ(builder->last_converted(), paper_blocks[8].size());
}

// The defect: each update converted the whole stream received so far, so a frame drawn took
// longer the longer the stream had run. Now a block converts its own frames, at minute 5 as at
// the start.
TEST_F(StreamClipTest, AnUpdateConvertsOnlyTheFramesThatArrived) {
  builder = std::make_unique<StreamClipBuilder>(target);
  test::LivePoses live(w.clip, w.skeleton, "paper30");
  std::vector<stream::Pose> poses;
  ASSERT_TRUE(live.next_block(poses));
  const std::size_t block = poses.size();
  ASSERT_TRUE(feed_and_update(poses));
  EXPECT_EQ(builder->last_converted(), block);
  poses.clear();
  while (reception.frames() + poses.size() < 5 * 60 * 30) {
    std::lock_guard<std::mutex> lock(mu);
    ASSERT_TRUE(live.next_block(poses));
    for (const stream::Pose& p : poses) reception.add(p);
    poses.clear();
  }
  ASSERT_TRUE(builder->update(reception, mu, clip, streaming));  // catches up
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(live.next_block(poses));
    ASSERT_TRUE(feed_and_update(poses));
    EXPECT_EQ(builder->last_converted(), poses.size()) << "at frame " << reception.frames();
    poses.clear();
  }
  expect_same_clip(clip, whole_clip(reception, target), "minute 5");
}

}  // namespace
}  // namespace hanim::view
