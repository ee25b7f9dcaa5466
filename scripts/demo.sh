#!/usr/bin/env bash
# The main job: builds hanim-stream and runs it on the project's own sample humanoid and motion
# (samples/skinned.wrl: samples/figure.wrl's skeleton under one H-Anim skin that the GPU deforms;
# samples/walk.bvh; nothing from ../shared is needed): the walk is encoded
# as a stream the 1998 way, decoded and measured; then `hanim serve` streams it over HTTP on
# 127.0.0.1 and hanim-view plays the stream URL on the humanoid as it arrives: in a window when
# there is a display, else rendered headless to PNG frames and a contact sheet. The web player is
# built too (scripts/web.sh, into build-web/), and the URL that shows the stream in a browser is
# printed. A scene of three clips on samples/scene.wrl's three humanoids is packed and drawn
# headless to a contact sheet on the way (under a second).
# Usage: scripts/demo.sh [--headless]
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$top/scripts/deps.sh"
build="$top/build"
out="$build/demo"
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$(nproc)" --target hanim hanim-view
view="$build/viewer/view/hanim-view"
hanim="$build/viewer/hanim"
mkdir -p "$out"
figure="$top/samples/skinned.wrl"

echo "== the humanoid"
"$hanim" parse "$figure"
echo
echo "== its motion, mapped onto it"
"$hanim" motion "$top/samples/walk.bvh" --on "$figure"
echo
echo "== streamed the 1998 way (paper30: 1 s blocks, spline nodes, 8-bit polar rotations)"
"$hanim" encode "$top/samples/walk.bvh" -o "$out/walk.hms" --mode paper30
"$hanim" decode "$out/walk.hms" -o "$out/walk_decoded.bvh" --skeleton "$top/samples/walk.bvh"
"$hanim" eval "$top/samples/walk.bvh" "$out/walk_decoded.bvh"
echo
echo "== a scene: three clips as one stream of three characters (format version 5), each on the"
echo "   humanoid samples/scene.wrl names for it (info \"hanim-stream-character=N\")"
S="$top/samples"
"$hanim" pack --world "$S/scene.wrl" "$S/march.bvh" "$S/wave.bvh" "$S/squat.bvh" \
  --representation keyed-10mm -o "$out/scene" --quiet
"$view" --headless "$S/scene.wrl" "$out/scene/keyed-10mm.hms" --fps 15 --frames 0:23 \
  --size 240x150 --columns 6 --contact-sheet "$out/scene_sheet.png" --quiet
echo "contact sheet: $out/scene_sheet.png"
echo
echo "== the web player (scripts/web.sh: emscripten, into build-web/)"
web=1
"$top/scripts/web.sh" "$top/build-web" >"$out/web.log" 2>&1 || { web=0; tail -20 "$out/web.log"; echo "demo: the web player did not build (see $out/web.log); going on without it"; }
echo
echo "== served over HTTP (hanim serve: raw, paper30, paper15, keyed-10mm, keyed-600)"
"$hanim" serve --port 0 "$top/samples/walk.bvh" >"$out/serve.out" 2>"$out/serve.log" &
serve_pid=$!
trap 'kill $serve_pid 2>/dev/null || true' EXIT
for _ in $(seq 1 300); do grep -q serving "$out/serve.out" 2>/dev/null && break; sleep 0.1; done
base=$(sed -n 's|^serving \(http://[0-9.:]*\)/streams$|\1|p' "$out/serve.out")
[[ -n "$base" ]] || { cat "$out/serve.log"; echo "demo: hanim serve did not start"; exit 1; }
url="$base/streams/walk/manifest.json"
echo "serving $url"
if ((web)); then
  echo "in a browser:  $base/?stream=/streams/walk/manifest.json   (the player, served by hanim serve)"
fi
if [[ -n "${DISPLAY:-}" && "${1:-}" != "--headless" ]]; then
  echo "== the stream on the humanoid, in a window (space pauses, arrows step, s skeleton, q quits;"
  echo "   the title shows the representation chosen, the bit rate and the buffer)"
  "$view" "$figure" "$url" --follow
else
  echo "== no display: the stream on the humanoid, rendered headless (OSMesa)"
  "$view" --headless "$figure" "$url" --follow --fps 15 --frames 0:47 \
    --size 240x240 --columns 12 --out "$out/frames/frame_%04d.png" \
    --contact-sheet "$out/walk_sheet.png" --quiet
  echo "frames:        $out/frames/frame_0000.png ... frame_0047.png (15 fps, 3.2 s)"
  echo "contact sheet: $out/walk_sheet.png"
fi
echo "demo output in $out"
