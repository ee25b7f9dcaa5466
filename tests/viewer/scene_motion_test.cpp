// A scene stream on a world of several humanoids (viewer core's scene_motion, the world's
// hanim-stream-character entries): each humanoid gets its own character's clip, exactly as a
// stream of that character alone would put it on that humanoid, and no other's.
#include <gtest/gtest.h>

#include <cstdio>

#include <optional>
#include <string>
#include <vector>

#include "hanim/codec/scene.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/viewer/motion.hpp"
#include "hanim/viewer/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "sample_streams.hpp"

namespace hanim {
namespace {

using test::kSamples;
using test::raw_stream;

struct Scene {
  std::vector<std::vector<std::uint8_t>> alone;  // character i's stream of one
  std::vector<std::uint8_t> bytes;               // the three joined
};

const Scene& scene() {
  static const Scene s = [] {
    Scene r;
    for (const char* f : {"march.bvh", "wave.bvh", "squat.bvh"}) r.alone.push_back(raw_stream(f));
    auto joined = codec::join_streams(r.alone);
    EXPECT_TRUE(joined.ok());
    if (joined.ok()) r.bytes = joined->bytes;
    return r;
  }();
  return s;
}

// `text` (a world) loaded as the viewers load one.
viewer::LoadedWorld load(const std::string& text) {
  viewer::LoadedWorld w;
  w.parsed = vrml::parse_string(text, "scene.wrl");
  EXPECT_TRUE(w.parsed.scene);
  if (w.parsed.scene) {
    EXPECT_TRUE(viewer::build_loaded_world(w, {}));
  }
  return w;
}

std::string sample_scene() {
  std::string text;  // as text, for the variants below
  FILE* f = std::fopen((kSamples + "scene.wrl").c_str(), "rb");
  EXPECT_TRUE(f);
  if (!f) return text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  return text;
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

// Humanoid h's clip from the scene equals character c's stream alone put on humanoid h.
void expect_plays(const viewer::LoadedWorld& w, const viewer::HumanoidMotion& m, int c) {
  EXPECT_EQ(m.character, c);
  const viewer::MotionOnSkeleton alone =
      viewer::stream_motion(scene().alone[std::size_t(c)], m.skeleton);
  ASSERT_TRUE(alone.ok);
  EXPECT_EQ(m.motion.clip.frame_count, alone.clip.frame_count);
  EXPECT_EQ(m.motion.clip.rotations, alone.clip.rotations) << "humanoid " << m.humanoid;
  EXPECT_EQ(m.motion.clip.root_translation, alone.clip.root_translation);
  EXPECT_EQ(m.skeleton.joint_nodes.front(), w.humanoids[m.humanoid].joints.front());
}

TEST(SceneMotion, TheWorldsEntriesChooseTheHumanoids) {
  const viewer::LoadedWorld w = load(sample_scene());
  ASSERT_EQ(w.humanoids.size(), 3u);
  const viewer::SceneMotion m = viewer::scene_motion(scene().bytes, w, "scene.wrl");
  EXPECT_EQ(m.characters, 3u);
  EXPECT_TRUE(m.diagnostics.empty());
  ASSERT_EQ(m.playing.size(), 3u);
  // File order: waver (character 1), marcher (0), squatter (2).
  EXPECT_EQ(m.playing[0].humanoid, 0u);
  expect_plays(w, m.playing[0], 1);
  expect_plays(w, m.playing[1], 0);
  expect_plays(w, m.playing[2], 2);
  // Character 1 does not drive humanoid 1 (the marcher): its clip is another.
  EXPECT_NE(m.playing[1].motion.clip.rotations, m.playing[0].motion.clip.rotations);
}

// The stream is decoded once for all its characters: scene_motion of the bytes is scene_motion of
// one stream::decode_scene, whose result the mapping only reads.
TEST(SceneMotion, OneDecodeForEveryCharacter) {
  const viewer::LoadedWorld w = load(sample_scene());
  const stream::DecodedScene decoded = stream::decode_scene(scene().bytes);
  ASSERT_EQ(decoded.characters.size(), 3u);
  const viewer::SceneMotion a = viewer::scene_motion(decoded, w, "scene.wrl");
  const viewer::SceneMotion b = viewer::scene_motion(scene().bytes, w, "scene.wrl");
  ASSERT_EQ(a.playing.size(), 3u);
  ASSERT_EQ(a.playing.size(), b.playing.size());
  for (std::size_t k = 0; k < a.playing.size(); ++k) {
    EXPECT_EQ(a.playing[k].humanoid, b.playing[k].humanoid);
    EXPECT_EQ(a.playing[k].character, b.playing[k].character);
    EXPECT_EQ(a.playing[k].motion.clip.rotations, b.playing[k].motion.clip.rotations);
    EXPECT_EQ(a.playing[k].motion.clip.root_translation, b.playing[k].motion.clip.root_translation);
  }
}

// The mapping the three players share (scene_motion, hanim-view's and the web player's live
// streams): a character the stream has nothing of yet (nullopt) leaves its humanoid out, without
// a diagnostic; each humanoid asks once.
TEST(MapHumanoids, ACharacterWithoutJointsLeavesItsHumanoidOut) {
  const viewer::LoadedWorld w = load(sample_scene());
  const stream::DecodedScene decoded = stream::decode_scene(scene().bytes);
  std::vector<int> asked;
  const viewer::HumanoidMap map = viewer::map_humanoids(
      w, 3,
      [&](int c) -> std::optional<std::vector<std::string>> {
        asked.push_back(c);
        if (c == 1) return std::nullopt;
        return decoded.characters[std::size_t(c)].clip.joint_names;
      },
      "scene.wrl");
  EXPECT_EQ(asked, (std::vector<int>{1, 0, 2}));  // file order: waver, marcher, squatter
  EXPECT_TRUE(map.diagnostics.empty());
  ASSERT_EQ(map.humanoids.size(), 2u);
  EXPECT_EQ(map.humanoids[0].humanoid, 1u);
  EXPECT_EQ(map.humanoids[0].character, 0);
  EXPECT_EQ(map.humanoids[1].humanoid, 2u);
  EXPECT_EQ(map.humanoids[1].character, 2);
  EXPECT_EQ(map.humanoids[1].skeleton.joint_nodes.front(), w.humanoids[2].joints.front());
}

TEST(SceneMotion, WithoutEntriesFileOrder) {
  const viewer::LoadedWorld w = load(replaced(sample_scene(), "hanim-stream-character=", "x="));
  const viewer::SceneMotion m = viewer::scene_motion(scene().bytes, w);
  ASSERT_EQ(m.playing.size(), 3u);
  for (int h = 0; h < 3; ++h) expect_plays(w, m.playing[std::size_t(h)], h);
}

TEST(SceneMotion, AStreamOfOneCharacterMovesOneHumanoid) {
  const viewer::LoadedWorld w = load(sample_scene());
  // Character 0 only: the marcher (humanoid 1) plays, the others name characters it lacks.
  const viewer::SceneMotion m = viewer::scene_motion(scene().alone[0], w, "scene.wrl");
  ASSERT_EQ(m.playing.size(), 1u);
  EXPECT_EQ(m.playing[0].humanoid, 1u);
  expect_plays(w, m.playing[0], 0);
  ASSERT_EQ(m.diagnostics.size(), 2u);
  for (const Diagnostic& d : m.diagnostics) EXPECT_EQ(code_name(d.code), "no-such-character");
}

TEST(SceneMotionBadInput, AHumanoidWhoseJointsDoNotFitStandsStill) {
  // The squatter's root renamed: character 2's channels do not name it.
  std::string text = sample_scene();
  const std::size_t squatter = text.find("DEF squatter_HumanoidRoot Joint { name \"HumanoidRoot\"");
  ASSERT_NE(squatter, std::string::npos);
  text.replace(text.find("\"HumanoidRoot\"", squatter), 14, "\"Root\"");
  const viewer::LoadedWorld w = load(text);
  const viewer::SceneMotion m = viewer::scene_motion(scene().bytes, w, "scene.wrl");
  ASSERT_EQ(m.playing.size(), 2u);
  EXPECT_EQ(m.playing[0].humanoid, 0u);
  EXPECT_EQ(m.playing[1].humanoid, 1u);
  ASSERT_EQ(m.diagnostics.size(), 1u);
  EXPECT_EQ(code_name(m.diagnostics[0].code), "character-joints-mismatch");
  EXPECT_EQ(m.diagnostics[0].severity, Severity::Error);
  EXPECT_EQ(m.diagnostics[0].file, "scene.wrl");
  EXPECT_GT(m.diagnostics[0].line, 0u);
}

TEST(SceneMotionBadInput, TwoCharactersOnOneHumanoidKeepsTheFirst) {
  const viewer::LoadedWorld w =
      load(replaced(sample_scene(), "\"hanim-stream-character=1\"",
                    "\"hanim-stream-character=1\" \"hanim-stream-character=2\""));
  const viewer::SceneMotion m = viewer::scene_motion(scene().bytes, w);
  ASSERT_EQ(m.playing.size(), 3u);
  expect_plays(w, m.playing[0], 1);
  ASSERT_EQ(m.diagnostics.size(), 1u);
  EXPECT_EQ(code_name(m.diagnostics[0].code), "humanoid-two-characters");
}

}  // namespace
}  // namespace hanim
