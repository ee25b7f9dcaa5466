#!/usr/bin/env python3
"""First frame of big ElevationGrid, Extrusion and Text worlds, fresh processes, hanim-view beside
Coin3D and view3dscene, and hanim-view's steady frame rate on them (issue 14). The grid and the
Extrusion are those of geometry_bench.cpp (a 1000 x 1000 grid, a 10,000-point helix spine
sweeping a 16-sided circle); the Text world is 10,000 glyphs (100 lines of 100 characters in one
Text node, FontStyle SANS). Each world has a Viewpoint so that every program looks at the same
thing. Every round runs each program once per world, interleaved, so a slow minute of the shared
machine hits all; the medians are printed as a Markdown table.

  hanim-view   --headless --size 640x480 --out F.png (OSMesa): process start to PNG on disk
  coinpeer     ../shared/tools/peers/coinpeer.cpp (Coin3D, GLX on the caller's X server):
               WORLD --time 0 --png F 640 480: process start to its picture on disk
  view3dscene  --geometry 640x480 --screenshot 0 F.png under the caller's X server: process
               start to PNG on disk (slow on the grid: about a minute; --view3dscene '' leaves it out)
  steady       hanim-view --headless --frames 0:N --timing: its own clock over the frame loop
               (each frame drawn and read back), frames per second

usage: xvfb-run -a -s '-screen 0 1024x768x24' tests/bench/geometry_first_frame.py \\
           --view build/viewer/view/hanim-view [--coin coinpeer] [--view3dscene view3dscene]
           [--rounds 5] [--frames 60] [--worlds grid,extrusion,text]
"""
import argparse
import math
import os
import re
import statistics
import subprocess
import tempfile
import time


def grid_world(n):
    rows = []
    for j in range(n):
        rows.append(" ".join("%g" % (0.5 * math.sin(i * 0.02) * math.cos(j * 0.03))
                             for i in range(n)))
    return ("#VRML V2.0 utf8\nViewpoint { position 5 8 20 orientation 1 0 0 -0.45 }\n"
            "Shape { appearance Appearance { material Material { } }\n"
            "geometry ElevationGrid { creaseAngle 1 xDimension %d zDimension %d "
            "xSpacing 0.01 zSpacing 0.01 height [\n%s\n] } }\n" % (n, n, "\n".join(rows)))


def extrusion_world(points):
    cs = ", ".join("%g %g" % (0.05 * math.cos(2 * math.pi * (k % 16) / 16),
                              -0.05 * math.sin(2 * math.pi * (k % 16) / 16)) for k in range(17))
    spine = ",\n".join("%g %g %g" % (math.cos(0.01 * k), 0.0005 * k, math.sin(0.01 * k))
                       for k in range(points))
    return ("#VRML V2.0 utf8\nViewpoint { position 0 2.5 9 }\n"
            "Shape { appearance Appearance { material Material { } }\n"
            "geometry Extrusion { creaseAngle 1 crossSection [ %s ] spine [\n%s\n] } }\n"
            % (cs, spine))


def text_world(lines, per_line):
    """lines x per_line glyphs, none of them a space (a space has no outline)."""
    alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
    strings = []
    for j in range(lines):
        strings.append('"%s"' % "".join(alphabet[(i * 7 + j * 3) % len(alphabet)]
                                         for i in range(per_line)))
    # The block is about 60 x 100 units (size 1, spacing 1): seen whole from z = 130.
    return ("#VRML V2.0 utf8\nViewpoint { position 30 -50 130 }\n"
            "Shape { appearance Appearance { material Material { diffuseColor 0.1 0.1 0.1 } }\n"
            "geometry Text { fontStyle FontStyle { family \"SANS\" } string [\n%s\n] } }\n"
            "Background { skyColor 1 1 1 }\n" % "\n".join(strings))


def timed(cmd, timeout=600):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                           errors="replace", timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "timed out"
    t = time.perf_counter() - t0
    return (t if p.returncode == 0 else None), p.stderr


def fmt(t):
    if t is None:
        return "failed"
    return "%.0f ms" % (1000 * t) if t < 10 else "%.1f s" % t


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--view", required=True, help="hanim-view")
    ap.add_argument("--coin", default="", help="coinpeer ('' leaves Coin3D out)")
    ap.add_argument("--view3dscene", default="", help="view3dscene ('' leaves it out)")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=60, help="frames of the steady run")
    ap.add_argument("--worlds", default="grid,extrusion,text")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="hanim-geometry-")
    make = {"grid": ("ElevationGrid 1000 x 1000", lambda: grid_world(1000)),
            "extrusion": ("Extrusion, 10,000-point spine", lambda: extrusion_world(10000)),
            "text": ("Text, 10,000 glyphs", lambda: text_world(100, 100))}
    paths = {}
    for key in a.worlds.split(","):
        name, gen = make[key]
        paths[name] = os.path.join(tmp, key + ".wrl")
        with open(paths[name], "w") as f:
            f.write(gen())
    tools = ["hanim-view"] + (["Coin3D"] if a.coin else []) + \
        (["view3dscene"] if a.view3dscene else [])
    runs = {(w, tool): [] for w in paths for tool in tools}
    fps = {w: [] for w in paths}
    errors = []
    posed = re.compile(r"([0-9.]+) frames/s posed and drawn")
    for r in range(a.rounds):
        for w, path in paths.items():
            for tool in tools:
                out = "%s.%s.png" % (path, tool)
                cmd = {"hanim-view": [a.view, "--headless", "--size", "640x480", "--out", out,
                                      "--quiet", path],
                       "Coin3D": [a.coin, path, "--time", "0", "--png", out, "640", "480"],
                       "view3dscene": [a.view3dscene, path, "--geometry", "640x480",
                                       "--no-sound", "--screenshot", "0", out]}[tool]
                t, err = timed(cmd)
                runs[(w, tool)].append(t)
                if t is None:
                    errors.append("%s, %s: %s" % (tool, w, err.strip()[-300:]))
            t, err = timed([a.view, "--headless", "--size", "640x480", "--frames",
                            "0:%d" % (a.frames - 1), "--timing", "--quiet", path])
            m = posed.search(err or "")
            fps[w].append(float(m.group(1)) if t is not None and m else None)
        print("round %d/%d done" % (r + 1, a.rounds), flush=True)

    def med(xs):
        ok = [x for x in xs if x is not None]
        return statistics.median(ok) if ok else None

    print("\n| first frame, fresh process, 640x480 (median of %d) | %s | hanim-view / Coin3D | "
          "hanim-view steady, frames/s |" % (a.rounds, " | ".join(tools)))
    print("|---|%s---|---|" % ("---|" * len(tools)))
    for w in paths:
        cells = [fmt(med(runs[(w, t)])) for t in tools]
        ours, coin = med(runs[(w, "hanim-view")]), med(runs.get((w, "Coin3D"), []))
        ratio = "%.2f" % (ours / coin) if ours and coin else "-"
        f = med(fps[w])
        print("| %s | %s | %s | %s |" % (w, " | ".join(cells), ratio,
                                         "%.1f" % f if f else "failed"))
    for e in errors:
        print("failure: " + e)


if __name__ == "__main__":
    main()
