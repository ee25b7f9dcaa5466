#!/usr/bin/env bash
# Measures the hanim library: forward kinematics per pose (22- and 77-joint humanoids) and BVH
# load throughput. The figures in docs/PERFORMANCE.md ("H-Anim model") come from this script.
# Usage: scripts/bench_hanim.sh [--repetitions N] [--help]
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
reps=9
while (($#)); do
  case "$1" in
    --repetitions) reps="$2"; shift 2 ;;
    --help|-h)
      cat <<USAGE
Usage: scripts/bench_hanim.sh [--repetitions N]

Builds hanim_fk_bench and hanim_bvh_bench in build-bench/ (Release) and runs each N times
(default 9), printing the median of each benchmark:
  BM_Fk22_Bandai     FK of the 22-joint Bandai Namco skeleton, ns per pose (target < 1000)
  BM_Fk77_SphereMan  FK of the 77-joint SphereMan (H-Anim 1.1), ns per pose
  read_bvh/*         read_bvh from memory (bytes_per_second; the console shows MiB/s)
  write_bvh/*        write_bvh of the parsed document
Inputs come from \$HANIM_CORPUS (default ../shared/corpus). JSON results go to
build-bench/bench-results/hanim_{fk,bvh}.json.
USAGE
      exit 0 ;;
    *) echo "bench_hanim: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
"$top/scripts/deps.sh"
export HANIM_CORPUS="${HANIM_CORPUS:-$top/../shared/corpus}"
build="$top/build-bench"
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHANIM_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j "$(nproc)" --target hanim_fk_bench hanim_bvh_bench
mkdir -p "$build/bench-results"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "commit:  $(git -C "$top" rev-parse --short HEAD)$(git -C "$top" diff --quiet || echo '+dirty')"
for b in fk bvh; do
  "$build/tests/bench/hanim_${b}_bench" --benchmark_repetitions="$reps" \
    --benchmark_report_aggregates_only=true --benchmark_out="$build/bench-results/hanim_$b.json" \
    --benchmark_out_format=json | grep -E "median|^Benchmark|^-" || true
done
