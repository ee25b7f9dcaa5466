// H-Anim skin drawn by linear blend skinning on the GPU (samples/skinned.wrl): the World finds
// the skin and its joints; the GPU's skinned picture equals that of the same skin deformed on
// the CPU by hanim::skin_vertices (the reference) and drawn rigid; a raised hand is where
// forward kinematics puts it; the walking figure matches its goldens.
#include <gtest/gtest.h>

#include <cmath>

#include "hanim/hanim/skin.hpp"
#include "motion_test_util.hpp"

namespace hanim::render {
namespace {

using test::at;
using test::Rgb;
using test::str;

const std::filesystem::path kSkinned =
    std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "skinned.wrl";
constexpr float kDegree = 3.14159265f / 180;
const Rgb kBackground{int(std::lround(0.78 * 255)), int(std::lround(0.84 * 255)),
                      int(std::lround(0.9 * 255))};

// Arms, a knee and the head all moved, so most of the skin's joints take part.
Pose test_pose(const Skeleton& s) {
  Pose p = Pose::rest(s);
  EXPECT_TRUE(p.set_rotation(s, "l_shoulder", quat_from_axis_angle({0, 0, 1}, 140 * kDegree)));
  EXPECT_TRUE(p.set_rotation(s, "r_elbow", quat_from_axis_angle({1, 0, 0}, -90 * kDegree)));
  EXPECT_TRUE(p.set_rotation(s, "l_knee", quat_from_axis_angle({1, 0, 0}, 60 * kDegree)));
  EXPECT_TRUE(p.set_rotation(s, "skullbase", quat_from_axis_angle({0, 1, 0}, 45 * kDegree)));
  return p;
}

// The skin's points deformed on the CPU by the reference skinning of hanim/.
std::vector<Vec3> cpu_skinned(const test::Rig& rig, const Pose& pose) {
  SkinResult skin = build_skin(rig.skeleton);
  EXPECT_TRUE(skin.present);
  EXPECT_TRUE(skin.diagnostics.empty());
  std::vector<Vec3> out(skin.skin.vertex_count);
  skin_vertices(skin.skin, test::model_matrices(rig, pose), out);
  return out;
}

// A copy of `world` whose skinned shapes are rigid meshes with their vertices at `points`
// (model space): what the GPU must draw for the pose those points were skinned for.
World rigid_copy(const World& world, const std::vector<Vec3>& points) {
  World w = world;
  for (ShapeData& s : w.shapes) {
    if (s.skin < 0) continue;
    MeshData& m = w.meshes[s.mesh];
    const Mat4 to_local = inverse_affine(s.rest);
    m.bounds = Bounds();
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      m.positions[v] = transform_point(to_local, points[m.points[v]]);
      m.bounds.add(m.positions[v]);
    }
    s.skin = -1;
  }
  w.skins.clear();
  return w;
}

// Pixels that are not the background.
std::vector<bool> figure_mask(const Image& img) {
  std::vector<bool> mask(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      mask[static_cast<std::size_t>(y) * img.width + x] =
          !test::near(at(img, x, y), kBackground, 8);
  return mask;
}

double iou(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    both += a[i] && b[i];
    either += a[i] || b[i];
  }
  return either ? double(both) / double(either) : 1.0;
}

TEST(SkinWorld, TheSampleSkinIsFoundWithAllItsJoints) {
  auto t = test::world_from_file(kSkinned);
  const World& w = t->world;
  ASSERT_EQ(w.skins.size(), 1u);
  const SkinData& skin = w.skins[0];
  ASSERT_EQ(skin.joint_nodes.size(), 17u);
  for (std::size_t j = 0; j < skin.joint_nodes.size(); ++j) EXPECT_GE(skin.joint_nodes[j], 0) << j;
  std::size_t skinned = 0;
  for (const ShapeData& s : w.shapes) {
    if (s.skin < 0) continue;
    ++skinned;
    const MeshData& m = w.meshes[s.mesh];
    EXPECT_EQ(m.points.size(), m.positions.size());
    EXPECT_FALSE(s.joint_boxes.empty());
  }
  EXPECT_EQ(skinned, 12u) << "every Shape in the Humanoid's skin field";
  EXPECT_EQ(skinned, w.shapes.size()) << "the sample has no rigid geometry";
  // In the file's pose every skinning matrix is the identity and the box is the rigid one.
  std::vector<Mat4> transforms, matrices;
  compute_transforms(w, nullptr, transforms);
  skin_matrices(skin, transforms, matrices);
  for (const Mat4& m : matrices)
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(glm::value_ptr(m)[i], i % 5 == 0 ? 1 : 0, 1e-5) << i;
  Bounds rigid;
  for (const ShapeData& s : w.shapes)
    rigid.merge(transform_bounds(w.meshes[s.mesh].bounds, s.rest));
  const Bounds b = world_bounds(w, transforms);
  for (float d :
       {b.min.x - rigid.min.x, b.min.y - rigid.min.y, b.max.x - rigid.max.x, b.max.z - rigid.max.z})
    EXPECT_NEAR(d, 0, 1e-5);
}

TEST(SkinWorld, PosedBoundsHoldEverySkinnedPoint) {
  auto t = test::world_from_file(kSkinned);
  const test::Rig rig = test::rig_of(*t);
  const Pose pose = test_pose(rig.skeleton);
  const std::vector<Vec3> points = cpu_skinned(rig, pose);
  const TransformOverrides o = test::overrides_for(rig, pose);
  std::vector<Mat4> transforms;
  compute_transforms(t->world, &o, transforms);
  const Bounds b = world_bounds(t->world, transforms);
  ASSERT_FALSE(points.empty());
  for (const Vec3& p : points) {
    EXPECT_TRUE(p.x >= b.min.x - 1e-4f && p.y >= b.min.y - 1e-4f && p.z >= b.min.z - 1e-4f &&
                p.x <= b.max.x + 1e-4f && p.y <= b.max.y + 1e-4f && p.z <= b.max.z + 1e-4f)
        << p.x << " " << p.y << " " << p.z;
  }
  EXPECT_GT(b.max.y, 1.9f) << "the raised left hand is above the head";
}

TEST(SkinRender, GpuSkinningMatchesTheCpuReference) {
  HANIM_REQUIRE_GL();
  constexpr int w = 400, h = 300;
  auto t = test::world_from_file(kSkinned);
  const test::Rig rig = test::rig_of(*t);
  const Pose pose = test_pose(rig.skeleton);
  const TransformOverrides o = test::overrides_for(rig, pose);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(float(w) / h);
  const Image gpu = test::render(t->world, w, h, &camera, &o);
  const World reference = rigid_copy(t->world, cpu_skinned(rig, pose));
  const Image cpu = test::render(reference, w, h, &camera);
  const Image rest = test::render(t->world, w, h, &camera);
  const std::vector<bool> g = figure_mask(gpu), c = figure_mask(cpu), s = figure_mask(rest);
  // The same silhouette up to rasterisation noise (shading differs a little: the reference's
  // normals were computed again from the moved points). The pose moves a good part of it.
  // Measured: 1.0 against the reference, 0.64 against the rest pose.
  EXPECT_GT(iou(g, c), 0.99);
  EXPECT_LT(iou(g, s), 0.8) << "the pose changes the picture";
  std::size_t figure = 0;
  for (bool b : g) figure += b;
  EXPECT_GT(figure, 2000u);
  if (iou(g, c) <= 0.99) {
    EXPECT_TRUE(write_png(gpu, (test::output_dir() / "skin_gpu.png").string()).ok());
    EXPECT_TRUE(write_png(cpu, (test::output_dir() / "skin_cpu.png").string()).ok());
  }
}

TEST(SkinRender, RaisedSkinnedHandIsWhereForwardKinematicsPutsIt) {
  HANIM_REQUIRE_GL();
  constexpr int w = 640, h = 480;
  auto t = test::world_from_file(kSkinned);
  const test::Rig rig = test::rig_of(*t);
  const int wrist = rig.skeleton.find_joint("l_wrist");
  ASSERT_GE(wrist, 0);
  Pose raised = Pose::rest(rig.skeleton);
  ASSERT_TRUE(raised.set_rotation(rig.skeleton, "l_shoulder",
                                  quat_from_axis_angle({0, 0, 1}, 140 * kDegree)));
  // The middle of the hand: 8 cm below the wrist centre at rest, moved by the wrist's joint.
  const Vec3 hand_rest = rig.setup.center[wrist] + Vec3{0, -0.08f, 0};
  const Vec3 hand_up = transform_point(test::model_matrices(rig, raised)[wrist], hand_rest);
  ASSERT_GT(hand_up.y, 1.6f);
  const TransformOverrides o = test::overrides_for(rig, raised);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(float(w) / h);
  const Image up = test::render(t->world, w, h, &camera, &o);
  const Image rest = test::render(t->world, w, h, &camera);
  double x, y, rx, ry;
  ASSERT_TRUE(test::project_to_pixel(camera, w, h, hand_up, x, y));
  ASSERT_TRUE(test::project_to_pixel(camera, w, h, hand_rest, rx, ry));
  const int ux = int(x), uy = int(y), hx = int(rx), hy = int(ry);
  ASSERT_TRUE(ux >= 0 && uy >= 0 && ux < w && uy < h && hx >= 0 && hy >= 0 && hx < w && hy < h);
  // Skin colour (0.87 0.69 0.55 lit by the headlight): red over green over blue.
  auto is_skin = [](Rgb c) {
    if (c.r < 60 || !(c.r > c.g && c.g > c.b)) return false;
    const double g = double(c.g) / c.r, b = double(c.b) / c.r;
    return std::fabs(g - 0.69 / 0.87) < 0.08 && std::fabs(b - 0.55 / 0.87) < 0.08;
  };
  EXPECT_TRUE(is_skin(at(up, ux, uy))) << ux << "," << uy << ": " << str(at(up, ux, uy));
  EXPECT_TRUE(test::near(at(up, hx, hy), kBackground, 2)) << str(at(up, hx, hy));
  EXPECT_TRUE(is_skin(at(rest, hx, hy))) << hx << "," << hy << ": " << str(at(rest, hx, hy));
  EXPECT_TRUE(test::near(at(rest, ux, uy), kBackground, 2)) << str(at(rest, ux, uy));
}

// samples/walk.bvh on the skinned figure, as hanim-view plays it.
TEST(SkinRender, SkinnedFigureWalkingMatchesItsGoldens) {
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(kSkinned);
  test::expect_walk_goldens(*t, "skinned_walk", {0, 12});
}

}  // namespace
}  // namespace hanim::render
