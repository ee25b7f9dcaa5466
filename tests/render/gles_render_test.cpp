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

class GlesGolden : public ::testing::TestWithParam<const char*> {};

// The world of tests/render/data/NAME.wrl, drawn as its desktop test draws it (default camera,
// 400 x 300, one sample), against the desktop golden with render_test_util.hpp's tolerance.
TEST_P(GlesGolden, DrawsTheDesktopGolden) {
  HANIM_REQUIRE_ES();
  const std::string name = GetParam();
  const std::filesystem::path data =
      std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "render" / "data" / (name + ".wrl");
  vrml::ParseResult parsed = vrml::parse_file(data.string());
  ASSERT_TRUE(parsed.scene) << data;
  World world;
  ASSERT_TRUE(build_world(*parsed.scene, {}, world).ok());
  Renderer& r = *es_gl().renderer;
  ASSERT_TRUE(r.upload(world).ok());
  DrawParams p;
  p.width = 400;
  p.height = 300;
  p.camera = r.default_camera(400.0f / 300.0f);
  Image actual;
  const Status s = r.render_image(p, actual, 1);
  ASSERT_TRUE(s.ok()) << format(s);
  Image golden;
  const std::filesystem::path golden_path =
      std::filesystem::path(HANIM_GOLDEN_DIR) / (name + "_400x300.png");
  ASSERT_TRUE(read_image_file(golden_path.string(), golden).ok()) << golden_path;
  const ImageDifference d = compare_images(actual, golden, 40);
  ASSERT_TRUE(d.same_size);
  const bool ok = d.mean_abs <= 1.0 && d.fraction_over <= 0.002;
  if (!ok) {
    const std::filesystem::path out = std::filesystem::path(HANIM_RENDER_TEST_OUTPUT);
    std::filesystem::create_directories(out);
    (void)write_png(actual, (out / (name + ".gles.actual.png")).string());
  }
  EXPECT_TRUE(ok) << name << ": mean " << d.mean_abs << ", " << d.fraction_over
                  << " of pixels off by more than 40 (written to " HANIM_RENDER_TEST_OUTPUT ")";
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
