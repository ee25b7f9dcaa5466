#!/usr/bin/env python3
"""`hanim serve --web-root` and `hanim pack --web` as a user runs them, on 127.0.0.1.

The web player is a stand-in folder written here (index.html, hanim-player.js,
hanim-player.wasm of a few bytes): the real one is built by scripts/web.sh. Checks the routes
and MIME types over HTTP, a traversal refused, the line and the 404 when the player is not
built, and what pack --web writes: for one clip on the default world, and for a scene (three
clips) with --world, whose world must fit it. Every process is bounded in time.

usage: serve_web_test.py HANIM SAMPLES_DIR
"""
import gzip
import http.client
import json
import os
import re
import subprocess
import sys
import tempfile
import time

HANIM, SAMPLES = sys.argv[1], sys.argv[2]
WALK = os.path.join(SAMPLES, "walk.bvh")
WASM = b"\0asm\1\0\0\0" + bytes(range(64))
JS = b"customElements.define('hanim-player', class extends HTMLElement {});\n" * 20


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def check(cond, msg):
    if not cond:
        fail(msg)


def stand_in_player(folder):
    os.makedirs(folder)
    with open(os.path.join(folder, "index.html"), "w") as f:
        f.write("<!doctype html><title>stand-in player</title>\n")
    with open(os.path.join(folder, "hanim-player.js"), "wb") as f:
        f.write(JS)
    with open(os.path.join(folder, "hanim-player.wasm"), "wb") as f:
        f.write(WASM)
    # What a build folder also holds, which pack --web must leave behind.
    with open(os.path.join(folder, "CMakeCache.txt"), "w") as f:
        f.write("# cache\n")
    with open(os.path.join(folder, "compile_commands.json"), "w") as f:
        f.write("[]\n")


class Server:
    """`hanim serve` on a free port; the lines it printed are kept."""

    def __init__(self, *args):
        self.proc = subprocess.Popen([HANIM, "serve", "--port", "0", *args, WALK],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        if not line.startswith("serving http://"):
            self.stop()
            fail("no 'serving' line: %r %s" % (line, self.proc.stderr.read()))
        self.port = int(line.strip().rsplit(":", 1)[1].split("/")[0])
        self.lines = [line]

    def get(self, path, method="GET", headers=None):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=5)
        c.putrequest(method, path, skip_accept_encoding=True)
        for k, v in (headers or {}).items():
            c.putheader(k, v)
        c.endheaders()
        r = c.getresponse()
        body = r.read()
        c.close()
        return r.status, dict(r.getheaders()), body

    def stop(self):
        self.proc.terminate()
        try:
            out, err = self.proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            out, err = self.proc.communicate()
        return out, err


def serve_built(tmp):
    web = os.path.join(tmp, "build-web")
    stand_in_player(web)
    s = Server("--web-root", web, "--world-root", SAMPLES)
    try:
        s.lines.append(s.proc.stdout.readline())
        check(s.lines[1] == "player at http://127.0.0.1:%d/\n" % s.port, s.lines)
        st, h, b = s.get("/")
        check(st == 200 and h["Content-Type"] == "text/html; charset=utf-8", (st, h))
        check(b"stand-in player" in b, b)
        check(h.get("Cache-Control") == "no-cache" and "ETag" in h, h)
        for path, typ, want in (("/player/hanim-player.js", "text/javascript", JS),
                                ("/player/hanim-player.wasm", "application/wasm", WASM),
                                ("/hanim-player.wasm", "application/wasm", WASM)):
            st, h, b = s.get(path)
            check(st == 200 and h["Content-Type"] == typ and b == want, (path, st, h))
        st, h, b = s.get("/player/")
        check(st == 200 and b"stand-in player" in b, (st, b))
        st, h, b = s.get("/worlds/figure.wrl")
        check(st == 200 and h["Content-Type"] == "model/vrml" and b.startswith(b"#VRML V2.0"),
              (st, h))
        st, h, b = s.get("/player/hanim-player.js", "HEAD")
        check(st == 200 and b == b"" and h["Content-Length"] == str(len(JS)), (st, h))
        # The streams beside the player.
        st, h, b = s.get("/streams")
        check(st == 200 and b'"walk"' in b, (st, b))
        st, h, b = s.get("/streams/walk/manifest.json")
        check(st == 200 and h["Content-Type"] == "application/json", (st, h))
        for path in ("/player/../../../../etc/passwd", "/player/%2e%2e/%2e%2e/etc/passwd",
                     "/worlds/..%2f..%2f..%2fetc%2fpasswd", "/player/CMakeCache.txt"):
            st, h, b = s.get(path)
            check(st == 404 and b"root:" not in b, (path, st, b))
        st, h, b = s.get("/player/x", "PUT", {"Content-Length": "0"})
        check(st == 405, st)
    finally:
        s.stop()


def serve_not_built(tmp):
    missing = os.path.join(tmp, "never-built")
    s = Server("--web-root", missing)
    try:
        st, h, b = s.get("/")
        check(st == 404, st)
        check(b"the web player is not built" in b and b"scripts/web.sh" in b, b)
        st, h, b = s.get("/streams/walk/manifest.json")
        check(st == 200, st)
    finally:
        out, err = s.stop()
    said = [l for l in err.splitlines() if "not built" in l]
    check(len(said) == 1 and missing in said[0] and "scripts/web.sh" in said[0], err)
    check("player at" not in out, out)


def pack_web(tmp):
    web = os.path.join(tmp, "player")
    stand_in_player(web)
    out = os.path.join(tmp, "www", "walk")
    r = subprocess.run([HANIM, "pack", WALK, "-o", out, "--duration", "2", "--web=" + web],
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 0, r.stdout + r.stderr)
    names = sorted(os.listdir(out))
    for want in ("manifest.json", "raw.hms", "skeleton.bvh", "index.html", "hanim-player.js",
                 "hanim-player.js.gz", "hanim-player.wasm", "hanim-player.wasm.gz", "figure.wrl"):
        check(want in names, (want, names))
    check("CMakeCache.txt" not in names and "compile_commands.json" not in names, names)
    for name, raw in (("hanim-player.js", JS), ("hanim-player.wasm", WASM)):
        with open(os.path.join(out, name), "rb") as f:
            check(f.read() == raw, name)
        with open(os.path.join(out, name + ".gz"), "rb") as f:
            check(gzip.decompress(f.read()) == raw, name + ".gz")
    page = open(os.path.join(out, "index.html")).read()
    check('<script src="hanim-player.js"></script>' in page, page)
    check('<hanim-player world="figure.wrl" stream="manifest.json"></hanim-player>' in page, page)
    check("stand-in player" not in page, page)
    # The packed folder is what `hanim serve --web-root` serves too.
    s = Server("--web-root", out, "--world-root", out)
    try:
        st, h, b = s.get("/player/hanim-player.wasm", headers={"Accept-Encoding": "gzip"})
        check(st == 200 and h.get("Content-Encoding") == "gzip", (st, h))
        check(gzip.decompress(b) == WASM, "gzip body")
        st, h, b = s.get("/manifest.json")
        check(st == 200 and h["Content-Type"] == "application/json", (st, h))
    finally:
        s.stop()
    # Not built: a clear error. --world without --web checks the world against the stream and
    # copies nothing.
    r = subprocess.run([HANIM, "pack", WALK, "-o", os.path.join(tmp, "x"), "--web=" + tmp + "/no"],
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 1 and "web player is not built" in r.stderr, r.stderr)
    r = subprocess.run([HANIM, "pack", WALK, "-o", os.path.join(tmp, "y"), "--world",
                        os.path.join(SAMPLES, "figure.wrl")],
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 0 and not os.path.exists(os.path.join(tmp, "y", "figure.wrl")) and
          not os.path.exists(os.path.join(tmp, "y", "index.html")), r.stderr)


def pack_web_scene(tmp):
    """A scene (three clips) packed with the player and its world (--world): the page on that
    world, the world as it is, and a stream of three characters that plays; a world that does not
    fit the scene is said (docs/ERRORS.md's messages) and, for an error, nothing is written."""
    web = os.path.join(tmp, "scene-player")
    stand_in_player(web)
    world = os.path.join(SAMPLES, "scene.wrl")
    clips = [os.path.join(SAMPLES, c) for c in ("march.bvh", "wave.bvh", "squat.bvh")]
    out = os.path.join(tmp, "www", "scene")
    r = subprocess.run([HANIM, "pack", "--web=" + web, "--world", world, *clips, "-o", out,
                        "--duration", "2"], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0 and "3 characters" in r.stdout, r.stdout + r.stderr)
    check("warning" not in r.stderr and "error" not in r.stderr, r.stderr)  # the world fits
    names = sorted(os.listdir(out))
    for want in ("index.html", "hanim-player.js", "hanim-player.wasm", "scene.wrl",
                 "manifest.json", "raw.hms", "skeleton-0.bvh", "skeleton-1.bvh", "skeleton-2.bvh"):
        check(want in names, (want, names))
    check("figure.wrl" not in names, names)  # the world given, not the default
    with open(world, "rb") as a, open(os.path.join(out, "scene.wrl"), "rb") as b:
        check(a.read() == b.read(), "the world is copied as it is")
    page = open(os.path.join(out, "index.html")).read()
    check('<hanim-player world="scene.wrl" stream="manifest.json"></hanim-player>' in page, page)
    manifest = json.load(open(os.path.join(out, "manifest.json")))
    reps = manifest["representations"]
    check(reps and all(rep.get("characters") == 3 for rep in reps), reps)
    # The stream: every character defined, a block of each in every data packet, no damage.
    r = subprocess.run([HANIM, "inspect", "--json", os.path.join(out, "raw.hms")],
                       capture_output=True, text=True, timeout=60)
    check(r.returncode == 0, r.stderr)
    packets = json.loads(r.stdout)
    check(packets["errors"] == [], packets["errors"])
    defs = [p for p in packets["packets"] if p["type"] == "channel_definition"]
    blocks = {}
    for p in packets["packets"]:
        if p["type"] == "data":
            blocks.setdefault(p["first_frame"], set()).add(p["character"])
    check(len(defs) == 3, len(defs))
    check(len(blocks) == 2 and all(c == {0, 1, 2} for c in blocks.values()), blocks)
    # Served as it is deployed: the page's world and stream beside it, and the folder as a stream
    # of three characters.
    s = Server("--web-root", out, "--world-root", out, out)
    try:
        st, h, b = s.get("/scene.wrl")
        check(st == 200 and h["Content-Type"] == "model/vrml" and b.startswith(b"#VRML V2.0"),
              (st, h))
        st, h, b = s.get("/raw.hms")
        check(st == 200 and b == open(os.path.join(out, "raw.hms"), "rb").read(), (st, h))
        st, h, b = s.get("/streams/scene/manifest.json")
        check(st == 200 and b'"characters":3' in b, (st, b[:200]))
    finally:
        s.stop()

    # A world that does not fit. Warnings (no-such-character, character-without-humanoid: those
    # humanoids stand, those characters are not seen) are said and the pack goes on; an error
    # (character-joints-mismatch: a clip of a BVH rig's joint names on an H-Anim humanoid) stops
    # it, exit 1, nothing written.
    seven = os.path.join(tmp, "seven.wrl")
    with open(world) as f, open(seven, "w") as g:
        g.write(f.read().replace("hanim-stream-character=1", "hanim-stream-character=7", 1))
    out7 = os.path.join(tmp, "www", "seven")
    r = subprocess.run([HANIM, "pack", "--web=" + web, "--world", seven, *clips, "-o", out7,
                        "--duration", "2", "--quiet"], capture_output=True, text=True, timeout=120)
    check(r.returncode == 0, r.stdout + r.stderr)
    check(re.search(r"seven\.wrl:\d+:\d+: warning: humanoid names a character the stream does "
                    r"not have; it stands still: humanoid 'waver', character 7 of a stream of 3",
                    r.stderr), r.stderr)
    check("seven.wrl: warning: no humanoid plays this character; it is not seen: character 1"
          in r.stderr, r.stderr)
    check(os.path.exists(os.path.join(out7, "seven.wrl")), os.listdir(out7))
    hips = os.path.join(tmp, "hips.bvh")
    with open(hips, "w") as f:
        f.write("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 90 0\n\tCHANNELS 6 Xposition Yposition "
                "Zposition Zrotation Xrotation Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 10 0\n"
                "\t}\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 90 0 0 0 0\n0 90 0 0 10 0\n")
    outh = os.path.join(tmp, "www", "hips")
    r = subprocess.run([HANIM, "pack", "--web=" + web, "--world", world, clips[0], hips, clips[2],
                        "-o", outh, "--quiet"], capture_output=True, text=True, timeout=120)
    check(r.returncode == 1, (r.returncode, r.stdout + r.stderr))
    check(re.search(r"scene\.wrl:\d+:\d+: error: the character's channels do not fit the "
                    r"humanoid's joints: humanoid 'waver', character 1 has no joint "
                    r"'HumanoidRoot'", r.stderr), r.stderr)
    check(not os.path.exists(outh), os.listdir(outh) if os.path.exists(outh) else None)


def main():
    r = subprocess.run([HANIM, "serve", "--help"], capture_output=True, text=True, timeout=10)
    check(r.returncode == 0 and "--web-root" in r.stdout and "--world-root" in r.stdout, r.stdout)
    with tempfile.TemporaryDirectory() as tmp:
        started = time.monotonic()
        serve_built(tmp)
        serve_not_built(tmp)
        pack_web(tmp)
        pack_web_scene(tmp)
        print("serve_web: ok (%.1f s)" % (time.monotonic() - started))


main()
