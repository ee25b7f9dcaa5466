#!/usr/bin/env python3
"""Where the web player's first frame goes (issue 16: <= 500 ms after navigation).

Serves BUILD_WEB (default build-web/ of the checkout, built by scripts/web.sh) on 127.0.0.1 with
Python's http.server (application/wasm for .wasm), opens the page with the sample world and walk
in a fresh headless Chromium (no HTTP or code cache) ROUNDS times, and prints per round and as
medians the milliseconds from navigation start to each of the element's performance marks
(hanim-*: hanim-player.js sets them at each step of its start) and to the page's load event,
with the resource timings of the wasm, world and motion fetches.

Usage: scripts/web_first_frame.py [--rounds N] [--query QUERY] [--settle S] [--flag F]... [--trace]
                                  [--keep-trace DIR] [BUILD_WEB]
  QUERY: the page's query string (default: the sample world and walk, 320 x 240, debug, as
  web_player_test.py opens it).
  --settle S: wait S seconds after the browser has started (its about:blank drawn) before the
  page is opened, so that the browser's own start (its GPU process drawing its first frames on
  SwiftShader) is not inside the page's time: a page opened in a running browser. Default 0
  (opened at once, as before).
  --flag F: one more Chromium flag (repeatable), e.g. --flag=--disable-gpu-compositing.
  --trace: record a Chrome trace of each round (Tracing over the DevTools pipe: every process) and
  add what the page's marks cannot see: "presented", when the GPU process finished the first
  display frame that holds the canvas's first frame (the end of the SkiaOutputSurfaceImplOnGpu::
  SwapBuffers after the page compositor's first draw that follows hanim-first-frame: in headless
  Chromium on SwiftShader each display frame is read back, so that is when the humanoid is on
  the screen); the GPU process's main thread busy time up to then, split by what it served
  ("gpu: ..."); the page's main-thread waits on GL round trips between hanim-gpu and
  hanim-context ("hp_attach GL waits"); and V8's lazy wasm compilation on the main thread up to
  the first frame ("wasm lazy compile"). Tracing itself costs some time: compare traced rounds
  with traced rounds. --keep-trace DIR writes each round's trace as DIR/round-N.json.
"""
import argparse
import json
import os
import pathlib
import statistics
import sys
import time

root = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(root / "tests" / "viewer" / "web"))
import cdp  # noqa: E402

MARKS_JS = """(() => {
  const n = performance.getEntriesByType('navigation')[0] || {};
  const out = {load: n.loadEventEnd ?? null};
  for (const m of performance.getEntriesByType('mark'))
    if (m.name.startsWith('hanim-')) out[m.name.slice(6)] = m.startTime;
  for (const r of performance.getEntriesByType('resource')) {
    const name = r.name.split('/').pop().split('?')[0];
    if (/\\.(wasm|wrl|bvh|js|json|hms)$/.test(name)) {
      out['fetch ' + name] = r.startTime;
      out['fetched ' + name] = r.responseEnd;
    }
  }
  return out;
})()"""


TRACE_CATEGORIES = ",".join([
    "toplevel", "blink.user_timing", "gpu", "gpu.angle", "viz", "cc", "v8.wasm", "devtools.timeline",
    "disabled-by-default-devtools.timeline"])


def trace_figures(events, marks):
    """The --trace figures of one round (ms after navigation start), from its trace events and the
    page's marks (performance.mark startTime, ms after navigation start)."""
    names = {}
    for e in events:
        if e.get("ph") == "M" and e.get("name") == "thread_name":
            names[(e["pid"], e["tid"])] = e["args"]["name"]
    # The trace's clock against navigation start: the hanim-start mark is in both.
    t0 = next((e["ts"] / 1000 - marks["start"] for e in events
               if e.get("name") == "hanim-start" and "user_timing" in e.get("cat", "")), None)
    if t0 is None or "first-frame" not in marks:
        return {}
    spans = [e for e in events if e.get("ph") == "X" and "dur" in e]
    for e in spans:
        e["_s"] = e["ts"] / 1000 - t0
        e["_e"] = e["_s"] + e["dur"] / 1000
    gpu_main = {k for k, v in names.items() if v == "CrGpuMain"}
    first = marks["first-frame"]
    # The page's renderer: the process of the user-timing marks.
    page_pid = next(e["pid"] for e in events if e.get("name") == "hanim-start")
    draw = min((e["_s"] for e in spans if e["pid"] == page_pid and e["name"] ==
                "ProxyImpl::ScheduledActionDraw" and e["_s"] >= first), default=None)
    out = {}
    swaps = sorted((e for e in spans if (e["pid"], e["tid"]) in gpu_main and e["name"] ==
                    "SkiaOutputSurfaceImplOnGpu::SwapBuffers"), key=lambda e: e["_s"])
    presented = next((e["_e"] for e in swaps if draw is not None and e["_s"] >= draw), None)
    if presented is None:
        return out
    out["presented (trace)"] = presented
    # What the GPU process's main thread (one queue for the browser's compositor, the page's
    # compositor and raster and its WebGL) did from navigation start to then, task by task.
    inner = {}
    for e in spans:
        if (e["pid"], e["tid"]) in gpu_main:
            inner.setdefault(e["name"], []).append(e)
    kinds = [("display frames (read back)", "SkiaOutputSurfaceImplOnGpu::SwapBuffers"),
             ("page WebGL", "WebGL"), ("page compositor", "RendererCompositor"),
             ("page raster", "RendererRasterWorker"), ("browser raster", "BrowserRasterWorker")]
    busy = {k: 0.0 for k, _ in kinds}
    busy["other"] = 0.0
    for t in inner.get("ThreadControllerImpl::RunTask", []):
        s, e = max(t["_s"], 0), min(t["_e"], presented)
        if e <= s:
            continue
        kind = "other"
        for k, n in kinds:
            if any(t["_s"] <= x["_s"] and x["_e"] <= t["_e"] for x in inner.get(n, [])):
                kind = k
                break
        busy[kind] += e - s
    out["gpu: busy in all"] = sum(busy.values())
    for k, v in busy.items():
        out["gpu: " + k] = v
    main = {(e["pid"], e["tid"]) for e in spans if e["pid"] == page_pid and
            names.get((e["pid"], e["tid"])) == "CrRendererMain"}
    lo, hi = marks.get("gpu", first), marks.get("context", first)
    out["hp_attach GL waits"] = sum(e["dur"] / 1000 for e in spans if (e["pid"], e["tid"]) in main and
                                    e["name"] == "ImplementationBase::WaitForCmd" and
                                    lo <= e["_s"] <= hi)
    out["wasm lazy compile"] = sum(e["dur"] / 1000 for e in spans if (e["pid"], e["tid"]) in main
                                   and e["name"] == "wasm.CompileLazy" and e["_s"] <= first)
    # V8's compilation of the module on the renderer's pool threads (validation, the optimising
    # tier) up to presented: CPU the two cores' GPU process and SwiftShader wait for meanwhile.
    out["wasm background compile"] = sum(
        min(e["_e"], presented) - max(e["_s"], 0) for e in spans
        if e["pid"] == page_pid and e["name"] == "wasm.ExecuteCompilationUnits" and
        (e["pid"], e["tid"]) not in main and e["_s"] < presented)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build_web", nargs="?", default=str(root / "build-web"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--settle", type=float, default=0)
    ap.add_argument("--flag", action="append", default=[])
    ap.add_argument("--trace", action="store_true")
    ap.add_argument("--keep-trace", default="")
    ap.add_argument("--query", default="world=worlds/figure.wrl&motion=worlds/walk.bvh"
                    "&width=320&height=240&debug")
    a = ap.parse_args()
    build = pathlib.Path(a.build_web)
    if not (build / "hanim-player.wasm").is_file():
        print(f"web_first_frame: no {build}/hanim-player.wasm: run scripts/web.sh", file=sys.stderr)
        return 2
    rounds = []
    with cdp.serve(build) as base:
        for i in range(a.rounds):
            with cdp.Browser(width=800, height=600, timeout=60, lifetime=120,
                             extra_flags=a.flag) as b:
                if a.settle > 0:
                    b.eval("new Promise(r => requestAnimationFrame(() => r(0)))")
                    time.sleep(a.settle)
                if a.trace or a.keep_trace:
                    b.send("Tracing.start", {"categories": TRACE_CATEGORIES,
                                             "transferMode": "ReportEvents"})
                b.open(f"{base}index.html?{a.query}")
                b.wait_for("window.hanimEvents && window.hanimEvents.some("
                           "e => e.type === 'ready' || e.type === 'error')")
                r = b.eval(MARKS_JS)
                if a.trace or a.keep_trace:
                    time.sleep(1.5)  # the display frames after the first one
                    since = len(b.events())
                    b.send("Tracing.end")
                    b.wait_event("Tracing.tracingComplete", timeout=60, since=since)
                    events = [x for m, p in b.events() if m == "Tracing.dataCollected"
                              for x in p["value"]]
                    if a.keep_trace:
                        os.makedirs(a.keep_trace, exist_ok=True)
                        with open(os.path.join(a.keep_trace, f"round-{i + 1}.json"), "w") as f:
                            json.dump({"traceEvents": events}, f)
                    r.update(trace_figures(events, r))
                rounds.append(r)
                print(f"round {i + 1}: " + json.dumps({k: round(v) for k, v in
                                                        sorted(r.items(), key=lambda kv: kv[1])
                                                        if v is not None}))
    durations = [k for k in ("gpu: busy in all", *(f"gpu: {n}" for n in (
        "display frames (read back)", "page compositor", "page raster", "page WebGL",
        "browser raster", "other")), "hp_attach GL waits", "wasm lazy compile",
        "wasm background compile")
        if any(k in r for r in rounds)]
    keys = sorted({k for r in rounds for k in r if r[k] is not None and k not in durations},
                  key=lambda k: statistics.median(r[k] for r in rounds if r.get(k) is not None))
    print(f"medians of {a.rounds} rounds (ms after navigation start; load average "
          f"{os.getloadavg()[0]:.1f}; settle {a.settle:g} s; flags {a.flag or 'none'}):")
    for k in keys + durations:
        vals = [r[k] for r in rounds if r.get(k) is not None]
        if k in durations and k == durations[0]:
            print("durations (ms; the GPU process's main thread from navigation start to "
                  "presented):")
        print(f"  {k:34s} {statistics.median(vals):7.0f}   (min {min(vals):.0f}, max "
              f"{max(vals):.0f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
