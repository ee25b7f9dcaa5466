// The renderer on an OpenGL ES 3.0 context (the API WebGL 2 is), natively: EGL's surfaceless
// Mesa platform gives an ES context on llvmpipe, the rasteriser OSMesa uses, so the GLSL ES
// 3.00 shaders must draw the desktop goldens (tests/golden/, made through OSMesa's GL 3.3) with
// the goldens' own tolerance. A separate test binary: it makes its own context and links EGL,
// not OSMesa. The goldens are never rewritten from here.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "hanim/render/image.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "motion_test_util.hpp"  // its helpers only: nothing here draws through OSMesa

namespace hanim::render {
namespace {

// One surfaceless ES 3.0 context for the process, current on the main thread, and its renderer.
struct EsGl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::unique_ptr<Renderer> renderer;
  std::string why;  // when there is no renderer
};

EsGl& es_gl() {
  static EsGl g = [] {
    EsGl x;
    auto platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (platform_display)
      x.display = platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (x.display == EGL_NO_DISPLAY || !eglInitialize(x.display, &major, &minor)) {
      x.why = "no EGL surfaceless display";
      return x;
    }
    eglBindAPI(EGL_OPENGL_ES_API);
    const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    eglChooseConfig(x.display, config_attributes, &config, 1, &configs);
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                         EGL_NONE};
    x.context = eglCreateContext(x.display, configs ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT,
                                 context_attributes);
    if (x.context == EGL_NO_CONTEXT ||
        !eglMakeCurrent(x.display, EGL_NO_SURFACE, EGL_NO_SURFACE, x.context)) {
      x.why = "no OpenGL ES 3.0 context (EGL error " + std::to_string(eglGetError()) + ")";
      return x;
    }
    Status s;
    x.renderer = Renderer::create(
        [](const char* name) { return reinterpret_cast<GlFunction>(eglGetProcAddress(name)); }, s);
    if (!x.renderer) x.why = format(s);
    return x;
  }();
  return g;
}

#define HANIM_REQUIRE_ES() ASSERT_TRUE(es_gl().renderer) << es_gl().why

TEST(GlesRender, TheContextIsEsAndTheRendererTakesTheEsShaders) {
  HANIM_REQUIRE_ES();
  const RendererInfo& info = es_gl().renderer->info();
  EXPECT_TRUE(info.es) << info.version;
  EXPECT_TRUE(info.version.starts_with("OpenGL ES")) << info.version;
  EXPECT_GE(info.major * 10 + info.minor, 30) << info.version;
}

// Every program and variant, in the ES dialect (the build's glslang check links each variant's ES
// text; this compiles and links them on a real ES driver).
TEST(GlesRender, EveryProgramBuilds) {
  HANIM_REQUIRE_ES();
  Renderer& r = *es_gl().renderer;
  const Status s = r.build_programs();
  EXPECT_TRUE(s.ok()) << format(s);
  EXPECT_EQ(r.programs_built(), 18);
}

// `actual` against tests/golden/NAME.png with render_test_util.hpp's default tolerance; a
// failure writes NAME.gles.actual.png to the test output directory.
void expect_desktop_golden(const Image& actual, const std::string& name) {
  Image golden;
  const std::filesystem::path golden_path =
      std::filesystem::path(HANIM_GOLDEN_DIR) / (name + ".png");
  ASSERT_TRUE(read_image_file(golden_path.string(), golden).ok()) << golden_path;
  const test::GoldenTolerance tol;
  const ImageDifference d = compare_images(actual, golden, tol.threshold);
  ASSERT_TRUE(d.same_size);
  const bool ok = d.mean_abs <= tol.max_mean_abs && d.fraction_over <= tol.max_fraction;
  if (!ok) (void)write_png(actual, (test::output_dir() / (name + ".gles.actual.png")).string());
  EXPECT_TRUE(ok) << name << ": mean " << d.mean_abs << ", " << d.fraction_over
                  << " of pixels off by more than " << tol.threshold << " (written to "
                  << test::output_dir() << ")";
}

Image draw(const World& world, const Camera* camera = nullptr,
           const TransformOverrides* overrides = nullptr) {
  Renderer& r = *es_gl().renderer;
  EXPECT_TRUE(r.upload(world).ok());
  DrawParams p;
  p.width = 400;
  p.height = 300;
  p.camera = camera ? *camera : r.default_camera(400.0f / 300.0f);
  p.overrides = overrides;
  Image out;
  const Status s = r.render_image(p, out, 1);
  EXPECT_TRUE(s.ok()) << format(s);
  return out;
}

class GlesGolden : public ::testing::TestWithParam<const char*> {};

// The world of tests/render/data/NAME.wrl, drawn as its desktop test draws it (default camera,
// 400 x 300, one sample), against the desktop golden.
TEST_P(GlesGolden, DrawsTheDesktopGolden) {
  HANIM_REQUIRE_ES();
  const std::string name = GetParam();
  auto t = test::world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" /
                                 "data" / (name + ".wrl"));
  expect_desktop_golden(draw(t->world), name + "_400x300");
}

// The H-Anim skin on the GPU (mesh.vert's integer joint attribute and Joints block) walking
// samples/walk.bvh, as skin_render_test.cpp draws it.
TEST(GlesRender, SkinnedFigureWalkingDrawsTheDesktopGoldens) {
  HANIM_REQUIRE_ES();
  auto t =
      test::world_from_file(std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "skinned.wrl");
  const test::Rig rig = test::rig_of(*t);
  MotionFile m =
      load_motion((std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / "walk.bvh").string());
  ASSERT_TRUE(m.ok);
  RetargetResult rt = retarget(m.skeleton, m.clip, rig.skeleton);
  ASSERT_TRUE(rt.ok);
  ASSERT_TRUE(es_gl().renderer->upload(t->world).ok());
  const Camera camera = es_gl().renderer->default_camera(400.0f / 300);
  Pose pose = Pose::rest(rig.skeleton);
  for (int frame : {0, 12}) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    sample_clip_frame(rt.clip, frame, pose);
    const TransformOverrides o = test::overrides_for(rig, pose);
    char name[64];
    std::snprintf(name, sizeof name, "skinned_walk_f%02d_400x300", frame);
    expect_desktop_golden(draw(t->world, &camera, &o), name);
  }
}

// Every program: lit and unlit meshes, textures (pixel, image, panorama, transformed), lights,
// fog, background gradients, lines and points.
INSTANTIATE_TEST_SUITE_P(
    Worlds, GlesGolden,
    ::testing::Values("bg_sky_gradient", "bg_ground", "bg_panorama", "fog_linear",
                      "fog_exponential", "light_spot", "light_point_attenuation", "light_radius",
                      "light_ambient", "light_directional_scope", "headlight_off",
                      "texture_transform", "pixel_texture", "point_set_colors",
                      "indexed_line_set_colors", "elevation_texture", "elevation_color_per_quad",
                      "extrusion_torus", "extrusion_texture", "billboard_y", "switch"));

}  // namespace
}  // namespace hanim::render
