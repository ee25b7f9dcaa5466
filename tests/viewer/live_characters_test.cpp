// A live scene stream whose characters change while it plays (viewer core's LiveCharacters, what
// hanim-view's and the web player's live streams map humanoids from): a character whose
// definition first arrives after some blocks (FORMAT.md 4.3: definitions are re-sendable
// mid-stream) is mapped onto its humanoid when its first frame comes, once; a definition sent
// again unchanged maps nothing again; a redefinition with other joints maps again.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/client_core.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/viewer/motion.hpp"
#include "hanim/viewer/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "sample_streams.hpp"

namespace hanim {
namespace {

using test::kSamples;
using test::raw_stream;

// A stream's packets, each whole (FORMAT.md 3: the payload length at offset 8, little-endian).
std::vector<std::vector<std::uint8_t>> packets(const std::vector<std::uint8_t>& bytes) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t at = 0; at + 20 <= bytes.size();) {
    const std::size_t n = std::size_t(bytes[at + 8]) | std::size_t(bytes[at + 9]) << 8 |
                          std::size_t(bytes[at + 10]) << 16 | std::size_t(bytes[at + 11]) << 24;
    out.emplace_back(bytes.begin() + std::ptrdiff_t(at),
                     bytes.begin() + std::ptrdiff_t(at + 20 + n));
    at += 20 + n;
  }
  return out;
}
bool is_definition(const std::vector<std::uint8_t>& p) {
  return p[5] == 1;
}
int definition_character(const std::vector<std::uint8_t>& p) {
  return p[20];
}  // FORMAT.md 4.3

// samples/scene.wrl's three clips joined (march, wave, squat: characters 0, 1, 2), character
// 1's definition moved to after the `late`-th data packet: a reader has no definition of it
// before, so its blocks there are dropped (missing-character-definition) and the others play.
std::vector<std::uint8_t> late_scene(std::size_t late) {
  auto joined = codec::join_streams(std::vector<std::vector<std::uint8_t>>{
      raw_stream("march.bvh"), raw_stream("wave.bvh"), raw_stream("squat.bvh")});
  EXPECT_TRUE(joined.ok());
  if (!joined.ok()) return {};
  std::vector<std::vector<std::uint8_t>> ps = packets(joined->bytes), rest;
  std::vector<std::uint8_t> moved;
  for (auto& p : ps)
    if (is_definition(p) && definition_character(p) == 1)
      moved = p;
    else
      rest.push_back(p);
  EXPECT_FALSE(moved.empty());
  std::vector<std::uint8_t> out;
  std::size_t data = 0;
  for (const auto& p : rest) {
    out.insert(out.end(), p.begin(), p.end());
    if (!is_definition(p) && ++data == late) out.insert(out.end(), moved.begin(), moved.end());
  }
  return out;
}

struct NoNetwork final : stream::Transport {
  std::vector<stream::TransportRequest> started;
  void start(const stream::TransportRequest& r) override { started.push_back(r); }
  void cancel(std::uint64_t) override {}
};

// Every frame of `bytes` as a live client plays it (stream::ClientCore, as both players do).
std::vector<stream::Pose> play(const std::vector<std::uint8_t>& bytes) {
  NoNetwork net;
  stream::ClientOptions o;
  o.url = "http://h/s";
  stream::ClientCore core(o, net);
  std::string error;
  EXPECT_TRUE(core.start(0, {}, error)) << error;
  std::vector<stream::Pose> out;
  if (net.started.empty()) return out;
  const std::uint64_t id = net.started[0].id;
  core.on_headers(id, 0, {200, 0, 0, {}});
  core.on_bytes(id, 0, bytes);
  core.on_end(id, 0, {});
  for (int guard = 0; guard < 100000 && core.pump(0, 8).more; ++guard) {
  }
  for (stream::Pose p; core.next_frame(0, p) == stream::PoseStatus::Ok;) out.push_back(p);
  return out;
}

bool has_character(const stream::Pose& p, int c) {
  for (const stream::CharacterPose& cp : p.characters)
    if (cp.character == c) return true;
  return false;
}

viewer::LoadedWorld sample_scene() {
  viewer::LoadedWorld w;
  w.parsed = vrml::parse_file(kSamples + "scene.wrl");
  EXPECT_TRUE(w.parsed.scene);
  if (w.parsed.scene) {
    EXPECT_TRUE(viewer::build_loaded_world(w, {}));
  }
  return w;
}

TEST(LiveCharacters, ACharacterDefinedLateIsMappedWhenItsFirstFrameComes) {
  const std::vector<stream::Pose> poses = play(late_scene(3));
  ASSERT_GT(poses.size(), 100u);  // 4 s at 30 frames/s, blocks of 30
  // What the client does: character 1 is absent until its definition came, then plays.
  std::size_t first = poses.size();
  for (std::size_t f = 0; f < poses.size() && first == poses.size(); ++f)
    if (has_character(poses[f], 1)) first = f;
  ASSERT_LT(first, poses.size()) << "character 1 never plays";
  EXPECT_GT(first, 0u);
  EXPECT_TRUE(has_character(poses[0], 0));
  EXPECT_TRUE(has_character(poses[0], 2));

  const viewer::LoadedWorld w = sample_scene();
  ASSERT_EQ(w.humanoids.size(), 3u);  // waver (character 1), marcher (0), squatter (2)
  viewer::LiveCharacters live;
  std::vector<std::size_t> mapped_at;
  std::vector<viewer::HumanoidMap> maps;
  for (std::size_t f = 0; f < poses.size(); ++f)
    if (live.note(poses[f])) {
      mapped_at.push_back(f);
      maps.push_back(live.map(w, "scene.wrl"));
    }
  // Mapped at the first frame and again at character 1's first, never per frame.
  ASSERT_EQ(mapped_at, (std::vector<std::size_t>{0, first}));
  ASSERT_EQ(maps[0].humanoids.size(), 2u);  // the marcher and the squatter
  EXPECT_EQ(maps[0].humanoids[0].humanoid, 1u);
  EXPECT_EQ(maps[0].humanoids[1].humanoid, 2u);
  EXPECT_TRUE(maps[0].diagnostics.empty());  // character 2 seen: the stream has 3
  ASSERT_EQ(maps[1].humanoids.size(), 3u);   // the waver too, now
  EXPECT_EQ(maps[1].humanoids[0].humanoid, 0u);
  EXPECT_EQ(maps[1].humanoids[0].character, 1);
  EXPECT_TRUE(maps[1].diagnostics.empty());
  EXPECT_EQ(live.count(), 3u);
}

// A clip of samples/`bvh` without its last joint (a leaf: r_wrist), as a raw stream of one.
std::vector<std::uint8_t> raw_stream_less_one(const std::string& bvh) {
  MotionFile m = load_motion(kSamples + bvh);
  EXPECT_TRUE(m.ok) << bvh;
  Clip c = m.clip;
  const std::size_t nj = c.joint_count();
  c.joint_names.pop_back();
  c.joint_parents.pop_back();
  std::vector<Quat> rotations;
  for (std::size_t f = 0; f < c.frame_count; ++f)
    rotations.insert(rotations.end(), m.clip.rotations.begin() + std::ptrdiff_t(f * nj),
                     m.clip.rotations.begin() + std::ptrdiff_t(f * nj + nj - 1));
  c.rotations = std::move(rotations);
  c.translations.clear();
  auto enc = stream::encode_clip(c, *codec::mode_from_name("raw"));
  EXPECT_TRUE(enc);
  return enc ? enc->bytes : std::vector<std::uint8_t>{};
}

// A one-character stream's definition and its data packets' bodies (FORMAT.md 5: what follows
// the 12-byte block header), by first frame.
struct Alone {
  codec::StreamDefinition def;
  std::vector<std::vector<std::uint8_t>> bodies;
  std::vector<std::uint16_t> frames;
};
Alone alone(const std::vector<std::uint8_t>& bytes) {
  Alone a;
  codec::Decoder d;
  d.push(bytes);
  d.finish();
  for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;)
    if (e == codec::DecodeEvent::Definition) a.def = *d.definition();
  for (const auto& p : packets(bytes)) {
    if (is_definition(p)) continue;
    a.bodies.emplace_back(p.begin() + 20 + 12, p.end());
    a.frames.push_back(std::uint16_t(p[20 + 10] | p[20 + 11] << 8));
  }
  return a;
}

// The scene's three characters; from the third data packet on, character 2 (the squat) is
// redefined under a new id without r_wrist, and its blocks are of that definition.
TEST(LiveCharacters, ARedefinitionWithOtherJointsMapsAgainWhenItsFramesCome) {
  const Alone march = alone(raw_stream("march.bvh")), wave = alone(raw_stream("wave.bvh")),
              squat = alone(raw_stream("squat.bvh")),
              fewer = alone(raw_stream_less_one("squat.bvh"));
  ASSERT_EQ(march.bodies.size(), 4u);
  ASSERT_EQ(fewer.bodies.size(), 4u);
  std::vector<std::uint8_t> bytes;
  for (const auto& [c, a] : {std::pair{0, &march}, {1, &wave}, {2, &squat}})
    ASSERT_EQ(codec::append_character_definition(a->def, std::uint8_t(c), 3, bytes),
              codec::ErrorCode::Ok);
  codec::StreamDefinition redefined = fewer.def;
  redefined.id = 2;
  for (std::size_t k = 0; k < 4; ++k) {
    if (k == 2) {
      ASSERT_EQ(codec::append_character_definition(redefined, 2, 3, bytes), codec::ErrorCode::Ok);
    }
    const bool late = k >= 2;
    const std::vector<codec::SceneBlock> blocks{
        {0, 1, march.frames[k], march.bodies[k]},
        {1, 1, wave.frames[k], wave.bodies[k]},
        {2, std::uint16_t(late ? 2 : 1), late ? fewer.frames[k] : squat.frames[k],
         late ? fewer.bodies[k] : squat.bodies[k]}};
    ASSERT_EQ(codec::append_scene_data(k * 30, blocks, bytes), codec::ErrorCode::Ok);
  }
  const std::vector<stream::Pose> poses = play(bytes);
  ASSERT_EQ(poses.size(), 120u);
  const viewer::LoadedWorld w = sample_scene();
  viewer::LiveCharacters live;
  std::vector<std::size_t> mapped_at;
  for (std::size_t f = 0; f < poses.size(); ++f)
    if (live.note(poses[f])) {
      mapped_at.push_back(f);
      const viewer::HumanoidMap map = live.map(w, "scene.wrl");
      EXPECT_EQ(map.humanoids.size(), 3u) << "frame " << f;
      EXPECT_TRUE(map.diagnostics.empty()) << "frame " << f;  // r_wrist then keeps its rest
      if (f > 0) {
        EXPECT_EQ(live.changed(), (std::vector<int>{2}));
      }
    }
  ASSERT_EQ(mapped_at, (std::vector<std::size_t>{0, 60}));
  ASSERT_TRUE(live.joints(2));
  EXPECT_EQ(live.joints(2)->size(), live.joints(0)->size() - 1);
  EXPECT_EQ(live.joints(2)->back(), "r_elbow");
}

// Definitions by hand: the same joints under a new id, then other joints.
std::shared_ptr<const codec::StreamDefinition> definition(std::uint16_t id,
                                                          const std::vector<std::string>& joints) {
  auto d = std::make_shared<codec::StreamDefinition>();
  d->id = id;
  std::uint16_t ch = 0;
  codec::Channel root;
  root.id = ch++;
  root.name = "HumanoidRoot";
  root.type = codec::ChannelType::SFVec3f;
  root.channel_class = codec::ChannelClass::RootPosition;
  d->channels.push_back(root);
  for (const std::string& j : joints) {
    codec::Channel c;
    c.id = ch++;
    c.name = j;
    d->channels.push_back(c);
  }
  return d;
}

TEST(LiveCharacters, ARedefinitionMapsAgainOnlyWhenItsJointsChange) {
  const auto a = definition(1, {"HumanoidRoot", "l_hip"});
  const auto same = definition(2, {"HumanoidRoot", "l_hip"});
  const auto more = definition(3, {"HumanoidRoot", "l_hip", "r_hip"});
  const auto pose = [](const std::shared_ptr<const codec::StreamDefinition>& d0,
                       const std::shared_ptr<const codec::StreamDefinition>& d1) {
    stream::Pose p;
    p.def = d0;
    p.characters.push_back({0, d0, {}});
    p.characters.push_back({1, d1, {}});
    return p;
  };
  viewer::LiveCharacters live;
  EXPECT_TRUE(live.note(pose(a, a)));
  EXPECT_EQ(live.changed(), (std::vector<int>{0, 1}));
  EXPECT_FALSE(live.note(pose(a, a)));
  EXPECT_FALSE(live.note(pose(a, same)));  // a new id, the same joints
  EXPECT_TRUE(live.note(pose(a, more)));
  EXPECT_EQ(live.changed(), (std::vector<int>{1}));
  EXPECT_EQ(live.joints(1), (std::vector<std::string>{"HumanoidRoot", "l_hip", "r_hip"}));
  EXPECT_FALSE(live.note(pose(a, more)));
  EXPECT_EQ(live.joints(2), std::nullopt);

  // A stream of one character: its pose's own definition is character 0's.
  viewer::LiveCharacters one;
  stream::Pose p;
  p.def = a;
  EXPECT_TRUE(one.note(p));
  EXPECT_EQ(one.count(), 1u);
  EXPECT_FALSE(one.note(p));
}

}  // namespace
}  // namespace hanim
