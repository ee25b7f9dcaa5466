"""Tests of the DevTools driver (cdp.py) and the picture measures (tests/render/png_tool.py).

  cdp_test.py webgl      the fixture's WebGL 2 triangle read back from the canvas, against the
                         mask it should cover; the viewport screenshot; the first-frame mark
  cdp_test.py console    console messages, a 404, an uncaught exception, JS errors of eval, a
                         page that cannot be fetched
  cdp_test.py timeout    a page that never becomes ready fails in time with a clear message; an
                         eval that never ends too
  cdp_test.py throttle   20 KB fetched as a stream, in the page and in a worker, free and at
                         28.8 kbit/s (prints the times)
  cdp_test.py cleanup    no Chromium process left after an exception, after the lifetime
                         watchdog, and (without chromium on PATH) the install hint
  cdp_test.py compare    png_tool's IoU and fraction on pictures of known answer, and against
                         hanim_render_iou / hanim_render_compare on the goldens (IOU, COMPARE
                         in the environment)

Each exits 0 when it passes and 1 with the reason when not: a missing chromium fails, with the
hint that scripts/deps.sh installs it. Each is bounded (under 60 s; ctest's TIMEOUT too).
"""
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "render"))
import cdp  # noqa: E402
import png_tool  # noqa: E402

FIXTURES = os.path.join(HERE, "fixtures")
GOLDEN = os.path.join(HERE, "..", "..", "golden")


class Fail(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Fail(what)
    print("ok:", what)


def raises(kind, what, fn, *args, **kwargs):
    """The exception of type kind that fn(*args, **kwargs) raises and the seconds it took;
    Fail when it returns."""
    t0 = time.monotonic()
    try:
        fn(*args, **kwargs)
    except kind as e:
        return e, time.monotonic() - t0
    raise Fail(what + " returned")


def ps_leftovers(browser):
    """ps's view of the browser's live processes: its session, or naming its profile."""
    out = subprocess.run(["ps", "-eo", "pid=,sid=,stat=,args="], capture_output=True, text=True,
                         timeout=10).stdout
    left = []
    for line in out.splitlines():
        pid, sid, stat, args = (line.split(None, 3) + [""])[:4]
        if stat.startswith("Z"):
            continue
        if int(sid) == browser.pid or browser.profile_path in args:
            left.append(line)
    return left


def check_gone(browser):
    left = ps_leftovers(browser)
    check(not left, "no Chromium process left after close (ps): %s" % (left or "none"))
    check(not os.path.exists(browser.profile_path), "the profile directory is removed")


def triangle_mask(w, h):
    """The pixels whose centres lie in the fixture's triangle (-0.5,-0.5) (0.5,-0.5) (0,0.5)."""
    mask = []
    for y in range(h):
        ny = 1 - 2 * (y + 0.5) / h  # canvas rows go down, clip space up
        for x in range(w):
            nx = 2 * (x + 0.5) / w - 1
            # Inside: above the base and below both slanted sides.
            mask.append(ny >= -0.5 and ny <= 0.5 - 2 * abs(nx) + 1e-9 and ny <= 0.5)
    return mask


def test_webgl():
    with cdp.serve(FIXTURES) as base, cdp.Browser(width=400, height=300) as b:
        t0 = time.monotonic()
        b.open(base + "triangle.html")
        b.wait_for("window.ready === true", timeout=20)
        print("page load to ready: %.0f ms (wall, first page of this browser)"
              % ((time.monotonic() - t0) * 1000))
        info = b.eval("""(() => {
          const g = document.getElementById('c').getContext('webgl2');
          const d = g.getExtension('WEBGL_debug_renderer_info');
          return {version: g.getParameter(g.VERSION),
                  renderer: d ? g.getParameter(d.UNMASKED_RENDERER_WEBGL) : ''};
        })()""")
        print("WebGL:", info)
        check(info["version"].startswith("WebGL 2.0"), "canvas.getContext('webgl2') works")
        m = b.metrics("first-frame")
        print("metrics:", m)
        check(m["mark"] is not None and m["mark"] > 0, "metrics() has the first-frame mark")
        check(b.metrics("no-such-mark")["mark"] is None, "metrics() of a mark not set is None")
        tmp = tempfile.mkdtemp(prefix="cdp-test-")
        try:
            b.canvas_png(os.path.join(tmp, "canvas.png"))
            b.screenshot(os.path.join(tmp, "view.png"))
            canvas = png_tool.load(os.path.join(tmp, "canvas.png"))
            view = png_tool.load(os.path.join(tmp, "view.png"))
        finally:
            shutil.rmtree(tmp)
        check((len(canvas[0]), len(canvas)) == (200, 150), "the canvas's PNG is 200 x 150")
        check((len(view[0]), len(view)) == (400, 300), "the screenshot is the 400 x 300 viewport")
        check(png_tool.border_colour(canvas) == (51, 77, 102),
              "the canvas's background is the clear colour (51, 77, 102): %s"
              % (png_tool.border_colour(canvas),))
        check(canvas[75][100] == (255, 0, 0), "the triangle is red: %s" % (canvas[75][100],))
        got = png_tool.silhouette(canvas)
        iou = png_tool.iou(got, triangle_mask(200, 150))
        check(iou >= 0.98, "the triangle's IoU with the expected mask %.4f >= 0.98" % iou)
        check(png_tool.iou(got, triangle_mask(200, 140)) < 0.98,
              "a mask 10 rows shorter does not pass (IoU %.4f)"
              % png_tool.iou(got, triangle_mask(200, 140)))
        corner = [row[:200] for row in view[:150]]
        frac = png_tool.fraction_over(corner, canvas, 16)
        check(frac == 0, "the screenshot's corner is the canvas (%.4f over 16)" % frac)
        check(not [c for c in b.console if c["level"] == "error" and "favicon" not in c["text"]],
              "no console errors: %s" % b.console)
    check_gone(b)


def test_console():
    with cdp.serve(FIXTURES) as base, cdp.Browser() as b:
        b.open(base + "throws.html")
        b.wait_for("window.ready", timeout=10)
        b.wait_for("true", timeout=1)  # lets the last events arrive
        print("console:", b.console)

        def has(level, source, text):
            return any(c["level"] == level and c["source"] == source and text in c["text"]
                       for c in b.console)

        check(has("warning", "console", "fixture warning"), "console.warn is captured")
        check(has("error", "console", "fixture error 42"), "console.error is captured, with args")
        check(has("error", "exception", "TypeError: fixture uncaught"),
              "an uncaught exception is captured with its text")
        check(has("error", "log", "404") and has("error", "log", "missing-script.js"),
              "a missing script (404) is captured with its URL")
        e, _ = raises(cdp.JsError, "eval of a throwing expression", b.eval,
                      "(() => { throw new RangeError('from eval'); })()")
        check("RangeError: from eval" in str(e), "eval raises JsError with the text: %s" % e)
        e, _ = raises(cdp.JsError, "eval of a rejected promise", b.eval,
                      "Promise.reject(new Error('rejected here'))")
        check("rejected here" in str(e), "a rejected promise raises JsError: %s" % e)
        check(b.eval("new Promise(ok => setTimeout(() => ok({a: [1, 'x']}), 50))") ==
              {"a": [1, "x"]}, "eval awaits a promise and returns its value as JSON")
        check(b.eval("Promise.resolve(1)", await_promise=False) == {},
              "await_promise=False does not wait (a promise is not JSON)")
        with socket.socket() as s:  # a port nobody listens on
            s.bind(("127.0.0.1", 0))
            closed = s.getsockname()[1]
        e, _ = raises(cdp.CdpError, "open of a refused URL", b.open,
                      "http://127.0.0.1:%d/" % closed)
        check("ERR_CONNECTION_REFUSED" in str(e), "open of a refused URL raises: %s" % e)
    check_gone(b)


def test_timeout():
    with cdp.serve(FIXTURES) as base, cdp.Browser() as b:
        b.open(base + "never_ready.html")
        e, took = raises(cdp.CdpTimeout, "wait_for of a page that never becomes ready",
                         b.wait_for, "window.ready === true", timeout=3)
        print("message:", e)
        check(3 <= took < 5, "wait_for fails after its timeout (%.1f s of 3)" % took)
        check("window.ready === true" in str(e) and "3.0 s" in str(e),
              "the message names the condition and the time")
        check("never_ready: waiting for nothing" in str(e),
              "the message carries the page's console errors")
        e, took = raises(cdp.CdpTimeout, "eval of a promise that never settles", b.eval,
                         "new Promise(() => {})", timeout=2)
        check(took < 4, "eval of a promise that never settles fails in %.1f s (of 2): %s"
              % (took, e))
        check(b.eval("1 + 1") == 2, "the page still answers after the timeouts")
    check_gone(b)


FETCH = """(async () => {
  const t0 = performance.now();
  const r = await fetch('blob.bin?' + Math.random(), {cache: 'no-store'});
  const reader = r.body.getReader();
  let n = 0, chunks = 0, half = null;
  for (;;) {
    const {done, value} = await reader.read();
    if (done) break;
    n += value.length; chunks++;
    if (half === null && n >= 10240) half = performance.now() - t0;
  }
  return {ms: performance.now() - t0, half, bytes: n, chunks};
})()"""

# The same read in a dedicated worker; window.worker_fetch(url) resolves to its {ms, bytes}.
WORKER = """(() => {
  const src = `onmessage = async (e) => {
    const t0 = performance.now();
    const r = await fetch(e.data, {cache: 'no-store'});
    const reader = r.body.getReader(); let n = 0;
    for (;;) { const {done, value} = await reader.read(); if (done) break; n += value.length; }
    postMessage({ms: performance.now() - t0, bytes: n});
  }`;
  window.worker = new Worker(URL.createObjectURL(new Blob([src])));
  window.worker_fetch = () => new Promise(ok => {
    worker.onmessage = (e) => ok(e.data);
    worker.postMessage(new URL('blob.bin?' + Math.random(), location.href).href);
  });
  return true;
})()"""


def test_throttle():
    tmp = tempfile.mkdtemp(prefix="cdp-test-")
    try:
        shutil.copy(os.path.join(FIXTURES, "triangle.html"), tmp)
        with open(os.path.join(tmp, "blob.bin"), "wb") as f:
            f.write(os.urandom(20480))
        with cdp.serve(tmp) as base, cdp.Browser(timeout=30) as b:
            b.open(base + "triangle.html")
            b.eval(WORKER)
            ideal = 20480 * 8 / 28800 * 1000  # ms: the body alone at 28.8 kbit/s
            free = b.eval(FETCH)
            print("free: %s" % free)
            check(free["bytes"] == 20480 and free["ms"] < 1500,
                  "20 KB unthrottled: %.0f ms" % free["ms"])
            b.throttle(28.8)  # the worker started before it
            slow = b.eval(FETCH)
            print("28.8 kbit/s: %s (the body alone %.0f ms)" % (slow, ideal))
            check(slow["bytes"] == 20480 and 0.9 * ideal <= slow["ms"] <= 1.5 * ideal,
                  "20 KB at 28.8 kbit/s: %.0f ms (%.0f ideal)" % (slow["ms"], ideal))
            check(slow["chunks"] >= 5 and slow["half"] < 0.75 * slow["ms"],
                  "the body streams in as it comes (%d chunks, half in %.0f ms)"
                  % (slow["chunks"], slow["half"]))
            old_worker = b.eval("worker_fetch()")
            check(0.9 * ideal <= old_worker["ms"] <= 1.5 * ideal,
                  "a worker started before throttle() is throttled: %.0f ms" % old_worker["ms"])
            b.eval(WORKER)
            new_worker = b.eval("worker_fetch()")
            check(0.9 * ideal <= new_worker["ms"] <= 1.5 * ideal,
                  "a worker started after throttle() is throttled: %.0f ms" % new_worker["ms"])
            b.throttle(None)
            lifted = b.eval(FETCH)
            check(lifted["ms"] < 1500, "throttle(None) lifts it: %.0f ms" % lifted["ms"])
        check_gone(b)
    finally:
        shutil.rmtree(tmp)


def test_cleanup():
    b = None
    try:
        with cdp.Browser() as b:
            check(len(ps_leftovers(b)) >= 3, "ps sees the browser's processes while it runs (%d)"
                  % len(ps_leftovers(b)))
            raise KeyError("an exception in the with block")
    except KeyError:
        pass
    check_gone(b)
    t0 = time.monotonic()
    b = cdp.Browser(lifetime=12)
    try:
        b.start()
        while time.monotonic() - t0 < 30:
            b.eval("1")
            time.sleep(0.2)
        raise Fail("the lifetime watchdog did not stop the browser in 30 s")
    except cdp.CdpError as e:
        check("lifetime" in str(e), "the lifetime watchdog stops every call: %s"
              % str(e).splitlines()[0])
        check(not ps_leftovers(b), "the watchdog killed every process (ps)")
    finally:
        b.close()
    check_gone(b)
    empty = tempfile.mkdtemp(prefix="cdp-test-")
    path = os.environ["PATH"]
    try:
        os.environ["PATH"] = empty
        e, _ = raises(cdp.CdpError, "Browser() without chromium on PATH", cdp.Browser)
    finally:
        os.environ["PATH"] = path
        os.rmdir(empty)
    check("scripts/deps.sh" in str(e), "without chromium: %s" % e)


def test_compare():
    bg, fg = (10, 20, 30), (200, 100, 0)
    a = [[fg if 2 <= x < 6 and 2 <= y < 6 else bg for x in range(10)] for y in range(10)]
    b = [[fg if 4 <= x < 8 and 2 <= y < 6 else bg for x in range(10)] for y in range(10)]
    check(png_tool.border_colour(a) == bg, "the border colour is the background")
    iou = png_tool.iou(png_tool.silhouette(a), png_tool.silhouette(b))
    check(abs(iou - 8 / 24) < 1e-9, "two 4 x 4 squares 2 apart: IoU 8/24 (%.4f)" % iou)
    check(png_tool.fraction_over(a, b, 16) == 0.16, "16 of 100 pixels differ")
    near = [[(p[0] + 16, p[1], p[2]) for p in row] for row in a]
    check(png_tool.fraction_over(a, near, 16) == 0, "a difference of 16 is not over 16")
    check(png_tool.iou(png_tool.silhouette(a), png_tool.silhouette(a)) == 1, "IoU of itself 1")
    iou_tool, compare_tool = os.environ.get("IOU"), os.environ.get("COMPARE")
    if not (iou_tool and compare_tool):
        print("(IOU and COMPARE not given: the C++ agreement is not checked)")
        return
    pairs = [("bg_ground_400x300.png", "bg_sky_gradient_400x300.png"),
             ("bg_panorama_400x300.png", "bg_ground_400x300.png"),
             ("corpus_nancy_walk_f00_silhouette_400x300.png",
              "corpus_nancy_walk_f10_silhouette_400x300.png")]
    for one, two in pairs:
        p, q = os.path.join(GOLDEN, one), os.path.join(GOLDEN, two)
        pa, pb = png_tool.load(p), png_tool.load(q)
        ours_iou = png_tool.iou(png_tool.silhouette(pa), png_tool.silhouette(pb))
        ours_frac = png_tool.fraction_over(pa, pb, 16)
        theirs_iou = float(subprocess.run([iou_tool, p, q], capture_output=True, text=True,
                                          timeout=30).stdout.split()[0])
        out = subprocess.run([compare_tool, p, q, "255", "1", "16"], capture_output=True,
                             text=True, timeout=30).stdout
        theirs_frac = float(out.split(", ")[1].split("%")[0]) / 100
        check(abs(ours_iou - theirs_iou) < 1e-4 and abs(ours_frac - theirs_frac) < 1e-6,
              "%s vs %s: IoU %.4f / %.4f, over 16 %.6f / %.6f (png_tool / C++)"
              % (one, two, ours_iou, theirs_iou, ours_frac, theirs_frac))


TESTS = {"webgl": test_webgl, "console": test_console, "timeout": test_timeout,
         "throttle": test_throttle, "cleanup": test_cleanup, "compare": test_compare}


def main(argv):
    if len(argv) != 2 or argv[1] not in TESTS:
        sys.exit("usage: cdp_test.py %s" % "|".join(TESTS))
    try:
        TESTS[argv[1]]()
    except (Fail, cdp.CdpError) as e:
        print("FAIL: %s" % e, file=sys.stderr)
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
