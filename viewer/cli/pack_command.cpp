// `hanim pack`: a stream's representations as static files for any HTTP server or CDN.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/net/catalog.hpp"

namespace hanim::cli {

namespace {
constexpr const char* kPackUsage =
    "usage: hanim pack INPUT -o DIR [--duration S]\n"
    "\n"
    "Encodes INPUT (a BVH or VRML motion, or a .hms stream) into the representations 'hanim\n"
    "serve' offers and writes DIR/manifest.json, DIR/ID.hms per representation and\n"
    "DIR/skeleton.bvh. Any static HTTP server can then serve DIR; 'hanim play\n"
    "http://HOST/DIR/manifest.json' plays it (the files are sent as fast as the link allows;\n"
    "the client paces playback). 'hanim serve DIR' serves it paced.\n"
    "\n"
    "exit status: 0 written, 1 the input did not load or a file could not be written, 2 bad "
    "usage\n";
}  // namespace

int pack_command(int argc, char** argv) {
  std::string in, out;
  double duration = 0;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kPackUsage, stdout);
      return 0;
    }
    if (a == "-o" || a == "--duration") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim pack: %s needs a value\n", argv[i]);
        return 2;
      }
      if (a == "-o") {
        out = argv[++i];
      } else {
        char* end = nullptr;
        duration = std::strtod(argv[++i], &end);
        if (*end || !(duration > 0)) {
          std::fprintf(stderr, "hanim pack: --duration needs a positive number\n");
          return 2;
        }
      }
      continue;
    }
    if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim pack: unknown option '%s'\n\n%s", argv[i], kPackUsage);
      return 2;
    }
    if (!in.empty()) {
      std::fprintf(stderr, "hanim pack: one input only\n");
      return 2;
    }
    in = argv[i];
  }
  if (in.empty() || out.empty()) {
    std::fputs(kPackUsage, stderr);
    return 2;
  }
  net::StoredStream s;
  std::string error;
  if (!net::load_stored_stream(in, net::default_representations(), duration, s, error) ||
      !net::write_packed(s, out, error)) {
    std::fprintf(stderr, "%s: error: %s\n", in.c_str(), error.c_str());
    return 1;
  }
  std::printf("%s -> %s: %zu representations, %.1f s\n", in.c_str(), out.c_str(), s.reps.size(),
              s.duration_s);
  for (const net::StoredRepresentation& r : s.reps)
    std::printf("  %-12s %9.1f B/s  max error %.3f mm\n", r.info.id.c_str(), r.info.bytes_per_s,
                r.info.max_error_mm);
  return 0;
}

}  // namespace hanim::cli
