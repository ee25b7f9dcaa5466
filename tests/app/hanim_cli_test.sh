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
check parse-help 0 "$HANIM" parse --help
check parse-no-file 2 "$HANIM" parse
check parse-bad-option 2 "$HANIM" parse --bogus x.wrl
check sample-loads 0 "$HANIM" parse "$SAMPLES/figure.wrl"
expect_output sample-joints 'Joint +PROTO, used 17 time' "$HANIM" parse "$SAMPLES/figure.wrl"
check missing-file 1 "$HANIM" parse "$tmp/none.wrl"
expect_output missing-file-message 'none.wrl: error: cannot read file' "$HANIM" parse "$tmp/none.wrl"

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

echo "hanim cli: $passes passed, $fails failed"
[[ $fails -eq 0 ]]
