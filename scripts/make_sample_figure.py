#!/usr/bin/env python3
"""Writes samples/figure.wrl: the project's own H-Anim 1.0 humanoid (LOA-1, 17 joints as in Nancy), with a
Segment of real geometry (cylinders, boxes, spheres) per joint so it looks like a figure.
Usage: scripts/make_sample_figure.py [OUT.wrl]   (default: samples/figure.wrl beside this script)"""
import os
import sys

# name: (parent, centre x y z) in metres; +X is the figure's left, +Y up, +Z forward.
JOINTS = [
    ("HumanoidRoot", None, (0, 0.95, 0)),
    ("sacroiliac", "HumanoidRoot", (0, 0.95, 0)),
    ("l_hip", "sacroiliac", (0.09, 0.92, 0)), ("l_knee", "l_hip", (0.09, 0.50, 0.01)),
    ("l_ankle", "l_knee", (0.09, 0.08, 0)),
    ("r_hip", "sacroiliac", (-0.09, 0.92, 0)), ("r_knee", "r_hip", (-0.09, 0.50, 0.01)),
    ("r_ankle", "r_knee", (-0.09, 0.08, 0)),
    ("vl5", "HumanoidRoot", (0, 1.05, -0.01)), ("vc4", "vl5", (0, 1.45, -0.02)),
    ("skullbase", "vc4", (0, 1.55, 0)),
    ("l_shoulder", "vc4", (0.19, 1.42, -0.02)), ("l_elbow", "l_shoulder", (0.20, 1.13, -0.03)),
    ("l_wrist", "l_elbow", (0.21, 0.87, 0)),
    ("r_shoulder", "vc4", (-0.19, 1.42, -0.02)), ("r_elbow", "r_shoulder", (-0.20, 1.13, -0.03)),
    ("r_wrist", "r_elbow", (-0.21, 0.87, 0)),
]
SKIN, SHIRT, TROUSERS, SHOES = "0.87 0.69 0.55", "0.20 0.45 0.75", "0.25 0.25 0.32", "0.15 0.1 0.08"


def limb(a, b, radius, colour):
    """A cylinder from point a to point b (limbs hang nearly vertical in the rest pose)."""
    mid = tuple((p + q) / 2 for p, q in zip(a, b))
    height = abs(a[1] - b[1])
    return ('Transform { translation %.3f %.3f %.3f children Shape { appearance Appearance { '
            'material Material { diffuseColor %s } } geometry Cylinder { radius %.3f height %.3f } } }'
            % (mid + (colour, radius, height)))


def box(centre, size, colour):
    return ('Transform { translation %.3f %.3f %.3f children Shape { appearance Appearance { '
            'material Material { diffuseColor %s } } geometry Box { size %.3f %.3f %.3f } } }'
            % (centre + (colour,) + size))


def sphere(centre, radius, colour):
    return ('Transform { translation %.3f %.3f %.3f children Shape { appearance Appearance { '
            'material Material { diffuseColor %s } } geometry Sphere { radius %.3f } } }'
            % (centre + (colour, radius)))


def segments():
    c = {name: centre for name, _, centre in JOINTS}
    seg = {
        "sacroiliac": ("pelvis", box((0, 0.93, 0), (0.30, 0.16, 0.18), TROUSERS)),
        "vl5": ("l5", box((0, 1.17, -0.01), (0.30, 0.26, 0.17), SHIRT)),
        "vc4": ("c7", box((0, 1.37, -0.02), (0.36, 0.18, 0.19), SHIRT)),
        "skullbase": ("skull", sphere((0, 1.66, 0.01), 0.11, SKIN)),
    }
    for s in "lr":
        seg[s + "_hip"] = (s + "_thigh", limb(c[s + "_hip"], c[s + "_knee"], 0.07, TROUSERS))
        seg[s + "_knee"] = (s + "_calf", limb(c[s + "_knee"], c[s + "_ankle"], 0.055, TROUSERS))
        x = c[s + "_ankle"][0]
        seg[s + "_ankle"] = (s + "_hindfoot", box((x, 0.04, 0.05), (0.10, 0.08, 0.26), SHOES))
        seg[s + "_shoulder"] = (s + "_upperarm",
                                limb(c[s + "_shoulder"], c[s + "_elbow"], 0.045, SHIRT))
        seg[s + "_elbow"] = (s + "_forearm", limb(c[s + "_elbow"], c[s + "_wrist"], 0.038, SKIN))
        w = c[s + "_wrist"]
        seg[s + "_wrist"] = (s + "_hand", box((w[0], w[1] - 0.08, w[2]), (0.04, 0.16, 0.09), SKIN))
    return seg


def protos(skin=False):
    """The H-Anim 1.0 Joint, Segment and Humanoid PROTOs; with `skin`, H-Anim 1.1's skin fields
    (Joint skinCoordIndex / skinCoordWeight, Humanoid skin / skinCoord / skinNormal, drawn
    through a Group of the skin)."""
    joint_skin = ("  exposedField MFInt32    skinCoordIndex   []\n"
                  "  exposedField MFFloat    skinCoordWeight  []\n") if skin else ""
    humanoid_skin = ("  exposedField MFNode     skin             []\n"
                     "  exposedField SFNode     skinCoord        NULL\n"
                     "  exposedField SFNode     skinNormal       NULL\n") if skin else ""
    skin_group = "      Group { children IS skin }\n" if skin else ""
    version = "1.1" if skin else "1.0"
    return r'''PROTO Joint [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         []
  exposedField MFFloat    llimit           []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
%s  exposedField MFFloat    stiffness        [ 0 0 0 ]
  exposedField SFVec3f    translation      0 0 0
  exposedField MFFloat    ulimit           []
] {
  Transform {
    children IS children  translation IS translation  rotation IS rotation
    scale IS scale  scaleOrientation IS scaleOrientation  center IS center
  }
}

PROTO Segment [
  field        SFVec3f  bboxCenter       0 0 0
  field        SFVec3f  bboxSize         -1 -1 -1
  exposedField SFVec3f  centerOfMass     0 0 0
  exposedField MFNode   children         []
  exposedField SFNode   coord            NULL
  exposedField MFNode   displacers       []
  exposedField SFFloat  mass             0
  exposedField MFFloat  momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ]
  exposedField SFString name             ""
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
] {
  Group {
    addChildren IS addChildren  removeChildren IS removeChildren  children IS children
    bboxCenter IS bboxCenter  bboxSize IS bboxSize
  }
}

PROTO Humanoid [
  field        SFVec3f    bboxCenter       0 0 0
  field        SFVec3f    bboxSize         -1 -1 -1
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     humanoidBody     []
  exposedField MFString   info             []
  exposedField MFNode     joints           []
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode     segments         []
  exposedField MFNode     sites            []
%s  exposedField SFVec3f    translation      0 0 0
  exposedField SFString   version          "%s"
  exposedField MFNode     viewpoints       []
] {
  Transform {
    bboxCenter IS bboxCenter  bboxSize IS bboxSize  center IS center  rotation IS rotation
    scale IS scale  scaleOrientation IS scaleOrientation  translation IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
%s    ]
  }
}
''' % (joint_skin, humanoid_skin, version, skin_group)


PROTOS = protos()


def humanoid(prefix="hanim_", name="figure", info=("authorName=hanim-stream",
              "copyright=CC0, written for hanim-stream"), extra=""):
    """The figure's Humanoid node, its DEF names starting with `prefix`; `extra` is more fields
    (e.g. a translation)."""
    seg = segments()
    kids = {n: [] for n, _, _ in JOINTS}
    for n, parent, _ in JOINTS:
        if parent:
            kids[parent].append(n)
    centre = {n: c for n, _, c in JOINTS}
    lines = []

    def joint(jname, depth):
        pad = "  " * depth
        lines.append('%sDEF %s%s Joint { name "%s" center %.3f %.3f %.3f children [' %
                     ((pad, prefix, jname, jname) + centre[jname]))
        if jname in seg:
            sname, geometry = seg[jname]
            lines.append('%s  DEF %s%s Segment { name "%s" children [ %s ] }' %
                         (pad, prefix, sname, sname, geometry))
        for k in kids[jname]:
            joint(k, depth + 1)
        lines.append("%s] }" % pad)

    joint("HumanoidRoot", 2)
    text = 'DEF %sFigure Humanoid {\n  name "%s"\n  version "1.0"\n' % (prefix, name)
    text += '  info [ %s ]\n' % " ".join('"%s"' % i for i in info)
    text += extra
    text += '  humanoidBody [\n'
    text += "\n".join(lines) + "\n"
    text += '  ]\n  joints [ %s ]\n' % " ".join("USE " + prefix + n for n, _, _ in JOINTS)
    text += '  segments [ %s ]\n}\n' % " ".join("USE " + prefix + seg[n][0] for n in seg)
    return text


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "samples", "figure.wrl")
    with open(out, "w") as f:
        f.write("#VRML V2.0 utf8 hanim-stream sample figure\n")
        f.write("# Written by scripts/make_sample_figure.py; edit that, not this file.\n")
        f.write("# H-Anim 1.0 humanoid, LOA-1: 17 joints, 16 segments of primitive geometry.\n\n")
        f.write(PROTOS)
        f.write('\nNavigationInfo { type [ "EXAMINE" "ANY" ] headlight TRUE }\n')
        # Three-quarter view from the front left, so a walk along +Z shows its stride.
        f.write('Viewpoint { position 2.4 1.1 3.6 orientation 0 1 0 0.55 fieldOfView 0.8 '
                'description "three-quarter" }\n')
        f.write('Background { skyColor 0.78 0.84 0.9 }\n\n')
        f.write(humanoid())


if __name__ == "__main__":
    main()
