#!/usr/bin/env python3
"""VRML Scripts in the web player, in the page's own JavaScript engine (ctest web.script; issue 16).

The element's scripts attribute chooses where a world's Scripts run: "page" (the page's engine:
runtime::make_page_engine, script_page.js) or "sandboxed" (Duktape in the module). Checked:

- Two Script worlds of tests/render/data, run with scripts="page" and stepped as the desktop
  test steps them (debugFrame 0.5, 1.5, 2.5 s), against the desktop's goldens at 2.5 s
  (tests/golden, world_update_gl_test.cpp: Duktape and OSMesa): silhouette IoU >= 0.98 and at
  most 2 % of pixels differing by more than 16 (the web player's measure against hanim-view).
  bind_background_timed binds a Background and sets its skyColor from a Script (eventOuts of
  SFBool and MFColor); create_children_timed makes nodes with Browser.createVrmlFromString,
  writes them into a Group's addChildren through an SFNode field (directOutput), and the Script
  it made runs too (initialize, an eventIn, an SFColor eventOut). Neither may report an error.
- A world of the page's own origin with no scripts attribute runs its Scripts in the page
  (the default, "auto").
- A Script that throws (fixtures/script_throws.wrl), in the page's engine, gives the runtime's
  script-exception as an error event at each call, with the script's line (from the page's
  stack) and the page engine's ReferenceError, and the world is drawn all the same.
- The sandboxed engine's CPU limit in wasm, where the page has no CPU clock (the limit counts
  Duktape's bytecode steps beside the wall time: runtime ScriptLimits::Meter::Steps): with the
  page's CPU slowed 20 times (DevTools' CPU throttling), fixtures/script_budget.wrl's Busy, whose
  calls take several times the 50 ms limit of wall time so slowed, never times out, and its
  Endless (an endless loop) does, once, with the 50 ms diagnostic.

Usage: web_script_test.py SOURCE_DIR [BUILD_WEB_DIR]
"""
import pathlib
import shutil
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent.parent / "render"))
import cdp  # noqa: E402
import png_tool  # noqa: E402  (tests/render/png_tool.py)
from web_player_test import build_player, fail  # noqa: E402

WORLDS = ("bind_background_timed", "create_children_timed")
STEPS = (0.5, 1.5)  # then 2.5, the golden's time
MIN_IOU, MAX_FRACTION, THRESHOLD = 0.98, 0.02, 16


def open_world(browser, base, world, scripts):
    query = f"&scripts={scripts}" if scripts else ""
    browser.open(f"{base}index.html?world=worlds/{world}.wrl&motion=&width=400&height=300"
                 f"&debug{query}")
    browser.wait_for("window.hanimEvents && window.hanimEvents.some("
                     "e => e.type === 'ready' || (e.type === 'error' && !e.detail.code))")


def errors(browser):
    return [e["detail"] for e in browser.eval("window.hanimEvents") if e["type"] == "error"]


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    source = pathlib.Path(sys.argv[1])
    build_web = pathlib.Path(sys.argv[2]) if len(sys.argv) > 2 else source / "build-web"
    build_player(source, build_web)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="hanim-web-script-"))
    failures = []
    try:
        root = tmp / "root"
        root.mkdir()
        for name in ("index.html", "hanim-player.js", "hanim-player.wasm"):
            (root / name).symlink_to((build_web / name).resolve())
        (root / "worlds").mkdir()
        for w in WORLDS:
            shutil.copy(source / "tests" / "render" / "data" / f"{w}.wrl", root / "worlds")
        shutil.copy(HERE / "fixtures" / "script_throws.wrl", root / "worlds")
        shutil.copy(HERE / "fixtures" / "script_budget.wrl", root / "worlds")
        with cdp.serve(root) as base, \
                cdp.Browser(width=800, height=600, timeout=60, lifetime=300) as browser:
            for w in WORLDS:
                open_world(browser, base, w, "page")
                engine = browser.eval("player.scripts")
                for t in STEPS:
                    browser.eval(f"player.debugFrame({t}), 0")
                got = tmp / f"web_{w}.png"
                browser.canvas_png(str(got), "(player.debugFrame(2.5), "
                                   "player.querySelector('canvas').toDataURL('image/png'))")
                web = png_tool.load(str(got))
                desk = png_tool.load(str(source / "tests" / "golden" / f"{w}_t2.5_400x300.png"))
                iou = png_tool.iou(png_tool.silhouette(web), png_tool.silhouette(desk))
                over = png_tool.fraction_over(web, desk, THRESHOLD)
                errs = errors(browser)
                print(f"web_script_test: {w}: scripts {engine}; IoU {iou:.4f}, pixels > "
                      f"{THRESHOLD}: {over:.2%}; errors {errs}")
                if engine != "page" or errs or iou < MIN_IOU or over > MAX_FRACTION:
                    failures.append(w)
                    shutil.copy(got, pathlib.Path(tempfile.gettempdir()) / f"hanim-web-{w}.png")

            # The default for a world of the page's own origin: the page's engine.
            open_world(browser, base, WORLDS[0], "")
            engine = browser.eval("player.scripts")
            print(f"web_script_test: no scripts attribute, same origin: scripts {engine}")
            if engine != "page":
                failures.append("default")

            open_world(browser, base, "script_throws", "page")
            browser.eval("player.debugFrame(0.5), player.debugFrame(1), 0")
            errs = errors(browser)
            drawn = browser.eval("player._status().drawn")
            print(f"web_script_test: script_throws, scripts page: drawn {drawn}; errors {errs}")
            thrown = [e for e in errs if e.get("code") == "script-exception"]
            others = [e for e in errs if e.get("code") != "script-exception"]
            # One diagnostic a frame after the load: the clock's time reaches the eventIn at each
            # tick (0.5 and 1; the load at ready is not a tick), and each call throws; the world is
            # drawn all the same, three times.
            ok = drawn == 3 and len(thrown) == drawn - 1 and not others and all(
                "script line 4" in e["message"] and "ReferenceError" in e["message"] and
                "noSuchThing" in e["message"] and "Broken" in e["message"] for e in thrown)
            if not ok:
                failures.append("script_throws")

            browser.send("Emulation.setCPUThrottlingRate", {"rate": 20})
            try:
                open_world(browser, base, "script_budget", "sandboxed")
                browser.eval("player.debugFrame(0.5), player.debugFrame(1), 0")
                errs = errors(browser)
                drawn = browser.eval("player._status().drawn")
            finally:
                browser.send("Emulation.setCPUThrottlingRate", {"rate": 1})
            engine = browser.eval("player.scripts")
            print(f"web_script_test: script_budget, scripts {engine}, CPU / 20: drawn {drawn}; "
                  f"errors {errs}")
            timeouts = [e for e in errs if e.get("code") == "script-timeout"]
            ok = (engine == "sandboxed" and drawn == 3 and len(timeouts) == 1 and
                  len(errs) == 1 and "Endless" in timeouts[0]["message"] and
                  "50 ms" in timeouts[0]["message"])
            if not ok:
                failures.append("script_budget")
        if failures:
            fail(f"Scripts in the page failed in {failures} (the page's pictures are in "
                 f"{tempfile.gettempdir()}/hanim-web-*.png)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("web_script_test: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
