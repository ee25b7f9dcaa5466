#!/usr/bin/env python3
"""Adversarial inputs for the parsers, and the time `hanim parse` (or `hanim motion` for BVH)
takes on each at SIZE_MB and at 4 x SIZE_MB megabytes: the growth exponent log(t4/t1)/log(4) is
about 1 for a linear path and 2 for a quadratic one, so a quadratic path cannot hide behind a
constant. A plain world is the reference. Needs /usr/bin/time (package time).

usage: worst_case.py HANIM [--size-mb N] [--runs K] [--markdown]
"""
import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time


def plain(n):
    unit = "Transform { translation 1 2 3 children [ Shape { geometry Box { size 1 2 3 } } ] }\n"
    return "#VRML V2.0 utf8\n" + unit * (n // len(unit))


def cases(n):
    h = "#VRML V2.0 utf8\n"
    yield "plain world (reference)", "wrl", plain(n)
    yield "one MFFloat of 2 M numbers", "wrl", h + "ScalarInterpolator { key [" + "0.5 " * (n // 4) + "] }\n"
    yield "unique DEF names", "wrl", h + "".join(f"DEF N{i} Group {{}}\n" for i in range(n // 20))
    yield "USE of one DEF, many times", "wrl", h + "DEF A Group {}\nGroup { children [" + "USE A " * (n // 6) + "] }\n"
    yield "ROUTEs between two nodes", "wrl", h + "DEF T TimeSensor {}\nDEF I ScalarInterpolator {}\n" + \
        "ROUTE T.fraction_changed TO I.set_fraction\n" * (n // 42)
    proto = "PROTO P [ field SFFloat a 1 exposedField MFNode c [] ] { Group { children IS c } }\n"
    yield "PROTO instances nested 500 deep, repeated", "wrl", h + proto + \
        ("P { c [ " * 500 + "] }" * 500 + "\n") * max(1, n // 5000)
    yield "nesting at the limit (511), repeated", "wrl", h + \
        ("Group { children [ " * 511 + "] }" * 511 + "\n") * max(1, n // 12000)
    yield "one string of N bytes", "wrl", h + 'WorldInfo { title "' + "a" * n + '" }\n'
    yield "errors on every line (diagnostics capped)", "wrl", h + "Bogus {}\n" * (n // 9)
    yield "comments only", "wrl", h + ("# " + "c" * 70 + "\n") * (n // 73)
    joints = 60
    hier = "HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    for i in range(1, joints):
        hier += f" JOINT J{i}\n {{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
    hier += " End Site\n {\n OFFSET 0 1 0\n }\n" + " }\n" * (joints - 1) + "}\n"
    row = " ".join(["1.234567"] * (3 + 3 * joints)) + "\n"
    frames = n // len(row)
    yield "BVH, 60 joints deep (one chain)", "bvh", hier + f"MOTION\nFrames: {frames}\nFrame Time: 0.0333333\n" + row * frames


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("hanim")
    ap.add_argument("--size-mb", type=float, default=10)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    n = int(a.size_mb * 1e6)
    rows = []

    def timed(name, ext, text, d):
        path = os.path.join(d, "case." + ext)
        with open(path, "w") as f:
            f.write(text)
        size = os.path.getsize(path)
        cmd = [a.hanim, "motion" if ext == "bvh" else "parse", path]
        times, peak = [], 0
        for _ in range(a.runs):
            # /usr/bin/time reports the peak of hanim itself (a child forked from this script
            # would count the script's own memory from before its exec).
            t = time.perf_counter()
            r = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
            times.append(time.perf_counter() - t)
            peak = max(peak, int(r.stderr.strip().splitlines()[-1]) * 1024)
        os.remove(path)
        return size, statistics.median(times), peak

    with tempfile.TemporaryDirectory() as d:
        big = {name: (ext, text) for name, ext, text in cases(4 * n)}
        for name, ext, text in cases(n):
            size1, t1, _ = timed(name, ext, text, d)
            size4, t4, peak4 = timed(name, *big[name], d)
            exponent = math.log(t4 / t1) / math.log(size4 / size1)
            rows.append((name, size1, t1, size4, t4, exponent, peak4))
            print(f"{name}: {size1 / 1e6:.1f} MB {t1:.3f} s, {size4 / 1e6:.1f} MB {t4:.3f} s, "
                  f"{size4 / 1e6 / t4:.0f} MB/s, exponent {exponent:.2f}, "
                  f"peak {peak4 / size4:.2f}x the file", file=sys.stderr)
    if a.markdown:
        print("| input | MB | median s | 4x MB | median s | MB/s at 4x | growth exponent "
              "| peak memory at 4x / file size |")
        print("|---|---|---|---|---|---|---|---|")
        for name, size1, t1, size4, t4, e, peak4 in rows:
            print(f"| {name} | {size1 / 1e6:.1f} | {t1:.3f} | {size4 / 1e6:.1f} | {t4:.3f} | "
                  f"{size4 / 1e6 / t4:.0f} | {e:.2f} | {peak4 / size4:.2f} |")


if __name__ == "__main__":
    main()
