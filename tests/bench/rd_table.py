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

Issue 17 counts as the user pays: the whole stream file (its definition packet included) divided
by the clip's duration, 1 s blocks, against the paper mode's whole stream (our paper30 file) and
ACL's bytes per second, on every captured clip:

  (a) `--rate` so that the whole stream is the paper30 file's size: pos p99 <= paper30 p99 / 10
  (b) `--tolerance-mm` = the paper mode's p99: whole-stream bytes per second <= paper30's / 5
  (c) `--tolerance-mm` = ACL's pos_max_mm: whole-stream bytes per second <= ACL's / 2

Usage: rd_table.py HANIM [--json OUT.json] [--markdown OUT.md] [--clips a,b] [--jobs N] [--only-whole]
       [--whole-markdown OUT.md]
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
            "definition_bytes_v2": enc.get("definition_bytes_v2", enc["definition_bytes"]),
            # Issue 17: the whole file (definition included) per second of motion.
            "file_bytes": enc["packet_bytes"],
            "whole_bytes_per_s": enc["packet_bytes"] / (enc["frames"] / enc["frame_rate"]),
            "missed_blocks": enc.get("missed_blocks", 0),
            "pos_p99_mm": ev["position_mm"]["p99"], "pos_max_mm": ev["position_mm"]["max"],
            "pos_mean_mm": ev["position_mm"]["mean"], "rot_rms_deg": ev["rotation_deg"]["rms"],
            "rot_max_deg": ev["rotation_deg"]["max"]}


def whole_runs(hanim, src, tmp, res, paper, acl):
    """Issue 17's runs: 1 s blocks, counted as whole files per second of motion."""
    if paper["pos_p99_mm"] > 0:
        res["b1"] = measure(hanim, src, tmp, "b1", ["--tolerance-mm", str(paper["pos_p99_mm"]),
                                                    "--block-seconds", "1"])
    if acl and acl["pos_max_mm"] > 0:
        res["c1"] = measure(hanim, src, tmp, "c1", ["--tolerance-mm", str(acl["pos_max_mm"]),
                                                    "--block-seconds", "1"])
    # (a): the data rate that makes the whole file the paper30 file's size. With 1 s blocks every
    # block, the padded last one too, gets rate x 1 s; the definition is the b1 run's if the
    # channels are the same (a joint translation streamed at one bound and not the other, or a
    # joint left out, changes them).
    p30 = res["paper30"]
    blocks = math.ceil(p30["motion_s"] - 1e-6)
    definition = res["b1"]["definition_bytes"] if "b1" in res else 80
    rate = (p30["file_bytes"] - definition) / blocks
    res["a1"] = measure(hanim, src, tmp, "a1", ["--rate", f"{rate:.1f}", "--block-seconds", "1"])
    # The error-bounded run may leave out joints the rate-controlled one keeps (joints whose
    # turns move little next to the tolerance): then again with the a1 run's own definition.
    if res["a1"]["definition_bytes"] != definition:
        rate = (p30["file_bytes"] - res["a1"]["definition_bytes"]) / blocks
        res["a1"] = measure(hanim, src, tmp, "a1", ["--rate", f"{rate:.1f}", "--block-seconds", "1"])


def clip_runs(hanim, corpus, clip, acl, only_whole=False):
    src = os.path.join(corpus, "bvh", clip["clip"])
    paper = clip["runs"]["full30"]
    res = {"clip": clip["clip"], "captured": clip.get("captured_motion", False),
           "paper30_anchor": paper, "acl": acl}
    with tempfile.TemporaryDirectory() as tmp:
        res["paper30"] = measure(hanim, src, tmp, "p30", ["--mode", "paper30"])
        whole_runs(hanim, src, tmp, res, paper, acl)
        if only_whole:
            return res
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


def target_rows(r, runs, key, paper_bytes, a_fits=True):
    """(name, met, ours, limit) per target of runs (a, b, c) for a captured clip; byte figures
    are r[run][key], (b)'s limit paper_bytes / 5."""
    out = []
    paper, acl = r["paper30_anchor"], r["acl"]
    a, b, c = runs
    if a in r and paper["pos_p99_mm"] > 0:
        lim = paper["pos_p99_mm"] / 10
        out.append(("a", r[a]["pos_p99_mm"] <= lim and a_fits, r[a]["pos_p99_mm"], lim))
    for name, run, lim, bound in (("b", b, paper_bytes / 5, paper["pos_p99_mm"]),
                                  ("c", c, (acl or {}).get("acl_bytes_per_s_30", 0) / 2,
                                   (acl or {}).get("pos_max_mm", 0))):
        if run in r:
            out.append((name, r[run][key] <= lim and r[run]["pos_max_mm"] <= bound * 1.0001,
                        r[run][key], lim))
    return out


def targets(r):
    """Issue 4's targets: data packets per started second, the table's block lengths."""
    return target_rows(r, "abc", "data_bytes_per_s", r["paper30_anchor"]["bytes_per_s"])


def whole_targets(r):
    """Issue 17's targets, counted as whole files per second, 1 s blocks; (a) must also fit the
    paper30 file's size."""
    p30 = r["paper30"]
    fits = "a1" in r and r["a1"]["whole_bytes_per_s"] <= p30["whole_bytes_per_s"] * 1.0001
    return target_rows(r, ("a1", "b1", "c1"), "whole_bytes_per_s", p30["whole_bytes_per_s"], fits)


def before_v3(x):
    """Whole-stream B/s of run x with version 2's definition packet (the data packets of
    versions 2 and 3 are the same bytes: codec_KeyedGolden)."""
    return (x["file_bytes"] - x["definition_bytes"] + x["definition_bytes_v2"]) / x["motion_s"]


def whole_markdown(results):
    lines = ["| clip | s | paper30 whole B/s | keyed definition B, v2 -> v3 | (a) at paper30's "
             "whole B/s: B/s, p99 mm (limit) | (b) at paper p99: whole B/s (limit), x paper30 "
             "(v2 definition) | (c) at ACL max: whole B/s (limit), x ACL (v2 definition) | met |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        p = r["paper30"]
        t = {n: (m, o, l) for n, m, o, l in whole_targets(r)}
        d = r.get("b1") or r.get("c1") or r["a1"]
        cells = [r["clip"].replace(".bvh", "") + ("" if r["captured"] else " (synthetic)"),
                 f"{p['motion_s']:.1f}", f"{p['whole_bytes_per_s']:.0f}",
                 f"{d['definition_bytes_v2']} -> {d['definition_bytes']}"]
        a = r["a1"]
        if "a" in t:
            m, o, l = t["a"]
            cells.append(f"{a['whole_bytes_per_s']:.0f}, {o:.2f} ({l:.2f})" + ("" if m else " **missed**"))
        else:
            cells.append(f"{a['whole_bytes_per_s']:.0f}, {a['pos_p99_mm']:.2f}")
        for key, run, ref in (("b", "b1", p["whole_bytes_per_s"]),
                              ("c", "c1", (r["acl"] or {}).get("acl_bytes_per_s_30", 0))):
            if run not in r:
                cells.append("-")
                continue
            x = r[run]
            ratio = (f", x{x['whole_bytes_per_s'] / ref:.3f} (x{before_v3(x) / ref:.3f})"
                     if ref else "")
            if key in t:
                m, o, l = t[key]
                cells.append(f"{o:.0f} ({l:.0f}){ratio}" + ("" if m else " **missed**"))
            else:
                cells.append(f"{x['whole_bytes_per_s']:.0f}{ratio}")
        met = [n for n, m, _, _ in whole_targets(r) if m]
        cells.append(("".join(met) + "/" + "".join(n for n, *_ in whole_targets(r)))
                     if r["captured"] else "n/a")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def whole_summary(results):
    """Lines for the text output: targets met, ratio ranges, misses."""
    out = []
    cap = [r for r in results if r["captured"]]
    met = sum(m for r in cap for _, m, _, _ in whole_targets(r))
    total = sum(1 for r in cap for _ in whole_targets(r))
    out.append(f"whole-stream targets met: {met} of {total}")
    for key, run, ref in (("b", "b1", lambda r: r["paper30"]["whole_bytes_per_s"]),
                          ("c", "c1", lambda r: r["acl"]["acl_bytes_per_s_30"])):
        now = sorted(r[run]["whole_bytes_per_s"] / ref(r) for r in cap if run in r)
        old = sorted(before_v3(r[run]) / ref(r) for r in cap if run in r)
        if now:
            out.append(f"whole-stream ({key}): {now[0]:.3f}-{now[-1]:.3f}x, median "
                       f"{now[len(now) // 2]:.3f}x; with version 2's definition "
                       f"{old[0]:.3f}-{old[-1]:.3f}x, median {old[len(old) // 2]:.3f}x")
    a = sorted(r["a1"]["pos_p99_mm"] / r["paper30_anchor"]["pos_p99_mm"] for r in cap
               if r["paper30_anchor"]["pos_p99_mm"] > 0)
    if a:
        out.append(f"whole-stream (a): p99 {a[0]:.3f}-{a[-1]:.3f}x paper30's, median "
                   f"{a[len(a) // 2]:.3f}x")
    for r in cap:
        for n, m, o, l in whole_targets(r):
            if m:
                continue
            clip = r["clip"].replace(".bvh", "")
            how = f"{o:.2f} mm vs {l:.2f} mm" if n == "a" else f"{o:.0f} B/s vs {l:.0f} B/s"
            if n == "a" and o <= l:
                how = (f"{r['a1']['whole_bytes_per_s']:.0f} B/s over paper30's "
                       f"{r['paper30']['whole_bytes_per_s']:.0f}")
            out.append(f"whole-stream missed: {clip} ({n}) {100 * (o / l - 1):+.1f} %: {how}")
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
    only_whole = "--only-whole" in sys.argv
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(
            lambda c: clip_runs(hanim, corpus, c, acl.get(c["clip"]), only_whole), clips))
    whole = whole_markdown(results)
    md = "" if only_whole else markdown(results)
    if opt("--json"):
        json.dump(results, open(opt("--json"), "w"), indent=1)
    if opt("--markdown"):
        open(opt("--markdown"), "w").write(md)
    if opt("--whole-markdown"):
        open(opt("--whole-markdown"), "w").write(whole)
    print(md + "\n" + whole)
    for line in whole_summary(results):
        print(line)
    if only_whole:
        return 0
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
