// hanim_bvh_bench: read_bvh throughput, in MB/s, on text already in memory (the parser alone).
//
// Inputs: $HANIM_CORPUS/bvh/cmu_01_01.bvh (2.1 MB, 96 channels x 2752 frames) and
// $HANIM_CORPUS/bvh/bandai_dataset-1_dance-short_normal_001.bvh (2.4 MB, 132 x 1901);
// HANIM_CORPUS defaults to ../shared/corpus beside the checkout. A missing file is left out with
// a note. Also write_bvh on the parsed document, for the writer's share of a round trip.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hanim/hanim/bvh.hpp"

#ifndef HANIM_BENCH_SOURCE_DIR
#define HANIM_BENCH_SOURCE_DIR "."
#endif

namespace {

struct Input {
  std::string name, text;
};

std::vector<Input>& inputs() {
  static std::vector<Input> all;
  return all;
}

void load_inputs() {
  const char* env = std::getenv("HANIM_CORPUS");
  const std::string corpus = env != nullptr && *env != '\0'
                                 ? std::string(env)
                                 : std::string(HANIM_BENCH_SOURCE_DIR) + "/../shared/corpus";
  for (const char* name : {"cmu_01_01.bvh", "bandai_dataset-1_dance-short_normal_001.bvh"}) {
    const std::string path = corpus + "/bvh/" + name;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "hanim_bvh_bench: %s not found, left out\n", path.c_str());
      continue;
    }
    std::ostringstream text;
    text << in.rdbuf();
    inputs().push_back({name, std::move(text).str()});
  }
}

void read(benchmark::State& state, const Input& input) {
  std::size_t frames = 0;
  for (auto _ : state) {
    hanim::BvhReadResult r = hanim::read_bvh(input.text, input.name);
    if (!r.ok) {
      state.SkipWithError("read_bvh failed");
      break;
    }
    frames = r.document.frame_count;
    benchmark::DoNotOptimize(r.document.values.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * input.text.size()));
  state.counters["frames"] = static_cast<double>(frames);
}

void write(benchmark::State& state, const Input& input) {
  const hanim::BvhReadResult r = hanim::read_bvh(input.text, input.name);
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string text = hanim::write_bvh(r.document);
    bytes += text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  load_inputs();
  if (inputs().empty()) {
    std::fprintf(stderr, "hanim_bvh_bench: no input files (set HANIM_CORPUS)\n");
    return 1;
  }
  for (const Input& input : inputs()) {
    benchmark::RegisterBenchmark(("read_bvh/" + input.name).c_str(),
                                 [&input](benchmark::State& s) { read(s, input); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark(("write_bvh/" + input.name).c_str(),
                                 [&input](benchmark::State& s) { write(s, input); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
