#!/usr/bin/env python3
"""Writes the sample scene: samples/scene.wrl, three copies of the sample figure side by side,
and three clips for them on the figure's skeleton (samples/march.bvh, wave.bvh, squat.bvh, 4 s
at 30 fps each). `hanim pack --world samples/scene.wrl samples/march.bvh samples/wave.bvh
samples/squat.bvh -o DIR` makes a stream of three characters, and each Humanoid's info entry
"hanim-stream-character=N" names the one it plays (docs/FORMAT.md 4.3.1). The humanoids are
written in another order than their characters (the middle one, character 1, first), so a
player that took file order instead of the entries would show it.
Usage: scripts/make_sample_scene.py [DIR]   (default: samples/ beside this script)"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_sample_figure import JOINTS, PROTOS, SHIRT, humanoid  # noqa: E402
from make_sample_walk import FPS, walk_rows, write_bvh  # noqa: E402

SECONDS = 4.0


def rows(pose):
    """Frames of a clip whose joint angles (Z, X, Y degrees) `pose(name, t)` gives; the root's
    position from pose("position", t)."""
    out = []
    for f in range(int(SECONDS * FPS)):
        t = f / FPS
        row = list(pose("position", t))
        for name, _, _ in JOINTS:
            row += pose(name, t)
        out.append(row)
    return out


def wave(name, t):
    """Standing, the right arm raised and waving at 1.25 Hz, the head turning to follow."""
    root = JOINTS[0][2]
    s = math.sin(2 * math.pi * 1.25 * t)
    if name == "position":
        return root[0], root[1], root[2]
    if name == "r_shoulder":
        return -150 - 10 * s, 0, 0  # the arm up and out to the side, swaying
    if name == "r_elbow":
        return -30 + 25 * s, 0, 0
    if name == "l_shoulder":
        return 8, 0, 0
    if name == "skullbase":
        return 0, 0, -15 + 5 * s
    return 0, 0, 0


def squat(name, t):
    """Knee bends, one every 2 s: the root goes down 0.3 m, arms forward for balance."""
    root = JOINTS[0][2]
    d = 0.5 - 0.5 * math.cos(2 * math.pi * t / 2.0)  # 0 standing .. 1 down
    if name == "position":
        return root[0], root[1] - 0.3 * d, root[2]
    if name.endswith("_hip"):
        return 0, -80 * d, 0
    if name.endswith("_knee"):
        return 0, 110 * d, 0
    if name.endswith("_ankle"):
        return 0, -30 * d, 0
    if name.endswith("_shoulder"):
        return 0, -80 * d, 0
    if name == "vl5":
        return 0, 20 * d, 0
    return 0, 0, 0


# (DEF prefix, name, character, x, shirt colour), in file order.
FIGURES = [("waver_", "waver", 1, 0.0, "0.80 0.35 0.25"),
           ("marcher_", "marcher", 0, -1.2, SHIRT),
           ("squatter_", "squatter", 2, 1.2, "0.30 0.65 0.35")]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "samples")
    # March: the walk in place (no travel), so the three stay side by side.
    write_bvh(os.path.join(out, "march.bvh"), walk_rows(SECONDS, 0.0))
    write_bvh(os.path.join(out, "wave.bvh"), rows(wave))
    write_bvh(os.path.join(out, "squat.bvh"), rows(squat))
    with open(os.path.join(out, "scene.wrl"), "w") as f:
        f.write("#VRML V2.0 utf8 hanim-stream sample scene\n")
        f.write("# Written by scripts/make_sample_scene.py; edit that, not this file.\n")
        f.write("# Three sample figures, each playing the character of a scene stream that its\n")
        f.write("# info entry hanim-stream-character=N names (march.bvh, wave.bvh, squat.bvh).\n\n")
        f.write(PROTOS)
        f.write('\nNavigationInfo { type [ "EXAMINE" "ANY" ] headlight TRUE }\n')
        f.write('Viewpoint { position 0.3 1.0 4.1 orientation 0 1 0 0.07 fieldOfView 0.8 '
                'description "front" }\n')
        f.write('Background { skyColor 0.78 0.84 0.9 }\n\n')
        for prefix, name, character, x, shirt in FIGURES:
            text = humanoid(prefix, name,
                            ("hanim-stream-character=%d" % character, "authorName=hanim-stream",
                             "copyright=CC0, written for hanim-stream"),
                            "  translation %.1f 0 0\n" % x)
            f.write(text.replace(SHIRT, shirt) + "\n")


if __name__ == "__main__":
    main()
