// load_motion over both kinds of file, and the H-Anim -> BVH -> H-Anim round trip: a world's
// interpolator animation written as BVH plays back on the world's own humanoid unchanged.
#include <gtest/gtest.h>

#include "corpus.hpp"
#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

TEST(MotionFile, BvhAndMissingFiles) {
  MotionFile m = load_motion(HANIM_SOURCE_DIR "/samples/walk.bvh");
  ASSERT_TRUE(m.ok);
  EXPECT_EQ(m.kind, "bvh");
  EXPECT_EQ(m.clip.frame_count, 240u);
  MotionFile none = load_motion("/nonexistent/x.bvh");
  EXPECT_FALSE(none.ok);
  EXPECT_FALSE(none.diagnostics.empty());
  MotionFile still = load_motion(HANIM_SOURCE_DIR "/samples/figure.wrl");
  EXPECT_FALSE(still.ok);
  EXPECT_EQ(test_util::codes(still.diagnostics).back(), "no-animation");
}

TEST(CorpusMotionFile, NancyWalkThroughBvhAndBack) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  const std::string nancy = (test::corpus_dir() / "wrl/nancy_h-anim.wrl").string();
  MotionFile m = load_motion(nancy);
  ASSERT_TRUE(m.ok) << test_util::dump(m.diagnostics);
  EXPECT_EQ(m.kind, "vrml");
  EXPECT_EQ(m.clip.name, "Walk_Time") << "the richest clip: looping, 2 s";
  EXPECT_EQ(m.clip.frame_count, 61u);
  EXPECT_EQ(load_motion(nancy, {"Run_Time", 15}).clip.frame_count, 16u);

  // Write it as BVH text, read it back, and play it on Nancy herself.
  BvhDocument doc;
  std::vector<Diagnostic> ds;
  ASSERT_TRUE(clip_to_bvh(m.clip, m.skeleton, doc, ds));
  BvhReadResult back = read_bvh(write_bvh(doc), "nancy_walk.bvh");
  ASSERT_TRUE(back.ok);
  Clip again = bvh_to_clip(back.document);

  auto w = test_util::world_file(nancy);
  const Skeleton& s = w->skeleton();
  RetargetResult r = retarget(back.document.skeleton, again, s);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.mapping.rig, "same");
  AnimationResult anim = extract_animations(*w->parse.scene, s, 30);
  const Clip& original = anim.animations.at(1).clip;
  ASSERT_EQ(original.name, "Walk_Time");
  ASSERT_EQ(r.clip.frame_count, original.frame_count);
  for (std::size_t i = 0; i < original.rotations.size(); ++i)
    ASSERT_LT(angle_between(r.clip.rotations[i], original.rotations[i]), 1e-4f) << i;
  for (std::size_t f = 0; f < original.frame_count; ++f) {
    EXPECT_NEAR(r.clip.root_translation[f].y, original.root_translation[f].y, 1e-5);
    EXPECT_NEAR(r.clip.root_translation[f].z, original.root_translation[f].z, 1e-5);
  }
}

}  // namespace
}  // namespace hanim
