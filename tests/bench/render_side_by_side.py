#!/usr/bin/env python3
"""Renderer figures side by side with Coin3D and view3dscene, for scripts/bench_render.sh.

Every measurement is a fresh process timed by wall clock, the tools interleaved round by round
(so a slow minute of a shared machine hits all of them), the median of the rounds reported.
Runs under one X server (the caller's xvfb-run), which the peers need; its start-up is not
counted for anyone.

  first frame   the process from start to its picture on disk: hanim-view --headless (PNG),
                coinpeer --png (PPM), view3dscene --screenshot (PNG)
  throughput    hanim-view --headless --timing with no output: frames posed (stream decode,
                FK) and drawn and read back per second, from its own clock over the frame
                loop; beside it Coin's time to render its one frame (coinpeer draws one)

Prints a Markdown table; --json writes the raw runs. Exit 1 with --strict when a target is
missed: the big world's first frame in at most a third of Coin's time, a small world's first
PNG in under 100 ms.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd, timeout):
    """Wall time of one run (seconds), its stderr; None for the time when it failed. A command
    may start with a dict: environment variables to set for it."""
    env = None
    if cmd and isinstance(cmd[0], dict):
        env = dict(os.environ, **cmd[0])
        cmd = cmd[1:]
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                           timeout=timeout, text=True, errors="replace", env=env)
    except subprocess.TimeoutExpired:
        return None, "timed out after %g s" % timeout
    t = time.perf_counter() - t0
    if p.returncode != 0:
        return None, p.stderr
    return t, p.stderr


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt_s(t):
    if t is None:
        return "failed"
    return "%.0f ms" % (t * 1e3) if t < 1 else "%.2f s" % t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--view", required=True, help="hanim-view (Release)")
    ap.add_argument("--coin", required=True, help="coinpeer")
    ap.add_argument("--view3dscene", default="", help="view3dscene, '' to leave it out")
    ap.add_argument("--big", required=True)
    ap.add_argument("--small", required=True)
    ap.add_argument("--nancy", required=True, help="nancy_h-anim.wrl")
    ap.add_argument("--nancy-stream", required=True, help="her walk encoded as .hms")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--frames", type=int, default=300, help="frames per throughput run")
    ap.add_argument("--view3dscene-big", action="store_true",
                    help="also time view3dscene on the big world (about 4 minutes a run)")
    ap.add_argument("--empty", default="", help="an empty program (the process floor)")
    ap.add_argument("--empty-osmesa", default="", help="the same linked to libOSMesa")
    ap.add_argument("--json", default="")
    ap.add_argument("--strict", action="store_true")
    a = ap.parse_args()
    if not os.environ.get("DISPLAY"):
        sys.exit("render_side_by_side: no DISPLAY (run it under xvfb-run)")

    tmp = tempfile.mkdtemp(prefix="bench_render_")
    png = lambda name: os.path.join(tmp, name)
    first = {  # name -> tool -> command
        "big": {
            "hanim-view": [a.view, "--headless", a.big, "--size", "640x480", "--out",
                           png("ours_big.png"), "--quiet"],
            "coin": [a.coin, a.big, "--time", "0", "--png", png("coin_big.png"), "640", "480"],
        },
        "small": {
            "hanim-view": [a.view, "--headless", a.small, "--size", "400x300", "--out",
                           png("ours_small.png"), "--quiet"],
            "coin": [a.coin, a.small, "--time", "0", "--png", png("coin_small.png"), "400",
                     "300"],
        },
        "nancy": {
            "hanim-view": [a.view, "--headless", a.nancy, "--size", "640x480", "--out",
                           png("ours_nancy.png"), "--quiet"],
            "coin": [a.coin, a.nancy, "--time", "0", "--png", png("coin_nancy.png"), "640",
                     "480"],
        },
    }
    # The same hanim-view with its heap in 4 KiB pages, for the effect of heap.cpp.
    pages_4k = {"HANIM_VIEW_HUGE_HEAP": "0"}
    for world in ("big", "small"):
        first[world]["hanim-view, 4 KiB pages"] = [pages_4k] + first[world]["hanim-view"]
    if a.empty and a.empty_osmesa:
        first["floor"] = {"empty": [a.empty], "empty-osmesa": [a.empty_osmesa]}
    if a.view3dscene:
        first["small"]["view3dscene"] = [a.view3dscene, a.small, "--geometry", "400x300",
                                         "--screenshot", "0", png("v3d_small.png")]
        if a.view3dscene_big:
            first["big"]["view3dscene"] = [a.view3dscene, a.big, "--geometry", "640x480",
                                           "--screenshot", "0", png("v3d_big.png")]
    last = a.frames - 1
    steady = {
        "nancy": [a.view, "--headless", a.nancy, a.nancy_stream, "--size", "640x480", "--frames",
                  "0:%d" % last, "--timing", "--quiet"],
        "big": [a.view, "--headless", a.big, "--size", "640x480", "--frames", "0:%d" % last,
                "--timing", "--quiet"],
    }

    times = {w: {t: [] for t in tools} for w, tools in first.items()}
    coin_frame = {w: [] for w in first}
    fps = {w: [] for w in steady}
    errors = []
    rendered = re.compile(r"rendered in ([0-9.]+) ms")
    posed = re.compile(r"([0-9.]+) frames/s posed and drawn")
    for r in range(a.runs):
        for world, tools in first.items():
            for tool, cmd in tools.items():
                t, err = run(cmd, 900 if tool == "view3dscene" else 120)
                times[world][tool].append(t)
                if t is None:
                    errors.append("%s %s: %s" % (tool, world, err.strip()[-300:]))
                if tool == "coin" and t is not None:
                    m = rendered.search(err)
                    coin_frame[world].append(float(m.group(1)) / 1e3 if m else None)
        for world, cmd in steady.items():
            t, err = run(cmd, 600)
            m = posed.search(err or "")
            fps[world].append(float(m.group(1)) if t is not None and m else None)
            if t is None or not m:
                errors.append("hanim-view throughput %s: %s" % (world, (err or "").strip()[-300:]))
        print("round %d/%d done" % (r + 1, a.runs), file=sys.stderr)

    med = {w: {t: median(v) for t, v in tools.items()} for w, tools in times.items()}
    out = []
    out.append("| first frame (fresh process, picture written) | hanim-view | Coin3D | view3dscene "
               "| target |")
    out.append("|---|---|---|---|---|")
    big_ours, big_coin = med["big"]["hanim-view"], med["big"]["coin"]
    small_ours = med["small"]["hanim-view"]
    ok_big = big_ours is not None and big_coin is not None and big_ours <= big_coin / 3
    ok_small = small_ours is not None and small_ours < 0.1
    v3d_big = fmt_s(med["big"]["view3dscene"]) if "view3dscene" in med["big"] else \
        "not run (232 s in peers/README.md)"
    out.append("| big world, 640x480 | %s | %s | %s | <= Coin / 3 = %s: %s |" % (
        fmt_s(big_ours), fmt_s(big_coin), v3d_big,
        fmt_s(big_coin / 3) if big_coin else "?", "met" if ok_big else "missed"))
    out.append("| small world, 400x300 | %s | %s | %s | < 100 ms: %s |" % (
        fmt_s(small_ours), fmt_s(med["small"]["coin"]),
        fmt_s(med["small"].get("view3dscene")) if "view3dscene" in med["small"] else "not run",
        "met" if ok_small else "missed"))
    out.append("| Nancy, 640x480 | %s | %s | - | - |" % (fmt_s(med["nancy"]["hanim-view"]),
                                                      fmt_s(med["nancy"]["coin"])))
    out.append("")
    out.append("| same rounds | wall time, median |")
    out.append("|---|---|")
    for world, label in (("big", "big world"), ("small", "small world")):
        out.append("| hanim-view, %s, heap in 4 KiB pages | %s |" % (
            label, fmt_s(med[world]["hanim-view, 4 KiB pages"])))
    if "floor" in med:
        out.append("| empty program | %s |" % fmt_s(med["floor"]["empty"]))
        out.append("| empty program linked to libOSMesa | %s |" % fmt_s(med["floor"]["empty-osmesa"]))
    out.append("")
    out.append("| steady headless throughput, 640x480, %d frames | hanim-view | ms per frame "
               "| Coin3D, its one frame rendered |" % a.frames)
    out.append("|---|---|---|---|")
    names = {"nancy": "Nancy walking, her walk streamed (.hms decode + FK + draw + read back)",
             "big": "big world, its own animation on the first humanoid (FK + draw + read back)"}
    for world in steady:
        f = median(fps[world])
        cf = median(coin_frame[world])
        out.append("| %s | %s | %s | %s |" % (
            names[world], "%.0f frames/s" % f if f else "failed", "%.1f" % (1e3 / f) if f else "-",
            "%.1f ms" % (cf * 1e3) if cf else "-"))
    print("\n".join(out))
    if errors:
        print("\nfailures:\n" + "\n".join("  " + e for e in errors))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"first_frame_s": times, "coin_render_s": coin_frame,
                       "throughput_fps": fps, "runs": a.runs, "frames": a.frames,
                       "errors": errors}, f, indent=1)
    if a.strict and not (ok_big and ok_small):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
