#!/usr/bin/env bash
# hanim-view in a GLFW window under xvfb-run: one frame, a screenshot, the same picture as the
# headless path draws. Exits 77 (skipped) when xvfb-run or xdotool is not installed or hanim-view
# was built without GLFW.
# Environment: VIEW, COMPARE, HANIM, SAMPLES, DATA as for hanim_view_test.sh.
set -u
command -v xvfb-run >/dev/null || { echo "xvfb-run not found: skipped"; exit 77; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fig="$SAMPLES/figure.wrl"
xvfb-run -a -s '-screen 0 800x600x24' "$VIEW" "$fig" --size 320x240 --samples 1 \
  --screenshot "$tmp/window.png" --frames 2 2>"$tmp/err"; status=$?
if grep -q 'window mode was not built' "$tmp/err"; then echo "built without GLFW: skipped"; exit 77; fi
[[ $status -eq 0 ]] || { echo "FAIL: window run exited $status"; cat "$tmp/err"; exit 1; }
[[ -f "$tmp/window.png" ]] || { echo "FAIL: no screenshot"; exit 1; }
"$VIEW" --headless "$fig" --size 320x240 --samples 1 --out "$tmp/headless.png" --quiet ||
  { echo "FAIL: headless run"; exit 1; }
# The same driver (llvmpipe) behind GLX and OSMesa: nearly the same pixels.
"$COMPARE" "$tmp/window.png" "$tmp/headless.png" 1.0 0.002 48 || { echo "FAIL: pictures differ"; exit 1; }
# A humanoid without geometry: the window draws its skeleton by itself, as headless does.
bones="$DATA/skeleton_only.wrl"
xvfb-run -a -s '-screen 0 800x600x24' "$VIEW" "$bones" --size 320x240 --samples 1 --quiet \
  --screenshot "$tmp/bones_window.png" --frames 2 2>"$tmp/err" ||
  { echo "FAIL: window run of $bones"; cat "$tmp/err"; exit 1; }
"$VIEW" --headless "$bones" --size 320x240 --samples 1 --out "$tmp/bones_headless.png" --quiet ||
  { echo "FAIL: headless run of $bones"; exit 1; }
"$COMPARE" "$tmp/bones_window.png" "$tmp/bones_headless.png" 1.0 0.002 48 ||
  { echo "FAIL: skeleton-only pictures differ"; exit 1; }
# A scene (three characters in one stream) on samples/scene.wrl's three figures: the window's
# frame 20 is the headless one (each figure with its own clip).
"$HANIM" pack "$SAMPLES/march.bvh" "$SAMPLES/wave.bvh" "$SAMPLES/squat.bvh" --representation raw \
  -o "$tmp/scene" --quiet >/dev/null || { echo "FAIL: pack the scene"; exit 1; }
xvfb-run -a -s '-screen 0 800x600x24' "$VIEW" "$SAMPLES/scene.wrl" "$tmp/scene/raw.hms" --size 320x200 \
  --samples 1 --quiet --screenshot "$tmp/scene_window.png" --frames 20 2>"$tmp/err" ||
  { echo "FAIL: window run of the scene"; cat "$tmp/err"; exit 1; }
"$VIEW" --headless "$SAMPLES/scene.wrl" "$tmp/scene/raw.hms" --size 320x200 --samples 1 \
  --frames 0:20 --out "$tmp/scene_%d.png" --quiet || { echo "FAIL: headless run of the scene"; exit 1; }
"$COMPARE" "$tmp/scene_window.png" "$tmp/scene_20.png" 1.0 0.002 48 ||
  { echo "FAIL: the window's scene at frame 20 is not headless frame 20"; exit 1; }
"$COMPARE" "$tmp/scene_window.png" "$tmp/scene_0.png" 1.0 0.002 48 >/dev/null &&
  { echo "FAIL: the window's scene did not move"; exit 1; }
# The world runs in the window on the same clock: two frames at 2 fps are world time 1 s, the
# picture headless draws for its frame 2 (time_spin.wrl's box turned and repainted), not frame 0.
spin="$DATA/time_spin.wrl"
xvfb-run -a -s '-screen 0 800x600x24' "$VIEW" "$spin" --size 320x240 --samples 1 --fps 2 --quiet \
  --screenshot "$tmp/spin_window.png" --frames 2 2>"$tmp/err" ||
  { echo "FAIL: window run of $spin"; cat "$tmp/err"; exit 1; }
"$VIEW" --headless "$spin" --size 320x240 --samples 1 --fps 2 --frames 0:2 \
  --out "$tmp/spin_%d.png" --quiet || { echo "FAIL: headless run of $spin"; exit 1; }
"$COMPARE" "$tmp/spin_window.png" "$tmp/spin_2.png" 1.0 0.002 48 ||
  { echo "FAIL: the window's world at 1 s is not headless frame 2"; exit 1; }
"$COMPARE" "$tmp/spin_window.png" "$tmp/spin_0.png" 1.0 0.002 48 >/dev/null &&
  { echo "FAIL: the window's world did not run"; exit 1; }
# A manifest URL with --representation: the window plays that representation (named as it
# arrived) and draws what headless draws from that representation's own URL.
"$HANIM" serve --port 0 --duration 2 "$SAMPLES/walk.bvh" >"$tmp/serve.out" 2>"$tmp/serve.err" &
serve_pid=$!
trap 'kill "$serve_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
for _ in $(seq 1 200); do grep -q serving "$tmp/serve.out" 2>/dev/null && break; sleep 0.1; done
base=$(sed -n 's|^serving \(http://[0-9.:]*\)/streams$|\1|p' "$tmp/serve.out")
[[ -n "$base" ]] || { echo "FAIL: hanim serve did not start"; cat "$tmp/serve.err"; exit 1; }
xvfb-run -a -s '-screen 0 800x600x24' "$VIEW" "$fig" "$base/streams/walk/manifest.json" \
  --representation paper15 --size 320x240 --samples 1 --screenshot "$tmp/stream_window.png" \
  --frames 3 2>"$tmp/err" || { echo "FAIL: window run of the stream"; cat "$tmp/err"; exit 1; }
grep -q 'representation paper15, forced' "$tmp/err" ||
  { echo "FAIL: the forced representation is not named"; cat "$tmp/err"; exit 1; }
"$VIEW" --headless "$fig" "$base/streams/walk/paper15" --size 320x240 --samples 1 --frames 3:3 \
  --out "$tmp/stream_headless.png" --quiet || { echo "FAIL: headless run of the stream"; exit 1; }
"$COMPARE" "$tmp/stream_window.png" "$tmp/stream_headless.png" 1.0 0.002 48 ||
  { echo "FAIL: streamed pictures differ"; exit 1; }
# The user's input, sent as X events (xdotool, through XTEST): `s` in the window shows the
# skeleton exactly as headless --skeleton draws it, and a middle-button drag of 40 px to the right
# pans the picture 40 px to the right. Without a frame limit the screenshot is of the frame drawn
# when `q` closes the window.
if command -v xdotool >/dev/null; then
  cat >"$tmp/input.sh" <<'INPUT'
set -u
view=$1 fig=$2 out=$3
pid=
wid=
start() {  # the window, the pointer in it (pid and wid set)
  "$view" "$fig" --size 320x240 --samples 1 --quiet --screenshot "$1" >/dev/null 2>>"$out/input.err" &
  pid=$!
  wid=$(timeout 20 xdotool search --sync --onlyvisible --pid "$pid" | head -1)
  [[ -n "$wid" ]] || { echo "no window"; return 1; }
  xdotool mousemove --window "$wid" 100 120
  sleep 0.5
}
finish() { sleep 0.5; xdotool key q; wait "$pid"; }
start "$out/keys.png" || exit 1
xdotool key s
finish || exit 1
start "$out/pan.png" || exit 1
# The whole drag in one go, so that its events wait in the queue while a frame is drawn: the
# drag must follow the events' positions, not where the pointer is when they are read.
xdotool mousedown 2 mousemove --window "$wid" 110 120 mousemove --window "$wid" 120 120 \
  mousemove --window "$wid" 130 120 mousemove --window "$wid" 140 120 mouseup 2
finish || exit 1
INPUT
  timeout 120 xvfb-run -a -s '-screen 0 800x600x24' bash "$tmp/input.sh" "$VIEW" "$fig" "$tmp" \
    >"$tmp/input.log" 2>&1 || { echo "FAIL: the input run"; cat "$tmp/input.log"; exit 1; }
  "$VIEW" --headless "$fig" --size 320x240 --samples 1 --skeleton --out "$tmp/skeleton.png" \
    --quiet || { echo "FAIL: headless --skeleton"; exit 1; }
  "$COMPARE" "$tmp/keys.png" "$tmp/skeleton.png" 1.0 0.002 48 ||
    { echo "FAIL: s did not show the skeleton"; exit 1; }
  "$COMPARE" "$tmp/pan.png" "$tmp/headless.png" 1.0 0.002 48 >/dev/null &&
    { echo "FAIL: the drag did not move the picture"; exit 1; }
  "$COMPARE" "$tmp/headless.png" "$tmp/pan.png" 1.5 0.012 48 40 0 ||
    { echo "FAIL: the picture did not pan 40 px right with the drag"; exit 1; }
  # A scene stream URL whose character 1 (the waver) is defined only 12 s into its 16 s, past
  # the client's 10 s lead, so that it arrives (paced) after the window has mapped the others
  # (FORMAT.md 4.3: definitions may be sent mid-stream): the window maps the humanoids again
  # when it comes, once, and plays on three, the --skeleton overlay drawn on all three.
  "$HANIM" pack "$SAMPLES/march.bvh" "$SAMPLES/wave.bvh" "$SAMPLES/squat.bvh" --loop 16 \
    --representation raw -o "$tmp/loop16" --quiet >/dev/null || { echo "FAIL: pack --loop 16"; exit 1; }
  python3 "$(dirname "${BASH_SOURCE[0]}")/../support/late_definition.py" "$tmp/loop16/raw.hms" "$tmp/late16.hms" --after 12 \
  || { echo "FAIL: late_definition.py"; exit 1; }
  "$HANIM" serve --port 0 "$tmp/late16.hms" >"$tmp/serve16.out" 2>"$tmp/serve16.err" &
  serve16_pid=$!
  trap 'kill "$serve_pid" "$serve16_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
  for _ in $(seq 1 200); do grep -q serving "$tmp/serve16.out" 2>/dev/null && break; sleep 0.1; done
  base16=$(sed -n 's|^serving \(http://[0-9.:]*\)/streams$|\1|p' "$tmp/serve16.out")
  [[ -n "$base16" ]] || { echo "FAIL: hanim serve of the late scene did not start"; exit 1; }
  cat >"$tmp/late.sh" <<'LATE'
set -u
view=$1 world=$2 url=$3 out=$4
"$view" "$world" "$url" --skeleton --size 320x200 --samples 1 --screenshot "$out/late.png" >/dev/null \
  2>"$out/late.err" &
pid=$!
wid=$(timeout 20 xdotool search --sync --onlyvisible --pid "$pid" | head -1)
[[ -n "$wid" ]] || { echo "no window"; exit 1; }
sleep 5  # the definition comes about 2 s in
xdotool key --window "$wid" q
wait "$pid"
LATE
  timeout 120 xvfb-run -a -s '-screen 0 800x600x24' bash "$tmp/late.sh" "$VIEW" \
    "$SAMPLES/scene.wrl" "$base16/streams/late16/hms" "$tmp" >"$tmp/late.log" 2>&1 ||
    { echo "FAIL: the late scene's window run"; cat "$tmp/late.log" "$tmp/late.err"; exit 1; }
  grep -q 'stream of 3 characters, on 2 humanoids' "$tmp/late.err" &&
    [[ $(grep -c "the stream's characters changed: now on 3 humanoids" "$tmp/late.err") -eq 1 ]] ||
    { echo "FAIL: the late character was not mapped once when it came"; cat "$tmp/late.err"; exit 1; }
  # The waver stands in the middle (columns 120-199 of 320; the others at about 90 and 230): the
  # overlay's lines (SkeletonOverlay::line_color, 255 217 26) on it too, not only on the two
  # humanoids mapped first.
  waver=$(python3 "$(dirname "${BASH_SOURCE[0]}")/png_tool.py" colour "$tmp/late.png" 255 217 26 40 120 200) ||
    { echo "FAIL: png_tool.py colour"; exit 1; }
  (( ${waver%% *} >= 30 )) ||
    { echo "FAIL: no skeleton drawn on the late character's humanoid ($waver)"; exit 1; }
else
  # Part of the test did not run: reported as skipped, not passed (HANIM_REQUIRE_CORPUS=1 fails it).
  echo "window mode: ok, but xdotool not found: the input checks skipped (scripts/deps.sh installs it)"
  exit 77
fi
echo "window mode: ok"
