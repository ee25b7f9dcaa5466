// Building the Skeleton: joint order, rest values, segments and sites, LOA, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "hanim/hanim/joint_names.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

using test_util::codes;
using test_util::world;

TEST(JointNames, TableIsATreeOfUniqueNames) {
  auto table = standard_joints();
  EXPECT_EQ(table.size(), 94u) << "H-Anim 1.1 names 94 joints";
  std::set<std::string_view> seen, seen_200x;
  for (const StandardJoint& j : table) {
    EXPECT_TRUE(seen.insert(j.name).second) << j.name;
    EXPECT_TRUE(seen_200x.insert(j.name_200x).second) << j.name_200x;
    EXPECT_GE(j.loa, 0);
    EXPECT_LE(j.loa, 4);
    if (j.name == "HumanoidRoot") {
      EXPECT_EQ(j.parent, "");
      continue;
    }
    const StandardJoint* p = find_standard_joint(j.parent);
    ASSERT_NE(p, nullptr) << j.name << " has parent " << j.parent;
    EXPECT_TRUE(seen.count(p->name)) << "parents come before children: " << j.name;
  }
}

TEST(JointNames, LevelsOfArticulation) {
  std::vector<std::string> all;
  for (const StandardJoint& j : standard_joints()) all.emplace_back(j.name);
  EXPECT_EQ(level_of_articulation(all), 4);
  std::vector<std::string> loa1;
  for (const StandardJoint& j : standard_joints())
    if (j.loa <= 1) loa1.emplace_back(j.name_200x);  // the 200x spelling counts the same
  EXPECT_EQ(loa1.size(), 17u);
  EXPECT_EQ(level_of_articulation(loa1), 1);
  loa1.pop_back();
  EXPECT_EQ(level_of_articulation(loa1), 0);
  EXPECT_EQ(level_of_articulation(std::vector<std::string>{"pelvis"}), -1);
  EXPECT_NE(find_standard_joint("hanim_l_hip"), nullptr) << "H-Anim 1.0 DEF convention";
  EXPECT_EQ(find_standard_joint("l_talocrural"), find_standard_joint("l_ankle"));
}

TEST(Skeleton, SampleFigureIsLoa1WithASegmentPerBodyPart) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  ASSERT_EQ(w->skeletons.size(), 1u);
  const SkeletonResult& r = w->skeletons[0];
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.diagnostics.empty()) << test_util::dump(r.diagnostics);
  const Skeleton& s = r.skeleton;
  EXPECT_EQ(s.version, "1.0");
  EXPECT_EQ(s.joint_count(), 17u);
  EXPECT_EQ(s.level_of_articulation, 1);
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    EXPECT_TRUE(s.standard_name[j]) << s.joint_names[j];
    EXPECT_LT(s.parents[j], static_cast<int>(j));
    // Every joint but the root carries a body part with geometry.
    if (j > 0) {
      EXPECT_EQ(s.segment_count(j), 1u) << s.joint_names[j];
    }
  }
  EXPECT_EQ(s.segments.size(), 16u);
  const int knee = s.find_joint("l_knee");
  ASSERT_GE(knee, 0);
  EXPECT_EQ(s.joint_names[s.parents[knee]], "l_hip");
  EXPECT_FLOAT_EQ(s.rest[knee].center.y, 0.50f);
}

TEST(Skeleton, RestValuesSegmentsAndSites) {
  auto w = world(R"(
DEF H Humanoid { name "h" version "1.1" info [ "author=test" ] translation 1 0 0
  humanoidBody [ DEF R Joint { name "HumanoidRoot" center 0 1 0 translation 0 0.1 0
    rotation 0 1 0 1.5 scale 2 2 2 ulimit [ 1 2 3 ] llimit [ -1 -2 -3 ]
    children [ Segment { name "pelvis" }
               Joint { name "sacroiliac" center 0 0.9 0 children [ Site { name "s_site" } ] } ] } ] }
)");
  ASSERT_EQ(w->skeletons.size(), 1u);
  const Skeleton& s = w->skeleton();
  EXPECT_EQ(s.name, "h");
  EXPECT_EQ(s.info, (std::vector<std::string>{"author=test"}));
  EXPECT_FLOAT_EQ(s.humanoid_transform.translation.x, 1);
  ASSERT_EQ(s.joint_count(), 2u);
  const JointRest& root = s.rest[0];
  EXPECT_FLOAT_EQ(root.center.y, 1);
  EXPECT_FLOAT_EQ(root.translation.y, 0.1f);
  EXPECT_NEAR(root.rotation.y, std::sin(0.75f), 1e-6);
  EXPECT_NEAR(root.rotation.w, std::cos(0.75f), 1e-6);
  EXPECT_FLOAT_EQ(root.scale.z, 2);
  EXPECT_EQ(s.limits[0].upper, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(s.limits[0].lower, (std::vector<float>{-1, -2, -3}));
  EXPECT_EQ(s.segment_count(0), 1u);
  EXPECT_EQ(s.segment_names[0], "pelvis");
  EXPECT_EQ(s.site_count(1), 1u);
  EXPECT_EQ(s.site_names[0], "s_site");
  EXPECT_EQ(s.level_of_articulation, 0);
}

TEST(Skeleton, JointNamedOnlyByDef) {
  auto w =
      world("Humanoid { humanoidBody DEF HumanoidRoot Joint { children DEF WAIST Joint {} } }");
  EXPECT_EQ(w->skeleton().joint_names, (std::vector<std::string>{"HumanoidRoot", "WAIST"}));
}

TEST(Skeleton, SeveralHumanoidsInOneFile) {
  auto w = world(R"(
Humanoid { name "a" humanoidBody Joint { name "HumanoidRoot" } }
Transform { children Humanoid { name "b" humanoidBody Joint { name "HumanoidRoot"
  children Joint { name "sacroiliac" } } } }
)");
  ASSERT_EQ(w->skeletons.size(), 2u);
  EXPECT_EQ(w->skeleton(0).name, "a");
  EXPECT_EQ(w->skeleton(1).name, "b");
  EXPECT_EQ(w->skeleton(1).joint_count(), 2u);
}

TEST(Skeleton, Hanim200xNames) {
  auto w = world(R"(
PROTO HAnimJoint [ exposedField SFString name "" exposedField MFNode children []
  exposedField SFVec3f center 0 0 0 exposedField SFRotation rotation 0 0 1 0 ]
  { Transform { children IS children center IS center rotation IS rotation } }
PROTO HAnimHumanoid [ exposedField SFString name "" exposedField SFString version "2.0"
  exposedField MFNode skeleton [] ] { Group { children IS skeleton } }
HAnimHumanoid { name "x" skeleton HAnimJoint { name "humanoid_root"
  children HAnimJoint { name "l_talocrural" } } }
)");
  ASSERT_EQ(w->skeletons.size(), 1u);
  const SkeletonResult& r = w->skeletons[0];
  EXPECT_TRUE(r.diagnostics.empty()) << test_util::dump(r.diagnostics);
  EXPECT_EQ(r.skeleton.version, "2.0");
  EXPECT_EQ(r.skeleton.joint_count(), 2u);
  EXPECT_TRUE(r.skeleton.standard_name[1]);
}

TEST(SkeletonBadInput, MissingHumanoidRoot) {
  auto w = world(
      "Humanoid { humanoidBody Joint { name \"pelvis\" children Joint { name \"l_hip\" } } }");
  const SkeletonResult& r = w->skeletons.at(0);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"missing-humanoid-root"}));
  EXPECT_NE(r.diagnostics[0].message.find("'pelvis'"), std::string::npos)
      << r.diagnostics[0].message;
  EXPECT_EQ(r.diagnostics[0].line, test_util::body_line(1)) << "points at the joint";
}

TEST(SkeletonBadInput, DuplicateJointNamesAreMadeUnique) {
  auto w = world(R"(Humanoid { humanoidBody Joint { name "HumanoidRoot"
  children [ Joint { name "l_hip" } Joint { name "l_hip" } ] } })");
  const SkeletonResult& r = w->skeletons.at(0);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"duplicate-joint-name"}));
  EXPECT_EQ(r.skeleton.joint_names, (std::vector<std::string>{"HumanoidRoot", "l_hip", "l_hip#2"}));
  EXPECT_NE(r.diagnostics[0].message.find("l_hip"), std::string::npos);
}

TEST(SkeletonBadInput, SharedJointIsCut) {
  auto w = world(R"(Humanoid { humanoidBody Joint { name "HumanoidRoot"
  children [ DEF A Joint { name "a" } Transform { children USE A } ] } })");
  const SkeletonResult& r = w->skeletons.at(0);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"shared-joint"}));
  EXPECT_EQ(r.skeleton.joint_count(), 2u);
}

TEST(SkeletonBadInput, JointCycleIsCut) {
  // The parser binds a DEF name before its body is read, so a USE inside it makes a cycle; build
  // one directly to be independent of that choice.
  auto w = world(R"(Humanoid { humanoidBody DEF R Joint { name "HumanoidRoot"
  children DEF A Joint { name "a" } } })");
  vrml::Node* a = nullptr;
  vrml::Node* root = nullptr;
  for (const vrml::Node& n : w->parse.scene->all_nodes()) {
    if (n.def_name == "A") a = const_cast<vrml::Node*>(&n);
    if (n.def_name == "R") root = const_cast<vrml::Node*>(&n);
  }
  ASSERT_TRUE(a && root);
  a->set(a->type->find_exact("children"), std::vector<vrml::Node*>{root});
  auto found = find_humanoids(*w->parse.scene);
  ASSERT_EQ(found.size(), 1u);
  SkeletonResult r = build_skeleton(found[0], "cycle.wrl");
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"joint-cycle"}));
  EXPECT_NE(r.diagnostics[0].message.find("HumanoidRoot"), std::string::npos);
  EXPECT_EQ(r.skeleton.joint_count(), 2u);
}

TEST(SkeletonBadInput, BadRotationsAndValues) {
  auto w = world(R"(Humanoid { humanoidBody Joint { name "HumanoidRoot" rotation 0 0 0 1.5
  children [ Joint { name "sacroiliac" rotation 0 0 0 0 } Joint { name "vl5" } ] } })");
  vrml::Node* vl5 = nullptr;
  for (const vrml::Node& n : w->parse.scene->all_nodes())
    if (const auto* s = n.get("name");
        s && std::get_if<std::string>(s) && std::get<std::string>(*s) == "vl5")
      vl5 = const_cast<vrml::Node*>(&n);
  ASSERT_NE(vl5, nullptr);
  const float nan = std::nanf("");
  vl5->set(vl5->type->find_exact("rotation"), vrml::Rotation{nan, 0, 1, 1});
  vl5->set(vl5->type->find_exact("center"), vrml::Vec3f{0, nan, 0});
  auto found = find_humanoids(*w->parse.scene);
  SkeletonResult r = build_skeleton(found.at(0), "bad.wrl");
  // "0 0 0 0" is an identity rotation written lazily: no diagnostic.
  EXPECT_EQ(codes(r.diagnostics),
            (std::vector<std::string>{"bad-rotation", "bad-joint-value", "bad-rotation"}));
  for (const JointRest& j : r.skeleton.rest) {
    EXPECT_EQ(j.rotation, Quat{});
    EXPECT_TRUE(std::isfinite(j.center.y));
  }
  EXPECT_EQ(r.diagnostics[0].file, "bad.wrl");
}

TEST(SkeletonBadInput, HumanoidWithoutJoints) {
  auto w = world("Humanoid { name \"empty\" }");
  const SkeletonResult& r = w->skeletons.at(0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"no-humanoid"}));
}

TEST(SkeletonBadInput, MultipleRootJoints) {
  auto w = world(
      R"(Humanoid { humanoidBody [ Joint { name "HumanoidRoot" } Joint { name "extra" } ] })");
  const SkeletonResult& r = w->skeletons.at(0);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"multiple-root-joints"}));
  EXPECT_EQ(r.skeleton.parents, (std::vector<int>{-1, -1}));
}

}  // namespace
}  // namespace hanim
