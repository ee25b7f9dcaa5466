#!/usr/bin/env python3
"""hanim-view's frame time at minute 1 and minute 30 of a live stream, two builds side by side.

Usage: view_stream_side_by_side.py --before BENCH --after BENCH [--rounds N] [--reps R]

BENCH is hanim_view_stream_bench (tests/bench/view_stream_bench.cpp) of each build. Each round
runs both once, in alternating order (after first in odd rounds, before first in even ones),
each with R repetitions of BM_FrameWithNewBlock; the figures are medians over all repetitions
of all rounds, per build and stream length, of the time per frame drawn with a new block (CPU
time of the benchmark thread, and wall time), and the ratio minute 30 / minute 1.
Prints a Markdown table.
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, reps):
    out = subprocess.run(
        [binary, f"--benchmark_repetitions={reps}", "--benchmark_format=json"],
        check=True, capture_output=True, text=True, timeout=1800).stdout
    rows = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration" or b.get("error_occurred"):
            continue
        minute = int(b["name"].split("minute:")[1].split("/")[0])
        unit = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
        rows.setdefault(minute, []).append((b["cpu_time"] * unit, b["real_time"] * unit))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--reps", type=int, default=10)
    a = ap.parse_args()
    got = {"before": {}, "after": {}}
    for r in range(a.rounds):
        order = ["after", "before"] if r % 2 == 0 else ["before", "after"]
        for which in order:
            for minute, v in run(getattr(a, which), a.reps).items():
                got[which].setdefault(minute, []).extend(v)
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    print("| build | minute 1: CPU us (wall us) | minute 30: CPU us (wall us) | "
          "ratio minute 30 / minute 1 (CPU) | repetitions |")
    print("|---|---|---|---|---|")
    for which in ("before", "after"):
        med = {}
        for minute in (1, 30):
            v = got[which].get(minute, [])
            med[minute] = (statistics.median(x[0] for x in v) if v else float("nan"),
                           statistics.median(x[1] for x in v) if v else float("nan"), len(v))
        ratio = med[30][0] / med[1][0] if med[1][0] else float("nan")
        print(f"| {which} | {med[1][0]:.1f} ({med[1][1]:.1f}) | {med[30][0]:.1f} "
              f"({med[30][1]:.1f}) | {ratio:.2f} | {med[1][2]} + {med[30][2]} |")


if __name__ == "__main__":
    main()
