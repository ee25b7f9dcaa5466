#!/usr/bin/env python3
"""The keyed modes keep their promises on every corpus clip (30 fps, own skeleton), measured by
`hanim encode` / `hanim decode` / `hanim eval`:
  --tolerance-mm X   position max (all joints and End Sites, figure scaled to 1.75 m) <= X
  --tolerance-deg X  rotation max <= X
  --rate B           data bytes per second (headers included) <= B, and no block missed it
and the decoder round-trips: the encoder's own error figure agrees with `hanim eval`'s.
Without the corpus it exits 77 (ctest reports it skipped), or 1 when HANIM_REQUIRE_CORPUS=1.

Usage: modes_anchor_test.py HANIM   (corpus: $HANIM_CORPUS or ../shared/corpus)"""
import json
import os
import subprocess
import sys
import tempfile

RUNS = [(["--tolerance-mm", "1"], "mm", 1.0), (["--tolerance-mm", "20"], "mm", 20.0),
        (["--tolerance-deg", "0.2"], "deg", 0.2), (["--rate", "600"], "rate", 600.0)]


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(" ".join(args) + ":\n" + r.stderr)
    return r.stdout


def main():
    hanim = sys.argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    corpus = os.environ.get("HANIM_CORPUS") or os.path.join(here, "..", "..", "..", "shared", "corpus")
    bvh = os.path.join(corpus, "bvh")
    if not os.path.isdir(bvh):
        if os.environ.get("HANIM_REQUIRE_CORPUS") == "1":
            print("corpus not found at", bvh, "and HANIM_REQUIRE_CORPUS=1")
            return 1
        print("skipped: corpus not found at", bvh)
        return 77
    failures, checked = [], 0
    # Under the sanitizers (scripts/sanitize.sh sets HANIM_SANITIZED=1; the search runs 5-6x
    # slower there) each clip is encoded in one of the runs, taken in turn, so every clip and
    # every run is still covered; the plain build runs every pair.
    sanitized = os.environ.get("HANIM_SANITIZED") == "1"
    clips = sorted(n for n in os.listdir(bvh) if n.endswith(".bvh"))
    with tempfile.TemporaryDirectory() as tmp:
        for i, name in enumerate(clips):
            src = os.path.join(bvh, name)
            for args, kind, bound in ([RUNS[i % len(RUNS)]] if sanitized else RUNS):
                hms, out = os.path.join(tmp, "s.hms"), os.path.join(tmp, "d.bvh")
                try:
                    enc = json.loads(run([hanim, "encode", src, "-o", hms, "--fps", "30", "--json"] + args))
                    run([hanim, "decode", hms, "-o", out, "--skeleton", src])
                    ev = json.loads(run([hanim, "eval", "--json", src, out]))
                except RuntimeError as e:
                    failures.append(f"{name} {' '.join(args)}: {e}")
                    continue
                checked += 1
                pos, rot = ev["position_mm"]["max"], ev["rotation_deg"]["max"]
                bad = []
                # The bound holds for the frames the encoder decodes and measures; `hanim eval`
                # reads them back through a BVH file (float32 values turned into Euler angles),
                # which moves a figure of 1.75 m by float32 rounding, the 1e-3 mm the agreement
                # check below allows (cmu_01_01 at 1 mm: encoder 0.99994, eval 1.00014).
                if kind == "mm" and enc["max_error_mm"] > bound * (1 + 1e-6):
                    bad.append(f"encoder's position max {enc['max_error_mm']:.6f} mm > {bound}")
                if kind == "mm" and pos > bound + 1e-3 * max(1.0, bound):
                    bad.append(f"position max {pos:.4f} mm > {bound}")
                if kind == "deg" and rot > bound * 1.0001 + 1e-4:
                    bad.append(f"rotation max {rot:.4f} deg > {bound}")
                if kind == "rate" and (enc["data_bytes_per_s"] > bound or enc["missed_blocks"]):
                    bad.append(f"{enc['data_bytes_per_s']:.1f} B/s, {enc['missed_blocks']} blocks over")
                if kind != "deg" and abs(enc["max_error_mm"] - pos) > 1e-3 * max(1.0, pos):
                    bad.append(f"encoder measured {enc['max_error_mm']:.4f} mm, eval {pos:.4f}")
                if bad:
                    failures.append(f"{name} {' '.join(args)}: " + "; ".join(bad))
    for f in failures:
        print("FAIL", f)
    print(f"keyed modes: {checked} runs checked, {len(failures)} failed")
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
