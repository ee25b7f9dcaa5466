// First frame of big ElevationGrid and Extrusion worlds (issue 14): a 1000 x 1000 grid (one
// million heights, two million triangles) and a 10,000-point spine (a helix) sweeping a
// 16-sided circle. Per world, the stages separately and together, each a fresh run of:
//   Mesh         build_elevation_grid / build_extrusion on the parsed fields alone
//   MeshAsFaceSet  the grid as an IndexedFaceSet through build_face_set (the route replaced)
//   World        vrml::parse_string of the world's text, then build_world
//   FirstFrame   parse, build_world, Renderer::upload and one 640x480 render_image (OSMesa,
//                one sample, read back): what hanim-view does before its first picture
// The OSMesa context and renderer are made once, before timing (context start-up is not the
// world's). Report medians: --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
//
// Text (issue 14 item 3): 100 Text nodes of two 50-character lines, 10,000 glyphs and no
// spaces, each node in its own Transform. Text10k_Mesh builds the fields with build_text alone;
// the *Cold variants first drop the process's fonts and glyph cache (TextFonts::reset_system,
// untimed), so they pay fontconfig's start-up and every glyph's outline, as a process's first
// Text does; the others find the glyphs cached by the run before. The *Texture variants draw the
// same Text as a texture font (TextRendering::Texture: a quad per glyph and an atlas per Text).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hanim/render/elevation_extrusion.hpp"
#include "hanim/render/renderer.hpp"
#include "hanim/render/text.hpp"
#include "hanim/render/world.hpp"
#include "hanim/vrml/parser.hpp"
#include "headless_gl.hpp"

namespace {

using namespace hanim::render;

std::string grid_world(int n) {
  std::ostringstream s;
  s << "#VRML V2.0 utf8\nShape { appearance Appearance { material Material { } }\n"
       "geometry ElevationGrid { creaseAngle 1 xDimension "
    << n << " zDimension " << n << " xSpacing 0.01 zSpacing 0.01 height [\n";
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i)
      s << 0.5f * std::sin(i * 0.02f) * std::cos(j * 0.03f) << (i + 1 < n ? " " : "\n");
  }
  s << "] } }\n";
  return s.str();
}

std::string extrusion_world(int points) {
  std::ostringstream s;
  s << "#VRML V2.0 utf8\nShape { appearance Appearance { material Material { } }\n"
       "geometry Extrusion { creaseAngle 1 crossSection [";
  for (int k = 0; k <= 16; ++k) {
    const float a = 2 * 3.14159265f * float(k % 16) / 16;
    s << " " << 0.05f * std::cos(a) << " " << -0.05f * std::sin(a) << ",";
  }
  s << " ] spine [\n";
  for (int k = 0; k < points; ++k) {
    const float a = 0.01f * k;
    s << std::cos(a) << " " << 0.0005f * k << " " << std::sin(a) << ",\n";
  }
  s << "] } }\n";
  return s.str();
}

std::string text_world(int nodes) {
  std::ostringstream s;
  s << "#VRML V2.0 utf8\nViewpoint { position 28.5 -54 140 }\n";
  const char* line = "Thequickbrownfoxjumpsoverthelazydog0123456789ABCDE";  // 50 glyphs
  for (int k = 0; k < nodes; ++k)
    s << "Transform { translation " << (k % 2) * 30 << " " << -(k / 2) * 2.2
      << " 0 children Shape { appearance Appearance { material Material { } }\n"
         "geometry Text { string [ \""
      << line << "\" \"" << line << "\" ] fontStyle FontStyle { size 0.9 } } } }\n";
  return s.str();
}

const std::string& grid_text() {
  static const std::string t = grid_world(1000);
  return t;
}
const std::string& extrusion_text() {
  static const std::string t = extrusion_world(10'000);
  return t;
}

// The shared context, prepared once for one sample at 640x480 (so the first frame does not pay
// for the framebuffers).
hanim::render::test::Gl& gl() {
  static hanim::render::test::Gl& g = []() -> hanim::render::test::Gl& {
    hanim::render::test::Gl& x = hanim::render::test::gl();
    if (x.renderer) x.status = x.renderer->prepare(1, 640, 480);
    return x;
  }();
  return g;
}

// The geometry node of the world's only Shape.
const hanim::vrml::Node* geometry(const hanim::vrml::Scene& scene) {
  for (const hanim::vrml::Node* root : scene.roots())
    if (const hanim::vrml::Value* v = root->get("geometry"))
      if (const auto* n = std::get_if<hanim::vrml::Node*>(v)) return *n;
  return nullptr;
}
template <class T>
std::span<const T> array(const hanim::vrml::Node* n, const char* name) {
  if (const hanim::vrml::Value* v = n->get(name))
    if (const auto* a = std::get_if<std::vector<T>>(v)) return *a;
  return {};
}

void mesh(benchmark::State& state, const std::string& text, bool grid) {
  hanim::vrml::ParseResult parsed = hanim::vrml::parse_string(text, "bench.wrl");
  const hanim::vrml::Node* g = parsed.ok() ? geometry(*parsed.scene) : nullptr;
  if (!g) return state.SkipWithError("the world did not parse");
  std::size_t triangles = 0;
  for (auto _ : state) {
    GeometryResult r;
    if (grid) {
      ElevationGridInput in;
      in.x_dimension = in.z_dimension = 1000;
      in.x_spacing = in.z_spacing = 0.01f;
      in.height = array<float>(g, "height");
      in.crease_angle = 1;
      in.texture_coordinates = false;  // as in the untextured world
      r = build_elevation_grid(in);
    } else {
      ExtrusionInput in;
      in.spine = array<hanim::vrml::Vec3f>(g, "spine");
      in.cross_section = array<hanim::vrml::Vec2f>(g, "crossSection");
      in.crease_angle = 1;
      r = build_extrusion(in);
    }
    triangles = r.mesh.triangle_count();
    benchmark::DoNotOptimize(r.mesh.indices.data());
  }
  state.counters["triangles"] = double(triangles);
}

// The same grid written out as an IndexedFaceSet of one quad per cell and built by
// build_face_set: what the direct grid builder replaced (it gives the same mesh; see
// ElevationGrid.SameMeshAsTheEquivalentFaceSet).
void grid_as_face_set(benchmark::State& state) {
  hanim::vrml::ParseResult parsed = hanim::vrml::parse_string(grid_text(), "bench.wrl");
  const hanim::vrml::Node* g = parsed.ok() ? geometry(*parsed.scene) : nullptr;
  if (!g) return state.SkipWithError("the world did not parse");
  const std::span<const float> height = array<float>(g, "height");
  const std::size_t n = 1000;
  std::size_t triangles = 0;
  for (auto _ : state) {
    std::vector<hanim::vrml::Vec3f> coords(n * n);
    std::vector<hanim::vrml::Vec2f> tex(n * n);
    std::vector<std::int32_t> index;
    index.reserve((n - 1) * (n - 1) * 5);
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 0; i < n; ++i) {
        coords[j * n + i] = {0.01f * float(i), height[j * n + i], 0.01f * float(j)};
        tex[j * n + i] = {float(i) / float(n - 1), float(j) / float(n - 1)};
      }
    for (std::size_t j = 0; j + 1 < n; ++j)
      for (std::size_t i = 0; i + 1 < n; ++i) {
        const auto a = std::int32_t(j * n + i), row = std::int32_t(n);
        index.insert(index.end(), {a, a + row, a + row + 1, a + 1, -1});
      }
    FaceSetInput f;
    f.coords = coords;
    f.coord_index = index;
    f.texcoords = tex;
    f.crease_angle = 1;
    const MeshData m = build_face_set(f);
    triangles = m.triangle_count();
    benchmark::DoNotOptimize(m.indices.data());
  }
  state.counters["triangles"] = double(triangles);
}

// Wall milliseconds since `t0`.
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Parse, build_world, and (draw) upload and one 640x480 frame of `text`; cold: with the fonts
// dropped first (for the Text world).
void world(benchmark::State& state, const std::string& text, bool draw, bool cold = false,
           TextRendering text_rendering = TextRendering::Outline) {
  WorldOptions options;
  options.text_rendering = text_rendering;
  if (draw && !gl().renderer) return state.SkipWithError(format(gl().status).c_str());
  std::size_t triangles = 0;
  // Per stage, wall ms summed over the iterations (reported as means per iteration).
  double parse_ms = 0, build_ms = 0, upload_ms = 0, draw_ms = 0;
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      TextFonts::reset_system();
      state.ResumeTiming();
    }
    auto t0 = std::chrono::steady_clock::now();
    hanim::vrml::ParseResult parsed = hanim::vrml::parse_string(text, "bench.wrl");
    parse_ms += ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    World w;
    const Status built = build_world(*parsed.scene, options, w);
    build_ms += ms_since(t0);
    if (!built || w.shapes.empty() || !w.warnings.empty())
      return state.SkipWithError("the world did not build cleanly");
    triangles = 0;
    for (const MeshData& m : w.meshes) triangles += m.triangle_count();
    if (!draw) continue;
    Renderer& r = *gl().renderer;
    t0 = std::chrono::steady_clock::now();
    Status s = r.upload(w);
    upload_ms += ms_since(t0);
    DrawParams p;
    p.width = 640;
    p.height = 480;
    p.camera = r.default_camera(640.0f / 480.0f);
    Image out;
    t0 = std::chrono::steady_clock::now();
    if (s) s = r.render_image(p, out, 1);
    draw_ms += ms_since(t0);
    if (!s) return state.SkipWithError(format(s).c_str());
    benchmark::DoNotOptimize(out.rgba.data());
  }
  const double n = double(state.iterations());
  state.counters["parse_ms"] = parse_ms / n;
  state.counters["build_ms"] = build_ms / n;
  if (draw) {
    state.counters["upload_ms"] = upload_ms / n;
    state.counters["draw_ms"] = draw_ms / n;
  }
  state.counters["triangles"] = double(triangles);
}

const std::string& text_text() {
  static const std::string t = text_world(100);
  return t;
}

void text_mesh(benchmark::State& state, bool cold,
               TextRendering rendering = TextRendering::Outline) {
  const std::string line = "Thequickbrownfoxjumpsoverthelazydog0123456789ABCDE";
  const std::vector<std::string> strings(200, line);  // the 100 nodes' lines in one Text
  std::size_t triangles = 0, glyphs = 0;
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      TextFonts::reset_system();
      state.ResumeTiming();
    }
    TextInput in;
    in.strings = strings;
    in.font_style.size = 0.9f;
    in.texture_coordinates = false;
    in.rendering = rendering;
    const TextResult r = build_text(in);
    if (!r.diagnostics.empty()) return state.SkipWithError(r.diagnostics[0].message.c_str());
    triangles = r.mesh.triangle_count();
    glyphs = r.glyphs;
    benchmark::DoNotOptimize(r.mesh.indices.data());
  }
  state.counters["triangles"] = double(triangles);
  state.counters["glyphs"] = double(glyphs);
}

void BM_Grid1000_Mesh(benchmark::State& s) {
  mesh(s, grid_text(), true);
}
void BM_Grid1000_MeshAsFaceSet(benchmark::State& s) {
  grid_as_face_set(s);
}
void BM_Grid1000_World(benchmark::State& s) {
  world(s, grid_text(), false);
}
void BM_Grid1000_FirstFrame(benchmark::State& s) {
  world(s, grid_text(), true);
}
void BM_Extrusion10k_Mesh(benchmark::State& s) {
  mesh(s, extrusion_text(), false);
}
void BM_Extrusion10k_World(benchmark::State& s) {
  world(s, extrusion_text(), false);
}
void BM_Extrusion10k_FirstFrame(benchmark::State& s) {
  world(s, extrusion_text(), true);
}

void BM_Text10k_Mesh(benchmark::State& s) {
  text_mesh(s, false);
}
void BM_Text10k_MeshCold(benchmark::State& s) {
  text_mesh(s, true);
}
void BM_Text10k_World(benchmark::State& s) {
  world(s, text_text(), false);
}
void BM_Text10k_FirstFrame(benchmark::State& s) {
  world(s, text_text(), true);
}
void BM_Text10k_FirstFrameCold(benchmark::State& s) {
  world(s, text_text(), true, true);
}
void BM_Text10k_MeshTexture(benchmark::State& s) {
  text_mesh(s, false, TextRendering::Texture);
}
void BM_Text10k_MeshColdTexture(benchmark::State& s) {
  text_mesh(s, true, TextRendering::Texture);
}
void BM_Text10k_FirstFrameTexture(benchmark::State& s) {
  world(s, text_text(), true, false, TextRendering::Texture);
}
void BM_Text10k_FirstFrameColdTexture(benchmark::State& s) {
  world(s, text_text(), true, true, TextRendering::Texture);
}

BENCHMARK(BM_Grid1000_Mesh)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Grid1000_MeshAsFaceSet)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Grid1000_World)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Grid1000_FirstFrame)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Extrusion10k_Mesh)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Extrusion10k_World)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Extrusion10k_FirstFrame)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_Mesh)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_MeshCold)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_World)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_FirstFrame)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_FirstFrameCold)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_MeshTexture)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_MeshColdTexture)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_FirstFrameTexture)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_Text10k_FirstFrameColdTexture)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
