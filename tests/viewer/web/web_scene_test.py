#!/usr/bin/env python3
"""The web player playing a scene on several humanoids (ctest web.scene; issues 16 and 17).

`hanim serve --scene --world samples/scene.wrl march.bvh wave.bvh squat.bvh` serves a stream of
three characters (format version 5), the world, and the web player (--web-root, built by
scripts/web.sh). Its three humanoids each name the character they play (the info entry
hanim-stream-character=N, hanim/characters.hpp). In headless Chromium (cdp.py) the page plays
the scene twice, as a motion fetched whole and as a stream played through fetch() by the shared
client logic (to its end, then its recorded frames loop), the raw representation and then the
manifest (the core's choice). Each time (the frame checks on raw only):

- the player says three humanoids play, characters 0, 1 and 2, and fires no error;
- frames 0 and 20 (0.67 s at 30 frames/s; debugFrame) match hanim-view --headless's OSMesa
  frames of the same world, stream and times: silhouette IoU >= 0.98 and at most 2 % of pixels
  differing by more than 16 (tests/render/png_tool.py, the measures of web.text and web.player);
- each figure moves: between frames 0 and 20 more than 100 pixels change in each third of the
  picture (marcher left, waver middle, squatter right), as hanim_view_scene_test.sh counts them.

A control, drawn by hanim-view: the scene world with only its first character moving (a BVH is
character 0, the marcher) must fail the frame checks against the scene's frame 20, so that those
checks alone fail a player that moves one humanoid. Then the mapping's diagnostics: a world with a
bad entry, and one whose humanoid names two characters, each show hanim/characters.hpp's message
(with the world's name and line) in the element as an error event, and the rest plays.

Last, the scene packed raw with character 1's definition moved after its third block (FORMAT.md
4.3), served as a stored .hms: two humanoids play from the first frame, the waver joins when its
definition comes (a second mapping, stats mappings 2, that says nothing new), and the loop's
frames 95 and 110 match hanim-view's of the same URL.

Usage: web_scene_test.py SOURCE_DIR HANIM_VIEW HANIM [BUILD_WEB_DIR]
"""
import pathlib
import shutil
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent.parent / "render"))
sys.path.insert(0, str(HERE.parent.parent / "support"))
import cdp  # noqa: E402
import late_definition  # noqa: E402  (tests/support/late_definition.py)
import png_tool  # noqa: E402  (tests/render/png_tool.py)
from web_player_test import build_player, run, serve_player  # noqa: E402

WIDTH, HEIGHT, FPS = 320, 200, 30
FRAMES = (0, 20)
MIN_IOU, MAX_FRACTION, THRESHOLD = 0.98, 0.02, 16
MIN_CHANGED = 100  # pixels changed per third between frames 0 and 20
CLIPS = ("march.bvh", "wave.bvh", "squat.bvh")
STREAM = "streams/march-scene/raw"  # raw: the frames hanim-view decodes from the same URL


def fail(message):
    print(f"web_scene_test: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def measures(a_path, b_path):
    a, b = png_tool.load(str(a_path)), png_tool.load(str(b_path))
    return (png_tool.iou(png_tool.silhouette(a), png_tool.silhouette(b)),
            png_tool.fraction_over(a, b, THRESHOLD))


def matches(iou, over):
    return iou >= MIN_IOU and over <= MAX_FRACTION


def thirds(a_path, b_path):
    """Pixels differing by more than 16 between two pictures, in the left, middle, right third."""
    a, b = png_tool.load(str(a_path)), png_tool.load(str(b_path))
    n = [0, 0, 0]
    for ra, rb in zip(a, b):
        w = len(ra)
        for x, (p, q) in enumerate(zip(ra, rb)):
            if max(abs(i - j) for i, j in zip(p, q)) > THRESHOLD:
                n[min(2, 3 * x // w)] += 1
    return n


def main():
    if len(sys.argv) < 4:
        print(__doc__, file=sys.stderr)
        return 2
    source, view, hanim = (pathlib.Path(a) for a in sys.argv[1:4])
    build_web = pathlib.Path(sys.argv[4]) if len(sys.argv) > 4 else source / "build-web"
    samples = source / "samples"
    build_player(source, build_web)

    tmp = pathlib.Path(tempfile.mkdtemp(prefix="hanim-web-scene-"))
    try:
        # The worlds the page may load: the sample scene, and two with bad mappings (as
        # hanim_view_scene_test.sh makes them).
        worlds = tmp / "worlds"
        worlds.mkdir()
        text = (samples / "scene.wrl").read_text()
        (worlds / "scene.wrl").write_text(text)
        (worlds / "bad.wrl").write_text(
            text.replace("hanim-stream-character=1", "hanim-stream-character=one", 1))
        (worlds / "two.wrl").write_text(text.replace(
            'hanim-stream-character=1"', 'hanim-stream-character=1" "hanim-stream-character=2"', 1))
        world = worlds / "scene.wrl"
        # The control's figure: the marcher moves, the others stand.
        r, _ = run([str(view), "--headless", str(world), str(samples / "march.bvh"), "--size",
                    f"{WIDTH}x{HEIGHT}", "--frames", "20:20", "--quiet", "--out",
                    str(tmp / "one_%02d.png")], timeout=300)
        if r.returncode != 0:
            fail(f"hanim-view --headless (the control) failed: {r.stderr}")

        args = ["--scene", "--world", world, *(samples / c for c in CLIPS), "--duration", "2",
                "--web-root", build_web, "--world-root", worlds]
        with serve_player(hanim, args) as (base, _):
            # The desktop's frames: OSMesa, the same world, stream, size and times.
            r, _ = run([str(view), "--headless", str(world), base + STREAM, "--size",
                        f"{WIDTH}x{HEIGHT}", "--frames", f"0:{max(FRAMES)}", "--out",
                        str(tmp / "desk_%02d.png")], timeout=300)
            if r.returncode != 0 or "stream of 3 characters, on 3 humanoids" not in r.stderr:
                fail(f"hanim-view --headless on {base + STREAM}: {r.returncode} {r.stderr}")
            iou, over = measures(tmp / "one_20.png", tmp / "desk_20.png")
            print(f"web_scene_test: control (one humanoid moves) against the scene at frame 20: "
                  f"IoU {iou:.4f}, pixels > {THRESHOLD}: {over:.2%}")
            if matches(iou, over):
                fail("the frame checks do not tell one humanoid moving from three")

            with cdp.Browser(width=800, height=600, timeout=60, lifetime=400) as browser:
                page = f"{base}?world=worlds/scene.wrl&width={WIDTH}&height={HEIGHT}"
                check_play(browser, tmp, "motion", f"{page}&motion={STREAM}&debug", "ready")
                check_play(browser, tmp, "stream", f"{page}&stream={STREAM}",
                           "player.stats.looping")
                # The manifest: the core's choice of representation (lossy ones too), every
                # figure still moving.
                check_play(browser, tmp, "manifest",
                           f"{page}&stream=streams/march-scene/manifest.json",
                           "player.stats.looping", compare=False)
                check_mapping(browser, base)

        # A stream whose character 1 (the waver) is defined only after its third block: mapped
        # again when its first frame comes, then all three play; the ended stream's loop keeps
        # the one timeline, as hanim-view shows the same URL.
        late = tmp / "late.hms"
        write_late_scene(hanim, world, samples, tmp, late)
        with serve_player(hanim, [late, "--web-root", build_web, "--world-root", worlds]) as (
                base, _):
            for f in LATE_FRAMES:
                r, _ = run([str(view), "--headless", str(world), base + LATE_STREAM, "--size",
                            f"{WIDTH}x{HEIGHT}", "--frames", f"{f}:{f}", "--quiet", "--out",
                            str(tmp / "desk_late_%03d.png")], timeout=300)
                if r.returncode != 0:
                    fail(f"hanim-view --headless on {base + LATE_STREAM}: {r.stderr}")
            with cdp.Browser(width=800, height=600, timeout=60, lifetime=400) as browser:
                check_late(browser, tmp,
                           f"{base}?world=worlds/scene.wrl&width={WIDTH}&height={HEIGHT}"
                           f"&stream={LATE_STREAM}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print("web_scene_test: PASS")
    return 0


def check_play(browser, tmp, name, url, until, compare=True):
    """Opens `url`, waits for `until` (an event's type, or a JS condition), then checks who plays,
    frames 0 and 20 against the desktop's (unless not `compare`), and that every figure moves."""
    browser.open(url)
    if until == "ready":
        browser.wait_for("window.hanimEvents && window.hanimEvents.some("
                         "e => e.type === 'ready' || e.type === 'error')")
    else:
        browser.wait_for(f"window.hanimEvents && window.hanimEvents.some(e => e.type === 'error')"
                         f" || ({until})", timeout=60)
    events = browser.eval("window.hanimEvents")
    errors = [e for e in events if e["type"] == "error"]
    status = browser.eval("player._status()")
    print(f"web_scene_test: {name}: status {status}")
    if errors:
        fail(f"{name}: error events: {errors}")
    if sorted(status.get("characters", [])) != [0, 1, 2] or len(status.get("playing", [])) != 3:
        fail(f"{name}: not three humanoids playing characters 0, 1 and 2: {status}")
    for f in FRAMES:
        browser.canvas_png(str(tmp / f"{name}_{f:02d}.png"),
                           f"(player.debugFrame({f} / {FPS}), "
                           "player.querySelector('canvas').toDataURL('image/png'))")
    for f in FRAMES if compare else ():
        got, desk = tmp / f"{name}_{f:02d}.png", tmp / f"desk_{f:02d}.png"
        iou, over = measures(got, desk)
        print(f"web_scene_test: {name}: frame {f}: IoU {iou:.4f}, pixels > {THRESHOLD}: "
              f"{over:.2%}")
        if not matches(iou, over):
            keep(got, desk)
            fail(f"{name}: frame {f} differs from hanim-view's (IoU {iou:.4f}, {over:.2%})")
    moved = thirds(tmp / f"{name}_00.png", tmp / f"{name}_20.png")
    print(f"web_scene_test: {name}: changed pixels per third, frame 0 -> 20: {moved}")
    if min(moved) <= MIN_CHANGED:
        fail(f"{name}: not every figure moves (changed pixels per third {moved})")


def check_mapping(browser, base):
    """A bad mapping is said in the element (an error event) and the rest plays."""
    # bad.wrl: the waver's entry is ignored, so it stands (the others name theirs); two.wrl: the
    # waver keeps its first character.
    for world, how, must, plays in (
            ("bad.wrl", "motion", "needs a character number 0..254", 2),
            ("two.wrl", "stream", "humanoid names two characters; the first is kept", 3)):
        browser.open(f"{base}?world=worlds/{world}&{how}={STREAM}&width={WIDTH}&height={HEIGHT}")
        browser.wait_for("window.hanimEvents && window.hanimEvents.some(e => e.type === 'error')",
                         timeout=60)
        shown = browser.eval("player.querySelector('.hp-message').textContent")
        print(f"web_scene_test: {world} ({how}): shown {shown!r}")
        if must not in shown or f"{world}:" not in shown:
            fail(f"{world} ({how}): the message does not say '{must}' with the world: {shown!r}")
        browser.wait_for("window.hanimEvents.some(e => e.type === 'playing')", timeout=60)
        status = browser.eval("player._status()")
        if len(status.get("playing", [])) != plays:
            fail(f"{world} ({how}): the humanoids the mapping keeps do not play: {status}")


LATE_STREAM = "streams/late/hms"  # `hanim serve late.hms`: the file as it is
# Frames after character 1's first (90): hanim-view --headless waits for the frames it shows
# only, so before 90 whether it has seen the late definition depends on the network.
LATE_FRAMES = (95, 110)


def write_late_scene(hanim, world, samples, tmp, out):
    """The scene packed raw, its character 1's definition moved after the third data packet."""
    r, _ = run([str(hanim), "pack", "--world", str(world), *(str(samples / c) for c in CLIPS),
                "--representation", "raw", "-o", str(tmp / "late-pack"), "--quiet"], timeout=300)
    if r.returncode != 0:
        fail(f"hanim pack: {r.stderr}")
    try:
        body = late_definition.move_definition((tmp / "late-pack" / "raw.hms").read_bytes(), 3)
    except ValueError as e:
        fail(f"the packed scene: {e}")
    out.write_bytes(body)


def check_late(browser, tmp, url):
    """Two humanoids play from the first frame, the third once its definition has come (a second
    mapping that says nothing); the loop's frames are hanim-view's. The only error events say
    that the blocks of character 1 before its definition were skipped."""
    browser.open(url)
    # The first mapping, or an error other than the expected one. The skipped blocks of character
    # 1 are said as the packet is decoded, which may be a tick before its frame plays and maps
    # the humanoids: stopping at that error read the status before the first mapping (a chance
    # failure in CI: one humanoid, the world's default, playing).
    browser.wait_for("(player.stats.core && player.stats.core.mappings >= 1) ||"
                     " (window.hanimEvents && window.hanimEvents.some(e => e.type === 'error' &&"
                     " !e.detail.message.includes('missing-character-definition')))", timeout=60)
    first = browser.eval("player._status()")
    print(f"web_scene_test: late: at the first mapping: {first}")
    if len(first.get("playing", [])) != 2:
        fail(f"late: before character 1's definition, not two humanoids playing: {first}")
    # The blocks of character 1 before its definition cannot be read: said (the client counts
    # them as damage skipped, missing-character-definition), and the stream plays on.
    browser.wait_for("player.stats.looping", timeout=60)
    errors = [e for e in browser.eval("window.hanimEvents") if e["type"] == "error" and
              "missing-character-definition" not in e["detail"]["message"]]
    status = browser.eval("player._status()")
    core = browser.eval("player.stats.core")
    print(f"web_scene_test: late: status {status}, mappings {core.get('mappings')}")
    if errors:
        fail(f"late: error events: {errors}")
    if sorted(status.get("characters", [])) != [0, 1, 2] or len(status.get("playing", [])) != 3:
        fail(f"late: not three humanoids playing characters 0, 1 and 2: {status}")
    if core.get("mappings") != 2:
        fail(f"late: mapped {core.get('mappings')} times, not twice (first frame, character 1)")
    # The loop's frame 0 at world time 0 (a loop starts when it is first shown), as check_play's
    # frame 0 does.
    browser.eval("player.debugFrame(0), true")
    for f in LATE_FRAMES:
        got, desk = tmp / f"late_{f:03d}.png", tmp / f"desk_late_{f:03d}.png"
        browser.canvas_png(str(got), f"(player.debugFrame({f} / {FPS}), "
                           "player.querySelector('canvas').toDataURL('image/png'))")
        iou, over = measures(got, desk)
        print(f"web_scene_test: late: frame {f}: IoU {iou:.4f}, pixels > {THRESHOLD}: {over:.2%}")
        if not matches(iou, over):
            keep(got, desk)
            fail(f"late: frame {f} differs from hanim-view's (IoU {iou:.4f}, {over:.2%})")


def keep(*files):
    out = pathlib.Path(tempfile.gettempdir())
    for f in files:
        shutil.copy(f, out / f"hanim-web-scene-{f.name}")
    print(f"web_scene_test: kept the frames in {out}/hanim-web-scene-*", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
