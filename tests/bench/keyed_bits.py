#!/usr/bin/env python3
"""Issue 17 items 3 and 4, measured: every captured corpus clip encoded at targets (b) (paper30's
p99 from anchors/paper.json as --tolerance-mm) and (c) (ACL's pos_max_mm from anchors/acl.json),
1 s blocks, 30 fps, then hanim_keyed_bits re-costs the key integers of every version 4 keyed
segment under other residual coders and predictors (the same keys, steps and key frames).
Also at 10 mm (the humanoids-per-link point), for the P-block model (blocks coded against the
previous block's decoded end), with the humanoids per link that model would give.

Usage: tests/bench/keyed_bits.py HANIM HANIM_KEYED_BITS [--streams DIR] [--json OUT]
Prints Markdown: per clip and point the whole-stream B/s today and, per alternative, its
whole-stream size as a fraction of today's; then the median, min and max fraction per
alternative at (b) and at (c); then the P-block tables. Streams already in DIR (CLIP_b.hms,
CLIP_c.hms, CLIP_10.hms) are reused.
"""
import argparse
import json
import os
import re
import statistics
import subprocess


def main():
    ap = argparse.ArgumentParser(
        description="Re-costs the key integers of version 4 keyed streams of every captured "
        "clip at issue 17's (b) and (c) under other coders and predictors (hanim_keyed_bits).")
    ap.add_argument("hanim", help="the hanim command (encodes the streams)")
    ap.add_argument("keyed_bits", help="the hanim_keyed_bits binary")
    ap.add_argument("--streams", default="/tmp/hanim_keyed_bits",
                    help="where the streams are written and reused (CLIP_b.hms, CLIP_c.hms)")
    ap.add_argument("--json", help="also write every figure as JSON to this file")
    ap.add_argument("--loop", type=float, default=30,
                    help="at 10 mm also each clip's frames repeated to S seconds (as `hanim pack "
                    "--loop S` plays them in scripts/humanoids_per_link.sh's scenes; default 30)")
    a = ap.parse_args()
    top = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    corpus = os.environ.get("HANIM_CORPUS", os.path.join(top, "..", "shared", "corpus"))
    anchors = os.path.join(corpus, "..", "anchors")
    acl = {c["clip"]: c for c in json.load(open(os.path.join(anchors, "acl.json")))["clips"]}
    paper = json.load(open(os.path.join(anchors, "paper.json")))["clips"]
    os.makedirs(a.streams, exist_ok=True)
    rows = []
    for c in paper:
        if not c.get("captured_motion"):
            continue
        clip = c["clip"][:-4]
        src = os.path.join(corpus, "bvh", c["clip"])
        looped = os.path.join(a.streams, f"{clip}_loop.bvh")
        if a.loop > 0 and not os.path.exists(looped):
            loop_bvh(src, looped, a.loop)
        for tag, tol in (("b", c["runs"]["full30"]["pos_p99_mm"]),
                         ("c", acl.get(c["clip"], {}).get("pos_max_mm", 0)), ("10", 10.0),
                         ("10loop", 10.0 if a.loop > 0 else 0)):
            src = looped if tag == "10loop" else os.path.join(corpus, "bvh", c["clip"])
            if tol <= 0:
                continue
            hms = os.path.join(a.streams, f"{clip}_{tag}.hms")
            log = hms[:-4] + ".txt"
            if not os.path.exists(hms):
                enc = subprocess.run([a.hanim, "encode", src, "-o", hms, "--fps", "30",
                                      "--tolerance-mm", str(tol), "--block-seconds", "1"],
                                     check=True, capture_output=True, text=True)
                open(log, "w").write(enc.stdout)
            # `hanim encode`'s "on the wire" B/s: what scripts/humanoids_per_link.sh counts.
            wire = None
            if os.path.exists(log):
                m = re.search(r"on the wire ([0-9.]+) B/s", open(log).read())
                wire = float(m.group(1)) if m else None
            speed = ["--speed"] if tag == "c" else []
            out = subprocess.run([a.keyed_bits, "--bvh", src, hms] + speed, check=True,
                                 capture_output=True, text=True).stdout
            r = json.loads(out)
            r.update(clip=clip, point=tag, tolerance_mm=tol, wire_Bps=wire)
            rows.append(r)
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)
    p_blocks(rows)
    rows = [r for r in rows if r["point"] not in ("10", "10loop")]
    names = sorted(n for n in rows[0]["alternatives"] if not n.startswith("P-blocks"))
    print("| clip | point | today whole B/s | keys / channel-frames | residuals / pose | "
          "residual fields % of segment |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        seg_bits = sum(r["fields_bits"].values())
        res = r["fields_bits"]["residuals"] + r["fields_bits"]["exceptions"]
        print(f"| {r['clip']} | {r['point']} | {r['whole_Bps']:.0f} | {r['key_fraction']:.2f} | "
              f"{r['residuals_per_pose']:.0f} | {100 * res / seg_bits:.0f} |")
    print()
    print("| alternative (whole stream, x today) | (b) median | (b) min-max | (c) median | "
          "(c) min-max |")
    print("|---|---|---|---|---|")
    for n in names:
        cells = []
        for tag in ("b", "c"):
            xs = [r["alternatives"][n]["x_today"] for r in rows if r["point"] == tag]
            cells += [f"{statistics.median(xs):.3f}", f"{min(xs):.3f}-{max(xs):.3f}"]
        print(f"| {n} | " + " | ".join(cells) + " |")
    print()
    print("Per clip at (c), x today:")
    print()
    pick = [n for n in names if n in (
        "rice_k_per_component", "parametric laplace (rANS bound)",
        "cross_component (all earlier) rice", "cross_component (all earlier) parametric laplace",
        "cross_component (all earlier) fixed_width", "pred {1,2,2s,3} fixed_width",
        "table per block and set: entropy (tANS/rANS bound)",
        "pred {1,2,2s,3} rice", "pred {1,2,2s,3} parametric laplace",
        "pred {1,2,2s,3} fixed_width or rice per channel",
        "fixed_width per group of 4 keys (2-bit widths), or today's per channel",
        "pred {1,2,2s,3} fixed_width per group of 4 keys (2-bit widths), or today's per channel",
        "pred {1,2,3} fixed_width per group of 4 keys (2-bit widths), or today's per channel")]
    print("| clip | (c) whole B/s | " + " | ".join(pick) + " |")
    print("|---|---|" + "---|" * len(pick))
    for r in rows:
        if r["point"] == "c":
            print(f"| {r['clip']} | {r['whole_Bps']:.0f} | " +
                  " | ".join(f"{r['alternatives'][n]['x_today']:.3f}" for n in pick) + " |")
    print()
    print("Decoding the residual fields alone at (c) (hanim_keyed_bits --speed: ns per pose of "
          "thread CPU time, fastest of 9 runs; load average " +
          open("/proc/loadavg").read().split()[0] + " at the end):")
    print()
    print("| clip | residuals / pose | fixed-width fields (today) | Rice, one string | "
          "Rice, three strings | fixed-width per group of 4 keys |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        if r["point"] == "c":
            d = r["residual_decode_ns_per_pose"]
            print(f"| {r['clip']} | {r['residuals_per_pose']:.0f} | {d['fixed_width']:.0f} | "
                  f"{d['rice']:.0f} | {d['rice_three_strings']:.0f} | "
                  f"{d['fixed_width_groups_of_4']:.0f} |")


def loop_bvh(src, dst, seconds):
    """The clip's frames over and over to `seconds`, then cut to it (as hanim pack --loop)."""
    lines = open(src).read().splitlines()
    m = next(i for i, l in enumerate(lines) if l.strip() == "MOTION")
    dt = float(lines[m + 2].split(":")[1])
    frames = [l for l in lines[m + 3:] if l.strip()]
    want = max(1, int(round(seconds / dt)))
    out = [frames[i % len(frames)] for i in range(want)]
    open(dst, "w").write("\n".join(lines[:m + 1] + [f"Frames: {want}", lines[m + 2]] + out) +
                         "\n")


def p_blocks(rows):
    """The P-block model: whole stream x today per variant and independent-block period at (b),
    (c) and 10 mm; the parts summed over the corpus; per clip at 10 mm and humanoids per link."""
    pts = ("b", "c", "10")
    names = sorted(n for n in rows[0]["alternatives"] if n.startswith("P-blocks"))
    print("| P-block alternative (whole stream, x today) | " +
          " | ".join(f"({p}) median (min-max)" if p != "10" else "10 mm median (min-max)"
                     for p in pts) + " |")
    print("|---|---|---|---|")
    for n in names:
        cells = []
        for p in pts:
            xs = [r["alternatives"][n]["x_today"] for r in rows if r["point"] == p]
            cells.append(f"{statistics.median(xs):.3f} ({min(xs):.3f}-{max(xs):.3f})")
        print(f"| {n[len('P-blocks: '):]} | " + " | ".join(cells) + " |")
    print()
    print("Parts over all P-blocks (every block after the first), bits summed over the clips:")
    print()
    parts = sorted(rows[0]["p_block_parts_bits"])
    print("| part | " + " | ".join(f"({p})" if p != "10" else "10 mm" for p in pts) + " |")
    print("|---|---|---|---|")
    for k in parts:
        print(f"| {k} | " + " | ".join(
            f"{sum(r['p_block_parts_bits'][k] for r in rows if r['point'] == p):.0f}"
            for p in pts) + " |")
    print()
    best = "P-blocks: all: first key (best of 4), fields, first residual"
    periods = ["independent every 1 s", "independent every 2 s", "independent every 5 s",
               "independent every 10 s", "none independent but the first"]
    for tag in ("10", "10loop"):
        humanoids(rows, tag, best, periods)


def humanoids(rows, tag, best, periods):
    ten = sorted((r for r in rows if r["point"] == tag),
                 key=lambda r: r["wire_Bps"] or r["whole_Bps"])
    if not ten:
        return
    print(("At 10 mm, each clip alone" if tag == "10" else
           "At 10 mm, each clip looped (frames repeated to --loop seconds)") +
          ", per clip, B/s (on the wire as `hanim encode` prints it and "
          "scripts/humanoids_per_link.sh counts it; P-blocks: that x the model's fraction):")
    print()
    print("| clip | today | " + " | ".join(periods) + " |")
    print("|---|---|" + "---|" * len(periods))
    est = {p: [] for p in periods}
    for r in ten:
        base = r["wire_Bps"] or r["whole_Bps"]
        cells = []
        for p in periods:
            v = base * r["alternatives"][f"{best}, {p}"]["x_today"]
            est[p].append(v)
            cells.append(f"{v:.1f}")
        print(f"| {r['clip']} | {base:.1f} | " + " | ".join(cells) + " |")
    print()
    print("Humanoids per link (3600 B/s), the cheapest N clips summed (an estimate from the cost "
          "model, not a played stream):")
    print()
    print("| | today | " + " | ".join(periods) + " |")
    print("|---|---|" + "---|" * len(periods))
    today = sorted(r["wire_Bps"] or r["whole_Bps"] for r in ten)
    cols = [today] + [sorted(est[p]) for p in periods]
    for n in range(6, min(11, len(today) + 1)):
        print(f"| {n} cheapest | " + " | ".join(f"{sum(c[:n]):.1f}" for c in cols) + " |")
    fits = [max(n for n in range(len(c) + 1) if sum(c[:n]) <= 3600) for c in cols]
    print("| fit in 3600 B/s | " + " | ".join(str(f) for f in fits) + " |")
    print()


if __name__ == "__main__":
    main()
