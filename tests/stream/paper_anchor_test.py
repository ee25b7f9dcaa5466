#!/usr/bin/env python3
"""The paper's method as built here against ../shared/anchors/paper.json: every open clip is
encoded in paper30, paper15, paper30q and paper15q with `hanim encode`, decoded on its own
skeleton with `hanim decode`, and measured with `hanim eval`; the payload bytes per second and
the error figures must agree with the anchor's run of the same configuration (full30, full15,
full30_quat, full15_quat) within 10 %, or within an absolute floor for near-zero figures.

One documented interpretation difference (docs/FORMAT.md, "Joint translations"): the paper's
stream carries the root's position and rotations only. The Bandai Namco rigs also move a Hips
joint's position channels under joint_Root (a bob of a few cm, or, when joint_Root stands still,
the whole travel, which this project then streams as the root position at the same bytes). The
anchor kept those translations exact and unpaid; here they are lost (or spline-coded). On such
clips rotation figures and bytes still have to agree; position figures are listed, not checked
(substituting the exact Hips translation reproduces the anchor within 3 %).

Usage: paper_anchor_test.py HANIM [--table OUT.md]   (corpus: $HANIM_CORPUS or ../shared/corpus)
Exit status: 0 all agree, 1 a figure disagrees or a step failed (or paper.json is missing and
HANIM_REQUIRE_CORPUS=1), 77 paper.json is missing (ctest reports the test skipped)."""
import json
import os
import subprocess
import sys
import tempfile

MODES = {"paper30": "full30", "paper15": "full15", "paper30q": "full30_quat",
         "paper15q": "full15_quat"}
# figure in paper.json -> (section, statistic) in `hanim eval --json`, absolute floor
FIGURES = {"rot_rms_deg": ("rotation_deg", "rms", 0.05), "rot_p99_deg": ("rotation_deg", "p99", 0.2),
           "pos_p99_mm": ("position_mm", "p99", 2.0), "pos_mean_mm": ("position_mm", "mean", 1.0),
           "ee_p99_mm": ("end_effector_mm", "p99", 2.0)}


def moving_joint_translations(path):
    """True when a non-root joint's position channels change over the clip."""
    lines = open(path, newline="").read().replace("\r\n", "\n").split("\n")
    m = next(i for i, l in enumerate(lines) if l.strip().upper() == "MOTION")
    cols, col, depth_root = [], 0, True
    for l in lines[:m]:
        t = l.split()
        if t and t[0] == "CHANNELS":
            for k, name in enumerate(t[2:]):
                if name.lower().endswith("position") and not depth_root:
                    cols.append(col + k)
            col += int(t[1])
            depth_root = False
    rows = [l.split() for l in lines[m + 1:] if l.strip() and not l.strip()[0].isalpha()]
    return any(max(float(r[c]) for r in rows) - min(float(r[c]) for r in rows) > 1e-3 for c in cols)


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(" ".join(args) + ":\n" + r.stderr)
    return r.stdout


def main():
    hanim = sys.argv[1]
    table = sys.argv[sys.argv.index("--table") + 1] if "--table" in sys.argv else None
    here = os.path.dirname(os.path.abspath(__file__))
    corpus = os.environ.get("HANIM_CORPUS") or os.path.join(here, "..", "..", "..", "shared", "corpus")
    anchors = os.path.join(corpus, "..", "anchors", "paper.json")
    if not os.path.exists(anchors):
        if os.environ.get("HANIM_REQUIRE_CORPUS") == "1":
            print("paper.json not found at", anchors, "and HANIM_REQUIRE_CORPUS=1")
            return 1
        print("skipped: paper.json not found at", anchors)
        return 77
    paper = json.load(open(anchors))
    rows, failures, checked = [], [], 0
    # Under the sanitizers (scripts/sanitize.sh sets HANIM_SANITIZED=1) each clip is run in one
    # of the modes it has an anchor for, taken in turn, so every clip and every mode is still
    # covered; the plain build runs every pair.
    sanitized = os.environ.get("HANIM_SANITIZED") == "1"
    with tempfile.TemporaryDirectory() as tmp:
        for ci, clip in enumerate(paper["clips"]):
            src = os.path.join(corpus, "bvh", clip["clip"])
            modes = [(m, r) for m, r in MODES.items() if clip["runs"].get(r)]
            if sanitized and modes:
                modes = [modes[ci % len(modes)]]
            for mode, run_name in modes:
                ref = clip["runs"][run_name]
                hms, out = os.path.join(tmp, "s.hms"), os.path.join(tmp, "d.bvh")
                try:
                    enc = json.loads(run([hanim, "encode", src, "-o", hms, "--mode", mode, "--json"]))
                    run([hanim, "decode", hms, "-o", out, "--skeleton", src])
                    ev = json.loads(run([hanim, "eval", "--json", src, out]))
                except RuntimeError as e:
                    failures.append(f"{clip['clip']} {mode}: {e}")
                    continue
                moved_root = moving_joint_translations(src)
                ours = {"bytes_per_s": enc["payload_bytes_per_s"]}
                for k, (sec, stat, _) in FIGURES.items():
                    ours[k] = ev[sec][stat]
                bad = []
                if abs(ours["bytes_per_s"] - ref["bytes_per_s"]) > 0.10 * ref["bytes_per_s"]:
                    bad.append(f"bytes_per_s {ours['bytes_per_s']:.1f} vs {ref['bytes_per_s']}")
                for k, (_, _, floor) in FIGURES.items():
                    if moved_root and not k.startswith("rot"):
                        continue
                    a, b = ours[k], ref[k]
                    if abs(a - b) > max(0.10 * abs(b), floor):
                        bad.append(f"{k} {a:.4g} vs {b:.4g}")
                checked += 1
                if bad:
                    failures.append(f"{clip['clip']} {mode}: " + "; ".join(bad))
                rows.append((clip["clip"], mode, ours, ref, bad, moved_root))
    for f in failures:
        print("DISAGREE", f)
    if table:
        with open(table, "w") as t:
            t.write("| clip | mode | B/s ours / paper.json | rot RMS deg | pos p99 mm | pos mean mm | agrees |\n")
            t.write("|---|---|---|---|---|---|---|\n")
            for name, mode, o, r, bad, moved in rows:
                t.write(f"| {name} | {mode} | {o['bytes_per_s']:.0f} / {r['bytes_per_s']} | "
                        f"{o['rot_rms_deg']:.3f} / {r['rot_rms_deg']:.3f} | "
                        f"{o['pos_p99_mm']:.1f} / {r['pos_p99_mm']:.1f} | "
                        f"{o['pos_mean_mm']:.1f} / {r['pos_mean_mm']:.1f} | "
                        f"{'no' if bad else ('rotations (joint translations)' if moved else 'yes')} |\n")
    print(f"paper anchors: {checked} runs checked, {len(failures)} disagree")
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
