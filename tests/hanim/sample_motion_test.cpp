// The project's own motion (samples/walk.bvh, made by scripts/make_sample_walk.py) on the
// project's own humanoid (samples/figure.wrl): it loads cleanly, plays joint for joint, and is
// a walk: the feet stay near the floor and take turns in front, the body moves forward.
#include <gtest/gtest.h>

#include <cmath>

#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

TEST(SampleMotion, WalkPlaysOnTheSampleFigure) {
  BvhReadResult rd = read_bvh_file(HANIM_SOURCE_DIR "/samples/walk.bvh");
  ASSERT_TRUE(rd.ok);
  EXPECT_TRUE(rd.diagnostics.empty()) << test_util::dump(rd.diagnostics);
  Clip clip = bvh_to_clip(rd.document);
  EXPECT_EQ(clip.frame_count, 240u);
  EXPECT_NEAR(clip.frame_rate, 30, 1e-3);

  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& fig = w->skeleton();
  RetargetResult r = retarget(rd.document.skeleton, clip, fig);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.mapping.rig, "same") << "the walk is made on the figure's own skeleton";
  EXPECT_TRUE(r.diagnostics.empty());

  FkSetup setup = make_fk_setup(fig);
  Pose pose = Pose::rest(fig);
  std::vector<Mat4> model(fig.joint_count());
  std::vector<Vec3> pos(fig.joint_count());
  const int la = fig.find_joint("l_ankle"), ra = fig.find_joint("r_ankle");
  float lowest = 1e9f, highest = -1e9f;
  int lead_changes = 0, lead = 0;
  Vec3 first_root, last_root;
  for (std::size_t f = 0; f < r.clip.frame_count; ++f) {
    sample_clip_frame(r.clip, f, pose);
    EXPECT_TRUE(compute_model_matrices(setup, pose, model));
    joint_positions(setup, model, pos);
    lowest = std::min({lowest, pos[la].y, pos[ra].y});
    highest = std::max({highest, pos[la].y, pos[ra].y});
    const int now = pos[la].z > pos[ra].z ? 1 : -1;
    if (lead && now != lead) ++lead_changes;
    lead = now;
    if (f == 0) first_root = pos[0];
    last_root = pos[0];
  }
  EXPECT_GT(lowest, 0.0f) << "ankles never go through the floor";
  EXPECT_LT(lowest, 0.12f) << "a foot is on the ground";
  EXPECT_LT(highest, 0.30f) << "and no foot kicks high";
  EXPECT_GE(lead_changes, 12) << "about two steps per 1.1 s cycle over 8 s";
  EXPECT_NEAR(last_root.z - first_root.z, 1.2f * 239 / 30, 0.02) << "1.2 m/s forward";
}

}  // namespace
}  // namespace hanim
