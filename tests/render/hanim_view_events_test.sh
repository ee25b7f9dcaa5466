#!/usr/bin/env bash
# hanim-view --headless --events: the pointer driving a world's sensors (issue 15). Bad events
# files; a TouchSensor starting a TimeSensor (touch_color.wrl), a PlaneSensor drag
# (plane_drag.wrl), a TouchSensor into a Script (script_touch.wrl), Anchors (followed, refused
# outside the world's directory and for network URLs); and Nancy's HUD: a click on
# "Walk" starts her walk, and her frames 1 s and 2 s after the click agree with view3dscene's
# pictures of a copy whose walk is started at the click's time by its startTime field.
# Environment: VIEW (hanim-view), IOU (hanim_render_iou), DATA (tests/render/data), HANIM_CORPUS
# (Nancy; with HANIM_REQUIRE_CORPUS=1 her part fails when the corpus, view3dscene or xvfb-run is
# missing, else it is left out with a note).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/view_test_lib.sh"
arith() { (( $1 )); }  # arith "EXPRESSION": true when it is not 0 (the variables are global)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# The mean colour of the pixels of PNG that are not its corner's colour, and their mean x:
# "R G B X" (0-255, pixels).
png_probe() { python3 "$(dirname "${BASH_SOURCE[0]}")/png_tool.py" probe "$1"; }

# Bad events files: the file and line, exit 1.
printf '0.5 jump 3 4\n' >"$tmp/bad1.events"
check bad-event 1 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/bad1.events" --out "$tmp/x.png"
expect bad-event-says grep -q "bad1.events:1: unknown event 'jump'" "$tmp/out"
printf '# fine\n2 move 1 1\n1 press 1 1\n' >"$tmp/bad2.events"
check time-back 1 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/bad2.events" --out "$tmp/x.png"
expect time-back-says grep -q "bad2.events:3: times must not go back" "$tmp/out"
printf '1 press 10\n' >"$tmp/bad3.events"
check missing-y 1 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/bad3.events" --out "$tmp/x.png"
expect missing-y-says grep -q "bad3.events:1: expected X Y pixels after 'press'" "$tmp/out"
check no-file 1 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/none.events" --out "$tmp/x.png"
expect no-file-says grep -q "cannot read the events file" "$tmp/out"

# TouchSensor -> TimeSensor -> ColorInterpolator: red until the click at 0.6 s, blue a second
# later; without the click, red.
printf '0.5 move 320 240\n0.55 press 320 240\n0.6 release 320 240\n' >"$tmp/click.events"
check touch 0 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/click.events" --fps 10 \
  --frames 0:20 --out "$tmp/touch_%d.png" --quiet
read -r r0 g0 b0 _ < <(png_probe "$tmp/touch_5.png")
read -r r1 g1 b1 _ < <(png_probe "$tmp/touch_20.png")
expect touch-red-before arith "r0 > 100 && b0 < 20"
expect touch-blue-after arith "b1 > 100 && r1 < 20"
check still 0 "$VIEW" --headless "$DATA/touch_color.wrl" --fps 10 --frames 20:20 --out "$tmp/still.png" --quiet
read -r r2 g2 b2 _ < <(png_probe "$tmp/still.png")
expect touch-red-without-click arith "r2 > 100 && b2 < 20"
# A click beside the box touches nothing.
printf '0.5 press 20 20\n0.6 release 20 20\n' >"$tmp/miss.events"
check miss 0 "$VIEW" --headless "$DATA/touch_color.wrl" --events "$tmp/miss.events" --fps 10 \
  --frames 20:20 --out "$tmp/miss.png" --quiet
read -r r3 g3 b3 _ < <(png_probe "$tmp/miss.png")
expect touch-miss-stays-red arith "r3 > 100 && b3 < 20"

# PlaneSensor: a drag of 120 pixels to the right moves the box right by about as much.
printf '0.2 press 320 240\n0.4 move 440 240\n0.6 release 440 240\n' >"$tmp/drag.events"
check drag 0 "$VIEW" --headless "$DATA/plane_drag.wrl" --events "$tmp/drag.events" --fps 10 \
  --frames 0:10 --out "$tmp/drag_%d.png" --quiet
read -r _ _ _ x0 < <(png_probe "$tmp/drag_0.png")
read -r _ _ _ x1 < <(png_probe "$tmp/drag_10.png")
expect drag-moves-right arith "x1 - x0 > 100 && x1 - x0 < 140"

# TouchSensor -> Script -> Material: one click blue, two clicks red again; print() reaches stderr.
check script-one 0 "$VIEW" --headless "$DATA/script_touch.wrl" --events "$tmp/click.events" \
  --fps 10 --frames 10:10 --out "$tmp/script1.png"
expect script-prints grep -q "hanim-view: script: clicks 1" "$tmp/out"
read -r r4 g4 b4 _ < <(png_probe "$tmp/script1.png")
expect script-one-blue arith "b4 > 100 && r4 < 20"
printf '0.5 press 320 240\n0.6 release 320 240\n0.8 press 320 240\n0.9 release 320 240\n' >"$tmp/two.events"
check script-two 0 "$VIEW" --headless "$DATA/script_touch.wrl" --events "$tmp/two.events" \
  --fps 10 --frames 10:10 --out "$tmp/script2.png" --quiet
read -r r5 g5 b5 _ < <(png_probe "$tmp/script2.png")
expect script-two-red arith "r5 > 100 && b5 < 20"

# Bindings and nodes a Script made, by time alone: the second Background bound at 1 s (green
# sky), the red Fog and the headlight's NavigationInfo at 1 s, createVrmlFromString's sphere
# added at 1 s (green from its own Script's initialize(), blue from 2 s) and removed at 3 s.
colour_count() { python3 "$(dirname "${BASH_SOURCE[0]}")/png_tool.py" colour "$@" | cut -d' ' -f1; }
check bind-bg 0 "$VIEW" --headless "$DATA/bind_background_timed.wrl" --fps 10 --frames 5:35 \
  --out "$tmp/bg_%d.png" --quiet
expect bind-bg-red-at-load arith "$(colour_count "$tmp/bg_5.png" 255 0 0 2) > 50000"
expect bind-bg-green-bound arith "$(colour_count "$tmp/bg_15.png" 0 255 0 2) > 50000"
expect bind-bg-blue-sky arith "$(colour_count "$tmp/bg_25.png" 0 0 255 2) > 50000"
expect bind-bg-red-unbound arith "$(colour_count "$tmp/bg_35.png" 255 0 0 2) > 50000"
check bind-fog 0 "$VIEW" --headless "$DATA/bind_fog_headlight_timed.wrl" --fps 10 --frames 5:15 \
  --out "$tmp/fog_%d.png" --quiet
expect bind-fog-white-box arith "$(colour_count "$tmp/fog_5.png" 255 255 255 2) > 5000"
expect bind-fog-fogged-box arith "$(colour_count "$tmp/fog_15.png" 255 255 255 2) == 0"
check create 0 "$VIEW" --headless "$DATA/create_children_timed.wrl" --fps 10 --frames 5:35 \
  --out "$tmp/made_%d.png" --quiet
expect create-none-before arith "$(colour_count "$tmp/made_5.png" 51 51 51 2) == 640 * 480"
expect create-green arith "$(colour_count "$tmp/made_15.png" 0 255 0 2) > 5000"
expect create-blue arith "$(colour_count "$tmp/made_25.png" 0 0 255 2) > 5000"
expect create-removed arith "$(colour_count "$tmp/made_35.png" 51 51 51 2) == 640 * 480"

# Anchor: a click on the red box follows its link to the green room (read through the resolver,
# under the world's directory); links outside that directory or to the network are refused with
# their runtime diagnostic, and the world goes on.
mkdir -p "$tmp/rooms"
anchor_world() {  # anchor_world FILE URL
  printf '#VRML V2.0 utf8\nViewpoint { position 0 0 6 }\nAnchor { url "%s" description "on"\n  children Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }\n    geometry Box { size 2 2 2 } } }\n' "$2" >"$1"
}
anchor_world "$tmp/rooms/red.wrl" green.wrl
printf '#VRML V2.0 utf8\nViewpoint { position 0 0 6 }\nShape { appearance Appearance { material Material { diffuseColor 0 1 0 } }\n  geometry Sphere { radius 1.5 } }\n' >"$tmp/rooms/green.wrl"
anchor_world "$tmp/rooms/out.wrl" ../outside.wrl
echo '#VRML V2.0 utf8' >"$tmp/outside.wrl"
anchor_world "$tmp/rooms/net.wrl" http://example.com/green.wrl
printf '0.5 press 160 120\n0.6 release 160 120\n' >"$tmp/anchor.events"
check anchor 0 "$VIEW" --headless "$tmp/rooms/red.wrl" --events "$tmp/anchor.events" \
  --size 320x240 --frames 0:10 --fps 10 --out "$tmp/anchor_%02d.png"
expect anchor-says grep -q "hanim-view: following the link to '.*/rooms/green.wrl'" "$tmp/out"
read -r r6 g6 b6 _ < <(png_probe "$tmp/anchor_05.png")
expect anchor-red-before arith "r6 > 100 && g6 < 20"
read -r r6 g6 b6 _ < <(png_probe "$tmp/anchor_07.png")
expect anchor-green-after arith "g6 > 100 && r6 < 20"
check anchor-outside 0 "$VIEW" --headless "$tmp/rooms/out.wrl" --events "$tmp/anchor.events" \
  --size 320x240 --frames 10:10 --fps 10 --out "$tmp/anchor_out.png"
expect anchor-outside-says grep -q "runtime: no url of a link could be read; the world stays as it is: Anchor at 3:1: '../outside.wrl': path is outside the allowed directories" "$tmp/out"
read -r r6 g6 b6 _ < <(png_probe "$tmp/anchor_out.png")
expect anchor-outside-stays arith "r6 > 100 && g6 < 20"
check anchor-net 0 "$VIEW" --headless "$tmp/rooms/net.wrl" --events "$tmp/anchor.events" \
  --size 320x240 --frames 10:10 --fps 10 --out "$tmp/anchor_net.png"
expect anchor-net-says grep -q "runtime: a link names network URLs only; worlds are loaded from local files only: Anchor at 3:1: 'http://example.com/green.wrl'" "$tmp/out"
# A link to "#Far" binds that Viewpoint of the same world: the view moves to the green sphere.
cat >"$tmp/rooms/views.wrl" <<'EOF'
#VRML V2.0 utf8
Viewpoint { position 0 0 6 description "near" }
DEF Far Viewpoint { position 20 0 6 description "the green one" }
Anchor { url "#Far" children Shape { appearance Appearance { material Material { diffuseColor 1 0 0 } }
  geometry Box { size 2 2 2 } } }
Transform { translation 20 0 0 children Shape {
  appearance Appearance { material Material { diffuseColor 0 1 0 } } geometry Sphere { radius 1.5 } } }
EOF
check anchor-viewpoint 0 "$VIEW" --headless "$tmp/rooms/views.wrl" --events "$tmp/anchor.events" \
  --size 320x240 --frames 0:10 --fps 10 --out "$tmp/views_%02d.png"
expect anchor-viewpoint-says grep -q 'hanim-view: Viewpoint "the green one" bound' "$tmp/out"
read -r r6 g6 b6 _ < <(png_probe "$tmp/views_05.png")
expect anchor-viewpoint-red-before arith "r6 > 100 && g6 < 20"
read -r r6 g6 b6 _ < <(png_probe "$tmp/views_07.png")
expect anchor-viewpoint-green-after arith "g6 > 100 && r6 < 20"
# A link to another world's "#Far": that world opens at that Viewpoint (its first shows red).
anchor_world "$tmp/rooms/to_far.wrl" "views.wrl#Far"
check anchor-world-viewpoint 0 "$VIEW" --headless "$tmp/rooms/to_far.wrl" --events \
  "$tmp/anchor.events" --size 320x240 --frames 10:10 --fps 10 --out "$tmp/to_far.png"
expect anchor-world-viewpoint-says grep -q "following the link to '.*/rooms/views.wrl' at Viewpoint Far" "$tmp/out"
read -r r6 g6 b6 _ < <(png_probe "$tmp/to_far.png")
expect anchor-world-viewpoint-green arith "g6 > 100 && r6 < 20"
echo hello >"$tmp/rooms/broken.wrl"
anchor_world "$tmp/rooms/to_broken.wrl" broken.wrl
check anchor-broken 0 "$VIEW" --headless "$tmp/rooms/to_broken.wrl" --events "$tmp/anchor.events" \
  --size 320x240 --frames 10:10 --fps 10 --out "$tmp/anchor_broken.png"
expect anchor-broken-says grep -q "rooms/broken.wrl:1:1: error: missing or malformed '#VRML V2.0 utf8' header" "$tmp/out"

# Nancy: her HUD's Walk button (at 160 262 in a 400x300 view from her first Viewpoint), pressed
# at 0.95 s and released at 1.0 s: touchTime 1.0 starts Walk_Time.
nancy="${HANIM_CORPUS:-}/wrl/nancy_h-anim.wrl"
if [[ ! -f $nancy ]] || ! command -v view3dscene >/dev/null || ! command -v xvfb-run >/dev/null; then
  if [[ ${HANIM_REQUIRE_CORPUS:-0} == 1 ]]; then
    echo "FAIL nancy: needs \$HANIM_CORPUS/wrl/nancy_h-anim.wrl, view3dscene and xvfb-run"
    fails=$((fails+1))
  else
    echo "note: Nancy's click left out (no corpus, view3dscene or xvfb-run)"
  fi
else
  printf '0.9 move 160 262\n0.95 press 160 262\n1.0 release 160 262\n' >"$tmp/walk.events"
  check nancy-click 0 "$VIEW" --headless "$nancy" --events "$tmp/walk.events" --size 400x300 \
    --fps 2 --frames 0:6 --out "$tmp/nancy_%d.png" --quiet
  check nancy-still 0 "$VIEW" --headless "$nancy" --size 400x300 --fps 2 --frames 0:6 \
    --out "$tmp/still_%d.png" --quiet
  # Before the click she stands; after it she walks; without it she stands on.
  read -r iou_before _ < <("$IOU" "$tmp/nancy_1.png" "$tmp/nancy_0.png")
  read -r iou_walked _ < <("$IOU" "$tmp/nancy_6.png" "$tmp/still_6.png")
  expect nancy-stands-before-click python3 -c "import sys; sys.exit(not $iou_before >= 0.999)"
  expect nancy-walks-after-click python3 -c "import sys; sys.exit(not $iou_walked < 0.95)"
  # view3dscene on a copy with Walk_Time's startTime 1 (the click's time), at 2 s and 3 s.
  python3 - "$nancy" "$tmp/nancy_walk.wrl" <<'EOF'
import sys
text = open(sys.argv[1], encoding="latin-1").read()
a = text.index("DEF Walk_Time TimeSensor")
b = text.index("}", a)
body = text[a:b].replace("startTime -1", "startTime 1")
assert "startTime 1" in body
open(sys.argv[2], "w", encoding="latin-1").write(text[:a] + body + text[b:])
EOF
  timeout -k 5 300 xvfb-run -a -n $((100 + RANDOM % 4000)) -s '-screen 0 1024x768x24' \
    view3dscene "$tmp/nancy_walk.wrl" --geometry 400x300 --no-sound \
    --screenshot 2 "$tmp/v3d_2.png" --screenshot 3 "$tmp/v3d_3.png" >"$tmp/v3d.log" 2>&1
  for t in 2 3; do
    f=$((t * 2))
    if [[ ! -f $tmp/v3d_$t.png ]]; then
      echo "FAIL nancy-view3dscene-$t: no picture"; sed 's/^/  | /' "$tmp/v3d.log" | head; fails=$((fails+1))
      continue
    fi
    read -r v both ours theirs < <("$IOU" "$tmp/nancy_$f.png" "$tmp/v3d_$t.png")
    echo "nancy $((t - 1)) s after the click: IoU $v beside view3dscene ($both both, $ours only ours, $theirs only view3dscene)"
    expect "nancy-agrees-at-$t" python3 -c "import sys; sys.exit(not $v >= 0.9)"
  done
fi

# Dork (corpus/wrl/dork-proto.wrl): a click on his nose (its TouchSensor, at 200 83), released at
# 0.2 s, starts hanim_wave_time; his wave 0.5 s and 1 s later agrees with view3dscene's on a copy
# whose hanim_wave_time has startTime 0.2 in the file, and the frames match silhouette goldens
# (tests/golden/corpus_dork_wave_fNN_silhouette_400x300.png; HANIM_UPDATE_GOLDEN=1 rewrites).
dork="${HANIM_CORPUS:-}/wrl/dork-proto.wrl"
if [[ -f $dork ]] && command -v view3dscene >/dev/null && command -v xvfb-run >/dev/null; then
  printf '0.1 press 200 83\n0.2 release 200 83\n' >"$tmp/nose.events"
  check dork-click 0 "$VIEW" --headless "$dork" --events "$tmp/nose.events" --size 400x300 \
    --fps 10 --frames 0:12 --out "$tmp/dork_%d.png" --quiet
  read -r iou_waved _ < <("$IOU" "$tmp/dork_7.png" "$tmp/dork_0.png")
  expect dork-waves python3 -c "import sys; sys.exit(not $iou_waved < 0.95)"
  # Golden frames of the wave (silhouettes): before the click, 0.5 s and 1 s after it.
  for f in 0 7 12; do golden "corpus_dork_wave_f$(printf %02d "$f")_silhouette_400x300" "$tmp/dork_$f.png"; done
  python3 - "$dork" "$tmp/dork_wave.wrl" <<'EOF2'
import sys
text = open(sys.argv[1], encoding="latin-1").read()
a = text.index("DEF hanim_wave_time TimeSensor")
b = text.index("}", a)
body = text[a:b].replace("startTime -1", "startTime 0.2")
assert "startTime 0.2" in body
open(sys.argv[2], "w", encoding="latin-1").write(text[:a] + body + text[b:])
EOF2
  timeout -k 5 300 xvfb-run -a -n $((100 + RANDOM % 4000)) -s '-screen 0 1024x768x24' \
    view3dscene "$tmp/dork_wave.wrl" --geometry 400x300 --no-sound \
    --screenshot 0.7 "$tmp/v3d_dork_07.png" --screenshot 1.2 "$tmp/v3d_dork_12.png" \
    >"$tmp/v3d_dork.log" 2>&1
  for pair in 07:0.5 12:1.0; do
    f=${pair%:*} after=${pair#*:}
    if [[ ! -f $tmp/v3d_dork_$f.png ]]; then
      echo "FAIL dork-view3dscene-$f: no picture"; fails=$((fails+1)); continue
    fi
    read -r v both ours theirs < <("$IOU" "$tmp/dork_$((10#$f)).png" "$tmp/v3d_dork_$f.png")
    echo "dork $after s after the click: IoU $v beside view3dscene ($both both, $ours only ours, $theirs only view3dscene)"
    expect "dork-agrees-$f" python3 -c "import sys; sys.exit(not $v >= 0.9)"
  done
elif [[ ${HANIM_REQUIRE_CORPUS:-0} == 1 ]]; then
  echo "FAIL dork: needs \$HANIM_CORPUS/wrl/dork-proto.wrl, view3dscene and xvfb-run"; fails=$((fails+1))
fi

# The same click in a window under Xvfb, sent as X events (xdotool): 1.5 s after it she walks
# (wall clock, so only "she moved" is checked), and without it she stands as headless draws her.
# Then the red room's Anchor: its description in the title under the pointer, a click follows it.
if [[ -f $nancy ]] && command -v xdotool >/dev/null && command -v xvfb-run >/dev/null; then
  cat >"$tmp/input.sh" <<'INPUT'
set -u
view=$1 nancy=$2 out=$3
run() {  # run SCREENSHOT CLICK: the window, a click on Walk (or none), q 1.5 s later
  # In the ASan build the window's X11/GLX libraries leak where LeakSanitizer cannot name them
  # (why scripts/sanitize.sh leaves app.hanim_view_window out): leak checks off for it alone.
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    "$view" "$nancy" --size 400x300 --samples 1 --quiet --screenshot "$1" 2>>"$out/window.err" &
  local pid=$! wid
  wid=$(timeout 30 xdotool search --sync --onlyvisible --pid "$pid" | head -1)
  [[ -n "$wid" ]] || { echo "no window"; kill "$pid"; return 1; }
  sleep 1
  xdotool mousemove --window "$wid" 160 262
  sleep 0.3
  [[ $2 == 1 ]] && xdotool click 1
  sleep 1.5
  xdotool key --window "$wid" q
  wait "$pid"
}
run "$out/window_walk.png" 1 && run "$out/window_still.png" 0 || exit 1
# An Anchor: its description in the title while the pointer is over it, and a click follows it.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
  "$view" "$4" --size 320x240 --samples 1 --screenshot "$out/window_anchor.png" \
  2>>"$out/window.err" &
pid=$!
wid=$(timeout 30 xdotool search --sync --onlyvisible --pid "$pid" | head -1)
[[ -n "$wid" ]] || { echo "no window"; kill "$pid"; exit 1; }
sleep 1
xdotool mousemove --window "$wid" 160 120
sleep 0.5
xdotool getwindowname "$wid" >"$out/title.txt"
xdotool click 1
sleep 1
xdotool key --window "$wid" q
wait "$pid"
INPUT
  if timeout 180 xvfb-run -a -n $((100 + RANDOM % 4000)) -s '-screen 0 800x600x24' \
      bash "$tmp/input.sh" "$VIEW" "$nancy" "$tmp" "$tmp/rooms/red.wrl" >"$tmp/input.log" 2>&1; then
    read -r w_moved _ < <("$IOU" "$tmp/window_walk.png" "$tmp/window_still.png")
    read -r w_still _ < <("$IOU" "$tmp/window_still.png" "$tmp/still_0.png")
    echo "window: walking beside standing IoU $w_moved; standing beside headless $w_still"
    expect window-click-walks python3 -c "import sys; sys.exit(not $w_moved < 0.95)"
    expect window-still-stands python3 -c "import sys; sys.exit(not $w_still >= 0.99)"
    expect window-anchor-title grep -q "link: on\$" "$tmp/title.txt"
    expect window-anchor-followed grep -q "following the link to '.*/rooms/green.wrl'" "$tmp/window.err"
    read -r r7 g7 b7 _ < <(png_probe "$tmp/window_anchor.png")
    expect window-anchor-green arith "g7 > 100 && r7 < 20"
  else
    echo "FAIL window: the input run"; sed 's/^/  | /' "$tmp/input.log" "$tmp/window.err" | head -20
    fails=$((fails+1))
  fi
elif [[ ${HANIM_REQUIRE_CORPUS:-0} == 1 ]]; then
  echo "FAIL window: needs Nancy, xdotool and xvfb-run"; fails=$((fails+1))
fi

echo "hanim_view_events_test: $passes passed, $fails failed"
[[ $fails -eq 0 ]]
