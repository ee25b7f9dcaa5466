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

namespace hanim::cli {

namespace {
constexpr const char* kMotionUsage =
    "usage: hanim motion IN.bvh|IN.wrl [--clip NAME] [--fps F] [--on FIGURE.wrl]\n"
    "                    [--write OUT.bvh] [--json]\n"
    "\n"
    "Loads motion: a BVH file, or the interpolator animation of a VRML world (one TimeSensor's\n"
    "clip, sampled at --fps). Prints its skeleton and timing, and with --on, how it maps onto\n"
    "the humanoid of FIGURE.wrl (rig, joints left over). --write saves the motion as BVH: on the\n"
    "source's own skeleton, or with --on on the figure's, so any BVH tool can read it.\n"
    "\n"
    "  --clip NAME   VRML: the TimeSensor to sample (default: the one moving most joints)\n"
    "  --fps F       VRML: frames per second to sample at (default 30)\n"
    "  --on FIGURE   retarget onto the first humanoid of FIGURE.wrl\n"
    "  --write FILE  write BVH to FILE ('-': standard output)\n"
    "  --json        print one JSON object (keys: file, kind, ok, diagnostics, joints, frames,\n"
    "                frame_rate, duration, clips, mapping)\n"
    "\n"
    "exit status: 0 done (warnings allowed), 1 the motion did not load or map, 2 bad usage\n";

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
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    auto next = [&](const char* what) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim motion: %s needs a value\n", what);
        return nullptr;
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::fputs(kMotionUsage, stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--clip" || a == "--fps" || a == "--on" || a == "--write") {
      const char* v = next(argv[i]);
      if (!v) return 2;
      if (a == "--clip") options.clip = v;
      if (a == "--on") figure = v;
      if (a == "--write") write_to = v;
      if (a == "--fps") {
        char* end = nullptr;
        options.frame_rate = std::strtod(v, &end);
        if (*end || !(options.frame_rate > 0) || options.frame_rate > 1000) {
          std::fprintf(stderr, "hanim motion: --fps needs a number in (0, 1000]\n");
          return 2;
        }
      }
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim motion: unknown option '%s'\n\n%s", argv[i], kMotionUsage);
      return 2;
    } else if (in.empty()) {
      in = argv[i];
    } else {
      std::fprintf(stderr, "hanim motion: one input file only\n");
      return 2;
    }
  }
  if (in.empty()) {
    std::fputs(kMotionUsage, stderr);
    return 2;
  }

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
    JsonWriter w;
    w.begin_object().key("file").value(in).key("kind").value(m.kind).key("ok").value(ok);
    w.key("diagnostics").begin_array();
    for (const Diagnostic& d : diagnostics) {
      w.begin_object()
          .key("severity")
          .value(d.severity == Severity::Error ? "error" : "warning")
          .key("code")
          .value(code_name(d.code))
          .key("file")
          .value(d.file)
          .key("line")
          .value(d.line)
          .key("message")
          .value(d.message)
          .end_object();
    }
    w.end_array();
    w.key("joints").value(std::uint64_t(c.joint_count()));
    w.key("frames").value(std::uint64_t(c.frame_count));
    w.key("frame_rate").value(c.frame_rate);
    w.key("duration").value(c.duration());
    w.key("clips").begin_array();
    for (const std::string& n : m.clip_names) w.value(n);
    w.end_array();
    if (mapped.ok) {
      w.key("mapping").begin_object().key("rig").value(mapped.mapping.rig);
      w.key("scale").value(double(mapped.mapping.scale));
      w.key("unused").begin_array();
      for (const std::string& n : mapped.mapping.unused) w.value(n);
      w.end_array().key("undriven").begin_array();
      for (const std::string& n : mapped.mapping.undriven) w.value(n);
      w.end_array().end_object();
    }
    w.end_object();
    std::printf("%s\n", w.str().c_str());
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
