#!/usr/bin/env bash
# The `hanim` command as a user meets it: help, exit codes, text and JSON output.
# Environment: HANIM (the binary), DATA (tests/data), SAMPLES (samples/).
set -u
fails=0; passes=0
check() {  # check NAME EXPECTED_STATUS COMMAND...
  local name=$1 want=$2; shift 2
  "$@" >/tmp/hanim_cli_out.$$ 2>&1; local got=$?
  if [[ $got -eq $want ]]; then passes=$((passes+1)); else
    echo "FAIL $name: exit $got, wanted $want"; sed 's/^/  | /' /tmp/hanim_cli_out.$$ | head -20; fails=$((fails+1)); fi
}
expect_output() {  # expect_output NAME PATTERN COMMAND...
  local name=$1 pattern=$2; shift 2
  if "$@" 2>&1 | grep -Eq -- "$pattern"; then passes=$((passes+1)); else
    echo "FAIL $name: output lacks /$pattern/"; "$@" 2>&1 | head -20 | sed 's/^/  | /'; fails=$((fails+1)); fi
}
tmp=$(mktemp -d); trap 'rm -rf "$tmp" /tmp/hanim_cli_out.$$' EXIT

check help 0 "$HANIM" --help
check no-args 2 "$HANIM"
check unknown-command 2 "$HANIM" frobnicate
expect_output unknown-command-named "^hanim: unknown command .frobnicate." "$HANIM" frobnicate
check parse-help 0 "$HANIM" parse --help
check parse-no-file 2 "$HANIM" parse
check parse-bad-option 2 "$HANIM" parse --bogus x.wrl
check sample-loads 0 "$HANIM" parse "$SAMPLES/figure.wrl"
expect_output sample-joints 'Joint +PROTO, used 17 time' "$HANIM" parse "$SAMPLES/figure.wrl"
check missing-file 1 "$HANIM" parse "$tmp/none.wrl"
expect_output missing-file-message 'none.wrl: error: cannot read file' "$HANIM" parse "$tmp/none.wrl"
# A FIFO or a device given as the world is refused at once: never waited on or read (issue 13).
mkfifo "$tmp/pipe.wrl"
check parse-fifo 1 timeout 10 "$HANIM" parse "$tmp/pipe.wrl"
expect_output parse-fifo-message 'pipe.wrl: error: not a regular file: .*/pipe.wrl is a FIFO' \
  timeout 10 "$HANIM" parse "$tmp/pipe.wrl"
check parse-device 1 timeout 10 "$HANIM" parse /dev/zero
expect_output parse-device-message '^/dev/zero: error: not a regular file: /dev/zero is a character device' \
  timeout 10 "$HANIM" parse /dev/zero

# Stream and motion files too (core::read_regular_file): a FIFO is refused, not waited on.
mkfifo "$tmp/pipe.hms" "$tmp/pipe.bvh"
check inspect-fifo 1 timeout 10 "$HANIM" inspect "$tmp/pipe.hms"
expect_output inspect-fifo-message 'pipe.hms: error: cannot read file: is a FIFO' \
  timeout 10 "$HANIM" inspect "$tmp/pipe.hms"
check encode-fifo 1 timeout 10 "$HANIM" encode "$tmp/pipe.bvh" -o "$tmp/out.hms"

printf '#VRML V2.0 utf8\nGroup {\n  children [ Bogus { } Shape { } ]\n}\n' >"$tmp/bad.wrl"
check bad-world 1 "$HANIM" parse "$tmp/bad.wrl"
expect_output bad-world-position 'bad.wrl:3:14: error: unknown node type: Bogus' "$HANIM" parse "$tmp/bad.wrl"

# JSON: one object with the documented keys, parseable by python's json module.
"$HANIM" parse --json "$tmp/bad.wrl" >"$tmp/bad.json"; status=$?
if [[ $status -eq 1 ]] && python3 - "$tmp/bad.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert set(["diagnostics", "node_count", "humanoids"]) <= set(d), d.keys()
diag = d["diagnostics"][0]
assert diag == {"severity": "error", "code": "unknown-node-type", "file": diag["file"], "line": 3,
                "column": 14, "message": "unknown node type: Bogus"}, diag
assert diag["file"].endswith("bad.wrl")
assert d["node_count"] == 2 and d["loaded"] is False, d
PY
then passes=$((passes+1)); else echo "FAIL json output"; cat "$tmp/bad.json"; fails=$((fails+1)); fi

# The sample humanoid is found, with its joints in order.
"$HANIM" parse --json "$SAMPLES/figure.wrl" >"$tmp/fig.json"
if python3 - "$tmp/fig.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
h = d["humanoids"]
assert len(h) == 1 and h[0]["name"] == "figure" and h[0]["version"] == "1.0", h
assert h[0]["joints"][:3] == ["HumanoidRoot", "sacroiliac", "l_hip"] and len(h[0]["joints"]) == 17, h
assert d["loaded"] is True and d["diagnostics"] == []
PY
then passes=$((passes+1)); else echo "FAIL humanoid json"; cat "$tmp/fig.json"; fails=$((fails+1)); fi

# --write gives a world that loads again with the same summary.
check write 0 "$HANIM" parse "$SAMPLES/figure.wrl" --write "$tmp/copy.wrl"
a=$("$HANIM" parse "$SAMPLES/figure.wrl" | tail -n +2); b=$("$HANIM" parse "$tmp/copy.wrl" | tail -n +2)
if [[ "$a" == "$b" ]]; then passes=$((passes+1)); else echo "FAIL write round trip"; fails=$((fails+1)); fi

# hanim motion: BVH and VRML motion, retargeting, BVH out.
check motion-help 0 "$HANIM" motion --help
check motion-no-file 2 "$HANIM" motion
check motion-bad-fps 2 "$HANIM" motion "$SAMPLES/walk.bvh" --fps zero
check motion-missing 1 "$HANIM" motion "$tmp/none.bvh"
expect_output motion-walk '240 frames at 30.000 fps' "$HANIM" motion "$SAMPLES/walk.bvh"
expect_output motion-onto 'rig same, scale 1.00000, 0 BVH joints unused' \
  "$HANIM" motion "$SAMPLES/walk.bvh" --on "$SAMPLES/figure.wrl"
check motion-no-animation 1 "$HANIM" motion "$SAMPLES/figure.wrl"
expect_output motion-no-animation-message 'no animation' "$HANIM" motion "$SAMPLES/figure.wrl"
check motion-write 0 "$HANIM" motion "$SAMPLES/walk.bvh" --write "$tmp/walk2.bvh"
expect_output motion-rewritten '17 joints, 240 frames' "$HANIM" motion "$tmp/walk2.bvh"
printf 'HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Qrotation\n}\n' >"$tmp/bad.bvh"
check motion-bad-bvh 1 "$HANIM" motion "$tmp/bad.bvh"
expect_output motion-bad-bvh-line 'bad.bvh:5:' "$HANIM" motion "$tmp/bad.bvh"
"$HANIM" motion --json "$SAMPLES/walk.bvh" --on "$SAMPLES/figure.wrl" >"$tmp/m.json"
if python3 - "$tmp/m.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["ok"] is True and d["kind"] == "bvh" and d["joints"] == 17 and d["frames"] == 240, d
assert d["mapping"]["rig"] == "same" and d["mapping"]["unused"] == [], d
PY
then passes=$((passes+1)); else echo "FAIL motion json"; cat "$tmp/m.json"; fails=$((fails+1)); fi

# hanim eval: same file -> zero error; usage errors.
check eval-help 0 "$HANIM" eval --help
check eval-one-file 2 "$HANIM" eval "$SAMPLES/walk.bvh"
check eval-bad-up 2 "$HANIM" eval "$SAMPLES/walk.bvh" "$SAMPLES/walk.bvh" --up w
expect_output eval-zero 'position \(mm\) +0\.0000 +0\.0000 +0\.0000' "$HANIM" eval "$SAMPLES/walk.bvh" "$SAMPLES/walk.bvh"
# Through a float clip and back: within float precision (9.6 m of travel: ~1 um).
expect_output eval-rewritten 'position \(mm\) +0\.000[0-9]' "$HANIM" eval "$SAMPLES/walk.bvh" "$tmp/walk2.bvh"
check eval-topology 1 "$HANIM" eval "$SAMPLES/walk.bvh" "$DATA/bvh/bvh-frame-count-mismatch.bvh"

# Bad usage, every command: an unknown option, an option missing its value, a malformed number
# (commands that take numbers) exit 2 with one line on stderr, nothing on stdout, naming the
# option.
bad_usage() {  # bad_usage NAME OPTION COMMAND...
  local name=$1 option=$2; shift 2
  "$@" >"$tmp/usage.out" 2>"$tmp/usage.err"; local got=$?
  local lines; lines=$(wc -l <"$tmp/usage.err")
  if [[ $got -eq 2 && $lines -eq 1 && ! -s "$tmp/usage.out" ]] && grep -qF -- "$option" "$tmp/usage.err"; then
    passes=$((passes+1))
  else
    echo "FAIL usage $name: exit $got (wanted 2), $lines stderr line(s) (wanted 1 naming '$option')"
    sed 's/^/  | err: /' "$tmp/usage.err" | head -5; sed 's/^/  | out: /' "$tmp/usage.out" | head -5
    fails=$((fails+1))
  fi
}
walk=$SAMPLES/walk.bvh fig=$SAMPLES/figure.wrl
for cmd in parse motion eval encode decode inspect serve play pack plan; do
  check "$cmd-help" 0 "$HANIM" "$cmd" --help
  expect_output "$cmd-help-text" "^usage: hanim $cmd" "$HANIM" "$cmd" --help
  expect_output "$cmd-help-exit" '^exit status: 0' "$HANIM" "$cmd" --help
done
bad_usage parse-unknown --bogus "$HANIM" parse "$fig" --bogus
bad_usage parse-missing --write "$HANIM" parse "$fig" --write
bad_usage parse-allow-missing --allow "$HANIM" parse "$fig" --allow
bad_usage parse-no-world WORLD "$HANIM" parse
bad_usage parse-two-worlds "$fig" "$HANIM" parse "$fig" "$fig"
bad_usage motion-unknown --bogus "$HANIM" motion "$walk" --bogus
bad_usage motion-missing --fps "$HANIM" motion "$walk" --fps
bad_usage motion-malformed --fps "$HANIM" motion "$walk" --fps zero
bad_usage motion-range --fps "$HANIM" motion "$walk" --fps 2000
bad_usage motion-on-missing --on "$HANIM" motion "$walk" --on
bad_usage eval-unknown --bogus "$HANIM" eval "$walk" "$walk" --bogus
bad_usage eval-missing --height "$HANIM" eval "$walk" "$walk" --height
bad_usage eval-malformed --height "$HANIM" eval "$walk" "$walk" --height 1,75
bad_usage eval-negative --scale "$HANIM" eval "$walk" "$walk" --scale -1
bad_usage eval-up --up "$HANIM" eval "$walk" "$walk" --up w
bad_usage eval-one-file DECODED "$HANIM" eval "$walk"
bad_usage encode-unknown --bogus "$HANIM" encode "$walk" -o "$tmp/x.hms" --bogus
bad_usage encode-missing -o "$HANIM" encode "$walk" -o
bad_usage encode-no-output -o "$HANIM" encode "$walk"
bad_usage encode-malformed --fps "$HANIM" encode "$walk" -o "$tmp/x.hms" --fps 30fps
bad_usage encode-rate --rate "$HANIM" encode "$walk" -o "$tmp/x.hms" --rate -600
bad_usage encode-tolerance --tolerance-mm "$HANIM" encode "$walk" -o "$tmp/x.hms" --tolerance-mm ten
bad_usage encode-mode --mode "$HANIM" encode "$walk" -o "$tmp/x.hms" --mode paper99
bad_usage encode-keyed-only --mode "$HANIM" encode "$walk" -o "$tmp/x.hms" --mode raw --rate 600
bad_usage encode-block --block-seconds "$HANIM" encode "$walk" -o "$tmp/x.hms" --block-seconds 0
bad_usage encode-threads --threads "$HANIM" encode "$walk" -o "$tmp/x.hms" --tolerance-mm 5 --threads 0
# Keyed blocks on 1 and 3 threads: the same file; and not on a terminal, nothing on stderr.
"$HANIM" encode "$walk" -o "$tmp/t1.hms" --tolerance-mm 5 --threads 1 >/dev/null 2>"$tmp/t1.err"
"$HANIM" encode "$walk" -o "$tmp/t3.hms" --tolerance-mm 5 --threads 3 >/dev/null 2>"$tmp/t3.err"
if cmp -s "$tmp/t1.hms" "$tmp/t3.hms" && [[ -s "$tmp/t1.hms" && ! -s "$tmp/t1.err" && ! -s "$tmp/t3.err" ]]
then passes=$((passes+1)); else echo "FAIL encode-threads-same-bytes"; fails=$((fails+1)); fi
# A level skeleton (every OFFSET in the x-z plane) has no height to scale millimetres by: the
# keyed mode says so (it said only "invalid argument"); a paper mode still encodes it.
printf 'HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\nJOINT B\n{\nOFFSET 10 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 0 5\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n1 0 0 0 0 0 10 0 0\n' >"$tmp/level.bvh"
check encode-level-keyed 1 "$HANIM" encode "$tmp/level.bvh" -o "$tmp/level.hms" --tolerance-mm 1
expect_output encode-level-keyed-message 'level.bvh: the rest pose has no height along y' \
  "$HANIM" encode "$tmp/level.bvh" -o "$tmp/level.hms" --tolerance-mm 1
check encode-level-paper 0 "$HANIM" encode "$tmp/level.bvh" -o "$tmp/level.hms" --mode paper30
bad_usage decode-unknown --bogus "$HANIM" decode "$tmp/x.hms" --json --bogus
bad_usage decode-missing --skeleton "$HANIM" decode "$tmp/x.hms" -o "$tmp/x.bvh" --skeleton
bad_usage decode-no-skeleton --skeleton "$HANIM" decode "$tmp/x.hms" -o "$tmp/x.bvh"
bad_usage inspect-unknown --bogus "$HANIM" inspect "$tmp/x.hms" --bogus
bad_usage inspect-two "$tmp/y.hms" "$HANIM" inspect "$tmp/x.hms" "$tmp/y.hms"
bad_usage serve-unknown --bogus "$HANIM" serve "$walk" --bogus
bad_usage serve-missing --port "$HANIM" serve "$walk" --port
bad_usage serve-malformed --port "$HANIM" serve "$walk" --port 80.5
bad_usage serve-range --port "$HANIM" serve "$walk" --port 70000
bad_usage serve-clients --max-connections "$HANIM" serve "$walk" --max-connections many
# --max-clients is the old name of --max-connections: its errors name the option as it is now.
bad_usage serve-clients-alias --max-connections "$HANIM" serve "$walk" --max-clients many
bad_usage serve-per-address --max-per-address "$HANIM" serve "$walk" --max-per-address 0
bad_usage serve-read-timeout --read-timeout "$HANIM" serve "$walk" --read-timeout 0
bad_usage serve-idle-timeout --idle-timeout "$HANIM" serve "$walk" --idle-timeout x
bad_usage serve-head-bytes --max-head-bytes "$HANIM" serve "$walk" --max-head-bytes 10
bad_usage serve-headers --max-headers "$HANIM" serve "$walk" --max-headers 0
bad_usage serve-body-bytes --max-body-bytes "$HANIM" serve "$walk" --max-body-bytes -1
bad_usage serve-duration --duration "$HANIM" serve "$walk" --duration -3
bad_usage serve-stdin-name --stdin "$HANIM" serve --stdin ../x --skeleton "$walk"
bad_usage serve-stdin-skeleton --skeleton "$HANIM" serve --stdin live
bad_usage serve-nothing INPUT "$HANIM" serve
bad_usage play-unknown --bogus "$HANIM" play http://127.0.0.1:9/x --bogus
bad_usage play-missing --stats "$HANIM" play http://127.0.0.1:9/x --stats
bad_usage play-malformed --duration "$HANIM" play http://127.0.0.1:9/x --duration 1s
bad_usage play-bps --max-recv-bps "$HANIM" play http://127.0.0.1:9/x --max-recv-bps 0
bad_usage pack-unknown --bogus "$HANIM" pack "$walk" -o "$tmp/p" --bogus
bad_usage pack-missing -o "$HANIM" pack "$walk" -o
bad_usage pack-malformed --duration "$HANIM" pack "$walk" -o "$tmp/p" --duration x
# A repeated option: the last one counts (as before CLI11).
expect_output motion-last-fps-wins '240 frames at 30.000 fps' "$HANIM" motion "$walk" --fps 5 --fps 30

# inspect --json labels every channel class, and a keyed channel's data size (it varies per
# block) is null, not 4294967295. The child joint's position channels move: keyed streams them
# as a JointTranslation (class 4) channel.
cat >"$tmp/slide.bvh" <<'BVH'
HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 4
Frame Time: 0.0333333
0 90 0 0 0 0 0 10 0 0 0 0
1 90 0 5 0 0 1 10 0 10 0 0
2 90 0 10 0 0 2 10 0 20 0 0
3 90 0 15 0 0 3 10 0 30 0 0
BVH
check encode-slide 0 "$HANIM" encode "$tmp/slide.bvh" -o "$tmp/slide.hms" --mode keyed
"$HANIM" inspect --json "$tmp/slide.hms" >"$tmp/slide.json"
if python3 - "$tmp/slide.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
channels = d["packets"][0]["channels"]
classes = [(c["name"], c["class"]) for c in channels]
assert classes == [("Hips", "root_position"), ("Hips", "root_orientation"),
                   ("Chest", "joint_rotation"), ("Chest", "joint_translation")], classes
translations = [c for c in channels if c["class"] == "joint_translation"]
assert [c["type"] for c in translations] == ["SFVec3f"], translations
assert all(c["data_size"] is None for c in channels if c["compression"].startswith("keyed")), channels
assert not any(c["data_size"] == 4294967295 for c in channels), channels
PY
then passes=$((passes+1)); else echo "FAIL inspect json classes"; cat "$tmp/slide.json"; fails=$((fails+1)); fi
# A fixed-size coding keeps its number.
"$HANIM" encode "$walk" -o "$tmp/raw.hms" --mode raw >/dev/null
"$HANIM" inspect --json "$tmp/raw.hms" >"$tmp/raw.json"
if python3 - "$tmp/raw.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
ch = d["packets"][0]["channels"]
assert all(isinstance(c["data_size"], int) and c["data_size"] > 0 for c in ch), ch
assert [p["type"] for p in d["packets"][:2]] == ["channel_definition", "data"], d["packets"][:2]
assert d["errors"] == [], d["errors"]
PY
then passes=$((passes+1)); else echo "FAIL inspect json raw"; cat "$tmp/raw.json"; fails=$((fails+1)); fi

# Progress: a line on a terminal (util-linux `script` gives the command one) once the work takes
# a second; nothing with --quiet or when stderr is not a terminal. The walk looped: a minute for
# pack (five representations), four for encode (one keyed representation, one thread: about 5 s
# here, so well past the second even on a faster machine).
loop_walk() {  # loop_walk N OUT: the walk's frames N times over
  awk -v n="$1" '/^Frames:/ { print "Frames: " 240 * n; next } motion { f[++k] = $0; next }
    { print } /^Frame Time:/ { motion = 1 }
    END { for (i = 0; i < n; ++i) for (j = 1; j <= k; ++j) print f[j] }' "$SAMPLES/walk.bvh" >"$2"
}
loop_walk 8 "$tmp/minute.bvh"
# Under the sanitizers (scripts/sanitize.sh sets HANIM_SANITIZED=1) the encoder is 5-6x slower,
# so a quarter of the motion takes as long.
loops=32; [[ "${HANIM_SANITIZED:-}" == 1 ]] && loops=8
long_s=$((loops * 8))
loop_walk "$loops" "$tmp/long.bvh"
enc_long="'$HANIM' encode '$tmp/long.bvh' -o '$tmp/long.hms' --mode keyed --tolerance-mm 1 --threads 1"
expect_output encode-progress-tty "encoding: [0-9]+/$long_s blocks, [0-9]+/$long_s s of motion, [0-9]+ s left" \
  script -qec "$enc_long" /dev/null
# (which representation is on the line once the first second has passed depends on the machine)
expect_output pack-progress-tty 'encoding [a-z0-9-]+ \([1-5]/5\): [0-9]+/[0-9]+ blocks, [0-9]+/64 s of motion' \
  script -qec "'$HANIM' pack '$tmp/minute.bvh' -o '$tmp/minute_pack'" /dev/null
# hanim serve encodes a motion file's representations before it listens: the same line, after
# the input's name; the server is stopped once it says it serves the stream.
serve_tty() {  # serve_tty OUT [OPTION...]: hanim serve of the minute on a terminal, into OUT
  local out="$1"; shift
  script -qfec "'$HANIM' serve '$tmp/minute.bvh' --port 0 $*" "$out" >/dev/null 2>&1 &
  local pid=$! i
  for ((i = 0; i < 1200; ++i)); do
    grep -q "stream 'minute'" "$out" 2>/dev/null && break
    sleep 0.1
  done
  pkill -f -- "serve $tmp/minute.bvh" || true
  wait "$pid" || true
}
serve_tty "$tmp/serve.tty"
if grep -Eq "minute.bvh: encoding [a-z0-9-]+ \([1-5]/5\): [0-9]+/[0-9]+ blocks, [0-9]+/64 s of motion" "$tmp/serve.tty" &&
   grep -q "stream 'minute', 5 representations" "$tmp/serve.tty"; then
  passes=$((passes+1)); else echo "FAIL serve-progress-tty"; cat "$tmp/serve.tty"; fails=$((fails+1)); fi
serve_tty "$tmp/serve_quiet.tty" --quiet
if grep -q "s left" "$tmp/serve_quiet.tty" || ! grep -q "stream 'minute'" "$tmp/serve_quiet.tty"; then
  echo "FAIL serve-quiet: a progress line with --quiet, or no stream"; cat "$tmp/serve_quiet.tty"
  fails=$((fails+1)); else passes=$((passes+1)); fi
if script -qec "$enc_long --quiet" /dev/null | grep -Eq "s left"; then
  echo "FAIL encode-quiet: a progress line with --quiet"; fails=$((fails+1)); else passes=$((passes+1)); fi
bash -c "$enc_long" >"$tmp/enc.out" 2>"$tmp/enc.err"
if grep -q "s left" "$tmp/enc.err" || ! grep -q "$long_s blocks" "$tmp/enc.out"; then
  echo "FAIL encode-not-tty: a progress line into a file, or no encoding"; fails=$((fails+1)); else passes=$((passes+1)); fi

# A scene (issue 17 item 5): two clips packed into one stream of two characters (format version
# 5), served and played; each character's skeleton beside the stream.
head -n "$(grep -n '^Frame Time:' "$walk" | cut -d: -f1)" "$walk" | sed 's/^Frames: .*/Frames: 45/' >"$tmp/short.bvh"
sed -n "$(( $(grep -n '^Frame Time:' "$walk" | cut -d: -f1) + 1 )),+44p" "$walk" >>"$tmp/short.bvh"
check pack-scene 0 "$HANIM" pack "$walk" "$tmp/short.bvh" -o "$tmp/scene" --representation paper30 \
  --representation keyed-10mm --quiet
expect_output pack-scene-summary '2 clips -> .*: 1 representations, 8.0 s, 2 characters' \
  "$HANIM" pack "$walk" "$tmp/short.bvh" -o "$tmp/scene2" --representation paper30 --quiet
if python3 - "$tmp/scene" <<'PY'
import json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
reps = m["representations"]
assert [r["id"] for r in reps] == ["paper30", "keyed-10mm"], reps
assert all(r["characters"] == 2 for r in reps), reps
assert reps[1]["max_error_mm"] <= 10.0001, reps[1]
for f in ["skeleton.bvh", "skeleton-0.bvh", "skeleton-1.bvh", "paper30.hms", "keyed-10mm.hms"]:
    assert os.path.isfile(os.path.join(d, f)), f
assert open(os.path.join(d, "paper30.hms"), "rb").read()[4] == 5  # version 5
PY
then passes=$((passes+1)); else echo "FAIL pack-scene-manifest"; fails=$((fails+1)); fi
expect_output inspect-scene '^character 1 of 2: definition 1: ' "$HANIM" inspect "$tmp/scene/paper30.hms"
expect_output inspect-scene-packets '^10 packets, 0 damaged' "$HANIM" inspect "$tmp/scene/paper30.hms"
# A scene's per-block sizes take their share of each packet's own bytes (packet header, first
# frame, block count): the blocks' sizes sum to the file's data bytes.
expect_output inspect-scene-shared '^character 0: data t=0.000 s .* B \(block [0-9]+ \+ 1[45] shared of the packet.s 29; ' \
  "$HANIM" inspect "$tmp/scene/paper30.hms"
"$HANIM" inspect --json "$tmp/scene/keyed-10mm.hms" >"$tmp/scene.json"
if python3 - "$tmp/scene.json" "$tmp/scene/keyed-10mm.hms" <<'PY'
import json, os, sys
d = json.load(open(sys.argv[1]))
size = os.path.getsize(sys.argv[2])
defs = [p for p in d["packets"] if p["type"] == "channel_definition"]
data = [p for p in d["packets"] if p["type"] == "data"]
assert len(defs) == 2 and len(data) > 2, d["packets"]
assert all(p["bytes"] == p["block_bytes"] + p["shared_bytes"] for p in data), data
assert {p["character"] for p in data} == {0, 1}, data
assert sum(p["bytes"] for p in data) == size - sum(p["bytes"] for p in defs), (size, data)
assert d["errors"] == [], d["errors"]
PY
then passes=$((passes+1)); else echo "FAIL inspect-scene-json"; cat "$tmp/scene.json" | head -50; fails=$((fails+1)); fi
check pack-scene-not-a-stream 1 "$HANIM" pack "$walk" "$tmp/scene/paper30.hms" -o "$tmp/scene3"
expect_output pack-scene-not-a-stream-message 'a scene is made of motion files' \
  "$HANIM" pack "$walk" "$tmp/scene/paper30.hms" -o "$tmp/scene3"
# hanim plan: the lowest worst error that fits the link, per character; over a link too narrow
# for any, status 1 and the cheapest shown.
expect_output plan-fits '^budget: [0-9.]+ B/s of 500.0 B/s .*worst error [0-9.]+ mm, 2 characters' \
  "$HANIM" plan --link 4000 "$walk" "$tmp/short.bvh" --quiet
check plan-too-narrow 1 "$HANIM" plan --link 800 "$walk" "$tmp/short.bvh" --quiet
# The clips' trials run several at once (--jobs): the plan is the same whatever the count.
"$HANIM" plan --link 4000 "$walk" "$tmp/short.bvh" "$walk" --quiet --jobs 1 >"$tmp/plan_j1.txt" 2>&1
"$HANIM" plan --link 4000 "$walk" "$tmp/short.bvh" "$walk" --quiet --jobs 3 >"$tmp/plan_j3.txt" 2>&1
check plan-jobs-same 0 cmp -s "$tmp/plan_j1.txt" "$tmp/plan_j3.txt"
check plan-jobs-output 0 grep -q '^budget: .* 3 characters' "$tmp/plan_j3.txt"
check plan-jobs-bad 2 "$HANIM" plan --link 4000 "$walk" --jobs 0
check plan-write 0 "$HANIM" plan --link 4000 "$walk" "$tmp/short.bvh" --quiet -o "$tmp/plan"
if python3 - "$tmp/plan" <<'PY'
import json, os, sys
m = json.load(open(os.path.join(sys.argv[1], "manifest.json")))
(r,) = m["representations"]
assert r["id"] == "plan" and r["characters"] == 2 and r["bytes_per_s"] <= 500, r
assert 0 < r["max_error_mm"] <= 50, r
PY
then passes=$((passes+1)); else echo "FAIL plan-write-manifest"; fails=$((fails+1)); fi
# hanim decode --character: one character of the scene, as its own clip.
expect_output decode-scene-character ': 17 joints, 45 frames at 30 fps, 2 blocks, 0 damaged' \
  "$HANIM" decode "$tmp/plan/plan.hms" -o "$tmp/c1.bvh" --skeleton "$tmp/short.bvh" --character 1
"$HANIM" serve --port 0 "$tmp/scene" >"$tmp/scene_serve.out" 2>&1 &
scene_pid=$!
for ((i = 0; i < 100; ++i)); do
  grep -q "serving http" "$tmp/scene_serve.out" 2>/dev/null && break
  sleep 0.1
done
scene_port=$(grep -o '127.0.0.1:[0-9]*' "$tmp/scene_serve.out" | head -1 | cut -d: -f2)
expect_output play-scene ': 240 frames, 8 blocks, .* 0 damaged, 2 character\(s\)' \
  "$HANIM" play "http://127.0.0.1:$scene_port/streams/scene/manifest.json" --representation paper30 \
  --stats "$tmp/scene_play.json"
if python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['characters'] == 2 and d['stalls'] == 0, d" \
  "$tmp/scene_play.json"; then passes=$((passes+1)); else echo "FAIL play-scene-stats"; fails=$((fails+1)); fi
kill "$scene_pid" 2>/dev/null; wait "$scene_pid" 2>/dev/null

echo "hanim cli: $passes passed, $fails failed"
[[ $fails -eq 0 ]]
