// Real humanoids from the shared corpus ($HANIM_CORPUS/wrl), rendered headless and compared
// with their golden images; skipped without the corpus unless HANIM_REQUIRE_CORPUS=1.
#include <gtest/gtest.h>

#include <cstdlib>
#include "corpus.hpp"

#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/recognize.hpp"
#include "hanim/render/world_update.hpp"
#include "hanim/runtime/runtime.hpp"
#include "motion_test_util.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

std::filesystem::path corpus_file(const char* name) {
  return ::hanim::test::corpus_dir() / "wrl" / name;
}

Image render_corpus(const char* name, int w, int h) {
  auto t = test::world_from_file(corpus_file(name));
  return test::render(t->world, w, h);
}

// Nancy's model is "all rights reserved", so her golden is only her silhouette: the pixels that
// change when her joints are collapsed to nothing (the floor and lights stay). That still catches a
// limb drawn in the wrong place, and keeps no picture of the model in the repository.
TEST(CorpusRender, NancySilhouetteMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(corpus_file("nancy_h-anim.wrl"));
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(400.0f / 300.0f);
  Image full = test::render(t->world, 400, 300, &camera);
  TransformOverrides gone;
  Mat4 zero(0.0f);
  zero[3][3] = 1;
  for (const auto& h : find_humanoids(*t->parsed.scene))
    for (const vrml::Node* j : h.joints) gone[j] = zero;
  ASSERT_FALSE(gone.empty());
  Image without = test::render(t->world, 400, 300, &camera, &gone);
  Image mask(400, 300);
  std::size_t inside = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) {
      const std::uint8_t *a = full.pixel(x, y), *b = without.pixel(x, y);
      bool differs = false;
      for (int c = 0; c < 3; ++c) differs |= std::abs(int(a[c]) - int(b[c])) > 24;
      std::uint8_t* m = mask.pixel(x, y);
      m[0] = m[1] = m[2] = differs ? 255 : 0;
      m[3] = 255;
      inside += differs;
    }
  EXPECT_GT(inside, 5000u) << "Nancy covers a good part of the frame";
  test::expect_golden(mask, "corpus_nancy_silhouette_400x300");
}

TEST(CorpusRender, DilbertMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  // Dilbert: LOD levels inside Segments, 79 joints, Background.
  test::expect_golden(render_corpus("dilbert_005.wrl", 400, 300), "corpus_dilbert_400x300");
}

TEST(CorpusRender, BrainMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  // Brain: 2.2 MB of IndexedFaceSet, smooth creases.
  test::expect_golden(render_corpus("brain_005.wrl", 400, 300), "corpus_brain_400x300");
}

TEST(CorpusRender, OpenHrpRobotMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  // OpenHRP sample1 (EPL-1.0): joints named only by DEF, primitives and IndexedFaceSets.
  test::expect_golden(render_corpus("openhrp_sample1.wrl", 400, 300), "corpus_openhrp_400x300");
}

TEST(CorpusRender, UnloadedExternProtosDrawLikeTheirProtos) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  // dork-extern's Joint/Segment/Humanoid EXTERNPROTOs point at a dead URL; dork-proto declares
  // the same PROTOs inline. Drawn as Transforms of their children, they must look the same.
  const Image proto = render_corpus("dork-proto.wrl", 400, 300);
  const Image ext = render_corpus("dork-extern.wrl", 400, 300);
  const ImageDifference d = compare_images(proto, ext, 48);
  EXPECT_TRUE(d.same_size);
  EXPECT_LT(d.fraction_over, 0.002) << "mean " << d.mean_abs;
  std::size_t drawn = 0;
  for (std::size_t i = 0; i < proto.rgba.size(); i += 4)
    drawn += proto.rgba[i] + proto.rgba[i + 1] + proto.rgba[i + 2] > 0;
  EXPECT_GT(drawn, 400u * 300 / 20) << "the figure should cover part of the frame";
}

TEST(CorpusRender, InlinedBodyPartsAreDrawn) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  // Y.T.'s geometry is all in (gzipped) Inline files of the yt/ folder.
  auto t = test::world_from_file(corpus_file("yt/yt_005.wrl"));
  EXPECT_GE(t->world.shapes.size(), 10u);
  test::expect_golden(test::render(t->world, 400, 300), "corpus_yt_400x300");
}

// Nancy walking, her own Walk_Time animation (the interpolators of the file, sampled at 30 fps
// as hanim-view plays it): silhouettes only, as above, at frames 0, 10 and 20 of the cycle.
TEST(CorpusRender, NancyWalkingSilhouettesMatchTheirGoldens) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(corpus_file("nancy_h-anim.wrl"));
  const test::Rig rig = test::rig_of(*t);
  ASSERT_EQ(rig.skeleton.joint_count(), 17u);
  const AnimationResult anim = extract_animations(*t->parsed.scene, rig.skeleton, 30);
  const WorldAnimation* walk = pick_animation(anim, "Walk_Time");
  ASSERT_NE(walk, nullptr);
  ASSERT_GT(walk->clip.frame_count, 20u);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(400.0f / 300.0f);
  Pose pose = Pose::rest(rig.skeleton);
  std::vector<Image> masks;
  for (int frame : {0, 10, 20}) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    sample_clip_frame(walk->clip, frame, pose);
    const TransformOverrides o = test::overrides_for(rig, pose);
    std::size_t inside = 0;
    masks.push_back(test::humanoid_silhouette(t->world, rig, camera, 400, 300, &o, &inside));
    EXPECT_GT(inside, 5000u);
    char name[64];
    std::snprintf(name, sizeof name, "corpus_nancy_walk_f%02d_silhouette_400x300", frame);
    test::expect_golden(masks.back(), name);
  }
  // The frames are different poses: a walk that does not move would pass the goldens above
  // only if they were made from a still figure.
  EXPECT_GT(compare_images(masks[0], masks[1], 128).pixels_over, 300u);
  EXPECT_GT(compare_images(masks[1], masks[2], 128).pixels_over, 300u);
}

// The same walk as hanim-view now plays it: not a clip, but the world run by hanim::runtime
// (Walk_Time started at load by its startTime, frame N at time N / 30 after every earlier
// frame), its fields carried into the World by WorldUpdater: the poses after the load are the
// clip's, so the same goldens hold. The load is not a tick: at frame 0 she stands as read, as
// without the start. Without the start she stands: frame 20 is frame 0.
TEST(CorpusRender, NancyWalkingThroughTheRuntimeMatchesTheClipGoldens) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  Image walk_load;
  for (const bool walk : {true, false}) {
    SCOPED_TRACE(walk ? "walking" : "standing");
    auto t = test::world_from_file(corpus_file("nancy_h-anim.wrl"));
    const test::Rig rig = test::rig_of(*t);
    runtime::Runtime rt(*t->parsed.scene);
    const WorldUpdater updater(t->world);
    const FieldLookup lookup = [&](const vrml::Node* n, std::string_view f) {
      return rt.value(n, f);
    };
    if (walk)
      for (const vrml::Node* n : t->parsed.scene->reachable_nodes())
        if (n->def_name == "Walk_Time") {
          ASSERT_TRUE(rt.post(n, "set_startTime", vrml::Value{0.0}));
        }
    Renderer& r = *test::gl().renderer;
    ASSERT_TRUE(r.upload(t->world).ok());
    const Camera camera = r.default_camera(400.0f / 300.0f);
    std::vector<Image> masks;
    for (int frame = 0; frame <= 20; ++frame) {
      rt.advance(frame / 30.0);
      updater.apply(t->world, rt.changed(), lookup);
      if (frame % 10) continue;
      SCOPED_TRACE("frame " + std::to_string(frame));
      masks.push_back(test::humanoid_silhouette(t->world, rig, camera, 400, 300, nullptr));
      char name[64];
      std::snprintf(name, sizeof name, "corpus_nancy_walk_f%02d_silhouette_400x300", frame);
      if (walk && frame > 0) test::expect_golden(masks.back(), name);
    }
    if (walk) walk_load = masks[0];
    if (!walk) {
      EXPECT_EQ(compare_images(masks[0], masks[2], 128).pixels_over, 0u);
      EXPECT_EQ(compare_images(walk_load, masks[0], 128).pixels_over, 0u);
    }
  }
}

// SphereMan (LIG/EPFL, no explicit licence): a silhouette only, like Nancy's. 77 joints of
// Sphere primitives under heavy DEF/USE, at its first Viewpoint.
TEST(CorpusRender, SphereManSilhouetteMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(corpus_file("SphereMan_1.1.wrl"));
  const test::Rig rig = test::rig_of(*t);
  ASSERT_GE(rig.skeleton.joint_count(), 70u);
  Renderer& r = *test::gl().renderer;
  ASSERT_TRUE(r.upload(t->world).ok());
  const Camera camera = r.default_camera(400.0f / 300.0f);
  std::size_t inside = 0;
  const Image mask = test::humanoid_silhouette(t->world, rig, camera, 400, 300, nullptr, &inside);
  // His spheres have a radius of 2 cm: a few pixels each, 77 of them.
  EXPECT_GT(inside, 400u);
  // So the tolerance is tight enough that moving one limb fails (checked below).
  const test::GoldenTolerance tol{0.1, 40, 0.0001};
  test::expect_golden(mask, "corpus_sphereman_silhouette_400x300", tol);
  Pose bent = Pose::rest(rig.skeleton);
  ASSERT_TRUE(bent.set_rotation(rig.skeleton, "l_elbow", quat_from_axis_angle({1, 0, 0}, 0.5f)));
  const TransformOverrides o = test::overrides_for(rig, bent);
  const Image moved = test::humanoid_silhouette(t->world, rig, camera, 400, 300, &o);
  EXPECT_GT(compare_images(mask, moved, tol.threshold).fraction_over, tol.max_fraction)
      << "a forearm bent by 0.5 rad would pass the golden comparison";
}

// Joe (LIG/EPFL): his 47 Inline body parts are missing upstream, so his skeleton is all there is
// to draw (hanim-view switches the overlay on by itself for such a humanoid). The golden is the
// overlay's mask at Joe's first Viewpoint.
TEST(CorpusRender, JoeSkeletonOnlyMatchesItsGolden) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  HANIM_REQUIRE_GL();
  auto t = test::world_from_file(corpus_file("joe_1.1.wrl"));
  const auto humanoids = find_humanoids(*t->parsed.scene);
  ASSERT_EQ(humanoids.size(), 1u);
  ASSERT_EQ(humanoids[0].joints.size(), 77u);
  std::vector<Mat4> m;
  compute_transforms(t->world, nullptr, m);
  EXPECT_TRUE(subtree_bounds(t->world, m, humanoids[0].node).empty()) << "Joe has no geometry";
  std::vector<bool> found;
  const std::vector<Vec3> centres = joint_centers(t->world, m, humanoids[0].joints, &found);
  for (bool f : found) EXPECT_TRUE(f);
  SkeletonOverlay sk;
  sk.positions = centres;
  sk.parents = humanoids[0].joint_parents;
  const Image bare = test::render(t->world, 400, 300);
  const Image drawn = test::render(t->world, 400, 300, nullptr, nullptr, &sk);
  std::size_t inside = 0;
  const Image mask = test::difference_mask(drawn, bare, 24, &inside);
  EXPECT_GT(inside, 300u) << "the skeleton is on screen";
  // Bones are one pixel wide: a tolerance that a forearm bent by 0.5 rad fails (checked below).
  const test::GoldenTolerance tol{0.3, 40, 0.0004};
  test::expect_golden(mask, "corpus_joe_skeleton_silhouette_400x300", tol);
  const test::Rig rig = test::rig_of(*t);
  Pose bent = Pose::rest(rig.skeleton);
  ASSERT_TRUE(bent.set_rotation(rig.skeleton, "l_elbow", quat_from_axis_angle({1, 0, 0}, 0.5f)));
  const std::vector<Mat4> model = test::model_matrices(rig, bent);
  std::vector<Vec3> bent_centres(model.size());
  joint_positions(rig.setup, model, bent_centres);
  sk.positions = bent_centres;  // the rig's joints are in the same order as find_humanoids'
  ASSERT_EQ(rig.skeleton.joint_nodes, humanoids[0].joints);
  const Image bent_drawn = test::render(t->world, 400, 300, nullptr, nullptr, &sk);
  EXPECT_GT(compare_images(test::difference_mask(bent_drawn, bare, 24), mask, tol.threshold)
                .fraction_over,
            tol.max_fraction)
      << "a forearm bent by 0.5 rad would pass the golden comparison";
}

}  // namespace
}  // namespace hanim::render
