#!/usr/bin/env python3
"""Writes samples/skinned.wrl: the sample figure's 17-joint skeleton (scripts/make_sample_figure.py)
wearing one continuous H-Anim 1.1 skin instead of rigid segment geometry. Every limb, the torso,
neck and head are tubes of rings around the bones; a ring belongs to the joint whose bone it is
on, and rings near a joint blend the two joints' weights, so the skin bends smoothly there when
the figure moves (linear blend skinning; hanim-view does it on the GPU).
Usage: scripts/make_skinned_figure.py [OUT.wrl]   (default: samples/skinned.wrl beside this script)"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_sample_figure as figure  # noqa: E402  (the skeleton and colours are shared)

SIDES = 12  # vertices per ring
CENTRE = {name: c for name, _, c in figure.JOINTS}


class Skin:
    def __init__(self):
        self.points = []   # (x, y, z)
        self.weights = []  # per point: {joint: weight}
        self.shapes = []   # (colour, faces)

    def ring(self, x, y, z, rx, rz, weights):
        """SIDES points around the vertical line through (x, y, z); angle runs from +X to +Z."""
        first = len(self.points)
        for k in range(SIDES):
            a = 2 * math.pi * k / SIDES
            self.points.append((x + rx * math.cos(a), y, z + rz * math.sin(a)))
            self.weights.append(weights)
        return list(range(first, first + SIDES))

    def tube(self, rings, colour):
        """Rings from top to bottom as (x, y, z, rx, rz, weights), capped at both ends. Faces wind
        counterclockwise seen from outside."""
        ids = [self.ring(*r) for r in rings]
        faces = []
        for top, bottom in zip(ids, ids[1:]):
            for k in range(SIDES):
                n = (k + 1) % SIDES
                faces.append([top[k], top[n], bottom[n], bottom[k]])
        faces.append(list(reversed(ids[0])))  # the top cap faces +Y
        faces.append(list(ids[-1]))           # the bottom cap faces -Y
        self.shapes.append((colour, faces))


def blend(a, b, t):
    """Weights moving from joint a (t <= 0) to joint b (t >= 1), smoothly."""
    t = min(1.0, max(0.0, t))
    t = t * t * (3 - 2 * t)
    if t <= 0:
        return {a: 1.0}
    if t >= 1:
        return {b: 1.0}
    return {a: 1.0 - t, b: t}


def along(bones, y):
    """The weights at height y on a vertical chain of bones [(joint, y_top, y_bottom)] listed top
    to bottom, each bone's bottom the next one's top: the bone's joint, blended with the
    neighbouring bone's within `band` metres of the joint between them (half and half there)."""
    band = 0.05
    i = next((k for k, (_, _, bottom) in enumerate(bones) if y >= bottom), len(bones) - 1)
    joint, top, bottom = bones[i]
    if i > 0 and y > top - band:
        return blend(bones[i - 1][0], joint, (top + band - y) / (2 * band))
    if i + 1 < len(bones) and y < bottom + band:
        return blend(joint, bones[i + 1][0], (bottom + band - y) / (2 * band))
    return {joint: 1.0}


def lerp_centre(a, b, y):
    """The point of segment a-b (joint centres) at height y."""
    pa, pb = CENTRE[a], CENTRE[b]
    t = 0.0 if pa[1] == pb[1] else min(1.0, max(0.0, (pa[1] - y) / (pa[1] - pb[1])))
    return tuple(p + (q - p) * t for p, q in zip(pa, pb))


def build():
    s = Skin()
    c = CENTRE
    for side in "lr":
        hip, knee, ankle = side + "_hip", side + "_knee", side + "_ankle"
        # Leg: hip bone down to the knee, knee bone down to the ankle, top inside the pelvis.
        bones = [("sacroiliac", 1.0, c[hip][1]), (hip, c[hip][1], c[knee][1]),
                 (knee, c[knee][1], c[ankle][1])]
        rings = []
        for y in [0.93, 0.88, 0.82, 0.74, 0.66, 0.58, 0.54, 0.50, 0.46, 0.40, 0.32, 0.24, 0.16,
                  0.10]:
            x, _, z = lerp_centre(hip, knee, y) if y > c[knee][1] else lerp_centre(knee, ankle, y)
            r = 0.078 - 0.03 * (0.93 - y) / 0.83 if y > 0.5 else 0.056 - 0.016 * (0.5 - y) / 0.4
            rings.append((x, y, z, r, r, along(bones, y)))
        s.tube(rings, figure.TROUSERS)
        # Foot: a flat puck reaching forward, on the ankle, its top blending into the shin.
        x = c[ankle][0]
        s.tube([(x, 0.11, 0.03, 0.045, 0.07, {ankle: 0.7, knee: 0.3}),
                (x, 0.07, 0.05, 0.055, 0.13, {ankle: 1.0}),
                (x, 0.0, 0.05, 0.055, 0.13, {ankle: 1.0})], figure.SHOES)
        shoulder, elbow, wrist = side + "_shoulder", side + "_elbow", side + "_wrist"
        arm = [("vc4", 1.5, c[shoulder][1]), (shoulder, c[shoulder][1], c[elbow][1]),
               (elbow, c[elbow][1], c[wrist][1]), (wrist, c[wrist][1], 0.70)]
        tip = c[wrist][1] - 0.16

        def arm_ring(y, r, rz=None):
            if y > c[elbow][1]:
                x, _, z = lerp_centre(shoulder, elbow, y)
            elif y > c[wrist][1]:
                x, _, z = lerp_centre(elbow, wrist, y)
            else:
                x, _, z = c[wrist]
            return (x, y, z, r, rz if rz else r, along(arm, y))

        # Sleeve to just below the elbow, then the bare forearm and the hand (flat, wider in z).
        s.tube([arm_ring(y, r) for y, r in [(1.47, 0.05), (1.42, 0.052), (1.34, 0.048),
                                            (1.24, 0.046), (1.17, 0.044), (1.13, 0.043),
                                            (1.10, 0.042)]], figure.SHIRT)
        s.tube([arm_ring(1.115, 0.036), arm_ring(1.05, 0.035), arm_ring(0.97, 0.033),
                arm_ring(0.90, 0.03), arm_ring(0.87, 0.028), arm_ring(0.84, 0.022, 0.042),
                arm_ring(0.78, 0.022, 0.045), arm_ring(tip + 0.02, 0.018, 0.036),
                arm_ring(tip, 0.01, 0.02)], figure.SKIN)
    # Torso: pelvis (sacroiliac) below the waist, lower back (vl5), chest (vc4).
    spine = [("vc4", 1.6, c["vc4"][1]), ("vl5", c["vc4"][1], 1.02), ("sacroiliac", 1.02, 0.8)]

    def torso(y, rx, rz):
        return (0.0, y, -0.01, rx, rz, along(spine, y))

    s.tube([torso(1.02, 0.15, 0.09), torso(0.96, 0.155, 0.095), torso(0.90, 0.16, 0.095),
            torso(0.84, 0.15, 0.09)], figure.TROUSERS)
    s.tube([torso(1.49, 0.12, 0.08), torso(1.45, 0.18, 0.1), torso(1.38, 0.18, 0.1),
            torso(1.28, 0.165, 0.095), torso(1.18, 0.15, 0.09), torso(1.10, 0.145, 0.088),
            torso(1.04, 0.148, 0.09)], figure.SHIRT)
    # Neck and head: the neck blends the chest into the skull; the head is the skull's.
    neck = [("skullbase", 1.8, c["skullbase"][1]), ("vc4", c["skullbase"][1], 1.3)]
    head_rings = [(0.0, 1.60, 0.0, 0.045, 0.045, along(neck, 1.60)),
                  (0.0, 1.55, 0.0, 0.048, 0.048, along(neck, 1.55)),
                  (0.0, 1.48, -0.01, 0.05, 0.05, along(neck, 1.48))]
    s.tube(head_rings, figure.SKIN)
    ring = []
    for k in range(9):
        a = math.pi * (k + 0.5) / 9  # from just below the crown to just above the chin
        y = 1.66 + 0.11 * math.cos(a)
        r = 0.11 * math.sin(a)
        ring.append((0.0, y, 0.01, r * 0.9, r, {"skullbase": 1.0}))
    s.tube(ring, figure.SKIN)
    return s




def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "samples", "skinned.wrl")
    skin = build()
    by_joint = {name: [] for name, _, _ in figure.JOINTS}
    for i, w in enumerate(skin.weights):
        total = sum(w.values())
        for joint, value in w.items():
            by_joint[joint].append((i, value / total))
    kids = {name: [] for name, _, _ in figure.JOINTS}
    for name, parent, _ in figure.JOINTS:
        if parent:
            kids[parent].append(name)
    lines = []

    def joint(name, depth):
        pad = "  " * depth
        lines.append('%sDEF hanim_%s Joint { name "%s" center %.3f %.3f %.3f' %
                     ((pad, name, name) + CENTRE[name]))
        if by_joint[name]:
            lines.append('%s  skinCoordIndex [ %s ]' %
                         (pad, " ".join(str(i) for i, _ in by_joint[name])))
            lines.append('%s  skinCoordWeight [ %s ]' %
                         (pad, " ".join("%.4g" % v for _, v in by_joint[name])))
        lines.append('%s  children [' % pad)
        for k in kids[name]:
            joint(k, depth + 2)
        lines.append("%s] }" % pad)

    joint("HumanoidRoot", 2)
    with open(out, "w") as f:
        f.write("#VRML V2.0 utf8 hanim-stream skinned sample figure\n")
        f.write("# Written by scripts/make_skinned_figure.py; edit that, not this file.\n")
        f.write("# H-Anim 1.1 humanoid, LOA-1: the 17 joints of samples/figure.wrl under one "
                "continuous skin of %d points.\n\n" % len(skin.points))
        f.write(figure.protos(skin=True))
        f.write('\nNavigationInfo { type [ "EXAMINE" "ANY" ] headlight TRUE }\n')
        f.write('Viewpoint { position 2.4 1.1 3.6 orientation 0 1 0 0.55 fieldOfView 0.8 '
                'description "three-quarter" }\n')
        f.write('Background { skyColor 0.78 0.84 0.9 }\n\n')
        f.write('DEF hanim_Skinned Humanoid {\n  name "skinned"\n  version "1.1"\n')
        f.write('  info [ "authorName=hanim-stream" "copyright=CC0, written for hanim-stream" ]\n')
        f.write('  skinCoord DEF hanim_SkinCoord Coordinate { point [\n')
        for i in range(0, len(skin.points), 4):
            f.write("    " + ", ".join("%.4f %.4f %.4f" % p for p in skin.points[i:i + 4]) + ",\n")
        f.write('  ] }\n  skin [\n')
        for colour, faces in skin.shapes:
            f.write('    Shape { appearance Appearance { material Material { diffuseColor %s } }\n'
                    '      geometry IndexedFaceSet { coord USE hanim_SkinCoord creaseAngle 1.2\n'
                    '        coordIndex [\n' % colour)
            for face in faces:
                f.write("          " + " ".join(str(i) for i in face) + " -1\n")
            f.write('        ] } }\n')
        f.write('  ]\n  humanoidBody [\n')
        f.write("\n".join(lines) + "\n")
        f.write('  ]\n  joints [ %s ]\n}\n' % " ".join("USE hanim_" + n for n, _, _ in figure.JOINTS))


if __name__ == "__main__":
    main()
