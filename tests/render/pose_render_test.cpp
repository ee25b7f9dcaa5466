// The picture is right, not only stable: a posed hand is drawn where forward kinematics puts the
// wrist, and the sample figure walking (samples/walk.bvh, our own) matches its goldens.
#include <gtest/gtest.h>

#include <cmath>

#include "motion_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::Rgb;
using test::str;

const std::filesystem::path kFigure =
    std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "figure.wrl";

// The figure's hands and forearms are diffuse 0.87 0.69 0.55, lit by the headlight only, so a
// skin pixel keeps those proportions at any brightness. The background (0.78 0.84 0.9), the
// shirt and trousers (blue or grey, b >= r) and the shoes (dark) all fail this.
bool is_skin(Rgb c) {
  if (c.r < 60 || !(c.r > c.g && c.g > c.b)) return false;
  const double g = double(c.g) / c.r, b = double(c.b) / c.r;
  return std::fabs(g - 0.69 / 0.87) < 0.08 && std::fabs(b - 0.55 / 0.87) < 0.08;
}

struct Pixel {
  int x = -1, y = -1;
};

Pixel project(const Camera& camera, int w, int h, Vec3 p) {
  double x, y;
  if (!test::project_to_pixel(camera, w, h, p, x, y)) return {};
  return {int(std::floor(x)), int(std::floor(y))};
}

bool inside(Pixel p, int w, int h) {
  return p.x >= 0 && p.y >= 0 && p.x < w && p.y < h;
}

TEST(PoseRender, RaisedHandIsWhereForwardKinematicsPutsTheWrist) {
  HANIM_REQUIRE_GL();
  constexpr int w = 640, h = 480;
  auto t = test::world_from_file(kFigure);
  const test::Rig rig = test::rig_of(*t);
  ASSERT_EQ(rig.skeleton.joint_count(), 17u);
  const int shoulder = rig.skeleton.find_joint("l_shoulder");
  const int wrist = rig.skeleton.find_joint("l_wrist");
  ASSERT_GE(shoulder, 0);
  ASSERT_GE(wrist, 0);

  // The left arm (at +X; the figure faces +Z) swung 140 degrees about +Z: up and out to its
  // left, hand above shoulder height. Turned the wrong way it would cross the chest instead.
  Pose raised = Pose::rest(rig.skeleton);
  ASSERT_TRUE(raised.set_rotation(rig.skeleton, "l_shoulder",
                                  quat_from_axis_angle({0, 0, 1}, 140 * 3.14159265f / 180)));
  const std::vector<Mat4> rest_model = test::model_matrices(rig, Pose::rest(rig.skeleton));
  const std::vector<Mat4> up_model = test::model_matrices(rig, raised);
  const Vec3 wrist_centre = rig.setup.center[wrist];
  const Vec3 rest_wrist = transform_point(rest_model[wrist], wrist_centre);
  const Vec3 up_wrist = transform_point(up_model[wrist], wrist_centre);
  // The middle of the hand: the l_hand Segment's box is centred 8 cm below the wrist at rest.
  const Vec3 up_hand = transform_point(up_model[wrist], wrist_centre + Vec3{0, -0.08f, 0});
  ASSERT_GT(up_wrist.y, 1.6f) << "the pose raises the wrist above the shoulder";
  ASSERT_GT(up_wrist.x, 0.4f);

  const TransformOverrides overrides = test::overrides_for(rig, raised);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(float(w) / h);  // the world's three-quarter Viewpoint
  const Image rest_image = test::render(t->world, w, h, &camera);
  const Image up_image = test::render(t->world, w, h, &camera, &overrides);

  const Pixel pr = project(camera, w, h, rest_wrist), pu = project(camera, w, h, up_wrist),
              ph = project(camera, w, h, up_hand);
  ASSERT_TRUE(inside(pr, w, h) && inside(pu, w, h) && inside(ph, w, h));
  const Rgb background{int(std::lround(0.78 * 255)), int(std::lround(0.84 * 255)),
                       int(std::lround(0.9 * 255))};
  // Posed: skin at the raised wrist and in the raised hand; the rest-pose wrist place no
  // longer shows a hand (the trousers or the background are there now).
  EXPECT_TRUE(is_skin(at(up_image, pu.x, pu.y)))
      << "wrist at " << pu.x << "," << pu.y << ": " << str(at(up_image, pu.x, pu.y));
  EXPECT_TRUE(is_skin(at(up_image, ph.x, ph.y)))
      << "hand at " << ph.x << "," << ph.y << ": " << str(at(up_image, ph.x, ph.y));
  EXPECT_FALSE(is_skin(at(up_image, pr.x, pr.y))) << str(at(up_image, pr.x, pr.y));
  // Rest pose: the hand hangs at the rest wrist, and where the raised wrist would be there is
  // only the background.
  EXPECT_TRUE(is_skin(at(rest_image, pr.x, pr.y)))
      << "rest wrist at " << pr.x << "," << pr.y << ": " << str(at(rest_image, pr.x, pr.y));
  EXPECT_TRUE(test::near(at(rest_image, pu.x, pu.y), background, 2))
      << str(at(rest_image, pu.x, pu.y));
  EXPECT_TRUE(test::near(at(rest_image, ph.x, ph.y), background, 2))
      << str(at(rest_image, ph.x, ph.y));
  // The probe tells a joint turned the wrong way: the same swing about -Z puts no hand there.
  Pose wrong = Pose::rest(rig.skeleton);
  ASSERT_TRUE(wrong.set_rotation(rig.skeleton, "l_shoulder",
                                 quat_from_axis_angle({0, 0, 1}, -140 * 3.14159265f / 180)));
  const TransformOverrides wrong_overrides = test::overrides_for(rig, wrong);
  const Image wrong_image = test::render(t->world, w, h, &camera, &wrong_overrides);
  EXPECT_FALSE(is_skin(at(wrong_image, pu.x, pu.y))) << str(at(wrong_image, pu.x, pu.y));
  EXPECT_FALSE(is_skin(at(wrong_image, ph.x, ph.y))) << str(at(wrong_image, ph.x, ph.y));
}

// samples/walk.bvh retargeted onto the sample figure, as hanim-view plays it; clip frame n is
// hanim-view's frame n at the clip's rate.
TEST(PoseRender, SampleFigureWalkingMatchesItsGoldens) {
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(kFigure);
  test::expect_walk_goldens(*t, "figure_walk", {0, 8, 16, 24});
}

}  // namespace
}  // namespace hanim::render
