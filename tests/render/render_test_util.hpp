// Helpers for the hanim::render tests: worlds from text, one OSMesa context per test process,
// pixel probes and golden-image comparison.
//
// Golden images live in tests/golden/. To regenerate them on purpose (after a deliberate change
// to the renderer), run the tests with HANIM_UPDATE_GOLDEN=1, look at the new PNGs, commit
// (tests/render/README.md has the commands). A failing comparison writes NAME.actual.png and
// NAME.diff.png to the output directory (build/tests/render/output/) and names them.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "hanim/render/osmesa_context.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "headless_gl.hpp"

namespace hanim::render::test {

// A scene parsed from VRML text (the header line is added) and its world.
struct TestWorld {
  vrml::ParseResult parsed;
  World world;
};

inline std::unique_ptr<TestWorld> world_from_text(std::string_view body,
                                                  const WorldOptions& options = {}) {
  auto t = std::make_unique<TestWorld>();
  std::string text = "#VRML V2.0 utf8\n";
  text += body;
  t->parsed = vrml::parse_string(text, "test.wrl");
  EXPECT_TRUE(t->parsed.ok()) << (t->parsed.diagnostics.empty()
                                      ? std::string()
                                      : vrml::format(t->parsed.diagnostics[0]));
  Status s = build_world(*t->parsed.scene, options, t->world);
  EXPECT_TRUE(s.ok()) << format(s);
  return t;
}

inline std::unique_ptr<TestWorld> world_from_file(const std::filesystem::path& path,
                                                  const WorldOptions& options = {}) {
  auto t = std::make_unique<TestWorld>();
  t->parsed = vrml::parse_file(path.string());
  Status s = build_world(*t->parsed.scene, options, t->world);
  EXPECT_TRUE(s.ok()) << format(s);
  return t;
}

#define HANIM_REQUIRE_GL()                                                                    \
  do {                                                                                        \
    ASSERT_TRUE(::hanim::render::test::gl().renderer)                                         \
        << "no headless GL: " << ::hanim::render::format(::hanim::render::test::gl().status); \
  } while (0)

// Uploads `world` and renders it at w x h with its default camera (or `camera`).
inline Image render(const World& world, int w, int h, const Camera* camera = nullptr,
                    const TransformOverrides* overrides = nullptr,
                    const SkeletonOverlay* skeleton = nullptr, int samples = 1) {
  Renderer& r = *gl().renderer;
  Status s = r.upload(world);
  EXPECT_TRUE(s.ok()) << format(s);
  DrawParams p;
  p.width = w;
  p.height = h;
  p.camera = camera ? *camera : r.default_camera(float(w) / float(h));
  p.overrides = overrides;
  p.skeleton = skeleton;
  Image out;
  s = r.render_image(p, out, samples);
  EXPECT_TRUE(s.ok()) << format(s);
  return out;
}

struct Rgb {
  int r, g, b;
};
inline Rgb at(const Image& img, int x, int y) {
  const std::uint8_t* p = img.pixel(x, y);
  return {p[0], p[1], p[2]};
}
inline bool near(Rgb a, Rgb b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
         std::abs(a.b - b.b) <= tolerance;
}
inline std::string str(Rgb c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

inline std::filesystem::path output_dir() {
  std::filesystem::path dir = HANIM_RENDER_TEST_OUTPUT;
  std::filesystem::create_directories(dir);
  return dir;
}

struct GoldenTolerance {
  // Loose enough for llvmpipe on another CPU (code generation may round differently), tight
  // enough that a missing hand (about 300 pixels at 400x300) fails.
  double max_mean_abs = 1.0;    // mean channel difference, 0..255
  int threshold = 40;           // a pixel "differs" when a channel is off by more
  double max_fraction = 0.002;  // of pixels that differ
};

// Compares `actual` with tests/golden/NAME.png. HANIM_UPDATE_GOLDEN=1 rewrites the golden.
inline void expect_golden(const Image& actual, const std::string& name, GoldenTolerance tol = {}) {
  const std::filesystem::path golden = std::filesystem::path(HANIM_GOLDEN_DIR) / (name + ".png");
  const char* update = std::getenv("HANIM_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    Status s = write_png(actual, golden.string());
    ASSERT_TRUE(s.ok()) << format(s);
    std::printf("[ golden ] rewrote %s\n", golden.c_str());
    return;
  }
  const std::filesystem::path out = output_dir();
  const std::string actual_path = (out / (name + ".actual.png")).string();
  Image expected;
  Status s = read_image_file(golden.string(), expected);
  if (!s) {
    EXPECT_TRUE(write_png(actual, actual_path).ok()) << actual_path;
    FAIL() << "no golden image " << golden << " (" << format(s) << "); the rendered one is "
           << actual_path << "; HANIM_UPDATE_GOLDEN=1 makes it the golden";
  }
  const ImageDifference d = compare_images(actual, expected, tol.threshold);
  const bool ok =
      d.same_size && d.mean_abs <= tol.max_mean_abs && d.fraction_over <= tol.max_fraction;
  if (ok) return;
  const std::string diff_path = (out / (name + ".diff.png")).string();
  EXPECT_TRUE(write_png(actual, actual_path).ok()) << actual_path;
  if (d.same_size) {
    EXPECT_TRUE(write_png(difference_image(actual, expected, tol.threshold), diff_path).ok())
        << diff_path;
  }
  ADD_FAILURE() << name << " differs from " << golden << ": "
                << (d.same_size ? "" : "size differs; ") << "mean |diff| " << d.mean_abs << " (max "
                << tol.max_mean_abs << "), " << d.fraction_over * 100
                << "% of pixels off by more than " << tol.threshold << " (max "
                << tol.max_fraction * 100 << "%), largest " << d.max_abs << "; wrote "
                << actual_path << (d.same_size ? " and " + diff_path : std::string());
}

}  // namespace hanim::render::test
