#!/usr/bin/env python3
"""hanim-view's frame time at minute 1 and minute 30 of a live stream, two builds side by side.

Usage: view_stream_side_by_side.py --before BENCH --after BENCH [--rounds N] [--reps R]
                                   [--json OUT.json]

BENCH is hanim_view_stream_bench (tests/bench/view_stream_bench.cpp) of each build. Each round
runs both once, in alternating order (after first in odd rounds, before first in even ones),
each with R repetitions of every benchmark (one frame each), the repetitions of the cases
interleaved in random order (so no case always runs first); the figures are medians over all
repetitions of all rounds, per build and case, of the time of a frame drawn with a new block
(CPU time of the benchmark thread, and wall time), the ratio minute 30 / minute 1, and the
quartiles of the CPU times (their spread: what "equal within noise" is judged against), and
the median count of minor page faults in the timed frame.
Prints a Markdown table.
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, reps):
    out = subprocess.run(
        [binary, f"--benchmark_repetitions={reps}", "--benchmark_format=json",
         "--benchmark_enable_random_interleaving=true"],
        check=True, capture_output=True, text=True, timeout=1800).stdout
    rows = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        name = b["run_name"].split("/iterations:")[0]
        unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
        rows.setdefault(name, []).append(
            (b["cpu_time"] * unit, b["real_time"] * unit, b.get("minor_faults", float("nan"))))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=10)
    ap.add_argument("--json", help="also write every repetition's figures here")
    a = ap.parse_args()
    got = {"before": {}, "after": {}}
    for r in range(a.rounds):
        order = ["after", "before"] if r % 2 == 0 else ["before", "after"]
        for which in order:
            for name, v in run(getattr(a, which), a.reps).items():
                got[which].setdefault(name, []).extend(v)
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(got, f)
    one, thirty = "BM_FrameWithNewBlock/minute:1", "BM_FrameWithNewBlock/minute:30"
    grow = [n for n in got["after"] if n.startswith("BM_FrameWhenVectorsGrow")]

    def med(which, name):
        v = got[which].get(name, [])
        if not v:
            return float("nan"), float("nan"), 0, float("nan")
        return (statistics.median(x[0] for x in v), statistics.median(x[1] for x in v), len(v),
                statistics.median(x[2] for x in v))

    def quartiles(which, name):
        v = sorted(x[0] for x in got[which].get(name, []))
        if len(v) < 4:
            return "-"
        q = statistics.quantiles(v, n=4)
        return f"{q[0]:.1f}-{q[2]:.1f}"

    print("| build | minute 1: CPU us (wall us) | minute 30: CPU us (wall us) | "
          "ratio minute 30 / minute 1 (CPU) | CPU us quartiles, minute 1 / minute 30 | "
          "the frame where the vectors grow (" +
          (grow[0].split("/")[1] if grow else "-") + "): CPU us (wall us) | "
          "page faults of the frame, minute 1 / 30 / growing | repetitions each |")
    print("|---|---|---|---|---|---|---|---|")
    for which in ("before", "after"):
        m1, m30 = med(which, one), med(which, thirty)
        g = med(which, grow[0]) if grow else (float("nan"), float("nan"), 0, float("nan"))
        print(f"| {which} | {m1[0]:.1f} ({m1[1]:.1f}) | {m30[0]:.1f} ({m30[1]:.1f}) | "
              f"{m30[0] / m1[0]:.2f} | {quartiles(which, one)} / {quartiles(which, thirty)} | "
              f"{g[0]:.1f} ({g[1]:.1f}) | {m1[3]:.0f} / {m30[3]:.0f} / {g[3]:.0f} | {m1[2]} |")

if __name__ == "__main__":
    main()
