// `hanim-view`: show a VRML97 world (an H-Anim humanoid) in a window, or render it to PNGs.
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <unistd.h>

#include "hanim/hanim/recognize.hpp"
#include "options.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {

bool parse_int(std::string_view s, int& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

// --size WxH into width and height; false unless both are 1..16384.
bool parse_size(std::string_view s, Options& opt) {
  const auto x = s.find('x');
  return x != std::string_view::npos && parse_int(s.substr(0, x), opt.width) &&
         parse_int(s.substr(x + 1), opt.height) && opt.width >= 1 && opt.height >= 1 &&
         opt.width <= 16384 && opt.height <= 16384;
}

// --frames A:B (0 <= A <= B) or N (frames 0..N-1), at most a million frames.
bool parse_frames(std::string_view s, Options& opt) {
  const auto colon = s.find(':');
  bool ok;
  if (colon == std::string_view::npos) {
    int n = 0;
    ok = parse_int(s, n) && n >= 1;
    opt.first_frame = 0;
    opt.last_frame = n - 1;
  } else {
    ok = parse_int(s.substr(0, colon), opt.first_frame) &&
         parse_int(s.substr(colon + 1), opt.last_frame) && opt.first_frame >= 0 &&
         opt.last_frame >= opt.first_frame;
  }
  return ok && opt.last_frame - opt.first_frame < 1000000;
}

// A check that runs `parse` on the option's text (into a scratch Options) and names what it wants.
CLI::Validator shape(bool (*parse)(std::string_view, Options&), std::string want) {
  return CLI::Validator(
      [parse, want](std::string& s) {
        Options scratch;
        return parse(s, scratch) ? std::string() : "bad value '" + s + "' (want " + want + ")";
      },
      std::string());
}

}  // namespace

int parse_options(int argc, char** argv, Options& opt) {
  CLI::App app{"", "hanim-view"};
  cli::setup_app(
      app, "usage: hanim-view [options] WORLD.wrl [MOTION]",
      "Shows a VRML97 world (an H-Anim humanoid) in a window, or renders it offscreen to PNG.\n"
      "MOTION moves its first humanoid: a BVH file (mapped onto the humanoid's joints), a .hms\n"
      "stream file (hanim encode), another VRML world's animation, or a stream URL served by\n"
      "'hanim serve' or a packed folder (http://.../manifest.json: the representation is chosen "
      "by\n"
      "throughput, or forced with --representation or the keys below; or one representation's\n"
      "URL). A stream plays as it arrives (the title shows its representation, auto or forced,\n"
      "bit rate, buffer and stalls); headless, frame N still shows time N/fps: the frames wait\n"
      "for the stream. MOTION's frames enter the humanoid's Joints as events, so the world's\n"
      "ROUTEs and Scripts see them; the world's own TimeSensors, sensors and Scripts run as\n"
      "VRML97 says either way. The motion loops (a stream once it has ended).",
      "window: drag to orbit, middle-drag or shift-drag to pan, wheel or right-drag to zoom,\n"
      "f frame all, h frame the humanoid, r back to the Viewpoint (or the default one), s\n"
      "skeleton on/off, space play/pause, ',' and '.' (or left/right arrows where the world\n"
      "does not walk) step a frame, q or Esc quit. A world whose NavigationInfo is WALK or\n"
      "FLY (WALK is VRML's default): up/down arrows move, left/right turn, Page Up/Down rise\n"
      "and sink (FLY), at its speed, WALK on the ground and neither through walls.\n"
      "A manifest URL playing: 1..9 force representation 1..9 of the manifest (in its order),\n"
      "0 or a back to the automatic choice (from the next block). The title shows the frame\n"
      "rate and the motion.\n"
      "\n"
      "exit status: 0 done, 1 failure (world unreadable, no GL context, output not\n"
      "written), 2 bad usage");
  std::string size, frames, camera;
  app.add_option("WORLD", opt.world, "the world to show (.wrl or .wrl.gz)")
      ->required()
      ->type_name("");
  app.add_option("MOTION", opt.motion,
                 "a BVH, .hms, VRML world or stream URL for the humanoid (default: none;\n"
                 "the world's own TimeSensors and ROUTEs run as VRML97 says)")
      ->type_name("");
  app.add_option("--clip", opt.clip,
                 "with MOTION, its VRML animation (TimeSensor DEF name) to play;\n"
                 "without, a TimeSensor of the world to start at load")
      ->type_name("NAME");
  app.add_option("--representation", opt.representation,
                 "MOTION a manifest URL: play representation ID only (in a\n"
                 "window the keys below change it)")
      ->type_name("ID")
      ->check(CLI::Validator(
          [](std::string& s) { return s.empty() ? std::string("needs an id") : std::string(); },
          std::string()));
  app.add_flag("--follow", opt.follow,
               "the camera keeps pace with the humanoid across the floor (a\n"
               "scene's several: with their mean travel, so the group stays in view)");
  app.add_flag("--headless", opt.headless, "render offscreen with OSMesa (no display needed)");
  app.add_option("--size", size, "picture or window size in pixels (default 640x480)")
      ->type_name("WxH")
      ->check(shape(parse_size, "WxH, 1..16384"));
  app.add_option("--out", opt.out,
                 "headless: the picture; with --frames a pattern with one %d,\n"
                 "e.g. DIR/frame_%04d.png (DIR is made if missing)")
      ->type_name("FILE.png");
  app.add_option("--frames", frames,
                 "headless: frames A..B (or 0..N-1), frame n at time n/fps;\n"
                 "window: close after drawing N frames")
      ->type_name("A:B|N")
      ->check(shape(parse_frames, "A:B with 0 <= A <= B, or N >= 1"));
  app.add_option("--fps", opt.fps, "frames per second for --frames (default 30)")
      ->type_name("F")
      ->check(cli::positive_number(1e6));
  app.add_option("--contact-sheet", opt.contact_sheet,
                 "headless: also write the frames as one labelled grid")
      ->type_name("FILE");
  app.add_option("--columns", opt.columns, "contact sheet columns (default: about square)")
      ->type_name("N")
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--camera", camera,
                 "viewpoint (default): the world's first Viewpoint, or without\n"
                 "one the VRML default (at 0 0 10 looking down -Z, as the spec\n"
                 "says); frame: looking down -Z at all geometry, framed (key f);\n"
                 "humanoid: the first humanoid framed (key h)")
      ->type_name("MODE")
      ->check(CLI::IsMember({"viewpoint", "frame", "humanoid"}));
  app.add_flag("--skeleton", opt.skeleton,
               "draw the humanoid's skeleton over it, every humanoid's that the\n"
               "motion plays on (all of the world's without a motion); on by itself\n"
               "when the first humanoid draws no geometry, e.g. its body parts are\n"
               "missing");
  app.add_option("--samples", opt.samples,
                 "multisampling (1 = off; default 1 headless, 4 in a window)")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  app.add_option("--line-width", opt.line_width,
                 "IndexedLineSet lines, pixels on screen (default 2, as\n"
                 "view3dscene; VRML97 leaves it to the browser, at least 1)")
      ->type_name("PX")
      ->check(cli::number_in(1, 64, false));
  app.add_option("--text", opt.text,
                 "how Text is drawn: outline (triangulated glyph outlines, sharp at\n"
                 "any size) or texture (a 20-pixel texture font, blurred when\n"
                 "magnified, as view3dscene draws it); default outline")
      ->type_name("outline|texture")
      ->check(CLI::IsMember({"outline", "texture"}));
  app.add_option("--screenshot", opt.screenshot, "window: save the last frame drawn")
      ->type_name("FILE.png");
  app.add_option("--allow", opt.allow,
                 "also read files under DIR (default: the world's directory);\n"
                 "may be repeated")
      ->type_name("DIR")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  app.add_option("--events", opt.events,
                 "drive the pointer and keys from FILE, one event a line: \"TIME\n"
                 "move X Y\", \"TIME press X Y\", \"TIME release X Y\" (pixels from\n"
                 "the top left, world seconds), \"TIME keydown NAME\", \"TIME keyup\n"
                 "NAME\" or \"TIME key NAME\" (held one frame), NAME one of Up Down\n"
                 "Left Right PageUp PageDown (WALK/FLY navigation); '#' comments")
      ->type_name("FILE");
  app.add_flag("--strict", opt.strict, "parse errors are fatal (default: draw what was read)");
  app.add_flag("--timing", opt.timing,
               "print how long each step took to stderr; headless without\n"
               "--out or --contact-sheet the frames are drawn and discarded");
  app.add_flag("--quiet", opt.quiet, "no warnings or progress on stderr");
  if (int status = cli::parse_args(app, argc, argv); status >= 0) return status;
  if (!size.empty()) parse_size(size, opt);  // checked above
  if (!frames.empty()) opt.frames_given = parse_frames(frames, opt);
  if (camera == "frame") opt.camera = CameraChoice::Frame;
  if (camera == "humanoid") opt.camera = CameraChoice::Humanoid;
  if (!opt.representation.empty() && opt.motion.rfind("http://", 0) != 0)
    return cli::usage_error(app, "--representation needs a stream URL (a manifest) as MOTION");
  if (opt.samples == 0) opt.samples = opt.headless ? 1 : 4;
  if (opt.headless) {
    // --timing alone renders and discards the frames: a measurement of the renderer.
    if (opt.out.empty() && opt.contact_sheet.empty() && !opt.timing)
      return cli::usage_error(app, "--headless needs --out or --contact-sheet (or --timing)");
    const bool many = opt.frames_given && opt.last_frame > opt.first_frame;
    if (many && !opt.out.empty() && !has_frame_field(opt.out))
      return cli::usage_error(
          app, "--out '" + opt.out + "' needs one %d (e.g. frame_%04d.png) for several frames");
    if (!opt.screenshot.empty())
      return cli::usage_error(app, "--screenshot is for window mode; use --out");
  } else if (!opt.out.empty() || !opt.contact_sheet.empty()) {
    return cli::usage_error(app, "--out and --contact-sheet need --headless");
  }
  return -1;
}

double now_seconds() {
  using clock = std::chrono::steady_clock;
  static const clock::time_point start = clock::now();
  return std::chrono::duration<double>(clock::now() - start).count();
}

}  // namespace hanim::view

int main(int argc, char** argv) {
  using namespace hanim::view;
  now_seconds();
  // Address space for the world's first touch, advised for huge pages (heap.cpp): a quarter of
  // the machine's memory at most, 1 GiB at most; only what is used is ever backed.
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  const std::size_t quarter =
      pages > 0 && page > 0 ? static_cast<std::size_t>(pages) * page / 4 : std::size_t{1} << 28;
  prepare_heap(std::min(quarter, std::size_t{1} << 30));
  Options opt;
  if (int status = parse_options(argc, argv, opt); status >= 0) return status;
  return opt.headless ? run_headless(opt) : run_window(opt);
}
