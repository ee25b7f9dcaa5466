// `hanim-view`: show a VRML97 world (an H-Anim humanoid) in a window, or render it to PNGs.
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string_view>

#include <unistd.h>

#include "hanim/hanim/recognize.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {

constexpr const char* kUsage =
    "usage: hanim-view [options] WORLD.wrl [MOTION]\n"
    "\n"
    "Shows a VRML97 world (an H-Anim humanoid) in a window, or renders it offscreen to PNG.\n"
    "MOTION moves its first humanoid: a BVH file (mapped onto the humanoid's joints), a .hms\n"
    "stream file (hanim encode), another VRML world's animation, or a stream URL served by\n"
    "'hanim serve' or a packed folder (http://.../manifest.json: the representation is chosen by\n"
    "throughput, or forced with --representation or the keys below; or one representation's\n"
    "URL). A stream plays as it arrives (the title shows its representation, auto or forced,\n"
    "bit rate, buffer and stalls); headless, frame N still shows time N/fps: the frames wait\n"
    "for the stream. Without MOTION the world's own interpolator animation plays, if it has\n"
    "one. The motion loops (a stream once it has ended).\n"
    "\n"
    "  --clip NAME            the VRML animation (TimeSensor DEF name) to play\n"
    "  --representation ID    MOTION a manifest URL: play representation ID only (in a\n"
    "                         window the keys below change it)\n"
    "  --follow               the camera keeps pace with the humanoid across the floor\n"
    "  --headless             render offscreen with OSMesa (no display needed)\n"
    "  --size WxH             picture or window size in pixels (default 640x480)\n"
    "  --out FILE.png         headless: the picture; with --frames a pattern with one %d,\n"
    "                         e.g. DIR/frame_%04d.png (DIR is made if missing)\n"
    "  --frames A:B | N       headless: frames A..B (or 0..N-1), frame n at time n/fps;\n"
    "                         window: close after drawing N frames\n"
    "  --fps F                frames per second for --frames (default 30)\n"
    "  --contact-sheet FILE   headless: also write the frames as one labelled grid\n"
    "  --columns N            contact sheet columns (default: about square)\n"
    "  --camera viewpoint|frame|humanoid\n"
    "                         the world's first Viewpoint (default when it has one), or\n"
    "                         a camera looking down -Z that frames all geometry, or the\n"
    "                         first humanoid only\n"
    "  --skeleton             draw the humanoid's skeleton over it (on by itself when the\n"
    "                         humanoid draws no geometry, e.g. its body parts are missing)\n"
    "  --samples N            multisampling (1 = off; default 1 headless, 4 in a window)\n"
    "  --screenshot FILE.png  window: save the last frame drawn\n"
    "  --allow DIR            also read files under DIR (default: the world's directory)\n"
    "  --strict               parse errors are fatal (default: draw what was read)\n"
    "  --timing               print how long each step took to stderr; headless without\n"
    "                         --out or --contact-sheet the frames are drawn and discarded\n"
    "  --quiet                no warnings or progress on stderr\n"
    "  -h, --help             this text\n"
    "\n"
    "window: drag to orbit, middle-drag or shift-drag to pan, wheel or right-drag to zoom,\n"
    "f frame all, h frame the humanoid, r back to the Viewpoint, s skeleton on/off, space\n"
    "play/pause, left/right arrows step a frame, q or Esc quit.\n"
    "A manifest URL playing: 1..9 force representation 1..9 of the manifest (in its order),\n"
    "0 or a back to the automatic choice (from the next block). The title shows the frame\n"
    "rate and the motion.\n"
    "\n"
    "exit status: 0 done, 1 failure (world unreadable, no GL context, output not\n"
    "written), 2 bad usage\n";

bool parse_int(std::string_view s, int& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

int usage_error(const char* fmt, const char* arg) {
  std::fputs("hanim-view: ", stderr);
  std::fprintf(stderr, fmt, arg);
  std::fputs("\n(hanim-view --help lists the options)\n", stderr);
  return 2;
}

}  // namespace

int parse_options(int argc, char** argv, Options& opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    auto value = [&](const char*& v) {
      if (i + 1 >= argc) return false;
      v = argv[++i];
      return true;
    };
    const char* v = nullptr;
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--headless") {
      opt.headless = true;
    } else if (a == "--skeleton") {
      opt.skeleton = true;
    } else if (a == "--strict") {
      opt.strict = true;
    } else if (a == "--quiet") {
      opt.quiet = true;
    } else if (a == "--timing") {
      opt.timing = true;
    } else if (a == "--size") {
      if (!value(v)) return usage_error("%s needs WxH", argv[i]);
      const std::string_view s = v;
      const auto x = s.find('x');
      if (x == std::string_view::npos || !parse_int(s.substr(0, x), opt.width) ||
          !parse_int(s.substr(x + 1), opt.height) || opt.width < 1 || opt.height < 1 ||
          opt.width > 16384 || opt.height > 16384)
        return usage_error("bad --size '%s' (want WxH, 1..16384)", v);
    } else if (a == "--out") {
      if (!value(v)) return usage_error("%s needs a file", argv[i]);
      opt.out = v;
    } else if (a == "--frames") {
      if (!value(v)) return usage_error("%s needs A:B or N", argv[i]);
      const std::string_view s = v;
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
      if (!ok || opt.last_frame - opt.first_frame >= 1000000)
        return usage_error("bad --frames '%s' (want A:B with 0 <= A <= B, or N >= 1)", v);
      opt.frames_given = true;
    } else if (a == "--fps") {
      if (!value(v)) return usage_error("%s needs a number", argv[i]);
      char* end = nullptr;
      opt.fps = std::strtod(v, &end);
      if (!end || *end || !(opt.fps > 0) || opt.fps > 1e6) return usage_error("bad --fps '%s'", v);
    } else if (a == "--contact-sheet") {
      if (!value(v)) return usage_error("%s needs a file", argv[i]);
      opt.contact_sheet = v;
    } else if (a == "--columns") {
      if (!value(v) || !parse_int(v, opt.columns) || opt.columns < 1)
        return usage_error("bad --columns '%s'", v ? v : "");
    } else if (a == "--camera") {
      if (!value(v)) return usage_error("%s needs viewpoint or frame", argv[i]);
      if (std::string_view(v) == "viewpoint")
        opt.camera = CameraChoice::Viewpoint;
      else if (std::string_view(v) == "frame")
        opt.camera = CameraChoice::Frame;
      else if (std::string_view(v) == "humanoid")
        opt.camera = CameraChoice::Humanoid;
      else
        return usage_error("bad --camera '%s' (viewpoint, frame or humanoid)", v);
    } else if (a == "--samples") {
      if (!value(v) || !parse_int(v, opt.samples) || opt.samples < 1 || opt.samples > 64)
        return usage_error("bad --samples '%s' (1..64)", v ? v : "");
    } else if (a == "--screenshot") {
      if (!value(v)) return usage_error("%s needs a file", argv[i]);
      opt.screenshot = v;
    } else if (a == "--follow") {
      opt.follow = true;
    } else if (a == "--clip") {
      if (!value(v)) return usage_error("%s needs a TimeSensor name", argv[i]);
      opt.clip = v;
    } else if (a == "--representation") {
      if (!value(v) || !*v) return usage_error("%s needs a representation id", "--representation");
      opt.representation = v;
    } else if (a == "--allow") {
      if (!value(v)) return usage_error("%s needs a directory", argv[i]);
      opt.allow.emplace_back(v);
    } else if (!a.empty() && a[0] == '-') {
      return usage_error("unknown option '%s'", argv[i]);
    } else if (opt.world.empty()) {
      opt.world = a;
    } else if (opt.motion.empty()) {
      opt.motion = a;
    } else {
      return usage_error("one world and one motion only ('%s')", argv[i]);
    }
  }
  if (opt.world.empty()) return usage_error("%sno world given", "");
  if (!opt.representation.empty() && opt.motion.rfind("http://", 0) != 0)
    return usage_error("%s--representation needs a stream URL (a manifest) as MOTION", "");
  if (opt.samples == 0) opt.samples = opt.headless ? 1 : 4;
  if (opt.headless) {
    // --timing alone renders and discards the frames: a measurement of the renderer.
    if (opt.out.empty() && opt.contact_sheet.empty() && !opt.timing)
      return usage_error("%s--headless needs --out or --contact-sheet (or --timing)", "");
    const bool many = opt.frames_given && opt.last_frame > opt.first_frame;
    if (many && !opt.out.empty() && !has_frame_field(opt.out))
      return usage_error("--out '%s' needs one %%d (e.g. frame_%%04d.png) for several frames",
                         opt.out.c_str());
    if (!opt.screenshot.empty())
      return usage_error("%s--screenshot is for window mode; use --out", "");
  } else if (!opt.out.empty() || !opt.contact_sheet.empty()) {
    return usage_error("%s--out and --contact-sheet need --headless", "");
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
