// H-Anim 1.1 skin: gathering weights per vertex, validation, and CPU skinning.
#include <gtest/gtest.h>

#include <cmath>

#include "hanim/hanim/skin.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

using test_util::codes;

// Two joints: the root at the origin and "arm" at (1, 0, 0); four skin points along the arm.
std::string skin_world(const std::string& root_skin, const std::string& arm_skin,
                       const std::string& points = "0 0 0, 1 0 0, 2 0 0, 3 0 0") {
  return "Humanoid { skinCoord Coordinate { point [ " + points +
         " ] } humanoidBody Joint { name \"HumanoidRoot\" " + root_skin +
         " children Joint { name \"arm\" center 1 0 0 " + arm_skin + " } } }";
}

TEST(Skin, WeightsGatheredAndSkinningFollowsTheJoints) {
  auto w = test_util::world(skin_world("skinCoordIndex [ 0 1 ] skinCoordWeight [ 1 0.5 ]",
                                       "skinCoordIndex [ 1 2 3 ] skinCoordWeight [ 0.5 1 1 ]"));
  const Skeleton& s = w->skeleton();
  SkinResult r = build_skin(s, "skin.wrl");
  ASSERT_TRUE(r.present);
  EXPECT_TRUE(r.diagnostics.empty()) << test_util::dump(r.diagnostics);
  const SkinBinding& k = r.skin;
  ASSERT_EQ(k.vertex_count, 4u);
  EXPECT_EQ(k.joints[1 * 4 + 0], 0);
  EXPECT_FLOAT_EQ(k.weights[1 * 4 + 0], 0.5f);
  EXPECT_EQ(k.joints[1 * 4 + 1], 1);
  EXPECT_FLOAT_EQ(k.weights[1 * 4 + 1], 0.5f);

  // Turn the arm 90 degrees about +Z at its center (1, 0, 0): point 3 (3,0,0) goes to (1,2,0),
  // point 2 to (1,1,0), point 1 (half root, half arm) stays at the pivot.
  FkSetup setup = make_fk_setup(s);
  Pose pose = Pose::rest(s);
  pose.set_rotation(1, quat_from_axis_angle({0, 0, 1}, M_PI / 2));
  std::vector<Mat4> model(2);
  EXPECT_TRUE(compute_model_matrices(setup, pose, model));
  std::vector<Vec3> out(4);
  skin_vertices(k, model, out);
  EXPECT_NEAR(out[3].x, 1, 1e-5);
  EXPECT_NEAR(out[3].y, 2, 1e-5);
  EXPECT_NEAR(out[2].y, 1, 1e-5);
  EXPECT_NEAR(out[1].x, 1, 1e-5);
  EXPECT_NEAR(out[1].y, 0, 1e-5);
  EXPECT_NEAR(out[0].x, 0, 1e-6);

  // Rest pose: every point where it was.
  EXPECT_TRUE(compute_model_matrices(setup, Pose::rest(s), model));
  skin_vertices(k, model, out);
  for (std::size_t v = 0; v < 4; ++v) EXPECT_NEAR(out[v].x, float(v), 1e-6);
}

TEST(Skin, SkinPointsFollowTheHumanoidTransform) {
  auto w = test_util::world(
      "Humanoid { translation 0 5 0 skinCoord Coordinate { point [ 1 0 0 ] }"
      " humanoidBody Joint { name \"HumanoidRoot\" skinCoordIndex 0 } }");
  SkinResult r = build_skin(w->skeleton());
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"skin-weight-count-mismatch"}))
      << "no weights: weight 1 assumed";
  FkSetup setup = make_fk_setup(w->skeleton());
  std::vector<Mat4> model(1);
  EXPECT_TRUE(compute_model_matrices(setup, Pose::rest(w->skeleton()), model));
  std::vector<Vec3> out(1);
  skin_vertices(r.skin, model, out);
  EXPECT_NEAR(out[0].y, 5, 1e-6) << "a skin point is in the humanoid's space";
}

TEST(SkinBadInput, WeightsNotSummingToOneAreNormalised) {
  auto w = test_util::world(skin_world("skinCoordIndex [ 0 1 2 3 ] skinCoordWeight [ 1 0.2 1 1 ]",
                                       "skinCoordIndex [ 1 ] skinCoordWeight [ 0.2 ]"));
  SkinResult r = build_skin(w->skeleton());
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"skin-weight-sum"}));
  EXPECT_NE(r.diagnostics[0].message.find("vertex 1"), std::string::npos)
      << r.diagnostics[0].message;
  EXPECT_FLOAT_EQ(r.skin.weights[4] + r.skin.weights[5], 1.0f);
  EXPECT_FLOAT_EQ(r.skin.weights[4], 0.5f);
}

TEST(SkinBadInput, OutOfRangeBadAndMissingWeights) {
  auto w = test_util::world(skin_world("skinCoordIndex [ 0 9 -1 ] skinCoordWeight [ 1 1 1 ]",
                                       "skinCoordIndex [ 1 2 ] skinCoordWeight [ -0.5 1 ]"));
  SkinResult r = build_skin(w->skeleton());
  EXPECT_EQ(codes(r.diagnostics),
            (std::vector<std::string>{"skin-index-out-of-range", "skin-bad-weight",
                                      "skin-unweighted-vertex"}))
      << test_util::dump(r.diagnostics);
  EXPECT_NE(r.diagnostics[0].message.find("2 entries"), std::string::npos);
  EXPECT_NE(r.diagnostics[2].message.find("2 vertices"), std::string::npos)
      << "vertices 1 and 3 are moved by no joint";
  EXPECT_FLOAT_EQ(r.skin.weights[3 * 4], 1.0f) << "bound to the root";
}

TEST(SkinBadInput, TooManyInfluencesKeepTheLargest) {
  auto w = test_util::world(R"(Humanoid { skinCoord Coordinate { point [ 0 0 0 ] } humanoidBody
  Joint { name "HumanoidRoot" skinCoordIndex 0 skinCoordWeight 0.05 children [
    Joint { name "a" skinCoordIndex 0 skinCoordWeight 0.3 }
    Joint { name "b" skinCoordIndex 0 skinCoordWeight 0.25 }
    Joint { name "c" skinCoordIndex 0 skinCoordWeight 0.2 }
    Joint { name "d" skinCoordIndex 0 skinCoordWeight 0.2 } ] } })");
  SkinResult r = build_skin(w->skeleton());
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"skin-too-many-influences"}));
  float sum = 0;
  for (int i = 0; i < 4; ++i) {
    EXPECT_NE(r.skin.joints[i], 0) << "the root's 0.05 is the smallest, dropped";
    sum += r.skin.weights[i];
  }
  EXPECT_NEAR(sum, 1, 1e-6);
}

TEST(SkinBadInput, WeightsWithoutSkinCoord) {
  auto w = test_util::world(
      "Humanoid { humanoidBody Joint { name \"HumanoidRoot\" skinCoordIndex 0 skinCoordWeight 1 } "
      "}");
  SkinResult r = build_skin(w->skeleton());
  EXPECT_TRUE(r.present);
  EXPECT_EQ(codes(r.diagnostics), (std::vector<std::string>{"skin-no-coordinates"}));
  EXPECT_EQ(r.skin.vertex_count, 0u);
}

TEST(Skin, NoSkinIsNotAnError) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  SkinResult r = build_skin(w->skeleton());
  EXPECT_FALSE(r.present);
  EXPECT_TRUE(r.diagnostics.empty());
}

}  // namespace
}  // namespace hanim
