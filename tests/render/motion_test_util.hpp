// Helpers for render tests of posed humanoids: a humanoid's skeleton and FK setup, the joint
// overrides of a pose (the same composition hanim-view's Animator uses), joint collapse for
// silhouettes, and projecting model-space points to pixels with the camera's own matrices.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/pose.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/render/camera.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "render_test_util.hpp"

namespace hanim::render::test {

// The first humanoid of a test world, ready for FK.
struct Rig {
  Skeleton skeleton;
  FkSetup setup;
  Mat4 above;  // the world's transform above the Humanoid node (FK starts at the humanoid)
};

inline Rig rig_of(const TestWorld& t) {
  Rig r;
  std::vector<SkeletonResult> all = build_skeletons(*t.parsed.scene);
  EXPECT_FALSE(all.empty());
  if (all.empty() || !all[0].ok) return r;
  r.skeleton = std::move(all[0].skeleton);
  r.setup = make_fk_setup(r.skeleton);
  // As hanim-view: the renderer's transform of the Humanoid node, less the humanoid's own
  // transform that FK applies itself.
  std::vector<Mat4> transforms;
  compute_transforms(t.world, nullptr, transforms);
  Mat4 humanoid;
  if (find_node_transform(t.world, transforms, r.skeleton.humanoid_node, humanoid))
    r.above = mul_affine(humanoid, inverse_affine(r.setup.base));
  return r;
}

// Model matrices of every joint for `pose` (above the humanoid included).
inline std::vector<Mat4> model_matrices(const Rig& r, const Pose& pose) {
  std::vector<Mat4> model(r.skeleton.joint_count());
  EXPECT_TRUE(compute_model_matrices(r.setup, pose, model));
  for (Mat4& m : model) m = mul_affine(r.above, m);
  return model;
}

inline TransformOverrides overrides_for(const Rig& r, const Pose& pose) {
  TransformOverrides o;
  const std::vector<Mat4> model = model_matrices(r, pose);
  for (std::size_t j = 0; j < model.size(); ++j)
    if (r.skeleton.joint_nodes[j]) o[r.skeleton.joint_nodes[j]] = model[j];
  return o;
}

// Every joint of the rig scaled to nothing: the picture without the humanoid's body (floors,
// props and lights stay), for silhouettes of models whose pictures we may not keep.
inline TransformOverrides collapsed(const Rig& r) {
  TransformOverrides gone;
  Mat4 zero(0.0f);
  zero[3][3] = 1;
  for (const vrml::Node* j : r.skeleton.joint_nodes)
    if (j) gone[j] = zero;
  return gone;
}

// White where `full` and `without` differ by more than `threshold` in a channel, else black.
inline Image difference_mask(const Image& full, const Image& without, int threshold,
                             std::size_t* count = nullptr) {
  Image mask(full.width, full.height);
  std::size_t inside = 0;
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x) {
      const std::uint8_t *a = full.pixel(x, y), *b = without.pixel(x, y);
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs |= std::abs(int(a[c]) - int(b[c])) > threshold;
      std::uint8_t* m = mask.pixel(x, y);
      m[0] = m[1] = m[2] = differs ? 255 : 0;
      m[3] = 255;
      inside += differs;
    }
  if (count) *count = inside;
  return mask;
}

// The silhouette of the rig's humanoid posed by `overrides` (null: rest pose) seen by
// `camera`: the pixels that change when its joints collapse (threshold 24, as Nancy's first).
inline Image humanoid_silhouette(const World& world, const Rig& r, const Camera& camera, int w,
                                 int h, const TransformOverrides* overrides,
                                 std::size_t* count = nullptr) {
  const Image full = render(world, w, h, &camera, overrides);
  const TransformOverrides gone = collapsed(r);
  const Image without = render(world, w, h, &camera, &gone);
  return difference_mask(full, without, 24, count);
}

// Where a model-space point lands in a w x h picture taken by `camera`, through the same view
// and projection matrices the renderer uses (pixel x right, y down; false when behind).
inline bool project_to_pixel(const Camera& camera, int w, int h, Vec3 p, double& px, double& py) {
  const Mat4 clip =
      projection_matrix(camera, float(w) / float(h), 0.1f, 100.0f) * view_matrix(camera);
  const float* m = glm::value_ptr(clip);
  const double cx = m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12];
  const double cy = m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13];
  const double cw = m[3] * p.x + m[7] * p.y + m[11] * p.z + m[15];
  if (!(cw > 0)) return false;
  px = (cx / cw + 1) / 2 * w;
  py = (1 - cy / cw) / 2 * h;
  return true;
}

// samples/walk.bvh retargeted onto the first humanoid of `t`, as hanim-view plays it (clip frame
// n is hanim-view's frame n), each of `frames` drawn at 400x300 by the world's own camera and
// compared with the golden "<prefix>_fNN_400x300".
inline void expect_walk_goldens(const TestWorld& t, const char* prefix,
                                std::initializer_list<int> frames) {
  const Rig rig = rig_of(t);
  MotionFile m =
      load_motion((std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "walk.bvh").string());
  ASSERT_TRUE(m.ok);
  RetargetResult rt = retarget(m.skeleton, m.clip, rig.skeleton);
  ASSERT_TRUE(rt.ok);
  Renderer& r = *gl().renderer;
  ASSERT_TRUE(r.upload(t.world).ok());
  const Camera camera = r.default_camera(400.0f / 300);
  Pose pose = Pose::rest(rig.skeleton);
  for (int frame : frames) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    ASSERT_LT(static_cast<std::size_t>(frame), rt.clip.frame_count);
    sample_clip_frame(rt.clip, frame, pose);
    const TransformOverrides o = overrides_for(rig, pose);
    char name[96];
    std::snprintf(name, sizeof name, "%s_f%02d_400x300", prefix, frame);
    expect_golden(render(t.world, 400, 300, &camera, &o), name);
  }
}

}  // namespace hanim::render::test
