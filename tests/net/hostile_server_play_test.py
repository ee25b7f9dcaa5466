#!/usr/bin/env python3
"""`hanim play` against hostile servers (issue 13, the client half): small HTTP servers of this
test on 127.0.0.1 (python3 stdlib), each sending something a hostile or broken server might,
made from a real stream (`hanim encode` of samples/walk.bvh, packets cut and patched with their
CRCs redone, docs/FORMAT.md). Each case checks that `hanim play` ends, in bounded time and
memory, with the specific message of docs/ERRORS.md "Servers and clients that misbehave".

usage: hostile_server_play_test.py HANIM WALK.bvh CASE
CASE: jump | repeat | rate | trickle | silent | http-404 | redirect | garbage | refused
      measure RUNS HANIM2: the figures of docs/PERFORMANCE.md "Hostile peers: client", for HANIM
      and HANIM2 (e.g. a build from before the bounds) run by run in turn, medians of RUNS:
      time and max RSS against the frame-2^24 server with the issue's 1 s
      blocks (no memory limit: before the bounds this takes about 5 GB), requests made in the
      first 10 s against the repeat-and-hang-up server, time to end with --duration 1 against
      the trickle and the silent server
"""
import statistics
import json
import os
import random
import resource
import socket
import socketserver
import struct
import subprocess
import sys
import tempfile
import threading
import time


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


# ---- Packets (docs/FORMAT.md sections 3-5).

def _crc_table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        t.append(c)
    return t


CRC_TABLE = _crc_table()


def crc32c(data, crc=0):
    crc ^= 0xFFFFFFFF
    for b in data:
        crc = CRC_TABLE[(crc ^ b) & 0xFF] ^ (crc >> 8)
    return crc ^ 0xFFFFFFFF


def packets(stream):
    """The packets of a stream as (type, payload)."""
    out, at = [], 0
    while at < len(stream):
        assert stream[at:at + 4] == b"\x89HMS", "not a stream"
        ptype, length = stream[at + 5], struct.unpack_from("<I", stream, at + 8)[0]
        out.append((ptype, stream[at + 20:at + 20 + length], stream[at + 4]))
        at += 20 + length
    return out


def packet(ptype, payload, version=2):
    head = b"\x89HMS" + bytes([version, ptype, 0, 0]) + struct.pack("<I", len(payload))
    head += struct.pack("<I", crc32c(head))
    # The packet CRC continues over the 16 header bytes, then the payload.
    return head + struct.pack("<I", crc32c(head + payload)) + payload


def with_first_frame(block_payload, first):
    return struct.pack("<Q", first) + block_payload[8:]


def with_rate(def_payload, num, den):
    return def_payload[:2] + struct.pack("<II", num, den) + def_payload[10:]


# ---- Servers.

class Server:
    """A threaded loopback server; `respond(sock, request_head)` writes whatever it likes."""

    def __init__(self, respond):
        self.requests = 0
        self.lock = threading.Lock()
        self.stopping = threading.Event()
        outer = self

        class Handler(socketserver.BaseRequestHandler):
            def handle(self):
                self.request.settimeout(30)
                head = b""
                try:
                    while b"\r\n\r\n" not in head and len(head) < 65536:
                        chunk = self.request.recv(4096)
                        if not chunk:
                            return
                        head += chunk
                    with outer.lock:
                        outer.requests += 1
                    respond(outer, self.request, head.decode("latin-1"))
                except OSError:
                    pass

        class TS(socketserver.ThreadingTCPServer):
            daemon_threads = True
            allow_reuse_address = True

        self.server = TS(("127.0.0.1", 0), Handler)
        self.port = self.server.server_address[1]
        self.thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self.thread.start()

    def url(self, path="/s"):
        return f"http://127.0.0.1:{self.port}{path}"

    def close(self):
        self.stopping.set()
        self.server.shutdown()
        self.server.server_close()


HEAD_CLOSE = (b"HTTP/1.1 200 OK\r\nContent-Type: application/vnd.hanim.stream\r\n"
              b"Connection: close\r\n\r\n")
HEAD_CHUNKED = (b"HTTP/1.1 200 OK\r\nContent-Type: application/vnd.hanim.stream\r\n"
                b"Transfer-Encoding: chunked\r\n\r\n")


def slow_responder(kind, definition, silent_s):
    """The trickle server (a header, then one byte of the definition every 0.25 s, never a whole
    packet) or the silent one (reads the request, never answers, for up to silent_s)."""
    def respond(srv, sock, head):
        if kind == "silent":
            srv.stopping.wait(silent_s)
            return
        sock.sendall(HEAD_CLOSE)
        for b in definition:
            if srv.stopping.wait(0.25):
                return
            sock.sendall(bytes([b]))
    return respond


def chunk(data):
    return b"%x\r\n" % len(data) + data + b"\r\n"


# ---- Running `hanim play`.

def play(hanim, url, *args, timeout=60, as_limit=None):
    """Runs `hanim play URL ARGS --stats`; returns (status, stderr, seconds, max RSS MiB, stats)."""
    with tempfile.TemporaryDirectory() as d:
        stats_path = os.path.join(d, "stats.json")

        def limit():
            if as_limit:
                resource.setrlimit(resource.RLIMIT_AS, (as_limit, as_limit))

        start = time.monotonic()
        p = subprocess.Popen([hanim, "play", url, "--stats", stats_path, *args],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=limit)
        killer = threading.Timer(timeout, p.kill)
        killer.start()
        err = []
        reader = threading.Thread(target=lambda: err.append(p.stderr.read()))
        reader.start()
        # wait4: this child's own peak RSS (not the encoder's, as RUSAGE_CHILDREN would mix in).
        _, wstatus, usage = os.wait4(p.pid, 0)
        seconds = time.monotonic() - start
        killer.cancel()
        reader.join()
        p.returncode = os.waitstatus_to_exitcode(wstatus)
        err = err[0].decode(errors="replace")
        rss = usage.ru_maxrss / 1024
        stats = json.load(open(stats_path)) if os.path.exists(stats_path) else {}
        return p.returncode, err, seconds, rss, stats


def walk_packets(hanim, walk, block_seconds):
    with tempfile.TemporaryDirectory() as d:
        hms = os.path.join(d, "walk.hms")
        subprocess.run([hanim, "encode", walk, "-o", hms, "--mode", "raw", "--fps", "30",
                        "--block-seconds", str(block_seconds)], check=True, capture_output=True)
        return packets(open(hms, "rb").read())


def measure(binaries, walk, runs):
    pk = walk_packets(binaries[0], walk, 1)  # the two blocks: 1 s each, 17.5 KB in all
    version = pk[0][2]
    definition = packet(1, pk[0][1], version)
    block0 = packet(2, pk[1][1], version)
    far = packet(2, with_first_frame(pk[1][1], 1 << 24), version)
    two = definition + block0 + packet(2, pk[2][1], version)
    print(f"frame-2^24 server: {len(definition + block0 + far)} bytes")

    def jump(hanim):
        srv = Server(lambda srv, sock, head: sock.sendall(HEAD_CLOSE + definition + block0 + far))
        status, err, secs, rss, _ = play(hanim, srv.url(), timeout=120)
        srv.close()
        return f"status {status}", (secs, rss)

    def repeat(hanim):
        def respond(srv, sock, head):
            sock.sendall(HEAD_CHUNKED + chunk(two))
            sock.shutdown(socket.SHUT_RDWR)
        srv = Server(respond)
        counted = {}
        timer = threading.Timer(10, lambda: counted.setdefault("n", srv.requests))
        timer.start()
        status, _, secs, _, _ = play(hanim, srv.url(), timeout=10.5)
        timer.join()
        srv.close()
        return f"status {status} after {secs:.1f} s", (counted["n"],)

    def slow(kind):
        def run(hanim):
            srv = Server(slow_responder(kind, definition, 60))
            status, _, secs, _, _ = play(hanim, srv.url(), "--duration", "1", timeout=60)
            srv.close()
            return f"status {status}", (secs,)
        return run

    cases = [("jump: seconds, max RSS MiB", jump), ("repeat: requests in the first 10 s", repeat),
             ("trickle --duration 1: seconds", slow("trickle")),
             ("silent --duration 1: seconds", slow("silent"))]
    for name, fn in cases:
        got = {b: [] for b in binaries}
        for r in range(runs):
            for b in binaries:  # interleaved: run r of each binary in turn
                note, figures = fn(b)
                got[b].append(figures)
                print(f"  {name} [{b}] run {r + 1}: {figures} ({note})", flush=True)
        for b in binaries:
            med = [statistics.median(f[i] for f in got[b]) for i in range(len(got[b][0]))]
            print(f"{name} [{b}] median: " + ", ".join(f"{m:.2f}" for m in med), flush=True)


def main():
    hanim, walk, case = sys.argv[1], sys.argv[2], sys.argv[3]
    if case == "measure":
        measure([hanim] + sys.argv[5:], walk, int(sys.argv[4]))
        return
    # Blocks of 0.2 s (6 frames at 30 fps): what is timed is the client's reaction, not the
    # playing of the valid block before the hostile one.
    pk = walk_packets(hanim, walk, 0.2)
    version = pk[0][2]
    definition = packet(1, pk[0][1], version)
    blocks = [packet(2, p, version) for t, p, _ in pk[1:] if t == 2]
    print(f"{case}: {len(blocks)} blocks of {len(blocks[0])} bytes")

    if case == "jump":
        # The server exactly: two valid blocks of 1 s (30 frames), the second
        # timestamped at frame 2^24 (issue 13 item 4). The far block ends playback at once, so
        # the run takes well under the 1 s of the valid block.
        pk1 = walk_packets(hanim, walk, 1)
        definition1 = packet(1, pk1[0][1], version)
        block1 = packet(2, pk1[1][1], version)
        far = packet(2, with_first_frame(pk1[1][1], 1 << 24), version)

        def respond(srv, sock, head):
            sock.sendall(HEAD_CLOSE + definition1 + block1 + far)

        srv = Server(respond)
        # Under a 1 GiB address-space limit: before the bounds the recorder asked for 4.7 GB and
        # died of an uncaught std::bad_alloc (SIGABRT); an exit status says none escapes now.
        # (Not under AddressSanitizer: it reserves terabytes of address space for its shadow.)
        # HANIM_ASAN=1: the build is instrumented (set by tests/CMakeLists.txt from the flags).
        sanitized = os.environ.get("HANIM_ASAN") == "1"
        status, err, secs, rss, stats = play(hanim, srv.url(), timeout=60,
                                             as_limit=None if sanitized else 1 << 30)
        srv.close()
        print(f"status {status}, {secs:.2f} s, max RSS {rss:.1f} MiB, stats {stats}\n{err}")
        if status < 0:
            fail(f"killed by signal {-status} (an exception escaped?)")
        if status != 1:
            fail(f"exit status {status}, expected 1 (an error)")
        if "past the newest block" not in err:
            fail("no message about the block beyond the timeline: " + err)
        if stats.get("error_code") != "timeline-jump":
            fail(f"error_code {stats.get('error_code')!r}, expected 'timeline-jump'")
        if stats.get("frames", 0) > 30 or stats.get("damaged", 0) < 1:
            fail(f"expected at most the 30 frames of the valid block, the far one damaged: {stats}")
        if secs >= 1.0:
            fail(f"took {secs:.2f} s (bound: under 1 s)")
        # AddressSanitizer's shadow and quarantine add tens of MiB to any process.
        rss_bound = 160 if sanitized else 64
        if rss >= rss_bound:
            fail(f"max RSS {rss:.1f} MiB (bound: under {rss_bound} MiB)")
    elif case == "repeat":
        # Re-sends the definition and the first two blocks whatever is asked, then hangs up in
        # the middle of the chunked body (issue 13 item 5).
        def respond(srv, sock, head):
            sock.sendall(HEAD_CHUNKED + chunk(definition + blocks[0] + blocks[1]))
            sock.shutdown(socket.SHUT_RDWR)

        srv = Server(respond)
        status, err, secs, rss, stats = play(hanim, srv.url(), timeout=40)
        requests = srv.requests
        srv.close()
        print(f"status {status}, {secs:.2f} s, {requests} requests, stats {stats}\n{err}")
        # The documented bound: 9 failed connections in a row (the first brought the blocks,
        # the 8 after it only repeats), after waits of at most 0.1 + 0.2 + 0.4 + 0.8 + 1.6 + 2 +
        # 2 + 2 = 9.1 s (docs/ERRORS.md).
        if status != 1 or "gave up" not in err:
            fail(f"not given up on: status {status}: {err}")
        if requests != 9:
            fail(f"{requests} requests; expected 9 (one that brought blocks, then 8 that did not)")
        if "only blocks already received" not in err:
            fail("the repeats are not named: " + err)
        if secs > 12:
            fail(f"took {secs:.1f} s; the waits are bounded by 9.1 s")
    elif case == "rate":
        # A definition at 1/4294967295 fps (issue 13 item 6).
        bad = packet(1, with_rate(pk[0][1], 1, 0xFFFFFFFF), version)

        def respond(srv, sock, head):
            sock.sendall(HEAD_CLOSE + bad + blocks[0])

        srv = Server(respond)
        status, err, secs, rss, stats = play(hanim, srv.url(), timeout=20)
        srv.close()
        print(f"status {status}, {secs:.2f} s\n{err}")
        if status != 1 or "frame rate 1/4294967295" not in err or "1-1000" not in err:
            fail(f"status {status}, no frame rate message: {err}")
        if secs > 3:
            fail(f"took {secs:.1f} s")
    elif case in ("trickle", "silent"):
        # --duration ends the run either way.
        srv = Server(slow_responder(case, definition, 30))
        status, err, secs, rss, stats = play(hanim, srv.url(), "--duration", "1", timeout=40)
        srv.close()
        print(f"status {status}, {secs:.2f} s\n{err}")
        # --duration 1: at the latest 1 + 5 + 1/10 s of wall-clock time (docs/ERRORS.md).
        if secs > 7.5:
            fail(f"--duration 1 took {secs:.1f} s")
        if status != 1 or "--duration" not in err:
            fail(f"status {status}, expected the --duration bound's message: {err}")
    elif case in ("http-404", "redirect", "garbage"):
        junk = random.Random(7).randbytes(65536)

        def respond(srv, sock, head):
            if case == "http-404":
                sock.sendall(b"HTTP/1.1 404 Not Found\r\nContent-Length: 9\r\n"
                             b"Connection: close\r\n\r\nnot found")
            elif case == "redirect":
                sock.sendall(b"HTTP/1.1 302 Found\r\nLocation: http://127.0.0.1:9/elsewhere\r\n"
                             b"Content-Length: 0\r\nConnection: close\r\n\r\n")
            else:
                sock.sendall(HEAD_CLOSE + junk)

        srv = Server(respond)
        status, err, secs, rss, stats = play(hanim, srv.url(), timeout=20)
        requests = srv.requests
        srv.close()
        print(f"status {status}, {secs:.2f} s, {requests} requests\n{err}")
        want = {"http-404": "HTTP 404",
                "redirect": "HTTP 302: redirected to http://127.0.0.1:9/elsewhere",
                "garbage": "not a hanim stream"}[case]
        if status != 1 or want not in err:
            fail(f"status {status}, expected '{want}': {err}")
        want_code = {"http-404": "http-status", "redirect": "redirect",
                     "garbage": "not-a-stream"}[case]
        if stats.get("error_code") != want_code or stats.get("error_cause") is not None:
            fail(f"error_code {stats.get('error_code')!r} / error_cause "
                 f"{stats.get('error_cause')!r}, expected {want_code!r} / None")
        if case == "garbage" and "skipped-bytes" not in err:
            fail("the decoder's error is not named: " + err)
        if requests != 1:
            fail(f"{requests} requests: a permanent answer is not retried")
    elif case == "refused":
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()  # nothing listens there now
        status, err, secs, rss, stats = play(hanim, f"http://127.0.0.1:{port}/s", timeout=40)
        print(f"status {status}, {secs:.2f} s\n{err}")
        if status != 1 or "connection refused" not in err or "gave up" not in err:
            fail(f"status {status}: {err}")
        if (stats.get("error_code"), stats.get("error_cause")) != ("too-many-failures",
                                                                   "connection-refused"):
            fail(f"error_code / error_cause {stats.get('error_code')!r} / "
                 f"{stats.get('error_cause')!r}, expected too-many-failures / connection-refused")
    else:
        fail("unknown case " + case)
    print("ok")


if __name__ == "__main__":
    main()
