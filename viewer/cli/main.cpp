// `hanim`: the project's command-line tools, one subcommand each. Each subcommand parses its own
// options (CLI11, options.hpp); this only picks the subcommand by its name.
#include <cstdio>
#include <cstring>
#include <string_view>

#include "commands.hpp"

namespace {
constexpr const char* kUsage =
    "usage: hanim <command> [options]\n"
    "\n"
    "Tools for VRML97 H-Anim humanoids and their motion streams.\n"
    "\n"
    "commands:\n"
    "  parse WORLD.wrl [--json]   load a VRML97 world; print diagnostics and a scene summary\n"
    "  motion IN.bvh|IN.wrl       load motion (BVH or a world's interpolators), map it onto a\n"
    "                             humanoid (--on FIGURE.wrl), write it as BVH (--write)\n"
    "  encode IN -o OUT.hms       encode motion as a stream (--mode raw|paper30|paper15|...)\n"
    "  decode IN.hms -o OUT.bvh   decode a stream back to BVH (--skeleton SOURCE)\n"
    "  inspect IN.hms [--json]    list a stream's packets, flag damaged ones\n"
    "  eval REF.bvh DECODED.bvh   rotation and position error of a decoded motion\n"
    "  serve INPUT... [--port N]  serve streams over HTTP, paced to real time (--live)\n"
    "  play URL [--out OUT.bvh]   receive and play a stream (adaptive from a manifest)\n"
    "  pack INPUT... -o DIR       write a stream's representations as static files (several\n"
    "                             motions: one stream of several characters)\n"
    "  plan --link BPS CLIP...    per character, the representation that fits a link\n"
    "\n"
    "Run 'hanim <command> --help' for a command's options.\n";

struct Command {
  const char* name;
  int (*run)(int, char**);
};
constexpr Command kCommands[] = {
    {"parse", hanim::cli::parse_command},   {"motion", hanim::cli::motion_command},
    {"eval", hanim::cli::eval_command},     {"encode", hanim::cli::encode_command},
    {"decode", hanim::cli::decode_command}, {"inspect", hanim::cli::inspect_command},
    {"serve", hanim::cli::serve_command},   {"play", hanim::cli::play_command},
    {"pack", hanim::cli::pack_command},     {"plan", hanim::cli::plan_command}};
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::string_view cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  for (const auto& c : kCommands)
    if (cmd == c.name) return c.run(argc - 1, argv + 1);
  std::fprintf(stderr, "hanim: unknown command '%s' (hanim --help lists the commands)\n", argv[1]);
  return 2;
}
