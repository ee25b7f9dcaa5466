#!/usr/bin/env python3
"""Rate-distortion table of the stream modes on the corpus: every clip at 30 fps on its own
skeleton, each mode encoded with `hanim encode`, decoded with `hanim decode` and measured with
`hanim eval` (the project's metric: model-space position error in mm on the figure scaled to
1.75 m, after forward kinematics). Checks the targets of issue 4 on every captured clip:

  (a) `--rate` = the paper mode's bytes per second on the clip: pos p99 <= paper30 p99 / 10
  (b) `--tolerance-mm` = the paper mode's p99: data bytes per second <= paper30's / 5
  (c) `--tolerance-mm` = ACL's pos_max_mm: data bytes per second <= ACL's acl_bytes_per_s_30 / 2

Our byte figures are data packets on the wire (20-byte packet header + 12-byte block header
included, a padded last block paid in full; the one definition packet is listed apart) per
started second of motion, as paper30's 1 s blocks count it, whatever our block length; the paper's are its Table 1 payload (headers excluded) and ACL's its compressed size with header, so ours are the stricter count.

Usage: rd_table.py HANIM [--json OUT.json] [--markdown OUT.md] [--clips a,b] [--jobs N]
Exit status: 0 ran (targets may be missed: see the table), 1 a step failed."""
import json
import math
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
# Block length per target (seconds; blocks decode alone at any length). Longer blocks pay the
# per-block costs (32 header bytes, every channel's first key and field widths) less often but
# add that much streaming latency and let one hard second set the whole block's precision;
# (b)'s coarse tolerance gains most from long blocks. Override: RD_BLOCK_SECONDS=a,b,c.
BLOCK_SECONDS = dict(zip("abc", (os.environ.get("RD_BLOCK_SECONDS") or "4,4,2").split(",")))


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(" ".join(args) + ":\n" + r.stderr)
    return r.stdout


def measure(hanim, src, tmp, tag, enc_args):
    hms, out = os.path.join(tmp, tag + ".hms"), os.path.join(tmp, tag + ".bvh")
    enc = json.loads(run([hanim, "encode", src, "-o", hms, "--fps", "30", "--json"] + enc_args))
    run([hanim, "decode", hms, "-o", out, "--skeleton", src])
    ev = json.loads(run([hanim, "eval", "--json", src, out]))
    # Data bytes per second counted as paper30's own figure is (one 1 s block per started second
    # of motion), whatever our block length: a long padded last block is paid in full.
    seconds = max(1, math.ceil(enc["frames"] / enc["frame_rate"] - 1e-6))
    data_bytes = enc["packet_bytes"] - enc["definition_bytes"]
    return {"args": " ".join(enc_args), "data_bytes_per_s": data_bytes / seconds,
            "block_data_bytes_per_s": enc["data_bytes_per_s"], "blocks": enc["blocks"],
            "payload_bytes_per_s": enc["payload_bytes_per_s"],
            # Encode speed: seconds of motion per CPU second of the encoding itself.
            "motion_s": enc["frames"] / enc["frame_rate"], "encode_cpu_s": enc["encode_cpu_s"],
            "encode_x_realtime": enc["frames"] / enc["frame_rate"] / max(enc["encode_cpu_s"], 1e-6),
            "definition_bytes": enc["definition_bytes"],
            "missed_blocks": enc.get("missed_blocks", 0),
            "pos_p99_mm": ev["position_mm"]["p99"], "pos_max_mm": ev["position_mm"]["max"],
            "pos_mean_mm": ev["position_mm"]["mean"], "rot_rms_deg": ev["rotation_deg"]["rms"],
            "rot_max_deg": ev["rotation_deg"]["max"]}


def clip_runs(hanim, corpus, clip, acl):
    src = os.path.join(corpus, "bvh", clip["clip"])
    paper = clip["runs"]["full30"]
    res = {"clip": clip["clip"], "captured": clip.get("captured_motion", False),
           "paper30_anchor": paper, "acl": acl}
    with tempfile.TemporaryDirectory() as tmp:
        res["paper30"] = measure(hanim, src, tmp, "p30", ["--mode", "paper30"])
        res["paper30q"] = measure(hanim, src, tmp, "p30q", ["--mode", "paper30q"])
        res["a"] = measure(hanim, src, tmp, "a", ["--rate", str(paper["bytes_per_s"]),
                                                  "--block-seconds", str(BLOCK_SECONDS["a"])])
        if paper["pos_p99_mm"] > 0:
            res["b"] = measure(hanim, src, tmp, "b", ["--tolerance-mm", str(paper["pos_p99_mm"]),
                                                      "--block-seconds", str(BLOCK_SECONDS["b"])])
        if acl and acl["pos_max_mm"] > 0:
            res["c"] = measure(hanim, src, tmp, "c", ["--tolerance-mm", str(acl["pos_max_mm"]),
                                                      "--block-seconds", str(BLOCK_SECONDS["c"])])
        for tol in (1.0, 10.0):
            res[f"tol{tol:g}"] = measure(hanim, src, tmp, f"t{tol}", ["--tolerance-mm", str(tol)])
    return res


def targets(r):
    """(name, met, ours, limit) per target for a captured clip."""
    out = []
    paper, acl = r["paper30_anchor"], r["acl"]
    if "a" in r and paper["pos_p99_mm"] > 0:
        lim = paper["pos_p99_mm"] / 10
        out.append(("a", r["a"]["pos_p99_mm"] <= lim, r["a"]["pos_p99_mm"], lim))
    if "b" in r:
        lim = paper["bytes_per_s"] / 5
        out.append(("b", r["b"]["data_bytes_per_s"] <= lim and r["b"]["pos_max_mm"] <=
                    paper["pos_p99_mm"] * 1.0001, r["b"]["data_bytes_per_s"], lim))
    if "c" in r:
        lim = acl["acl_bytes_per_s_30"] / 2
        out.append(("c", r["c"]["data_bytes_per_s"] <= lim and r["c"]["pos_max_mm"] <=
                    acl["pos_max_mm"] * 1.0001, r["c"]["data_bytes_per_s"], lim))
    return out


def markdown(results):
    bs = BLOCK_SECONDS
    lines = [f"| clip | paper30 (1 s blocks) B/s, p99 mm | (a) keyed at paper B/s, {bs['a']} s blocks: "
             f"p99 mm (limit) | (b) keyed at paper p99, {bs['b']} s blocks: B/s (limit) | "
             f"(c) keyed at ACL max, {bs['c']} s blocks: B/s (limit) | "
             "1 mm / 10 mm, 1 s blocks: B/s | encode x real time (a / b / c) | met |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        p = r["paper30"]
        cells = [r["clip"].replace(".bvh", "") + ("" if r["captured"] else " (synthetic)"),
                 f"{p['payload_bytes_per_s']:.0f}, {p['pos_p99_mm']:.1f}"]
        t = {n: (m, o, l) for n, m, o, l in targets(r)}
        for key, fmt in (("a", "{:.2f}"), ("b", "{:.0f}"), ("c", "{:.0f}")):
            if key in t:
                m, o, l = t[key]
                cells.append(fmt.format(o) + " (" + fmt.format(l) + ")" + ("" if m else " **missed**"))
            elif key in r:
                v = r[key]["pos_p99_mm"] if key == "a" else r[key]["data_bytes_per_s"]
                cells.append(fmt.format(v))
            else:
                cells.append("-")
        cells.append(f"{r['tol1']['data_bytes_per_s']:.0f} / {r['tol10']['data_bytes_per_s']:.0f}")
        cells.append(" / ".join(f"{r[k]['encode_x_realtime']:.0f}" if k in r else "-" for k in "abc"))
        met = [n for n, m, _, _ in targets(r) if m] if r["captured"] else []
        cells.append(("".join(met) + "/" + "".join(n for n, *_ in targets(r))) if r["captured"] else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main():
    hanim = sys.argv[1]
    opt = lambda name: sys.argv[sys.argv.index(name) + 1] if name in sys.argv else None
    corpus = os.environ.get("HANIM_CORPUS") or os.path.join(HERE, "..", "..", "..", "shared", "corpus")
    anchors = os.path.join(corpus, "..", "anchors")
    paper = json.load(open(os.path.join(anchors, "paper.json")))
    acl = {c["clip"]: c for c in json.load(open(os.path.join(anchors, "acl.json")))["clips"]}
    clips = paper["clips"]
    if opt("--clips"):
        want = opt("--clips").split(",")
        clips = [c for c in clips if any(w in c["clip"] for w in want)]
    jobs = int(opt("--jobs") or 2)
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(lambda c: clip_runs(hanim, corpus, c, acl.get(c["clip"])), clips))
    md = markdown(results)
    if opt("--json"):
        json.dump(results, open(opt("--json"), "w"), indent=1)
    if opt("--markdown"):
        open(opt("--markdown"), "w").write(md)
    print(md)
    met = sum(m for r in results if r["captured"] for _, m, _, _ in targets(r))
    total = sum(1 for r in results if r["captured"] for _ in targets(r))
    print(f"targets met: {met} of {total}")
    print(f"block lengths: paper30 1 s; keyed (a) {BLOCK_SECONDS['a']} s, (b) {BLOCK_SECONDS['b']} s, "
          f"(c) {BLOCK_SECONDS['c']} s, the 1 mm / 10 mm columns 1 s")
    for r in results:
        if not r["captured"]:
            continue
        for n, m, o, l in targets(r):
            if m:
                continue
            clip = r["clip"].replace(".bvh", "")
            if o > l:
                how = f"{o:.2f} mm vs {l:.2f} mm" if n == "a" else f"{o:.0f} B/s vs {l:.0f} B/s"
                if n != "a":  # how much of it is the padded last block
                    x = r[n]
                    coded = x["blocks"] * float(BLOCK_SECONDS[n])
                    how += (f" ({x['block_data_bytes_per_s']:.0f} B/s per second of coded blocks: "
                            f"{x['motion_s']:.1f} s of motion in {coded:g} s of blocks, counted "
                            f"as {max(1, math.ceil(x['motion_s'] - 1e-6))} s)")
                print(f"missed: {clip} ({n}) {100 * (o / l - 1):+.1f} %: {how}")
            else:  # within the byte limit but over the error bound
                print(f"missed: {clip} ({n}) error {r[n]['pos_max_mm']:.4f} mm over the bound")
    speeds = {k: sorted(r[k]["encode_x_realtime"] for r in results if r["captured"] and k in r)
              for k in "abc"}
    print("encode speed (captured clips, seconds of motion per CPU second of encoding): " +
          "; ".join(f"({k}) {v[0]:.0f}-{v[-1]:.0f}x real time, median {v[len(v) // 2]:.0f}x"
                    for k, v in speeds.items() if v))
    return 0


if __name__ == "__main__":
    sys.exit(main())
