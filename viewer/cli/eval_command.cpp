// `hanim eval REF.bvh DECODED.bvh`: joint-angle and model-space position error of a decoded
// motion, the same figures ../shared/tools/motion_error.py reports.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/hanim/eval.hpp"
#include "json.hpp"

namespace hanim::cli {

namespace {
constexpr const char* kEvalUsage =
    "usage: hanim eval REFERENCE.bvh DECODED.bvh [--json] [--height M] [--up x|y|z] [--scale S]\n"
    "\n"
    "Compares a decoded motion with its reference (same joints, parents and End Sites):\n"
    "  rotation     geodesic angle between local joint rotations, degrees (max, RMS, p99)\n"
    "  position     model-space distance after forward kinematics, mm, over joints and End\n"
    "               Sites, on the skeleton scaled so its rest pose is --height m tall\n"
    "  end effector the same over End Sites (leaf joints when there are none)\n"
    "  root         the root joint's position\n"
    "If the frame rates differ the reference is resampled at the decoded frame times.\n"
    "\n"
    "  --json       one JSON object (rotation_deg, position_mm, end_effector_mm,\n"
    "               root_translation_mm, each with max, rms or mean, p99, count, worst)\n"
    "  --height M   rest-pose height in metres (default 1.75)\n"
    "  --up AXIS    vertical axis for that height (default y)\n"
    "  --scale S    metres per file unit, instead of --height\n"
    "\n"
    "exit status: 0 compared, 1 an input did not load or the skeletons differ, 2 bad usage\n";

void stats_json(JsonWriter& w, const char* key, const ErrorStats& s, const char* central) {
  w.key(key).begin_object();
  w.key("max").value(s.max).key(central).value(s.central).key("p99").value(s.p99);
  w.key("count").value(std::uint64_t(s.count));
  w.key("worst").begin_object().key("name").value(s.worst_name);
  w.key("frame").value(std::uint64_t(s.worst_frame)).end_object();
  w.end_object();
}
}  // namespace

int eval_command(int argc, char** argv) {
  std::string paths[2];
  int n = 0;
  bool json = false;
  EvalOptions options;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kEvalUsage, stdout);
      return 0;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--height" || a == "--scale" || a == "--up") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim eval: %s needs a value\n", argv[i]);
        return 2;
      }
      std::string_view v = argv[++i];
      if (a == "--up") {
        if (v != "x" && v != "y" && v != "z") {
          std::fprintf(stderr, "hanim eval: --up is x, y or z\n");
          return 2;
        }
        options.up_axis = v[0] - 'x';
        continue;
      }
      char* end = nullptr;
      const double d = std::strtod(argv[i], &end);
      if (*end || !(d > 0)) {
        std::fprintf(stderr, "hanim eval: %s needs a positive number\n", argv[i - 1]);
        return 2;
      }
      (a == "--height" ? options.height_m : options.scale) = d;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim eval: unknown option '%s'\n\n%s", argv[i], kEvalUsage);
      return 2;
    } else if (n < 2) {
      paths[n++] = argv[i];
    } else {
      std::fprintf(stderr, "hanim eval: two files only\n");
      return 2;
    }
  }
  if (n != 2) {
    std::fputs(kEvalUsage, stderr);
    return 2;
  }
  BvhReadResult doc[2];
  std::vector<std::string> warnings;
  for (int k = 0; k < 2; ++k) {
    doc[k] = read_bvh_file(paths[k]);
    for (const Diagnostic& d : doc[k].diagnostics) {
      if (!json || d.severity == Severity::Error) std::fprintf(stderr, "%s\n", format(d).c_str());
      if (d.severity == Severity::Warning) warnings.push_back(format(d));
    }
    if (!doc[k].ok) return 1;
  }
  MotionError e;
  std::string error;
  if (!compare_motion(doc[0].document, doc[1].document, options, e, error)) {
    std::fprintf(stderr, "hanim eval: %s\n", error.c_str());
    return 1;
  }
  warnings.insert(warnings.end(), e.warnings.begin(), e.warnings.end());
  if (json) {
    JsonWriter w;
    w.begin_object().key("reference").value(paths[0]).key("decoded").value(paths[1]);
    w.key("joints").value(std::uint64_t(e.joints));
    w.key("rotation_joints").value(std::uint64_t(e.rotation_joints));
    w.key("end_sites").value(std::uint64_t(e.end_sites));
    w.key("frames").value(std::uint64_t(e.frames)).key("resampled").value(e.resampled);
    w.key("metres_per_unit").value(e.metres_per_unit).key("rest_height_units").value(e.rest_height);
    stats_json(w, "rotation_deg", e.rotation_deg, "rms");
    stats_json(w, "position_mm", e.position_mm, "mean");
    stats_json(w, "end_effector_mm", e.end_effector_mm, "mean");
    stats_json(w, "root_translation_mm", e.root_mm, "mean");
    w.key("warnings").begin_array();
    for (const std::string& s : warnings) w.value(s);
    w.end_array().end_object();
    std::printf("%s\n", w.str().c_str());
    return 0;
  }
  std::printf("reference : %s  (%zu joints, %zu End Sites)\n", paths[0].c_str(), e.joints,
              e.end_sites);
  std::printf("decoded   : %s  (%zu frames%s)\n", paths[1].c_str(), e.frames,
              e.resampled ? ", reference resampled" : "");
  std::printf("scale     : rest height %.4g units -> %g m (%.6g m/unit)\n\n", e.rest_height,
              options.scale > 0 ? e.rest_height * options.scale : options.height_m,
              e.metres_per_unit);
  std::printf("%-22s%11s%11s%11s   worst\n", "", "max", "mean/rms", "p99");
  auto row = [](const char* label, const ErrorStats& s) {
    std::printf(
        "%-22s%11.4f%11.4f%11.4f   %s\n", label, s.max, s.central, s.p99,
        s.max < 5e-5 ? "-" : (s.worst_name + " @ frame " + std::to_string(s.worst_frame)).c_str());
  };
  row("rotation (deg)", e.rotation_deg);
  row("position (mm)", e.position_mm);
  row("end effector (mm)", e.end_effector_mm);
  row("root transl. (mm)", e.root_mm);
  std::printf("(rotation: central column is RMS; others: mean)\n");
  for (const std::string& s : warnings) std::printf("warning: %s\n", s.c_str());
  return 0;
}

}  // namespace hanim::cli
