// What a morphing mesh costs per frame (issue 15, world_update.hpp): a Coordinate whose point a
// running world changes, its IndexedFaceSet rebuilt by WorldUpdater::apply (render::rebuild_mesh,
// build_world's own code) and uploaded again by Renderer::update_state. A grid face set of
// N x N points (2 (N-1)^2 triangles, creaseAngle 0.5), its points alternating between two
// heights fields per iteration; and coordmorph_ifs.wrl's 4-point pyramid through the runtime.
//   Rebuild/N        apply() alone: the CPU rebuild of the one mesh
//   RebuildUpload/N  apply() and update_state(): the rebuild and its upload (OSMesa)
//   Untouched/N      apply() for a changed Material of the same world: no mesh is rebuilt
//   CoordMorphFrame  runtime advance + apply + update_state for the pyramid, one frame
// A structural change (a Group given other children, as a Script's addChildren does) against a
// load, for a world of N shapes, each a 10 x 10 grid face set (162 triangles) in its Transform:
//   Load/N             parse + build_world + Renderer::upload: the world opened
//   BuildUpload/N      build_world + upload of the parsed scene
//   StructureRebuild/N rebuild_world (build_world with the runtime's node fields, the changed
//                      nodes applied) + upload: what the viewers do for Change::Structure. Given
//                      the World drawn before (as RunningWorld::rebuild does), it takes the face
//                      sets' meshes from it and the upload keeps their GPU copies: here every
//                      mesh (the child added is a USE of a drawn Shape)
//   StructureBuild/N   rebuild_world alone (its CPU part)
// Report medians: --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "hanim/render/renderer.hpp"
#include "hanim/render/world.hpp"
#include "hanim/render/world_update.hpp"
#include "hanim/runtime/runtime.hpp"
#include "hanim/vrml/parser.hpp"
#include "headless_gl.hpp"

namespace {

using namespace hanim;
using namespace hanim::render;

std::string grid_world(int n) {
  std::ostringstream s;
  s << "#VRML V2.0 utf8\nShape { appearance Appearance { material DEF M Material { } }\n"
       "geometry IndexedFaceSet { creaseAngle 0.5 coord DEF C Coordinate { point [\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) s << 0.01f * i << " 0 " << 0.01f * j << ",\n";
  s << "] } coordIndex [\n";
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      s << a << " " << a + n << " " << a + n + 1 << " " << a + 1 << " -1\n";
    }
  s << "] } }\n";
  return s.str();
}

std::vector<vrml::Vec3f> heights(int n, float phase) {
  std::vector<vrml::Vec3f> p;
  p.reserve(std::size_t(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      p.push_back({0.01f * i, 0.1f * std::sin(0.1f * i + phase) * std::cos(0.07f * j), 0.01f * j});
  return p;
}

void morph(benchmark::State& state, bool upload, bool mesh) {
  const int n = static_cast<int>(state.range(0));
  vrml::ParseResult parsed = vrml::parse_string(grid_world(n), "grid.wrl");
  World world;
  if (!parsed.ok() || !build_world(*parsed.scene, {}, world).ok())
    return state.SkipWithError("world not built");
  Renderer* r = upload ? test::gl().renderer.get() : nullptr;
  if (upload && (!r || !r->upload(world).ok())) return state.SkipWithError("no upload");
  const vrml::Node* changed[1] = {};
  for (const vrml::Node* x : parsed.scene->reachable_nodes())
    if (x->def_name == (mesh ? "C" : "M")) changed[0] = x;
  const vrml::Value values[2] = {heights(n, 0), heights(n, 1)};
  const vrml::Value diffuse{vrml::Color{1, 0, 0}};
  int k = 0;
  const FieldLookup lookup = [&](const vrml::Node*, std::string_view name) -> const vrml::Value* {
    if (name == "point") return &values[k];
    return name == "diffuseColor" ? &diffuse : nullptr;
  };
  const WorldUpdater u(world);
  for (auto _ : state) {
    k = 1 - k;
    const WorldUpdateStats st = u.apply(world, changed, lookup);
    benchmark::DoNotOptimize(st);
    if (r && !r->update_state(world).ok()) return state.SkipWithError("update_state failed");
  }
  state.counters["triangles"] = double(world.meshes[0].triangle_count());
}

void BM_Rebuild(benchmark::State& s) {
  morph(s, false, true);
}
void BM_RebuildUpload(benchmark::State& s) {
  morph(s, true, true);
}
void BM_Untouched(benchmark::State& s) {
  morph(s, false, false);
}
BENCHMARK(BM_Rebuild)->Arg(10)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RebuildUpload)->Arg(10)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Untouched)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_CoordMorphFrame(benchmark::State& state) {
  vrml::ParseResult parsed = vrml::parse_string(R"(#VRML V2.0 utf8
    DEF TS TimeSensor { cycleInterval 5 loop TRUE }
    DEF CI CoordinateInterpolator { key [ 0 1 ] keyValue [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0,
                                                           1 0 -1, -1 0 -1, 0 0 1, 0 3 0 ] }
    Shape { geometry IndexedFaceSet { coord DEF C Coordinate {
      point [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0 ] } coordIndex [ 0 1 3 -1 1 2 3 -1 2 0 3 ] } }
    ROUTE CI.value_changed TO C.point
    ROUTE TS.fraction_changed TO CI.set_fraction)",
                                                "coordmorph.wrl");
  World world;
  if (!parsed.ok() || !build_world(*parsed.scene, {}, world).ok())
    return state.SkipWithError("world not built");
  Renderer* r = test::gl().renderer.get();
  if (!r || !r->upload(world).ok()) return state.SkipWithError("no upload");
  runtime::Runtime rt(*parsed.scene);
  const WorldUpdater u(world);
  const FieldLookup lookup = [&](const vrml::Node* n, std::string_view f) {
    return rt.value(n, f);
  };
  double t = 0;
  for (auto _ : state) {
    rt.advance(t += 1.0 / 60);
    if (u.apply(world, rt.changed(), lookup).any() && !r->update_state(world).ok())
      return state.SkipWithError("update_state failed");
  }
}
BENCHMARK(BM_CoordMorphFrame)->Unit(benchmark::kMicrosecond);

std::string shapes_world(int n) {
  std::ostringstream s;
  s << "#VRML V2.0 utf8\nDEF Holder Group { }\n";
  for (int k = 0; k < n; ++k) {
    s << "Transform { translation " << k % 32 << " " << k / 32 << " 0 children "
      << (k == 0 ? "DEF Extra " : "")
      << "Shape { appearance Appearance { material Material { } }\n"
         "geometry IndexedFaceSet { creaseAngle 0.5 coord Coordinate { point [\n";
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i)
        s << 0.1f * i << " " << 0.01f * ((i * j + k) % 7) << " " << 0.1f * j << ",\n";
    s << "] } coordIndex [\n";
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) {
        const int a = j * 10 + i;
        s << a << " " << a + 10 << " " << a + 11 << " " << a + 1 << " -1\n";
      }
    s << "] } } }\n";
  }
  return s.str();
}

enum class Case { Load, BuildUpload, StructureRebuild, StructureBuild };

void structure(benchmark::State& state, Case c) {
  const int n = static_cast<int>(state.range(0));
  const std::string text = shapes_world(n);
  vrml::ParseResult parsed = vrml::parse_string(text, "shapes.wrl");
  World world;
  if (!parsed.ok() || !build_world(*parsed.scene, {}, world).ok())
    return state.SkipWithError("world not built");
  Renderer* r = test::gl().renderer.get();
  if (!r || !r->upload(world).ok()) return state.SkipWithError("no upload");
  const vrml::Node *holder = nullptr, *extra = nullptr;
  for (const vrml::Node* x : parsed.scene->reachable_nodes()) {
    if (x->def_name == "Holder") holder = x;
    if (x->def_name == "Extra") extra = x;
  }
  // The Holder given a child (the first shape, USEd): the runtime's value of its children (an
  // MFNode holds mutable pointers; nothing writes through this one).
  const vrml::Value children{std::vector<vrml::Node*>{const_cast<vrml::Node*>(extra)}};
  const FieldLookup top = [&](const vrml::Node* x, std::string_view name) -> const vrml::Value* {
    return x == holder && name == "children" ? &children : nullptr;
  };
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* x, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(x, name);
  };
  const vrml::Node* changed[1] = {holder};
  if (WorldUpdater(world).apply(world, changed, top).structure != 1)
    return state.SkipWithError("the change is not structural");
  const WorldOptions options;
  for (auto _ : state) {
    World next;
    Status st;
    if (c == Case::Load) {
      vrml::ParseResult again = vrml::parse_string(text, "shapes.wrl");
      st = build_world(*again.scene, options, next);
      if (st) st = r->upload(next);
    } else if (c == Case::BuildUpload) {
      st = build_world(*parsed.scene, options, next);
      if (st) st = r->upload(next);
    } else {
      RebuildStats rs;
      st = rebuild_world(*parsed.scene, options, changed, {}, {}, top, body, world, next, &rs);
      if (st && c == Case::StructureRebuild) st = r->upload(next);
      state.counters["built"] = double(rs.meshes_built);
    }
    if (!st) return state.SkipWithError("build or upload failed");
    benchmark::DoNotOptimize(next.shapes.data());
  }
  state.counters["shapes"] = double(world.shapes.size());
}

void BM_Load(benchmark::State& s) {
  structure(s, Case::Load);
}
void BM_BuildUpload(benchmark::State& s) {
  structure(s, Case::BuildUpload);
}
void BM_StructureRebuild(benchmark::State& s) {
  structure(s, Case::StructureRebuild);
}
void BM_StructureBuild(benchmark::State& s) {
  structure(s, Case::StructureBuild);
}
BENCHMARK(BM_Load)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildUpload)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StructureRebuild)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StructureBuild)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
