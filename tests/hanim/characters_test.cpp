// Which humanoid each character of a scene drives (hanim/characters.hpp): the file-order
// default, the info entries, and each diagnostic.
#include "hanim/hanim/characters.hpp"

#include <gtest/gtest.h>

#include "hanim_test_util.hpp"

namespace hanim {
namespace {

using test_util::codes;
using test_util::world;

// A humanoid of two joints with `info` entries (VRML MFString text, e.g. "\"a\" \"b\"").
std::string humanoid(const std::string& def, const std::string& info) {
  return "DEF " + def + " Humanoid { name \"" + def + "\" info [ " + info +
         " ] humanoidBody Joint { name \"HumanoidRoot\" children Joint { name \"sacroiliac\" } "
         "} }\n";
}

std::vector<HumanoidFound> found(const test_util::World& w) {
  return find_humanoids(*w.parse.scene);
}

TEST(CharacterMap, DefaultIsFileOrder) {
  auto w = world(humanoid("A", "") + humanoid("B", "\"other=1\"") + humanoid("C", ""));
  const auto hs = found(*w);
  const CharacterMap m = map_characters(hs, 3);
  EXPECT_FALSE(m.explicit_entries);
  EXPECT_EQ(m.character_of, (std::vector<int>{0, 1, 2}));
  EXPECT_TRUE(m.diagnostics.empty());
  // More humanoids than characters: the rest stand still, nothing to say.
  EXPECT_EQ(map_characters(hs, 2).character_of, (std::vector<int>{0, 1, -1}));
  EXPECT_TRUE(map_characters(hs, 2).diagnostics.empty());
}

TEST(CharacterMap, EntriesChoose) {
  auto w = world(humanoid("A", "\"hanim-stream-character=2\"") + humanoid("B", "") +
                 humanoid("C", "\"x\" \"hanim-stream-character=0\""));
  const CharacterMap m = map_characters(found(*w), 3);
  EXPECT_TRUE(m.explicit_entries);
  // B names none: it stands still, even though the default would give it character 1.
  EXPECT_EQ(m.character_of, (std::vector<int>{2, -1, 0}));
  EXPECT_EQ(codes(m.diagnostics), (std::vector<std::string>{"character-without-humanoid"}));
  EXPECT_NE(m.diagnostics[0].message.find("character 1"), std::string::npos);
  EXPECT_EQ(m.humanoids_of(2), (std::vector<std::size_t>{0}));
  EXPECT_TRUE(m.humanoids_of(1).empty());
}

TEST(CharacterMap, TwoHumanoidsMayPlayOneCharacter) {
  auto w = world(humanoid("A", "\"hanim-stream-character=0\"") +
                 humanoid("B", "\"hanim-stream-character=0\""));
  const CharacterMap m = map_characters(found(*w), 1);
  EXPECT_EQ(m.character_of, (std::vector<int>{0, 0}));
  EXPECT_TRUE(m.diagnostics.empty());
}

TEST(CharacterMapBadInput, CharacterWithoutHumanoid) {
  auto w = world(humanoid("A", "") + humanoid("B", ""));
  const CharacterMap m = map_characters(found(*w), 3, "scene.wrl");
  EXPECT_EQ(m.character_of, (std::vector<int>{0, 1}));
  ASSERT_EQ(codes(m.diagnostics), (std::vector<std::string>{"character-without-humanoid"}));
  EXPECT_EQ(m.diagnostics[0].severity, Severity::Warning);
  EXPECT_EQ(format(m.diagnostics[0]),
            "scene.wrl: warning: no humanoid plays this character; it is not seen: character 2 "
            "(the world has 2 humanoids)");
}

TEST(CharacterMapBadInput, TwoCharactersOnOneHumanoid) {
  auto w = world(humanoid("A", "\"hanim-stream-character=1\" \"hanim-stream-character=0\"") +
                 humanoid("B", "\"hanim-stream-character=0\""));
  const CharacterMap m = map_characters(found(*w), 2, "scene.wrl");
  EXPECT_EQ(m.character_of, (std::vector<int>{1, 0}));
  ASSERT_EQ(codes(m.diagnostics), (std::vector<std::string>{"humanoid-two-characters"}));
  EXPECT_EQ(m.diagnostics[0].severity, Severity::Error);
  EXPECT_NE(m.diagnostics[0].message.find("humanoid 'A', characters 1 and 0"), std::string::npos);
  EXPECT_GT(m.diagnostics[0].line, 0u);  // at the Humanoid
  // The same character twice is no conflict.
  auto w2 = world(humanoid("A", "\"hanim-stream-character=1\" \"hanim-stream-character=1\""));
  EXPECT_TRUE(codes(map_characters(found(*w2), 2).diagnostics) ==
              (std::vector<std::string>{"character-without-humanoid"}));
}

TEST(CharacterMapBadInput, BadEntries) {
  for (const char* bad :
       {"hanim-stream-character=", "hanim-stream-character=x", "hanim-stream-character=-1",
        "hanim-stream-character=255", "hanim-stream-character=1 ", "hanim-stream-character=+1"}) {
    auto w = world(humanoid("A", std::string("\"") + bad + "\"") + humanoid("B", ""));
    const CharacterMap m = map_characters(found(*w), 2);
    ASSERT_FALSE(m.diagnostics.empty()) << bad;
    EXPECT_EQ(codes(m.diagnostics)[0], "bad-character-entry") << bad;
    EXPECT_EQ(m.diagnostics[0].severity, Severity::Error);
    // Ignored: with no good entry the default holds.
    EXPECT_FALSE(m.explicit_entries) << bad;
    EXPECT_EQ(m.character_of, (std::vector<int>{0, 1})) << bad;
  }
}

TEST(CharacterMapBadInput, CharacterOutOfRange) {
  auto w = world(humanoid("A", "\"hanim-stream-character=0\"") +
                 humanoid("B", "\"hanim-stream-character=7\""));
  const CharacterMap m = map_characters(found(*w), 1);
  EXPECT_EQ(m.character_of, (std::vector<int>{0, -1}));
  ASSERT_EQ(codes(m.diagnostics), (std::vector<std::string>{"no-such-character"}));
  EXPECT_NE(m.diagnostics[0].message.find("character 7 of a stream of 1"), std::string::npos);
}

TEST(CharacterJoints, MatchMissingAndForeign) {
  auto w = world(humanoid("A", ""));
  const auto hs = found(*w);
  std::vector<Diagnostic> ds;
  const std::vector<std::string> all{"HumanoidRoot", "sacroiliac"};
  EXPECT_TRUE(check_character_joints(hs[0], all, 0, ds));
  EXPECT_TRUE(ds.empty());
  // Humanoid joints not named keep their rest rotation, silently (a still joint left out).
  const std::vector<std::string> root_only{"HumanoidRoot"};
  EXPECT_TRUE(check_character_joints(hs[0], root_only, 1, ds));
  EXPECT_TRUE(ds.empty());
  // Joints the humanoid lacks: their motion is not seen (a warning).
  const std::vector<std::string> foreign{"HumanoidRoot", "sacroiliac", "l_wing", "r_wing"};
  EXPECT_TRUE(check_character_joints(hs[0], foreign, 1, ds));
  ASSERT_EQ(codes(ds), (std::vector<std::string>{"character-joints-mismatch"}));
  EXPECT_EQ(ds[0].severity, Severity::Warning);
  EXPECT_NE(ds[0].message.find("character 1 names 2 of its 4 joints that the humanoid does not "
                               "have ('l_wing' first)"),
            std::string::npos);
  // A BVH rig's names (the root not among them): it cannot play (an error).
  ds.clear();
  const std::vector<std::string> bvh{"Hips", "Spine"};
  EXPECT_FALSE(check_character_joints(hs[0], bvh, 2, ds, "scene.wrl"));
  ASSERT_EQ(codes(ds), (std::vector<std::string>{"character-joints-mismatch"}));
  EXPECT_EQ(ds[0].severity, Severity::Error);
  EXPECT_NE(ds[0].message.find("character 2 has no joint 'HumanoidRoot'"), std::string::npos);
}

}  // namespace
}  // namespace hanim
