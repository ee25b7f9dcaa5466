#!/usr/bin/env bash
# Decoding in the web player beside native (issue 16: wasm <= 2x native): the same program,
# tests/bench/decode_pose_time.cpp, built natively in build/ and by emscripten in build-web/
# (run under node), on the same stream files, in interleaved rounds. docs/PERFORMANCE.md's "The
# web player" section comes from this script.
# Usage: scripts/bench_web.sh [--rounds N] [--help]
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rounds=5
while (($#)); do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --help|-h)
      cat <<USAGE
Usage: scripts/bench_web.sh [--rounds N]

Builds hanim_decode_pose_time (native, build/) and hanim-decode-pose-time.js (wasm, build-web/,
through scripts/web.sh's configuration), encodes samples/walk.bvh and two corpus clips
(\$HANIM_CORPUS, default ../shared/corpus) as paper30, raw and keyed (--tolerance-mm 10)
streams, and runs native then wasm (node --no-liftoff: optimised code, as a page's hot
decoding runs) N times (default 5), alternating. Prints per stream the
median ns per decoded pose of each and wasm / native.
USAGE
      exit 0 ;;
    *) echo "bench_web: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
export HANIM_CORPUS="${HANIM_CORPUS:-$top/../shared/corpus}"
export NODE_PATH=/usr/share/nodejs
"$top/scripts/web.sh" >/dev/null
cmake --build "$top/build-web" --target hanim-decode-pose-time >/dev/null
if [[ ! -d "$top/build" ]]; then
  cmake -S "$top" -B "$top/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$top/build" --target hanim_decode_pose_time hanim >/dev/null
native="$top/build/tests/bench/hanim_decode_pose_time"
wasm="$top/build-web/bench/hanim-decode-pose-time.js"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
clips=("$top/samples/walk.bvh" "$HANIM_CORPUS/bvh/cmu_01_01.bvh"
       "$HANIM_CORPUS/bvh/bandai_dataset-1_walk_normal_002.bvh")
streams=()
for c in "${clips[@]}"; do
  [[ -f "$c" ]] || { echo "bench_web: missing $c" >&2; exit 1; }
  n="$(basename "$c" .bvh)"
  for mode in paper30 raw keyed; do
    extra=()
    [[ "$mode" == keyed ]] && extra=(--tolerance-mm 10)
    "$top/build/viewer/hanim" encode "$c" -o "$work/$n.$mode.hms" --mode "$mode" "${extra[@]}" \
      >/dev/null
    streams+=("$work/$n.$mode.hms")
  done
done
for ((r = 0; r < rounds; ++r)); do
  "$native" --rounds 1 "${streams[@]}" | sed 's/^/native /' >>"$work/results"
  # --no-liftoff: the optimising compiler's code from the start, which is what a page runs once
  # its decoding is hot (V8 starts every function in its baseline compiler and moves hot ones up
  # in the background; on a loaded machine that can take the whole run and the figure is then
  # the baseline compiler's, as the first file's was before this flag).
  node --no-liftoff "$wasm" --rounds 1 "${streams[@]}" | sed 's/^/wasm /' >>"$work/results"
done
python3 - "$work/results" <<'PYEOF'
import json, os, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    kind, rest = line.split(" ", 1)
    r = json.loads(rest)
    runs.setdefault(os.path.basename(r["file"]), {}).setdefault(kind, []).append(r["ns_per_pose_median"])
print("| stream | native ns/pose | wasm ns/pose | wasm / native |")
print("|---|---|---|---|")
for name, k in runs.items():
    n, w = statistics.median(k["native"]), statistics.median(k["wasm"])
    print(f"| {name} | {n:.0f} | {w:.0f} | {w / n:.2f} |")
PYEOF
