// `hanim pack`: a stream's representations as static files for any HTTP server or CDN.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/net/catalog.hpp"
#include "options.hpp"

namespace hanim::cli {

int pack_command(int argc, char** argv) {
  std::string in, out;
  double duration = 0;
  CLI::App app{"", "hanim pack"};
  setup_app(app, "usage: hanim pack INPUT -o DIR [--duration S]",
            "Encodes INPUT (a BVH or VRML motion, or a .hms stream) into the representations "
            "'hanim\n"
            "serve' offers and writes DIR/manifest.json, DIR/ID.hms per representation and\n"
            "DIR/skeleton.bvh. Any static HTTP server can then serve DIR; 'hanim play\n"
            "http://HOST/DIR/manifest.json' plays it (the files are sent as fast as the link "
            "allows;\n"
            "the client paces playback). 'hanim serve DIR' serves it paced.",
            "exit status: 0 written, 1 the input did not load or a file could not be written, 2 "
            "bad usage");
  app.add_option("INPUT", in, "a BVH or VRML motion, or a .hms stream")->required()->type_name("");
  app.add_option("-o", out, "the folder to write (made if missing)")->required()->type_name("DIR");
  app.add_option("--duration", duration, "cut the motion to S seconds")
      ->type_name("S")
      ->check(positive_number());
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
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
