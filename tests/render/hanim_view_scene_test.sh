#!/usr/bin/env bash
# hanim-view playing a scene (a stream of several characters, format version 5) on the several
# humanoids of samples/scene.wrl, each the one its info entry hanim-stream-character=N names:
# goldens at two times, each figure moving by its own clip, the mapping honoured, bad mappings
# reported, and `hanim pack --world` / `hanim serve --scene --world` checking the world.
# Environment: VIEW, HANIM, COMPARE, SAMPLES, GOLDEN (as hanim_view_test.sh). HANIM_UPDATE_GOLDEN=1
# rewrites the goldens this script compares with.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/view_test_lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
world="$SAMPLES/scene.wrl"
clips=("$SAMPLES/march.bvh" "$SAMPLES/wave.bvh" "$SAMPLES/squat.bvh")

check pack 0 "$HANIM" pack --world "$world" "${clips[@]}" --representation raw -o "$tmp/scene"
expect pack-three grep -q '3 characters' "$tmp/out"
scene="$tmp/scene/raw.hms"

# Two times of one run: frame 0 and frame 20 (0.67 s: the squat three quarters down, the march
# past half its 1.1 s cycle, the wave's arm at the other side of its sway).
check frames 0 "$VIEW" --headless "$world" "$scene" --size 320x200 --frames 0:20 --out "$tmp/s_%02d.png"
expect playing-note grep -q 'stream of 3 characters, on 3 humanoids' "$tmp/out"
golden() {
  if [[ "${HANIM_UPDATE_GOLDEN:-}" == 1 ]]; then cp "$2" "$GOLDEN/$1.png"; echo "rewrote $GOLDEN/$1.png"; return; fi
  check "golden-$1" 0 "$COMPARE" "$2" "$GOLDEN/$1.png" 1.0 0.002 40
}
golden scene_f00_320x200 "$tmp/s_00.png"
golden scene_f20_320x200 "$tmp/s_20.png"

# Each figure moves: the pixels that change between the two times, counted in the left, middle
# and right thirds of the picture (marcher, waver, squatter), are many in each.
thirds() {  # thirds A B: "L M R", changed pixels per third
  python3 - "$png" "$1" "$2" <<'PY'
import importlib.util, sys
spec = importlib.util.spec_from_file_location("png_tool", sys.argv[1]); t = importlib.util.module_from_spec(spec); spec.loader.exec_module(t)
a, b = t.load(sys.argv[2]), t.load(sys.argv[3])
w = len(a[0]); n = [0, 0, 0]
for ra, rb in zip(a, b):
    for x, (p, q) in enumerate(zip(ra, rb)):
        if max(abs(i - j) for i, j in zip(p, q)) > 16: n[min(2, 3 * x // w)] += 1
print(*n)
PY
}
read -r l m r <<<"$(thirds "$tmp/s_00.png" "$tmp/s_20.png")"
expect each-moves test "${l:-0}" -gt 100 -a "${m:-0}" -gt 100 -a "${r:-0}" -gt 100
echo "changed pixels per third, frame 0 -> 20: $l $m $r"

# --skeleton draws every playing humanoid's skeleton, not only the first's (the waver, in the
# middle): over frame 0 it changes pixels in each third.
check skeleton-all 0 "$VIEW" --headless "$world" "$scene" --size 320x200 --frames 0:0 --skeleton --out "$tmp/k_%02d.png"
read -r l m r <<<"$(thirds "$tmp/s_00.png" "$tmp/k_00.png")"
expect skeleton-each test "${l:-0}" -gt 50 -a "${m:-0}" -gt 50 -a "${r:-0}" -gt 50
echo "skeleton pixels per third, frame 0: $l $m $r"

# --follow keeps pace with the playing humanoids (their mean travel): with the walk as character
# 0 (the marcher, not the first humanoid, whose wave stays put) the camera moves.
check pack-walk 0 "$HANIM" pack --world "$world" "$SAMPLES/walk.bvh" "${clips[@]:1}" --representation raw -o "$tmp/walk"
check follow-off 0 "$VIEW" --headless "$world" "$tmp/walk/raw.hms" --size 320x200 --frames 40:40 --out "$tmp/w_%02d.png"
check follow-on 0 "$VIEW" --headless "$world" "$tmp/walk/raw.hms" --size 320x200 --frames 40:40 --follow --out "$tmp/f_%02d.png"
check follow-moves 1 "$COMPARE" "$tmp/w_40.png" "$tmp/f_40.png" 0 0 0
# At frame 0 nobody has travelled: the same picture.
check follow-still 0 "$VIEW" --headless "$world" "$tmp/walk/raw.hms" --size 320x200 --frames 0:0 --follow --out "$tmp/g_%02d.png"
check follow-off-0 0 "$VIEW" --headless "$world" "$tmp/walk/raw.hms" --size 320x200 --frames 0:0 --out "$tmp/h_%02d.png"
check follow-still-same 0 "$COMPARE" "$tmp/g_00.png" "$tmp/h_00.png" 0 0 0

# The stream of character 1 alone (the wave, packed by itself as a scene's character 0 would not
# be): on a world whose entries are gone, file order rules and humanoid 0 (the middle figure)
# plays character 0. With the entries, character 0 is the marcher on the left: the middle one
# stands still and the left one moves.
check pack-one 0 "$HANIM" pack "$SAMPLES/wave.bvh" --representation raw -o "$tmp/one"
check one-entries 0 "$VIEW" --headless "$world" "$tmp/one/raw.hms" --size 320x200 --frames 0:20 --out "$tmp/e_%02d.png"
read -r l m r <<<"$(thirds "$tmp/e_00.png" "$tmp/e_20.png")"
expect one-left-only test "${l:-0}" -gt 100 -a "${m:-1}" -eq 0 -a "${r:-1}" -eq 0
expect one-notes grep -q 'humanoid names a character the stream does not have' "$tmp/out"
sed 's/hanim-stream-character=/unused=/' "$world" >"$tmp/plain.wrl"
check one-file-order 0 "$VIEW" --headless "$tmp/plain.wrl" "$tmp/one/raw.hms" --size 320x200 --frames 0:20 --out "$tmp/p_%02d.png"
read -r l m r <<<"$(thirds "$tmp/p_00.png" "$tmp/p_20.png")"
expect one-middle-only test "${l:-1}" -eq 0 -a "${m:-0}" -gt 100 -a "${r:-1}" -eq 0

# A motion file is character 0: on the scene world, the marcher (left) plays it.
check bvh-character-0 0 "$VIEW" --headless "$world" "$SAMPLES/wave.bvh" --size 320x200 --frames 0:20 --out "$tmp/v_%02d.png"
read -r l m r <<<"$(thirds "$tmp/v_00.png" "$tmp/v_20.png")"
expect bvh-left-only test "${l:-0}" -gt 100 -a "${m:-1}" -eq 0 -a "${r:-1}" -eq 0

# The scene on that world: file order gives the middle figure character 0 (the march), so the
# picture at frame 20 is not the entries' one.
check scene-file-order 0 "$VIEW" --headless "$tmp/plain.wrl" "$scene" --size 320x200 --frames 20:20 --out "$tmp/q_%02d.png"
check file-order-differs 1 "$COMPARE" "$tmp/s_20.png" "$tmp/q_20.png" 0 0 0

# Bad mappings: reported with the world's line, the rest plays.
sed '0,/hanim-stream-character=1/s//hanim-stream-character=one/' "$world" >"$tmp/bad.wrl"
check bad-entry 0 "$VIEW" --headless "$tmp/bad.wrl" "$scene" --size 160x100 --out "$tmp/b.png"
expect bad-entry-message grep -q 'bad.wrl:[0-9]*:[0-9]*: error: hanim-stream-character= needs a character number 0..254' "$tmp/out"
expect bad-entry-unplayed grep -q "no humanoid plays this character; it is not seen: character 1" "$tmp/out"
sed '0,/hanim-stream-character=1"/s//hanim-stream-character=1" "hanim-stream-character=2"/' "$world" >"$tmp/two.wrl"
check two-characters 0 "$VIEW" --headless "$tmp/two.wrl" "$scene" --size 160x100 --out "$tmp/b.png"
expect two-characters-message grep -q "humanoid names two characters; the first is kept: humanoid 'waver', characters 1 and 2" "$tmp/out"
# A BVH rig's joint names on the figures: no humanoid can play, the view refuses the motion.
printf 'HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 10 0\n\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 90 0 0 0 0\n0 90 0 0 10 0\n' >"$tmp/hips.bvh"
check pack-hips 0 "$HANIM" pack "$tmp/hips.bvh" "$tmp/hips.bvh" --representation raw -o "$tmp/hips"
check hips-mismatch 1 "$VIEW" --headless "$world" "$tmp/hips/raw.hms" --size 160x100 --out "$tmp/b.png"
expect hips-message grep -q "the character's channels do not fit the humanoid's joints: humanoid 'marcher', character 0 has no joint 'HumanoidRoot'" "$tmp/out"

# The CLI checks the world against the scene before writing or serving.
check pack-bad-world 1 "$HANIM" pack --world "$tmp/two.wrl" "${clips[@]}" --representation raw -o "$tmp/no"
expect pack-bad-world-message grep -q 'humanoid names two characters' "$tmp/out"
expect pack-bad-world-nothing test ! -e "$tmp/no/manifest.json"
check pack-hips-world 1 "$HANIM" pack --world "$world" "$tmp/hips.bvh" "$tmp/hips.bvh" --representation raw -o "$tmp/no"
check pack-few-clips 0 "$HANIM" pack --world "$world" "${clips[@]:0:2}" --representation raw -o "$tmp/two"
expect pack-few-clips-warning grep -q "warning: humanoid names a character the stream does not have; it stands still: humanoid 'squatter', character 2 of a stream of 2" "$tmp/out"
check serve-bad-world 1 timeout 60 "$HANIM" serve --port 0 --scene --world "$tmp/two.wrl" "${clips[@]}"
expect serve-bad-world-message grep -q 'humanoid names two characters' "$tmp/out"
check serve-world-needs-scene 2 "$HANIM" serve --port 0 --world "$world" "${clips[@]}"

# A scene from `hanim serve --scene`, as a stream URL: the same frames as the file.
"$HANIM" serve --port 0 --duration 2 --scene --world "$world" "${clips[@]}" >"$tmp/serve.out" 2>"$tmp/serve.err" &
serve_pid=$!
for _ in $(seq 1 300); do grep -q serving "$tmp/serve.out" 2>/dev/null && break; sleep 0.1; done
base=$(sed -n 's|^serving \(http://[0-9.:]*\)/streams$|\1|p' "$tmp/serve.out")
expect serve-started test -n "$base"
check url-scene 0 "$VIEW" --headless "$world" "$base/streams/march-scene/raw" --size 320x200 --frames 20:20 --out "$tmp/u_%02d.png"
expect url-scene-note grep -q "march-scene/raw (stream of 3 characters, on 3 humanoids)" "$tmp/out"
check url-equals-file 0 "$COMPARE" "$tmp/s_20.png" "$tmp/u_20.png" 0 0 0
# The manifest: the client's choice of representation (all characters together); every figure
# still moves.
check url-manifest 0 "$VIEW" --headless "$world" "$base/streams/march-scene/manifest.json" --size 320x200 --frames 0:20 --out "$tmp/m_%02d.png"
read -r l m r <<<"$(thirds "$tmp/m_00.png" "$tmp/m_20.png")"
expect url-manifest-each-moves test "${l:-0}" -gt 100 -a "${m:-0}" -gt 100 -a "${r:-0}" -gt 100
kill "$serve_pid"; wait "$serve_pid" 2>/dev/null

# A stream whose character 1 (the waver, in the middle) is defined only after its third block
# (FORMAT.md 4.3: definitions may be sent mid-stream), served as a stored .hms: the server passes
# the definition on where it is, and the waver plays from frame 90 (its first block), holding its
# first frame before, while the others play from the start.
python3 "$(dirname "${BASH_SOURCE[0]}")/../support/late_definition.py" "$scene" "$tmp/late.hms" --after 3 \
  || { echo "FAIL: late_definition.py"; exit 1; }
"$HANIM" serve --port 0 "$tmp/late.hms" >"$tmp/serve.out" 2>"$tmp/serve.err" &
serve_pid=$!
for _ in $(seq 1 300); do grep -q serving "$tmp/serve.out" 2>/dev/null && break; sleep 0.1; done
base=$(sed -n 's|^serving \(http://[0-9.:]*\)/streams$|\1|p' "$tmp/serve.out")
expect late-serve-started test -n "$base"
check late-early 0 "$VIEW" --headless "$world" "$base/streams/late/hms" --size 320x200 --frames 0:20 --out "$tmp/late_%03d.png"
# Frames 0:20 wait for frame 20 only: whether block 3's definition had come by then is the
# client's pace (under a sanitizer often not), so the waver may or may not be mapped yet.
expect late-note-early grep -Eq "late/hms \(stream of 3 characters, on [23] humanoids\)" "$tmp/out"
read -r l m r <<<"$(thirds "$tmp/late_000.png" "$tmp/late_020.png")"
expect late-waver-waits test "${l:-0}" -gt 100 -a "${m:-1}" -eq 0 -a "${r:-0}" -gt 100
check late-later 0 "$VIEW" --headless "$world" "$base/streams/late/hms" --size 320x200 --frames 95:115 --out "$tmp/late_%03d.png"
# Frame 115 waited for comes after the definition (before frame 90): all three mapped.
expect late-note grep -q "late/hms (stream of 3 characters, on 3 humanoids)" "$tmp/out"
read -r l m r <<<"$(thirds "$tmp/late_095.png" "$tmp/late_115.png")"
expect late-waver-plays test "${m:-0}" -gt 100
echo "late definition: changed pixels per third, frame 95 -> 115: $l $m $r"
kill "$serve_pid"; wait "$serve_pid" 2>/dev/null

echo "hanim-view scene: $passes passed, $fails failed"
[[ $fails -eq 0 ]]
