// `hanim motion IN.bvh|IN.wrl [--on FIGURE.wrl] [--write OUT.bvh]`: load motion, optionally move
// it onto a humanoid, summarise it, and write it back out as BVH.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"
#include "json.hpp"
#include "options.hpp"

namespace hanim::cli {

namespace {
template <typename D>
void print_diagnostics(const std::vector<D>& ds) {
  for (const D& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
}

bool write_text(const std::string& path, const std::string& text) {
  if (path == "-") return std::fwrite(text.data(), 1, text.size(), stdout) == text.size();
  std::ofstream out(path, std::ios::binary);
  out << text;
  return bool(out);
}
}  // namespace

int motion_command(int argc, char** argv) {
  std::string in, figure, write_to;
  MotionOptions options;
  bool json = false;
  CLI::App app{"", "hanim motion"};
  setup_app(app,
            "usage: hanim motion IN.bvh|IN.wrl [--clip NAME] [--fps F] [--on FIGURE.wrl]\n"
            "                    [--write OUT.bvh] [--json]",
            "Loads motion: a BVH file, or the interpolator animation of a VRML world (one "
            "TimeSensor's\n"
            "clip, sampled at --fps). Prints its skeleton and timing, and with --on, how it maps "
            "onto\n"
            "the humanoid of FIGURE.wrl (rig, joints left over). --write saves the motion as BVH: "
            "on the\n"
            "source's own skeleton, or with --on on the figure's, so any BVH tool can read it.",
            "exit status: 0 done (warnings allowed), 1 the motion did not load or map, 2 bad "
            "usage");
  app.add_option("INPUT", in, "the motion: IN.bvh or IN.wrl")->required()->type_name("");
  app.add_option("--clip", options.clip,
                 "VRML: the TimeSensor to sample (default: the one moving most joints)")
      ->type_name("NAME");
  app.add_option("--fps", options.frame_rate, "VRML: frames per second to sample at (default 30)")
      ->type_name("F")
      ->check(positive_number(1000));
  app.add_option("--on", figure, "retarget onto the first humanoid of FIGURE.wrl")
      ->type_name("FIGURE");
  app.add_option("--write", write_to, "write BVH to FILE ('-': standard output)")
      ->type_name("FILE");
  app.add_flag("--json", json,
               "print one JSON object (keys: file, kind, ok, diagnostics, joints,\n"
               "frames, frame_rate, duration, clips, mapping)");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;

  MotionFile m = load_motion(in, options);
  std::vector<Diagnostic> diagnostics = m.diagnostics;
  bool ok = m.ok;
  RetargetResult mapped;
  vrml::ParseResult fig_parse;
  std::vector<SkeletonResult> fig;
  if (ok && !figure.empty()) {
    fig_parse = vrml::parse_file(figure);
    if (fig_parse.scene) fig = build_skeletons(*fig_parse.scene);
    if (fig.empty() || !fig[0].ok) {
      diagnostics.push_back({Severity::Error, ErrorCode::NoHumanoid, figure, 0, 0,
                             std::string(message_text(ErrorCode::NoHumanoid))});
      ok = false;
    } else {
      mapped = retarget(m.skeleton, m.clip, fig[0].skeleton);
      diagnostics.insert(diagnostics.end(), mapped.diagnostics.begin(), mapped.diagnostics.end());
      ok = mapped.ok;
    }
  }

  if (ok && !write_to.empty()) {
    BvhDocument doc;
    bool made = mapped.ok ? clip_to_bvh(clip_in_bvh_terms(mapped.clip, fig[0].skeleton),
                                        bvh_skeleton_of(fig[0].skeleton), doc, diagnostics)
                          : clip_to_bvh(m.clip, m.skeleton, doc, diagnostics);
    if (!made || !write_text(write_to, write_bvh(doc))) {
      std::fprintf(stderr, "hanim motion: cannot write %s\n", write_to.c_str());
      ok = false;
    }
  }

  const Clip& c = m.clip;
  if (json) {
    Json diagnostic_list = Json::array();
    for (const Diagnostic& d : diagnostics)
      diagnostic_list.push_back({{"severity", d.severity == Severity::Error ? "error" : "warning"},
                                 {"code", code_name(d.code)},
                                 {"file", d.file},
                                 {"line", d.line},
                                 {"message", d.message}});
    Json j = {{"file", in},
              {"kind", m.kind},
              {"ok", ok},
              {"diagnostics", std::move(diagnostic_list)},
              {"joints", c.joint_count()},
              {"frames", c.frame_count},
              {"frame_rate", c.frame_rate},
              {"duration", c.duration()},
              {"clips", m.clip_names}};
    if (mapped.ok)
      j["mapping"] = {{"rig", mapped.mapping.rig},
                      {"scale", double(mapped.mapping.scale)},
                      {"unused", mapped.mapping.unused},
                      {"undriven", mapped.mapping.undriven}};
    print_json(j);
  } else {
    print_diagnostics(diagnostics);
    if (m.ok) {
      std::printf("%s: %s motion, %zu joints, %zu frames at %.3f fps (%.2f s)\n", in.c_str(),
                  m.kind.c_str(), c.joint_count(), c.frame_count, c.frame_rate, c.duration());
      if (!m.clip_names.empty()) {
        std::printf("  clips:");
        for (const std::string& n : m.clip_names) std::printf(" %s", n.c_str());
        std::printf("\n");
      }
      if (c.frame_count > 0) {
        Vec3 a = c.root_translation.front(), b = c.root_translation.back();
        std::printf("  root moves %.3f units from first to last frame\n", length(b - a));
      }
    }
    if (mapped.ok)
      std::printf(
          "  onto %s: rig %s, scale %.5f, %zu BVH joints unused, %zu joints follow their "
          "parent\n",
          figure.c_str(), mapped.mapping.rig.c_str(), mapped.mapping.scale,
          mapped.mapping.unused.size(), mapped.mapping.undriven.size());
    if (ok && !write_to.empty() && write_to != "-") std::printf("  wrote %s\n", write_to.c_str());
  }
  return ok ? 0 : 1;
}

}  // namespace hanim::cli
