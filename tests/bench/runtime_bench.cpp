// The VRML97 runtime's event cascade per frame (issue 15's target: 10,000 ROUTEs in < 1 ms).
// The world: one looping TimeSensor routed to 100 PositionInterpolators, each routed to 99
// Transforms (100 + 9,900 = 10,000 ROUTEs); every frame the sensor sends, every interpolator
// computes and every Transform takes its new translation: 10,100 events through 10,000 ROUTEs.
// One iteration is Runtime::advance for a frame at 60 fps.
//
// usage: hanim_runtime_bench [--benchmark_repetitions=N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <string>

#include "hanim/runtime/runtime.hpp"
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

}  // namespace

BENCHMARK_MAIN();
