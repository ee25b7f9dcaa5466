#!/usr/bin/env python3
"""Script calls per frame in the web player: the page's JavaScript engine against Duktape in the
module (docs/PERFORMANCE.md, "Scripts in the page"). Not a test (no pass or fail): Google
Benchmark cannot drive the page's engine, so this times the page itself, in headless Chromium.

A world of N Scripts (default 1,000), each with an SFFloat eventIn from one TimeSensor's
fraction_changed and an SFVec3f eventOut it sets from the fraction (new SFVec3f, Math.sin), so a
frame makes N Script calls and N eventOuts; --work K adds a loop of K Math.sin calls to each. The page draws it with debugFrame(t) for FRAMES
successive frames (1/30 s apart) after WARMUP frames, timed with performance.now() around each
call; printed: the median and quartiles per frame for scripts="page", scripts="sandboxed" and the
same world without its Scripts (the rest of a frame: the cascade of the clock, the drawing).

Usage: bench_scripts.py BUILD_WEB_DIR [--scripts N] [--frames F] [--warmup W] [--work K]
(scripts/web.sh builds BUILD_WEB_DIR.)
"""
import argparse
import pathlib
import statistics
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import cdp  # noqa: E402


def world(n, with_scripts, work=0):
    out = ["#VRML V2.0 utf8", "Viewpoint { position 0 0 6 }",
           "Shape { geometry Box { } }",
           "DEF Clock TimeSensor { cycleInterval 10 loop TRUE }"]
    if with_scripts:
        for i in range(n):
            loop = (f"var a = 0; for (var k = 0; k < {work}; ++k) a += Math.sin(f + k); "
                    if work else "var a = f; ")
            out.append(f"DEF S{i} Script {{ eventIn SFFloat set_fraction eventOut SFVec3f "
                       f"value_changed url \"javascript: function set_fraction(f) {{ {loop}"
                       f"value_changed = new SFVec3f(Math.sin(f * 6.283), a, {i}); }}\" }}")
            out.append(f"ROUTE Clock.fraction_changed TO S{i}.set_fraction")
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("build_web", type=pathlib.Path)
    ap.add_argument("--scripts", type=int, default=1000)
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=30)
    ap.add_argument("--work", type=int, default=0,
                    help="iterations of a Math.sin loop in each call (0: none)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="hanim-web-bench-") as tmp:
        root = pathlib.Path(tmp)
        for name in ("index.html", "hanim-player.js", "hanim-player.wasm"):
            (root / name).symlink_to((a.build_web / name).resolve())
        (root / "worlds").mkdir()
        (root / "worlds" / "scripts.wrl").write_text(world(a.scripts, True, a.work))
        (root / "worlds" / "none.wrl").write_text(world(a.scripts, False))
        with cdp.serve(root) as base, \
                cdp.Browser(width=800, height=600, timeout=600, lifetime=1800) as browser:
            for label, w, scripts in (("page", "scripts", "page"),
                                      ("sandboxed", "scripts", "sandboxed"),
                                      ("no Scripts", "none", "sandboxed")):
                browser.open(f"{base}index.html?world=worlds/{w}.wrl&motion=&width=400"
                             f"&height=300&debug&scripts={scripts}")
                browser.wait_for("window.hanimEvents && window.hanimEvents.some("
                                 "e => e.type === 'ready' || e.type === 'error')")
                times = browser.eval(
                    f"(() => {{ const out = []; for (let k = 1; k <= {a.warmup + a.frames}; "
                    f"++k) {{ const s = performance.now(); player.debugFrame(k / 30); "
                    f"out.push(performance.now() - s); }} return out.slice({a.warmup}); }})()")
                errors = [e for e in browser.eval("window.hanimEvents") if e["type"] == "error"]
                q = statistics.quantiles(times, n=4)
                print(f"{label:11s} ({a.scripts if w == 'scripts' else 0} Scripts): median "
                      f"{statistics.median(times):.2f} ms/frame (quartiles {q[0]:.2f} / "
                      f"{q[2]:.2f}), {len(times)} frames; errors {len(errors)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
