// Sampling the interpolator animation of a VRML world into clips.
#include <gtest/gtest.h>

#include <cmath>

#include "corpus.hpp"
#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

using test_util::codes;

constexpr const char* kWaving = R"(
Humanoid { humanoidBody DEF R Joint { name "HumanoidRoot" translation 0 1 0
  children DEF A Joint { name "arm" rotation 1 0 0 0.1 } } }
DEF Clock TimeSensor { cycleInterval 2 loop TRUE }
DEF Turn OrientationInterpolator { key [ 0 0.5 1 ] keyValue [ 0 0 1 0, 0 0 1 1.5, 0 0 1 0 ] }
DEF Move PositionInterpolator { key [ 0 1 ] keyValue [ 0 1 0, 2 1 0 ] }
ROUTE Clock.fraction_changed TO Turn.set_fraction
ROUTE Clock.fraction_changed TO Move.set_fraction
ROUTE Turn.value_changed TO A.set_rotation
ROUTE Move.value_changed TO R.set_translation
)";

TEST(Animation, TimeSensorInterpolatorsRoutedToJointsBecomeAClip) {
  auto w = test_util::world(kWaving);
  AnimationResult r = extract_animations(*w->parse.scene, w->skeleton(), 10);
  EXPECT_TRUE(r.diagnostics.empty()) << test_util::dump(r.diagnostics);
  ASSERT_EQ(r.animations.size(), 1u);
  const WorldAnimation& a = r.animations[0];
  EXPECT_EQ(a.name, "Clock");
  EXPECT_DOUBLE_EQ(a.cycle_interval, 2);
  EXPECT_TRUE(a.loop);
  EXPECT_EQ(a.driven_joints, 1u);
  const Clip& c = a.clip;
  ASSERT_EQ(c.frame_count, 21u) << "2 s at 10 fps, both ends";
  EXPECT_EQ(c.joint_names, (std::vector<std::string>{"HumanoidRoot", "arm"}));
  // t = 0.5 s: fraction 0.25, halfway to the 1.5 rad key.
  Vec3 axis;
  float angle;
  quat_to_axis_angle(c.frame_rotations(5)[1], axis, angle);
  EXPECT_NEAR(angle, 0.75, 1e-5);
  EXPECT_NEAR(axis.z, 1, 1e-5);
  quat_to_axis_angle(c.frame_rotations(10)[1], axis, angle);
  EXPECT_NEAR(angle, 1.5, 1e-5);
  // The root keeps its rest rotation; the position interpolator moves it.
  EXPECT_EQ(c.frame_rotations(7)[0], Quat{});
  EXPECT_NEAR(c.root_translation[5].x, 0.5, 1e-6);
  EXPECT_NEAR(c.root_translation[20].x, 2, 1e-6);
  EXPECT_TRUE(c.translations.empty());
}

TEST(Animation, UndrivenJointsKeepTheirRestRotation) {
  auto w = test_util::world(kWaving);
  AnimationResult r = extract_animations(*w->parse.scene, w->skeleton(), 10);
  ASSERT_EQ(r.animations.size(), 1u);
  const Clip& c = r.animations[0].clip;
  EXPECT_EQ(c.frame_rotations(0)[0], w->skeleton().rest[0].rotation);
}

TEST(AnimationBadInput, KeyCountMismatchAndUnsortedKeys) {
  auto w = test_util::world(R"(
Humanoid { humanoidBody DEF R Joint { name "HumanoidRoot" } }
DEF T TimeSensor {}
DEF I OrientationInterpolator { key [ 0.7 0.5 1 ] keyValue [ 0 0 1 0, 0 0 1 1 ] }
ROUTE T.fraction_changed TO I.set_fraction
ROUTE I.value_changed TO R.set_rotation
)");
  AnimationResult r = extract_animations(*w->parse.scene, w->skeleton(), 30);
  EXPECT_EQ(codes(r.diagnostics),
            (std::vector<std::string>{"interpolator-bad-keys", "interpolator-bad-keys"}));
  EXPECT_NE(r.diagnostics[0].message.find("'I'"), std::string::npos) << r.diagnostics[0].message;
  EXPECT_EQ(r.diagnostics[0].line, test_util::body_line(4));
  ASSERT_EQ(r.animations.size(), 1u) << "the two usable keys are still used";
}

TEST(AnimationBadInput, WorldWithoutAnimation) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  AnimationResult r = extract_animations(*w->parse.scene, w->skeleton(), 30);
  EXPECT_TRUE(r.animations.empty());
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"no-animation"}));
}

// Nancy's Walk, Run and Jump (and Stand) clips, the reference case.
TEST(CorpusAnimation, NancyClips) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  auto w = test_util::world_file((test::corpus_dir() / "wrl/nancy_h-anim.wrl").string());
  ASSERT_EQ(w->skeletons.size(), 1u);
  const Skeleton& s = w->skeleton();
  AnimationResult r = extract_animations(*w->parse.scene, s, 30);
  std::vector<std::string> names;
  for (const WorldAnimation& a : r.animations) names.push_back(a.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Stand_Time", "Walk_Time", "Run_Time", "Jump_Time"}));
  FkSetup setup = make_fk_setup(s);
  std::vector<Mat4> model(s.joint_count());
  std::vector<Vec3> pos(s.joint_count());
  Pose pose = Pose::rest(s);
  for (const WorldAnimation& a : r.animations) {
    SCOPED_TRACE(a.name);
    EXPECT_GT(a.driven_joints, 0u);
    EXPECT_EQ(a.clip.frame_count, std::size_t(std::llround(a.cycle_interval * 30)) + 1);
    if (a.name == "Stand_Time") continue;
    // The walk, run and jump really move the feet: the ankle travels more than 5 cm.
    const int ankle = s.find_joint("l_ankle");
    ASSERT_GE(ankle, 0);
    float lo = 1e9f, hi = -1e9f;
    for (std::size_t f = 0; f < a.clip.frame_count; ++f) {
      sample_clip_frame(a.clip, f, pose);
      EXPECT_TRUE(compute_model_matrices(setup, pose, model));
      joint_positions(setup, model, pos);
      lo = std::min(lo, pos[ankle].z + pos[ankle].y);
      hi = std::max(hi, pos[ankle].z + pos[ankle].y);
    }
    EXPECT_GT(hi - lo, 0.05f);
  }
}

}  // namespace
}  // namespace hanim
