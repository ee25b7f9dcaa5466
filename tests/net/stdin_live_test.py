#!/usr/bin/env python3
"""`hanim serve --stdin NAME --skeleton SKEL`: frames written to the server's standard input by
another program are encoded block by block as they arrive and streamed live. This test is that
other program: it writes a known motion at 30 frames per second (the root moving 1 cm per frame
along x, every joint turning about x with the frame number), plays the live raw representation
with `hanim play --out`, and checks the recorded frames are the ones it wrote, in order, none
twice. Bad lines (a wrong value count) are skipped with a message, not fatal.

usage: stdin_live_test.py HANIM SKELETON.bvh
"""
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
import time


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def main():
    hanim, skel = sys.argv[1], sys.argv[2]
    joints = sum(1 for line in open(skel) if re.match(r"\s*(ROOT|JOINT)\s", line))
    server = subprocess.Popen([hanim, "serve", "--port", "0", "--stdin", "cap", "--skeleton", skel],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, bufsize=1)
    line = server.stdout.readline()
    m = re.match(r"serving (http://[\d.:]+)/streams", line)
    if not m:
        fail("no 'serving' line: " + line + server.stderr.read())
    base = m.group(1)

    stop = threading.Event()

    def feed():
        start = time.monotonic()
        server.stdin.write("not a frame\n")  # skipped with a message
        for f in range(10 * 30):
            if stop.is_set():
                break
            time.sleep(max(0.0, start + f / 30 - time.monotonic()))
            angle = 0.001 * f
            values = [0.01 * f, 1.0, 0.0] + [1.0, 0.0, 0.0, angle] * joints
            server.stdin.write(" ".join(f"{v:.6f}" for v in values) + "\n")
            server.stdin.flush()

    feeder = threading.Thread(target=feed)
    feeder.start()
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "got.bvh")
        play = subprocess.run([hanim, "play", base + "/streams/cap/raw", "--out", out,
                               "--duration", "4"], capture_output=True, text=True, timeout=60)
        stop.set()
        feeder.join()
        server.terminate()
        _, err = server.communicate(timeout=10)
        if play.returncode != 0:
            fail("hanim play: " + play.stdout + play.stderr)
        if "frame skipped" not in err:
            fail("the bad line was not reported: " + err)
        text = open(out).read()
    rows = text.split("Frame Time:")[1].strip().splitlines()[1:]
    if len(rows) < 60:
        fail(f"only {len(rows)} frames recorded")
    xs = [float(r.split()[0]) for r in rows]
    # Root x is 0.01 per frame, in the BVH's units: consecutive frames differ by one step.
    steps = [round((b - a) / 0.01, 3) for a, b in zip(xs, xs[1:])]
    if any(s != 1.0 for s in steps):
        fail(f"frames out of order, missing or repeated: steps {sorted(set(steps))}")
    # Every frame's rotations are the ones written for it: root and first joint (channels
    # Zrotation Xrotation Yrotation) turned 0.001 rad per frame about x (raw is float32).
    f0 = round(xs[0] / 0.01)
    for k, r in enumerate(rows):
        v = [float(x) for x in r.split()]
        deg = math.degrees(0.001 * (f0 + k))
        for z, x, y in ((v[3], v[4], v[5]), (v[6], v[7], v[8])):
            if abs(x - deg) > 1e-3 or abs(z) > 1e-3 or abs(y) > 1e-3:
                fail(f"frame {f0 + k}: rotation {z} {x} {y}, expected 0 {deg} 0")
    print(f"ok: {len(rows)} frames from the live stdin stream, frames {f0}..{f0 + len(rows) - 1}")


if __name__ == "__main__":
    main()
