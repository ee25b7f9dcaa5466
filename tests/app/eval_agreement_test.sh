#!/usr/bin/env bash
# `hanim eval` must agree with the reference evaluator ../shared/tools/motion_error.py. Decoded
# stand-ins are made from corpus clips by perturbing every channel value (deterministic noise),
# and for the resampling path by dropping every other frame; both tools compare each pair and
# every reported figure must match to 1e-6 relative (both compute in double precision).
# Environment: HANIM (the binary); CORPUS (default $HANIM_CORPUS, else ../shared/corpus beside
# the checkout) and TOOLS (default the tools/ folder beside the corpus).
# Exit status: 0 all agree, 1 a pair disagrees (or the data is missing and HANIM_REQUIRE_CORPUS=1),
# 77 the corpus or the evaluator is missing (ctest reports the test skipped).
set -u
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
CORPUS="${CORPUS:-${HANIM_CORPUS:-$here/../../../shared/corpus}}"
TOOLS="${TOOLS:-$CORPUS/../tools}"
py=/usr/bin/python3   # Debian's python3 with python3-numpy (the evaluator needs numpy)
if [[ ! -d "$CORPUS/bvh" || ! -f "$TOOLS/motion_error.py" ]]; then
  if [[ "${HANIM_REQUIRE_CORPUS:-}" == 1 ]]; then
    echo "corpus ($CORPUS/bvh) or evaluator ($TOOLS/motion_error.py) missing and HANIM_REQUIRE_CORPUS=1"
    exit 1
  fi
  echo "skipped: corpus ($CORPUS/bvh) or evaluator ($TOOLS/motion_error.py) missing"; exit 77
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0; checked=0
perturb() {  # perturb IN OUT SEED STEP: noise on every value, keep every STEP-th frame
  $py - "$@" <<'PY'
import random, sys
src, dst, seed, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
lines = open(src, newline="").read().replace("\r\n", "\n").split("\n")
m = next(i for i, l in enumerate(lines) if l.strip().upper() == "MOTION")
rng = random.Random(seed)
head, body = lines[:m + 1], [l for l in lines[m + 1:] if l.strip()]
frames_line = next(i for i, l in enumerate(body) if l.lower().startswith("frames:"))
time_line = next(i for i, l in enumerate(body) if l.lower().startswith("frame time:"))
rows = body[max(frames_line, time_line) + 1:]
rows = rows[::step]
dt = float(body[time_line].split(":", 1)[1]) * step
out = head + ["Frames: %d" % len(rows), "Frame Time: %.9g" % dt]
for r in rows:
    out.append(" ".join("%.6f" % (float(v) + rng.gauss(0, 0.8)) for v in r.split()))
open(dst, "w").write("\n".join(out) + "\n")
PY
}
for clip in bandai_dataset-1_walk_normal_002 cmu_01_01 perfume_A_test fairmotion_sinusoidal \
            bvhpy_test_freebvh xia_angry_13_000; do
  for step in 1 2; do
    ref="$CORPUS/bvh/$clip.bvh"; dec="$tmp/$clip.$step.bvh"
    perturb "$ref" "$dec" 7 "$step" || { echo "FAIL perturb $clip"; fails=$((fails+1)); continue; }
    "$HANIM" eval --json "$ref" "$dec" >"$tmp/ours.json" 2>"$tmp/ours.err" ||
      { echo "FAIL hanim eval $clip step $step"; cat "$tmp/ours.err"; fails=$((fails+1)); continue; }
    $py "$TOOLS/motion_error.py" --json "$ref" "$dec" >"$tmp/ref.json" 2>"$tmp/ref.err" ||
      { echo "FAIL motion_error.py $clip"; cat "$tmp/ref.err"; fails=$((fails+1)); continue; }
    if $py - "$tmp/ours.json" "$tmp/ref.json" "$clip/$step" <<'PY'
import json, sys
ours, ref, name = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
bad = []
for key in ("rotation_deg", "position_mm", "end_effector_mm", "root_translation_mm"):
    for stat in ("max", "rms", "mean", "p99", "count"):
        if stat not in ref[key]:
            continue
        a, b = float(ours[key][stat]), float(ref[key][stat])
        if abs(a - b) > 1e-6 * max(1.0, abs(b)):
            bad.append(f"{key}.{stat}: ours {a!r} reference {b!r}")
    if ref[key].get("worst") and ref[key]["max"] > 1e-9 and ours[key]["worst"]["name"] != ref[key]["worst"]["name"]:
        bad.append(f"{key}.worst: ours {ours[key]['worst']} reference {ref[key]['worst']}")
for key in ("frames", "resampled", "joints", "end_sites"):
    if ours[key] != ref[key]:
        bad.append(f"{key}: ours {ours[key]} reference {ref[key]}")
if abs(ours["metres_per_unit"] - ref["metres_per_unit"]) > 1e-6 * ref["metres_per_unit"]:  # OFFSETs are float
    bad.append("metres_per_unit")
if bad:
    print(f"FAIL {name}: " + "; ".join(bad))
    sys.exit(1)
PY
    then checked=$((checked+1)); else fails=$((fails+1)); fi
  done
done
echo "eval agreement: $checked pairs agree, $fails failed"
[[ $fails -eq 0 && $checked -eq 12 ]]
