#!/usr/bin/env bash
# Keyed decoding speed at issue 17's target (c) on every captured corpus clip: each clip encoded
# at ACL's max error (acl.json pos_max_mm, in anchors/ beside the corpus) as --tolerance-mm with
# 1 s blocks, then hanim_codec_bench's decode_file/*_quat (quaternion output, the target's
# figure) run for one or more builds of the benchmark in interleaved rounds; prints the median
# (min) ns per pose of each (docs/PERFORMANCE.md, "Decoding at (c) on every captured clip").
# Usage: scripts/decode_speed.sh [--rounds N] [--streams DIR] [BENCH_BINARY...]
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds=5
streams=""
bins=()
while (($#)); do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --streams) streams="$2"; shift 2 ;;
    --help|-h)
      cat <<USAGE
Usage: scripts/decode_speed.sh [--rounds N] [--streams DIR] [BENCH_BINARY...]

Builds hanim and hanim_codec_bench in build-bench/ (Release; another directory with
HANIM_BENCH_BUILD=DIR), encodes every captured clip of \$HANIM_CORPUS/bvh (default
../shared/corpus) at ACL's pos_max_mm as --tolerance-mm, 1 s blocks, 30 fps, into DIR (default
build-bench/bench-results/decode_c1), then runs each BENCH_BINARY (default: build-bench's
hanim_codec_bench) on them N times (default 5), alternating the order from round to round,
--benchmark_filter='decode_file.*_quat|decode/keyed_quat'. Prints a Markdown table of median
(min) ns per decoded pose per stream and binary, and the load average at each run. To compare
two versions of the decoder, copy the first build's binary away, rebuild, and pass both.
USAGE
      exit 0 ;;
    -*) echo "decode_speed: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) bins+=("$1"); shift ;;
  esac
done
build="${HANIM_BENCH_BUILD:-$top/build-bench}"
corpus="${HANIM_CORPUS:-$top/../shared/corpus}"
anchors="$corpus/../anchors/acl.json"  # beside the corpus, as tests/bench/rd_table.py reads it
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHANIM_BUILD_BENCHMARKS=ON \
  -DHANIM_BUILD_RENDERER=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target hanim hanim_codec_bench >/dev/null
[ ${#bins[@]} -gt 0 ] || bins=("$build/tests/bench/hanim_codec_bench")
streams="${streams:-$build/bench-results/decode_c1}"
mkdir -p "$streams"
python3 - "$anchors" <<'PY' | while read -r clip tol; do
import json, sys
for c in json.load(open(sys.argv[1]))["clips"]:
    if c.get("captured_motion") and c["pos_max_mm"] > 0:
        print(c["clip"][:-4], c["pos_max_mm"])
PY
  "$build/viewer/hanim" encode "$corpus/bvh/$clip.bvh" -o "$streams/$clip.hms" --fps 30 \
    --tolerance-mm "$tol" --block-seconds 1 >/dev/null
done
python3 - "$rounds" "$streams" "${bins[@]}" <<'PY'
import glob, json, os, statistics, subprocess, sys
rounds, streams, bins = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
env = dict(os.environ, HANIM_BENCH_STREAMS=":".join(sorted(glob.glob(streams + "/*.hms"))))
res = {b: {} for b in bins}
loads = []
for r in range(rounds):
    for b in (bins if r % 2 == 0 else bins[::-1]):
        loads.append(open("/proc/loadavg").read().split()[0])
        out = subprocess.run([b, "--benchmark_filter=decode_file.*_quat|decode/keyed_quat",
                              "--benchmark_min_time=0.15", "--benchmark_format=json"],
                             env=env, capture_output=True, text=True, check=True).stdout
        for x in json.loads(out)["benchmarks"]:
            name = x["name"].replace("decode_file/", "").replace(".hms_quat", "")
            res[b].setdefault(name, []).append(x["pose_time"] * 1e9)
print("| stream (ns per pose, median (min) of %d) | " % rounds + " | ".join(bins) + " |")
print("|---|" + "---|" * len(bins))
for name in res[bins[0]]:
    print(f"| {name} | " + " | ".join(
        f"{statistics.median(res[b][name]):.0f} ({min(res[b][name]):.0f})" for b in bins) + " |")
print("load average (1 min) at each run:", " ".join(loads))
PY
