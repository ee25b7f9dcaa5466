// Forward kinematics per pose (ns): a 22-joint humanoid (the Bandai Namco rig, the paper's
// figure size) and a 77-joint one (SphereMan, H-Anim 1.1), one core, caller-owned buffers.
// Inputs come from the corpus ($HANIM_CORPUS, default ../shared/corpus beside the checkout).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"

namespace {

std::filesystem::path corpus() {
  if (const char* e = std::getenv("HANIM_CORPUS"); e && *e) return e;
  return std::filesystem::path(HANIM_BENCH_SOURCE_DIR) / ".." / "shared" / "corpus";
}

// Poses that move every joint, so no branch or cache line is favoured.
std::vector<hanim::Pose> poses(const hanim::Skeleton& s, std::size_t n) {
  std::vector<hanim::Pose> out;
  for (std::size_t k = 0; k < n; ++k) {
    hanim::Pose p = hanim::Pose::rest(s);
    for (std::size_t j = 0; j < s.joint_count(); ++j)
      p.rotations[j] =
          hanim::quat_from_axis_angle({1, float(j % 3), float(k % 5)}, 0.01f * float(k * 7 + j));
    p.root_translation = {0.01f * k, 1, 0};
    out.push_back(std::move(p));
  }
  return out;
}

void run(benchmark::State& state, const hanim::Skeleton& s) {
  hanim::FkSetup setup = hanim::make_fk_setup(s);
  auto ps = poses(s, 64);
  std::vector<hanim::Mat4> model(s.joint_count());
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(hanim::compute_model_matrices(setup, ps[k++ & 63], model));
    benchmark::DoNotOptimize(model.data());
    benchmark::ClobberMemory();
  }
  state.counters["joints"] = double(s.joint_count());
  state.counters["ns_per_pose"] = benchmark::Counter(
      double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Fk22_Bandai(benchmark::State& state) {
  auto r = hanim::read_bvh_file((corpus() / "bvh/bandai_dataset-1_walk_normal_002.bvh").string());
  if (!r.ok) return state.SkipWithError("corpus BVH not found");
  hanim::Skeleton s = hanim::skeleton_from_bvh(r.document.skeleton, "bandai");
  run(state, s);
}
BENCHMARK(BM_Fk22_Bandai);

void BM_Fk77_SphereMan(benchmark::State& state) {
  auto parsed = hanim::vrml::parse_file((corpus() / "wrl/SphereMan_1.1.wrl").string());
  auto skeletons = hanim::build_skeletons(*parsed.scene);
  if (skeletons.empty()) return state.SkipWithError("corpus world not found");
  run(state, skeletons[0].skeleton);
}
BENCHMARK(BM_Fk77_SphereMan);

}  // namespace

BENCHMARK_MAIN();
