// The VRML97 runtime's event cascade per frame (issue 15's target: 10,000 ROUTEs in < 1 ms).
// The world: one looping TimeSensor routed to 100 PositionInterpolators, each routed to 99
// Transforms (100 + 9,900 = 10,000 ROUTEs); every frame the sensor sends, every interpolator
// computes and every Transform takes its new translation: 10,100 events through 10,000 ROUTEs.
// One iteration is Runtime::advance for a frame at 60 fps.
// BM_Script1000Calls: the same sensor routed to 1,000 Scripts (Duktape), each with a function of
// the fraction that computes a rotation (SFRotation objects and slerp, as a typical animation
// Script does) and sends it to its Transform: 1,000 Script calls and their 1,000 events a frame.
// BM_Script1000CallsTrivial: the same calls with a body that only assigns a number (the cost of
// a call itself: conversions in and out, the limits' clock).
//
// usage: hanim_runtime_bench [--benchmark_repetitions=N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "hanim/vrml/parser.hpp"

namespace {

std::string cascade_world(int interpolators, int per) {
  std::string s = "#VRML V2.0 utf8\nDEF T TimeSensor { loop TRUE cycleInterval 5 }\n";
  for (int i = 0; i < interpolators; ++i) {
    const std::string p = "P" + std::to_string(i);
    s += "DEF " + p + " PositionInterpolator { key [0 1] keyValue [0 0 0, " + std::to_string(i) +
         " 1 0] }\nROUTE T.fraction_changed TO " + p + ".set_fraction\n";
    for (int k = 0; k < per; ++k) {
      const std::string x = "X" + std::to_string(i) + "_" + std::to_string(k);
      s += "DEF " + x + " Transform { }\nROUTE " + p + ".value_changed TO " + x +
           ".set_translation\n";
    }
  }
  return s;
}

void BM_Cascade10kRoutes(benchmark::State& state) {
  const hanim::vrml::ParseResult parsed =
      hanim::vrml::parse_string(cascade_world(100, 99), "cascade.wrl");
  if (!parsed.ok()) {
    state.SkipWithError("the cascade world does not parse");
    return;
  }
  hanim::runtime::Runtime rt(*parsed.scene);
  double t = 0;
  rt.advance(t);
  std::size_t events = 0;
  for (auto _ : state) {
    t += 1.0 / 60;
    events = rt.advance(t).events;
    benchmark::DoNotOptimize(rt.changed().data());
  }
  state.counters["routes"] = double(rt.route_count());
  state.counters["events_per_frame"] = double(events);
}
BENCHMARK(BM_Cascade10kRoutes)->Unit(benchmark::kMicrosecond);

std::string script_world(int scripts, bool trivial) {
  std::string s = "#VRML V2.0 utf8\nDEF T TimeSensor { loop TRUE cycleInterval 5 }\n";
  const std::string rotate =
      "javascript: function f(v) { out = new SFRotation(0, 1, 0, 0).slerp("
      "new SFRotation(0, 1, 0, 3), v).multiply(base); }";
  const std::string plain = "javascript: function f(v) { n = v * 2; }";
  for (int i = 0; i < scripts; ++i) {
    const std::string n = std::to_string(i);
    s += "DEF S" + n + " Script { eventIn SFFloat f field SFRotation base 1 0 0 " + n +
         " eventOut SFRotation out eventOut SFFloat n url \"" + (trivial ? plain : rotate) +
         "\" }\nDEF X" + n + " Transform { }\nROUTE T.fraction_changed TO S" + n + ".f\nROUTE S" +
         n + ".out TO X" + n + ".set_rotation\n";
  }
  return s;
}

void script_calls(benchmark::State& state, bool trivial) {
  const hanim::vrml::ParseResult parsed =
      hanim::vrml::parse_string(script_world(1000, trivial), "scripts.wrl");
  if (!parsed.ok()) return state.SkipWithError("the Script world does not parse");
  const std::unique_ptr<hanim::runtime::ScriptEngine> engine =
      hanim::runtime::make_duktape_engine();
  hanim::runtime::RuntimeOptions options;
  options.scripts = engine.get();
  hanim::runtime::Runtime rt(*parsed.scene, options);
  double t = 0;
  rt.advance(t);
  if (rt.scripts_running() != 1000 || !rt.diagnostics().empty())
    return state.SkipWithError("the Scripts did not all load");
  std::size_t events = 0;
  for (auto _ : state) {
    t += 1.0 / 60;
    events = rt.advance(t).events;
    benchmark::DoNotOptimize(rt.changed().data());
  }
  if (!rt.diagnostics().empty()) return state.SkipWithError("a Script failed");
  state.counters["events_per_frame"] = double(events);
}
void BM_Script1000Calls(benchmark::State& state) {
  script_calls(state, false);
}
void BM_Script1000CallsTrivial(benchmark::State& state) {
  script_calls(state, true);
}
BENCHMARK(BM_Script1000Calls)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Script1000CallsTrivial)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
