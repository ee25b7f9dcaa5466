// Real humanoids from the shared corpus ($HANIM_CORPUS/wrl), rendered headless and compared
// with their golden images; skipped without the corpus unless HANIM_REQUIRE_CORPUS=1.
#include <gtest/gtest.h>

#include "corpus.hpp"
#include <cstdlib>

#include "hanim/hanim/recognize.hpp"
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
  Mat4 zero;
  for (float& v : zero.m) v = 0;
  zero.m[15] = 1;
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

}  // namespace
}  // namespace hanim::render
