#!/usr/bin/env python3
"""Rewrites a scene stream so that one character's definition comes mid-stream.

FORMAT.md 4.3 lets a definition be sent (again) at any point. The players' tests need a stream
whose character C is first defined after its N-th data packet: this moves C's definition packet
there, leaving every other packet as it was. Used by the hanim-view and web player tests.

    late_definition.py IN.hms OUT.hms --after N [--character C]
"""
import argparse
import sys

HEADER = 20  # FORMAT.md 3: every packet's header; its payload length at offset 8
DEFINITION, DATA = 1, 2  # the packet type at offset 5


def packets(b):
    out, at = [], 0
    while at + HEADER <= len(b):
        n = int.from_bytes(b[at + 8:at + 12], "little")
        out.append(b[at:at + HEADER + n])
        at += HEADER + n
    return out


def move_definition(b, after, character=1):
    """The stream b with character's one definition packet after the after-th data packet.
    ValueError when the stream does not have exactly one definition of that character."""
    ps = packets(b)
    # A version 5 definition's payload starts with its character id (FORMAT.md 4.3).
    moved = [p for p in ps if p[5] == DEFINITION and p[HEADER] == character]
    if len(moved) != 1:
        raise ValueError(f"the stream has {len(moved)} definitions of character {character}")
    out, data = b"", 0
    for p in ps:
        if p is moved[0]:
            continue
        out += p
        data += p[5] == DATA
        if p[5] == DATA and data == after:
            out += moved[0]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--after", type=int, required=True,
                    help="the number of data packets before the definition")
    ap.add_argument("--character", type=int, default=1, help="the character (default 1)")
    a = ap.parse_args()
    with open(a.input, "rb") as f:
        b = f.read()
    try:
        out = move_definition(b, a.after, a.character)
    except ValueError as e:
        print(f"late_definition.py: {a.input}: {e}", file=sys.stderr)
        return 1
    with open(a.output, "wb") as f:
        f.write(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
