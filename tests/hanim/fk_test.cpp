// Forward kinematics against an independent composition of the VRML Transform matrices.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "hanim/hanim/fk.hpp"
#include "hanim_test_util.hpp"

namespace hanim {
namespace {

// Double-precision 4x4 row-major matrices, written independently of Mat4.
using M = std::array<std::array<double, 4>, 4>;
M identity() {
  M m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1;
  return m;
}
M mul(const M& a, const M& b) {
  M r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
M translation(double x, double y, double z) {
  M m = identity();
  m[0][3] = x;
  m[1][3] = y;
  m[2][3] = z;
  return m;
}
M scale(double x, double y, double z) {
  M m = identity();
  m[0][0] = x;
  m[1][1] = y;
  m[2][2] = z;
  return m;
}
// Rodrigues' formula for a rotation of `a` radians about a unit axis.
M rotation(double x, double y, double z, double a) {
  double n = std::sqrt(x * x + y * y + z * z);
  x /= n, y /= n, z /= n;
  double c = std::cos(a), s = std::sin(a), t = 1 - c;
  M m = identity();
  m[0] = {t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0};
  m[1] = {t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0};
  m[2] = {t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0};
  return m;
}
// T * C * R * SR * S * -SR * -C of clause 6.52, from the field values.
M vrml_transform(const double t[3], const double c[3], const double r[4], const double s[3],
                 const double so[4]) {
  M m = mul(translation(t[0], t[1], t[2]), translation(c[0], c[1], c[2]));
  m = mul(m, rotation(r[0], r[1], r[2], r[3]));
  m = mul(m, rotation(so[0], so[1], so[2], so[3]));
  m = mul(m, scale(s[0], s[1], s[2]));
  m = mul(m, rotation(so[0], so[1], so[2], -so[3]));
  return mul(m, translation(-c[0], -c[1], -c[2]));
}

void expect_same(const Mat4& a, const M& b, double tol) {
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col)
      EXPECT_NEAR(glm::value_ptr(a)[col * 4 + row], b[row][col], tol)
          << "row " << row << " col " << col;
}

TEST(Fk, RestPoseOfSamplePutsJointsAtTheirCenters) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& s = w->skeleton();
  FkSetup setup = make_fk_setup(s);
  std::vector<Mat4> model(s.joint_count());
  EXPECT_TRUE(compute_model_matrices(setup, Pose::rest(s), model));
  std::vector<Vec3> pos(s.joint_count());
  joint_positions(setup, model, pos);
  for (std::size_t j = 0; j < s.joint_count(); ++j) {
    EXPECT_NEAR(pos[j].x, s.rest[j].center.x, 1e-6) << s.joint_names[j];
    EXPECT_NEAR(pos[j].y, s.rest[j].center.y, 1e-6) << s.joint_names[j];
    EXPECT_NEAR(pos[j].z, s.rest[j].center.z, 1e-6) << s.joint_names[j];
  }
}

TEST(Fk, RaisingTheLeftArmMovesTheWristAboutTheShoulder) {
  auto w = test_util::world_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  const Skeleton& s = w->skeleton();
  FkSetup setup = make_fk_setup(s);
  Pose pose = Pose::rest(s);
  // +X is the figure's left: turning the left shoulder +90 degrees about +Z lifts the arm out.
  ASSERT_TRUE(pose.set_rotation(s, "l_shoulder", quat_from_axis_angle({0, 0, 1}, M_PI / 2)));
  std::vector<Mat4> model(s.joint_count());
  EXPECT_TRUE(compute_model_matrices(setup, pose, model));
  std::vector<Vec3> pos(s.joint_count());
  joint_positions(setup, model, pos);
  const Vec3 sh = s.rest[s.find_joint("l_shoulder")].center;
  const Vec3 wr = s.rest[s.find_joint("l_wrist")].center;
  const Vec3 d = wr - sh;  // hangs down: (small x, -0.55, ...)
  const Vec3 expect{sh.x - d.y, sh.y + d.x, sh.z + d.z};
  const Vec3 got = pos[s.find_joint("l_wrist")];
  EXPECT_NEAR(got.x, expect.x, 1e-5);
  EXPECT_NEAR(got.y, expect.y, 1e-5);
  EXPECT_NEAR(got.z, expect.z, 1e-5);
  EXPECT_GT(got.x, sh.x + 0.4f) << "the hand is out to the left";
  // The other arm did not move.
  const int rw = s.find_joint("r_wrist");
  EXPECT_NEAR(pos[rw].y, s.rest[rw].center.y, 1e-6);
  EXPECT_FALSE(pose.set_rotation(s, "no_such_joint", Quat{}));
  EXPECT_FALSE(pose.set_rotation(0, Quat(1, std::nanf(""), 0, 0)));
}

TEST(Fk, ExactVrmlTransformSemanticsWithScaleCenterAndHumanoidTransform) {
  // A chain of three joints with every Transform field set, and a Humanoid transform, against
  // the product of the seven matrices per level composed in double precision.
  auto w = test_util::world(R"(
Humanoid { translation 0.5 -1 2 rotation 1 1 0 0.3 center 0.1 0.2 0.3 scale 1 2 1
  scaleOrientation 0 0 1 0.4 humanoidBody
  Joint { name "HumanoidRoot" center 0 1 0 translation 0.1 0.2 0.3 scale 1.5 0.5 2
    scaleOrientation 1 0 0 0.7 children
    Joint { name "a" center 0.2 0.8 -0.1 translation -0.3 0 0.05 children
      Joint { name "b" center 0.4 0.5 0 scale 0.9 1.1 1 scaleOrientation 0 1 1 1.2 } } } }
)");
  const Skeleton& s = w->skeleton();
  ASSERT_EQ(s.joint_count(), 3u);
  FkSetup setup = make_fk_setup(s);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    Pose pose = Pose::rest(s);
    double rot[3][4];
    for (int j = 0; j < 3; ++j) {
      rot[j][0] = u(rng), rot[j][1] = u(rng), rot[j][2] = u(rng), rot[j][3] = 3 * u(rng);
      pose.rotations[j] = quat_from_axis_angle(
          {float(rot[j][0]), float(rot[j][1]), float(rot[j][2])}, float(rot[j][3]));
    }
    pose.root_translation = {float(u(rng)), float(u(rng)), float(u(rng))};
    std::vector<Mat4> model(3);
    EXPECT_TRUE(compute_model_matrices(setup, pose, model));

    const double ht[3] = {0.5, -1, 2}, hc[3] = {0.1, 0.2, 0.3}, hr[4] = {1, 1, 0, 0.3},
                 hs[3] = {1, 2, 1}, hso[4] = {0, 0, 1, 0.4};
    M expect = vrml_transform(ht, hc, hr, hs, hso);
    const double t0[3] = {pose.root_translation.x, pose.root_translation.y,
                          pose.root_translation.z};
    const double c0[3] = {0, 1, 0}, s0[3] = {1.5, 0.5, 2}, so0[4] = {1, 0, 0, 0.7};
    expect = mul(expect, vrml_transform(t0, c0, rot[0], s0, so0));
    expect_same(model[0], expect, 1e-4);
    const double t1[3] = {-0.3, 0, 0.05}, c1[3] = {0.2, 0.8, -0.1}, one[3] = {1, 1, 1},
                 no[4] = {0, 0, 1, 0};
    expect = mul(expect, vrml_transform(t1, c1, rot[1], one, no));
    expect_same(model[1], expect, 1e-4);
    const double t2[3] = {0, 0, 0}, c2[3] = {0.4, 0.5, 0}, s2[3] = {0.9, 1.1, 1},
                 so2[4] = {0, 1, 1, 1.2};
    expect = mul(expect, vrml_transform(t2, c2, rot[2], s2, so2));
    expect_same(model[2], expect, 1e-4);
  }
}

TEST(Fk, PerJointTranslationsReplaceRest) {
  auto w = test_util::world(
      "Humanoid { humanoidBody Joint { name \"HumanoidRoot\" children Joint { name \"a\" "
      "translation 0 1 0 } } }");
  const Skeleton& s = w->skeleton();
  FkSetup setup = make_fk_setup(s);
  Pose pose = Pose::rest(s);
  std::vector<Mat4> model(2);
  EXPECT_TRUE(compute_model_matrices(setup, pose, model));
  EXPECT_FLOAT_EQ(hanim::translation(model[1]).y, 1);
  pose.translations = {Vec3{}, Vec3{0, 3, 0}};
  EXPECT_TRUE(compute_model_matrices(setup, pose, model));
  EXPECT_FLOAT_EQ(hanim::translation(model[1]).y, 3);
}

TEST(Math, InverseAffineUndoesTheMatrix) {
  Mat4 a = mul_affine(rigid(quat_from_axis_angle({1, 2, 3}, 0.7f), {1, -2, 3}), Mat4{});
  glm::value_ptr(a)[0] *= 2;  // a scale too
  Mat4 i = mul_affine(inverse_affine(a), a);
  const Mat4 identity_matrix;
  for (int k = 0; k < 16; ++k)
    EXPECT_NEAR(glm::value_ptr(i)[k], glm::value_ptr(identity_matrix)[k], 1e-5) << k;
}

// The GPU layout: column-major, the translation in the last column (floats 12..14).
TEST(Math, MatricesAreColumnMajor) {
  const Mat4 m = rigid(Quat{}, {1, 2, 3});
  EXPECT_EQ(glm::value_ptr(m)[12], 1);
  EXPECT_EQ(glm::value_ptr(m)[13], 2);
  EXPECT_EQ(glm::value_ptr(m)[14], 3);
  EXPECT_EQ(glm::value_ptr(m)[15], 1);
  EXPECT_EQ(Quat{}, Quat(1, 0, 0, 0));  // GLM_FORCE_CTOR_INIT: identity by default
  EXPECT_EQ(Vec3{}, Vec3(0, 0, 0));
}

// Wrongly sized buffers are refused, not read or written past their end.
TEST(Fk, RefusesBuffersOfTheWrongSize) {
  auto w = test_util::world(
      "Humanoid { humanoidBody Joint { name \"HumanoidRoot\" children Joint { name \"a\" "
      "translation 0 1 0 } } }");
  const Skeleton& s = w->skeleton();
  const FkSetup setup = make_fk_setup(s);
  const Pose rest = Pose::rest(s);
  const Mat4 marker = rigid(Quat{}, {7, 7, 7});
  std::vector<Mat4> short_model(1, marker), long_model(3, marker), model(2, marker);
  EXPECT_FALSE(compute_model_matrices(setup, rest, short_model));
  EXPECT_FALSE(compute_model_matrices(setup, rest, long_model));
  Pose few = rest;
  few.rotations.pop_back();
  EXPECT_FALSE(compute_model_matrices(setup, few, model));
  Pose odd = rest;
  odd.translations = {Vec3{}};  // neither empty nor one per joint
  EXPECT_FALSE(compute_model_matrices(setup, odd, model));
  FkSetup broken = setup;
  broken.center.pop_back();
  EXPECT_FALSE(compute_model_matrices(broken, rest, model));
  for (const Mat4& m : model) EXPECT_EQ(m, marker) << "model untouched";
  EXPECT_TRUE(compute_model_matrices(setup, rest, model));
  EXPECT_FLOAT_EQ(hanim::translation(model[1]).y, 1);
}

}  // namespace
}  // namespace hanim
