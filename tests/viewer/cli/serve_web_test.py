#!/usr/bin/env python3
"""`hanim serve --web-root` and `hanim pack --web` as a user runs them, on 127.0.0.1.

The web player is a stand-in folder written here (index.html, hanim-player.js,
hanim-player.wasm of a few bytes): the real one is built by scripts/web.sh. Checks the routes
and MIME types over HTTP, a traversal refused, the line and the 404 when the player is not
built, and what pack --web writes. Every process is bounded in time.

usage: serve_web_test.py HANIM SAMPLES_DIR
"""
import gzip
import http.client
import os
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


def main():
    r = subprocess.run([HANIM, "serve", "--help"], capture_output=True, text=True, timeout=10)
    check(r.returncode == 0 and "--web-root" in r.stdout and "--world-root" in r.stdout, r.stdout)
    with tempfile.TemporaryDirectory() as tmp:
        started = time.monotonic()
        serve_built(tmp)
        serve_not_built(tmp)
        pack_web(tmp)
        print("serve_web: ok (%.1f s)" % (time.monotonic() - started))


main()
