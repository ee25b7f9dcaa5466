// `hanim pack`: a stream's representations as static files for any HTTP server or CDN, and with
// --web the web player beside them.
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "hanim/core/file.hpp"
#include "hanim/net/catalog.hpp"
#include "hanim/net/server.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "scene_world.hpp"

namespace hanim::cli {

namespace {

namespace fs = std::filesystem;

bool write_file(const fs::path& path, const void* data, std::size_t n, std::string& error) {
  std::ofstream f(path, std::ios::binary);
  f.write(static_cast<const char*>(data), std::streamsize(n));
  f.close();
  if (!f) error = "cannot write " + path.string();
  return bool(f);
}

// `in` as a gzip member (zlib's deflate with the gzip wrapper, level 9): what nginx's
// gzip_static and `hanim serve` send with Content-Encoding: gzip.
bool gzip_bytes(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out) {
  z_stream z{};
  if (deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK) return false;
  out.resize(deflateBound(&z, uLong(in.size())) + 32);
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = uInt(in.size());
  z.next_out = out.data();
  z.avail_out = uInt(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return rc == Z_STREAM_END;
}

std::string html_escape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

// Whether `web` holds a built player (its script), so that nothing is written when it does not.
bool player_built(const std::string& web, std::string& error) {
  std::error_code ec;
  const fs::path script = fs::path(web) / "hanim-player.js";
  if (fs::is_regular_file(script, ec)) return true;
  error = "the web player is not built (no " + script.string() +
          "): run scripts/web.sh, or give --web=DIR";
  return false;
}

// The player's files: the regular top-level files of `web` of a kind a page loads (not
// index.html, which is written for the stream; not the build's JSON or earlier .gz copies),
// copied into `out`, with a .gz copy of each .js and .wasm. Then the world (when given) and an
// index.html embedding the element on manifest.json.
bool write_web(const std::string& web, const std::string& world, const std::string& title,
               const std::string& out, std::string& error) {
  const fs::path dir(web);
  std::error_code ec;
  if (!player_built(web, error)) return false;
  std::size_t copied = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string_view type = net::static_file_type(name);
    if (name.empty() || name[0] == '.' || name == "index.html" || type.empty() ||
        type == "application/json" || type == "application/gzip" || !e.is_regular_file(ec))
      continue;
    std::vector<std::uint8_t> bytes;
    std::string why;
    if (core::read_regular_file(e.path().string(), bytes, why) != core::ReadFileStatus::Ok) {
      error = e.path().string() + ": " + why;
      return false;
    }
    if (!write_file(fs::path(out) / name, bytes.data(), bytes.size(), error)) return false;
    ++copied;
    if (type == "text/javascript" || type == "application/wasm") {
      std::vector<std::uint8_t> packed;
      if (!gzip_bytes(bytes, packed)) {
        error = "cannot compress " + e.path().string();
        return false;
      }
      if (!write_file(fs::path(out) / (name + ".gz"), packed.data(), packed.size(), error))
        return false;
    }
  }
  if (ec) {
    error = web + ": " + ec.message();
    return false;
  }
  std::string world_attr;
  if (!world.empty()) {
    std::vector<std::uint8_t> bytes;
    std::string why;
    if (core::read_regular_file(world, bytes, why) != core::ReadFileStatus::Ok) {
      error = world + ": " + why;
      return false;
    }
    const std::string name = fs::path(world).filename().string();
    if (!write_file(fs::path(out) / name, bytes.data(), bytes.size(), error)) return false;
    world_attr = " world=\"" + html_escape(name) + "\"";
  }
  const std::string page =
      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
      html_escape(title) +
      "</title>\n<script src=\"hanim-player.js\"></script>\n</head>\n<body>\n<hanim-player" +
      world_attr + " stream=\"manifest.json\"></hanim-player>\n</body>\n</html>\n";
  if (!write_file(fs::path(out) / "index.html", page.data(), page.size(), error)) return false;
  std::printf("web player: %zu files from %s, index.html on manifest.json\n", copied, web.c_str());
  return true;
}

}  // namespace

int pack_command(int argc, char** argv) {
  std::vector<std::string> inputs, only;
  std::string out, web, world;
  double duration = 0, loop = 0;
  bool quiet = false;
  CLI::App app{"", "hanim pack"};
  setup_app(
      app,
      "usage: hanim pack INPUT... -o DIR [--duration S] [--loop S] [--representation ID]...\n"
      "                  [--web[=PLAYER]] [--world FILE.wrl] "
      "[--quiet]",
      "Encodes INPUT (a BVH or VRML motion, or a .hms stream) into the representations "
      "'hanim\n"
      "serve' offers and writes DIR/manifest.json, DIR/ID.hms per representation and\n"
      "DIR/skeleton.bvh. Any static HTTP server can then serve DIR; 'hanim play\n"
      "http://HOST/DIR/manifest.json' plays it (the files are sent as fast as the link "
      "allows;\n"
      "the client paces playback). 'hanim serve DIR' serves it paced. With --web, DIR also\n"
      "gets the web player's files (.js, .wasm, ... from PLAYER, with .gz copies of the .js\n"
      "and .wasm for servers that send them precompressed, as nginx's gzip_static does), the\n"
      "world, and an index.html showing the stream on it.\n"
      "Several INPUTs (motion files) make a scene: one stream of several characters (format\n"
      "version 5), INPUT i as character i, every representation holding all of them; its\n"
      "max error is the worst character's, and DIR/skeleton-I.bvh is character i's skeleton.",
      "exit status: 0 written, 1 the input did not load or a file could not be written, 2 "
      "bad usage");
  app.add_option("INPUT", inputs,
                 "a BVH or VRML motion, or a .hms stream; several motions: a scene")
      ->required()
      ->type_name("");
  app.add_option("--representation", only,
                 "write only representation ID of the defaults (raw, paper30, paper15,\n"
                 "keyed-10mm, keyed-600); may be given several times")
      ->type_name("ID");
  app.add_option("-o", out, "the folder to write (made if missing)")->required()->type_name("DIR");
  app.add_flag("--quiet", quiet,
               "no progress line (otherwise shown on a terminal when encoding takes over a\n"
               "second: representation, blocks done, seconds of motion, time left)");
  app.add_option("--duration", duration, "cut the motion to S seconds")
      ->type_name("S")
      ->check(positive_number());
  app.add_option("--loop", loop,
                 "play each motion over and over to S seconds (then cut to S): in a scene,\n"
                 "every character moves for the whole stream")
      ->type_name("S")
      ->check(positive_number(86400));
  auto* web_opt = app.add_option("--web", web,
                                 "also write the web player from PLAYER (default: build-web/ of\n"
                                 "the checkout hanim was built from; give it as --web=PLAYER\n"
                                 "before INPUT)")
                      ->type_name("[=PLAYER]")
                      ->expected(0, 1);
  auto* world_opt = app.add_option("--world", world,
                                   "the world the stream is shown on, checked against it first\n"
                                   "(a scene: the humanoid each character drives, its\n"
                                   "hanim-stream-character=N info entry, must fit that\n"
                                   "character's joints; errors stop the pack), and with --web\n"
                                   "copied into DIR (default with --web: samples/figure.wrl of\n"
                                   "that checkout)")
                        ->type_name("FILE.wrl");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (web_opt->count() > 0 && web.empty()) web = HANIM_SOURCE_DIR "/build-web";
  if (web_opt->count() > 0 && world.empty()) {
    std::error_code ec;  // the sample figure when this checkout still has it; else no world
    if (fs::is_regular_file(HANIM_SOURCE_DIR "/samples/figure.wrl", ec))
      world = HANIM_SOURCE_DIR "/samples/figure.wrl";
  }
  net::StoredStream s;
  std::string error;
  if (web_opt->count() > 0 && !player_built(web, error)) {
    std::fprintf(stderr, "hanim pack: error: %s\n", error.c_str());
    return 1;
  }
  ProgressLine line(quiet);  // draws nothing when quiet or off a terminal
  std::vector<net::RepresentationSpec> specs;
  for (const net::RepresentationSpec& r : net::default_representations())
    if (only.empty() || std::find(only.begin(), only.end(), r.id) != only.end()) specs.push_back(r);
  if (specs.size() < std::max<std::size_t>(1, std::min(only.size(), std::size_t(5)))) {
    std::fprintf(stderr, "hanim pack: error: --representation: not one of the defaults\n");
    return 2;
  }
  const bool loaded = net::load_stored_scene(inputs, specs, duration, loop, s, error,
                                             [&](const net::StoreProgress& p) { line.update(p); });
  const std::string in = inputs.size() == 1 ? inputs[0] : std::to_string(inputs.size()) + " clips";
  line.finish();
  if (loaded && world_opt->count() > 0 && !check_scene_world(world, s, inputs.size())) return 1;
  if (!loaded || !net::write_packed(s, out, error)) {
    std::fprintf(stderr, "%s: error: %s\n", in.c_str(), error.c_str());
    return 1;
  }
  std::printf("%s -> %s: %zu representations, %.1f s", in.c_str(), out.c_str(), s.reps.size(),
              s.duration_s);
  if (inputs.size() > 1) std::printf(", %zu characters", inputs.size());
  std::printf("\n");
  for (const net::StoredRepresentation& r : s.reps)
    std::printf("  %-12s %9.1f B/s  max error %.3f mm\n", r.info.id.c_str(), r.info.bytes_per_s,
                r.info.max_error_mm);
  if (web_opt->count() > 0 && !write_web(web, world, s.name, out, error)) {
    std::fprintf(stderr, "hanim pack: error: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace hanim::cli
