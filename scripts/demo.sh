#!/usr/bin/env bash
# The main job: builds hanim-stream and runs it on the project's own sample humanoid and motion
# (samples/figure.wrl, samples/walk.bvh; nothing from ../shared is needed).
# Usage: scripts/demo.sh
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$top/scripts/deps.sh"
build="$top/build"
out="$build/demo"
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$(nproc)" --target hanim
hanim="$build/viewer/hanim"
mkdir -p "$out"

echo "== the humanoid"
"$hanim" parse "$top/samples/figure.wrl"
echo
echo "== its motion, mapped onto it"
"$hanim" motion "$top/samples/walk.bvh" --on "$top/samples/figure.wrl"
echo
echo "== streamed the 1998 way (paper30: 1 s blocks, spline nodes, 8-bit polar rotations)"
"$hanim" encode "$top/samples/walk.bvh" -o "$out/walk.hms" --mode paper30
"$hanim" decode "$out/walk.hms" -o "$out/walk_decoded.bvh" --skeleton "$top/samples/walk.bvh"
"$hanim" eval "$top/samples/walk.bvh" "$out/walk_decoded.bvh"
echo
echo "demo output in $out"
