#!/usr/bin/env python3
"""Where the web player's first frame goes (issue 16: <= 500 ms after navigation).

Serves BUILD_WEB (default build-web/ of the checkout, built by scripts/web.sh) on 127.0.0.1 with
Python's http.server (application/wasm for .wasm), opens the page with the sample world and walk
in a fresh headless Chromium (no HTTP or code cache) ROUNDS times, and prints per round and as
medians the milliseconds from navigation start to each of the element's performance marks
(hanim-*: hanim-player.js sets them at each step of its start) and to the page's load event,
with the resource timings of the wasm, world and motion fetches.

Usage: scripts/web_first_frame.py [--rounds N] [--query QUERY] [--settle S] [--flag F]... [BUILD_WEB]
  QUERY: the page's query string (default: the sample world and walk, 320 x 240, debug, as
  web_player_test.py opens it).
  --settle S: wait S seconds after the browser has started (its about:blank drawn) before the
  page is opened, so that the browser's own start (its GPU process drawing its first frames on
  SwiftShader) is not inside the page's time: a page opened in a running browser. Default 0
  (opened at once, as before).
  --flag F: one more Chromium flag (repeatable), e.g. --flag=--disable-gpu-compositing.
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build_web", nargs="?", default=str(root / "build-web"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--settle", type=float, default=0)
    ap.add_argument("--flag", action="append", default=[])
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
                b.open(f"{base}index.html?{a.query}")
                b.wait_for("window.hanimEvents && window.hanimEvents.some("
                           "e => e.type === 'ready' || e.type === 'error')")
                r = b.eval(MARKS_JS)
                rounds.append(r)
                print(f"round {i + 1}: " + json.dumps({k: round(v) for k, v in
                                                        sorted(r.items(), key=lambda kv: kv[1])
                                                        if v is not None}))
    keys = sorted({k for r in rounds for k in r if r[k] is not None},
                  key=lambda k: statistics.median(r[k] for r in rounds if r.get(k) is not None))
    print(f"medians of {a.rounds} rounds (ms after navigation start; load average "
          f"{os.getloadavg()[0]:.1f}; settle {a.settle:g} s; flags {a.flag or 'none'}):")
    for k in keys:
        vals = [r[k] for r in rounds if r.get(k) is not None]
        print(f"  {k:28s} {statistics.median(vals):7.0f}   (min {min(vals):.0f}, max "
              f"{max(vals):.0f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
