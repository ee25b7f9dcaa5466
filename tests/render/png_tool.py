"""PNG helpers for the hanim-view shell tests (our PNGs are 8-bit RGB or RGBA, not interlaced).

  png_tool.py probe IN      "R G B X": the mean colour of the pixels that are not IN's corner's
                            colour, and their mean x (0 0 0 -1 when there are none)
  png_tool.py mask IN OUT   OUT: IN's silhouette, white where IN is not its corner's colour
  png_tool.py diff A B      "N X0 Y0 X1 Y1": the pixels that differ and their bounding box
  png_tool.py colour IN R G B TOL [X0 X1]   "N X Y": the pixels within TOL of colour R G B in
                            every channel (in columns X0 to X1 - 1, if given), their count and
                            mean position (X Y -1 when N is 0)
  png_tool.py compare A B [THRESHOLD]   "IOU FRACTION": the IoU of A's and B's silhouettes and
                            the fraction of pixels differing by more than THRESHOLD (default 16)
                            in some channel; exit 2 when their sizes differ
The functions (load, border_colour, silhouette, iou, fraction_over) are the library of the web
tests (tests/viewer/web); they measure as hanim::render does (tests/render/peer_util.hpp's
silhouette, render::compare_images's threshold), so the figures agree with the C++ tests'.
"""
from collections import Counter
import struct
import sys
import zlib


def load(path):
    """The picture as rows of (R, G, B) tuples (alpha dropped); ValueError for the kinds of PNG
    it does not read (not 8-bit RGB or RGBA, or interlaced)."""
    d = open(path, "rb").read()
    pos, idat, w, h, ctype, depth, interlace = 8, b"", 0, 0, 0, 0, 0
    while pos < len(d):
        n, kind = struct.unpack(">I4s", d[pos:pos + 8])
        body = d[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body[:13])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    if depth != 8 or ctype not in (2, 6) or interlace:
        raise ValueError("%s: a PNG of depth %d, colour type %d, interlace %d (this reads 8-bit "
                         "RGB or RGBA, not interlaced)" % (path, depth, ctype, interlace))
    bpp = 4 if ctype == 6 else 3
    raw, stride = zlib.decompress(idat), w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            p = [0, a, b, (a + b) // 2, a + b - c][f]
            if f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            line[i] = (line[i] + p) & 255
        rows.append(line)
        prev = line
    return [[tuple(r[x * bpp:x * bpp + 3]) for x in range(w)] for r in rows]


def border_colour(px):
    """The most common colour on the picture's border: its background (as peer_util.hpp)."""
    h, w = len(px), len(px[0])
    border = px[0] + px[h - 1] + [row[0] for row in px] + [row[w - 1] for row in px]
    return Counter(border).most_common(1)[0][0]


def silhouette(px, background=None):
    """One bool a pixel, row by row: True where the pixel differs from background (default the
    border colour) by more than 1 in some channel (as peer_util.hpp)."""
    bg = border_colour(px) if background is None else background
    return [any(abs(p[i] - bg[i]) > 1 for i in range(3)) for row in px for p in row]


def iou(a, b):
    """The intersection over union of two silhouettes of the same size (1 when both are empty)."""
    both = sum(1 for x, y in zip(a, b) if x and y)
    either = sum(1 for x, y in zip(a, b) if x or y)
    return both / either if either else 1.0


def fraction_over(a, b, threshold=16):
    """The fraction of the pixels of two pictures of the same size that differ by more than
    threshold in some channel (as render::compare_images)."""
    over = sum(1 for ra, rb in zip(a, b) for p, q in zip(ra, rb)
               if max(abs(p[i] - q[i]) for i in range(3)) > threshold)
    return over / (len(a) * len(a[0]))


def write_rgb(path, px):
    raw = b"".join(b"\0" + b"".join(bytes(p) for p in row) for row in px)
    def chunk(k, b):
        return struct.pack(">I", len(b)) + k + b + struct.pack(">I", zlib.crc32(k + b))
    ihdr = struct.pack(">IIBBBBB", len(px[0]), len(px), 8, 2, 0, 0, 0)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
                           chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def main(argv):
    px = load(argv[2])
    bg = px[0][0]
    if argv[1] == "probe":
        fg = [(x, p) for row in px for x, p in enumerate(row) if p != bg]
        n = len(fg)
        mean = [sum(p[i] for _, p in fg) // n for i in range(3)] if n else [0, 0, 0]
        print(*mean, sum(x for x, _ in fg) // n if n else -1)
    elif argv[1] == "mask":
        white, black = (255, 255, 255), (0, 0, 0)
        write_rgb(argv[3], [[white if p != bg else black for p in row] for row in px])
    elif argv[1] == "diff":
        other = load(argv[3])
        pts = [(x, y) for y, row in enumerate(px) for x, p in enumerate(row) if p != other[y][x]]
        box = ((min(x for x, _ in pts), min(y for _, y in pts), max(x for x, _ in pts),
                max(y for _, y in pts)) if pts else (-1, -1, -1, -1))
        print(len(pts), *box)
    elif argv[1] == "colour":
        want, tol = [int(v) for v in argv[3:6]], int(argv[6])
        x0, x1 = (int(argv[7]), int(argv[8])) if len(argv) > 8 else (0, len(px[0]))
        pts = [(x, y) for y, row in enumerate(px) for x, p in enumerate(row)
               if x0 <= x < x1 and all(abs(p[i] - want[i]) <= tol for i in range(3))]
        n = len(pts)
        print("%d %.1f %.1f" % ((n, sum(x for x, _ in pts) / n, sum(y for _, y in pts) / n)
                                if n else (0, -1, -1)))
    elif argv[1] == "compare":
        other = load(argv[3])
        if (len(px), len(px[0])) != (len(other), len(other[0])):
            print("png_tool.py: %dx%d and %dx%d" % (len(px[0]), len(px), len(other[0]),
                                                    len(other)), file=sys.stderr)
            sys.exit(2)
        threshold = int(argv[4]) if len(argv) > 4 else 16
        print("%.4f %.4f" % (iou(silhouette(px), silhouette(other)),
                             fraction_over(px, other, threshold)))
    else:
        sys.exit("png_tool.py: unknown command " + argv[1])


if __name__ == "__main__":
    main(sys.argv)
