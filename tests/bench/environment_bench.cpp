// What the Background and Fog cost per frame (issue 14): one 640x480 render_image (OSMesa, one
// sample, read back) of the same lit box, with
//   Clear      a one-colour Background (the clear colour only: no background pass)
//   Gradient   a three-colour sky and a two-colour ground (the full-viewport pass)
//   Panorama   the gradient and tests/render/data/bg_panorama.wrl's six faces
//   Fog        the one-colour Background and LINEAR fog on the box
// The world is uploaded once, before timing; each iteration draws and reads one frame. Report
// medians: --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "headless_gl.hpp"

namespace {

using namespace hanim::render;

using hanim::render::test::gl;

const char* const kBox =
    "Viewpoint { position 0 0 6 }\n"
    "Shape { appearance Appearance { material Material { diffuseColor 0.8 0.3 0.2 } }\n"
    "        geometry Box { } }\n";

void frame(benchmark::State& state, const std::string& environment) {
  if (!gl().renderer) return state.SkipWithError(format(gl().status).c_str());
  // Panorama URLs resolve against the data directory the world text claims to be in.
  const std::string url = std::string(HANIM_SOURCE_DIR) + "/tests/render/data/bench.wrl";
  hanim::vrml::ParseResult parsed =
      hanim::vrml::parse_string("#VRML V2.0 utf8\n" + environment + kBox, url);
  World w;
  if (!parsed.scene || !build_world(*parsed.scene, WorldOptions{}, w) || !w.warnings.empty())
    return state.SkipWithError("the world did not build cleanly");
  Renderer& r = *gl().renderer;
  if (Status s = r.upload(w); !s) return state.SkipWithError(format(s).c_str());
  DrawParams p;
  p.width = 640;
  p.height = 480;
  p.camera = r.default_camera(640.0f / 480.0f);
  Image out;
  for (auto _ : state) {
    if (Status s = r.render_image(p, out, 1); !s) return state.SkipWithError(format(s).c_str());
    benchmark::DoNotOptimize(out.rgba.data());
  }
}

const char* const kGradient =
    "skyColor [ 0 0 1, 1 0 0, 0 1 0 ] skyAngle [ 1.0, 2.0 ]\n"
    "groundColor [ 0.1 0.1 0.1, 0.6 0.4 0.2 ] groundAngle [ 1.3 ]\n";

void BM_Frame_Clear(benchmark::State& s) {
  frame(s, "Background { skyColor 0.2 0.3 0.4 }\n");
}
void BM_Frame_Gradient(benchmark::State& s) {
  frame(s, std::string("Background { ") + kGradient + "}\n");
}
void BM_Frame_Panorama(benchmark::State& s) {
  frame(s, std::string("Background { ") + kGradient +
               "frontUrl \"bg_panorama_front.png\" backUrl \"bg_panorama_back.png\"\n"
               "leftUrl \"bg_panorama_left.png\" rightUrl \"bg_panorama_right.png\"\n"
               "topUrl \"bg_panorama_top.png\" bottomUrl \"bg_panorama_bottom.png\" }\n");
}
void BM_Frame_Fog(benchmark::State& s) {
  frame(s, "Background { skyColor 0.2 0.3 0.4 } Fog { visibilityRange 10 }\n");
}

BENCHMARK(BM_Frame_Clear)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Gradient)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Panorama)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame_Fog)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
