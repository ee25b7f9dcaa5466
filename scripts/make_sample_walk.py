#!/usr/bin/env python3
"""Writes samples/walk.bvh: the project's own motion, a walk cycle for the sample humanoid.

The skeleton is samples/figure.wrl's (same joint names, order and centres, from
make_sample_figure.py), so the clip plays on the figure joint for joint. Gait: 1.1 s per
cycle (two steps), 30 fps, 8 s walking forward along +Z at 1.2 m/s; hips, knees and ankles
swing as in a normal walk, the arms swing against the legs, the pelvis bobs and turns a little.
Usage: scripts/make_sample_walk.py [OUT.bvh]   (default: samples/walk.bvh beside this script)"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_sample_figure import JOINTS  # noqa: E402

FPS, SECONDS, CYCLE, SPEED = 30, 8.0, 1.1, 1.2
END_SITES = {"l_ankle": (0, -0.08, 0.16), "r_ankle": (0, -0.08, 0.16),
             "l_wrist": (0, -0.09, 0), "r_wrist": (0, -0.09, 0), "skullbase": (0, 0.24, 0)}


def bump(x, centre, width):
    """A smooth peak of height 1 at `centre` on the cycle [0, 1), wrapping round."""
    d = min(abs(x - centre), 1 - abs(x - centre))
    return math.exp(-(d / width) ** 2)


def angles(name, phase):
    """Z, X, Y rotation in degrees of a joint at gait phase (radians; 0 = left heel strike).
    Legs hang along -Y, so a negative X rotation swings a limb forward (+Z)."""
    x = (phase / (2 * math.pi) + (0.0 if name.startswith("l_") else 0.5)) % 1.0  # gait cycle
    if name.endswith("_hip"):
        # Flexion peaks late in swing (~25 deg), extension ~10 deg at push-off.
        return 0, -(8 + 17 * math.cos(2 * math.pi * (x - 0.87))), 0
    if name.endswith("_knee"):
        # Flexes ~60 deg in early swing, ~15 deg on loading, nearly straight at heel strike.
        return 0, 5 + 55 * bump(x, 0.72, 0.13) + 12 * bump(x, 0.15, 0.08), 0
    if name.endswith("_ankle"):
        return 0, 10 * bump(x, 0.62, 0.06) - 8 * bump(x, 0.45, 0.1), 0
    # Arms swing against the legs: forward while the other leg is forward.
    if name.endswith("_shoulder"):
        return (-6 if name[0] == "l" else 6), 18 * math.cos(2 * math.pi * x), 0
    if name.endswith("_elbow"):
        return 0, -12 - 10 * max(0.0, -math.cos(2 * math.pi * x)), 0
    if name == "vl5":
        return 0, 4, 5 * math.cos(phase)  # lean forward, counter-rotate the chest
    if name == "sacroiliac":
        return 3 * math.sin(phase), 0, -5 * math.cos(phase)
    if name == "skullbase":
        return 0, -3, -4 * math.cos(phase)  # keep the gaze steady
    return 0, 0, 0


def hierarchy():
    """The HIERARCHY section of a BVH of the sample figure's skeleton, as lines."""
    centre = {n: c for n, _, c in JOINTS}
    children = {}
    for n, p, _ in JOINTS:
        children.setdefault(p, []).append(n)
    lines = ["HIERARCHY"]

    def joint(name, depth):
        tab = "\t" * depth
        parent = next(p for n, p, _ in JOINTS if n == name)
        off = centre[name] if parent is None else tuple(
            a - b for a, b in zip(centre[name], centre[parent]))
        lines.append(f"{tab}{'ROOT' if parent is None else 'JOINT'} {name}")
        lines.append(tab + "{")
        lines.append(f"{tab}\tOFFSET {off[0]:.4f} {off[1]:.4f} {off[2]:.4f}")
        if parent is None:
            lines.append(f"{tab}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation")
        else:
            lines.append(f"{tab}\tCHANNELS 3 Zrotation Xrotation Yrotation")
        for c in children.get(name, []):
            joint(c, depth + 1)
        if name in END_SITES:
            e = END_SITES[name]
            lines.extend([f"{tab}\tEnd Site", tab + "\t{", f"{tab}\t\tOFFSET {e[0]} {e[1]} {e[2]}",
                          tab + "\t}"])
        lines.append(tab + "}")

    joint(JOINTS[0][0], 0)
    return lines


def write_bvh(out, rows):
    """Writes a BVH of the sample figure's skeleton with `rows` (root position then Z X Y
    rotations per joint in JOINTS order, degrees) at FPS."""
    lines = hierarchy()
    lines += ["MOTION", f"Frames: {len(rows)}", f"Frame Time: {1.0 / FPS:.7f}"]
    lines += [" ".join(f"{v:.4f}" for v in row) for row in rows]
    # The BVH order is depth first, as JOINTS is (each joint follows its parent's subtree).
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


def walk_rows(seconds=SECONDS, speed=SPEED):
    root = JOINTS[0][2]
    rows = []
    for f in range(int(seconds * FPS)):
        t = f / FPS
        phase = 2 * math.pi * t / CYCLE
        row = [root[0] + 0.015 * math.sin(phase), root[1] - 0.025 + 0.02 * math.cos(2 * phase),
               root[2] + speed * t]
        row += angles(JOINTS[0][0], phase)
        for name, _, _ in JOINTS[1:]:
            row += angles(name, phase)
        rows.append(row)
    return rows


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "samples", "walk.bvh")
    write_bvh(out, walk_rows())


if __name__ == "__main__":
    main()
