// `hanim eval REF.bvh DECODED.bvh`: joint-angle and model-space position error of a decoded
// motion, the same figures ../shared/tools/motion_error.py reports.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "commands.hpp"
#include "hanim/hanim/eval.hpp"
#include "json.hpp"
#include "options.hpp"

namespace hanim::cli {

namespace {
Json stats_json(const ErrorStats& s, const char* central) {
  return {{"max", s.max},
          {central, s.central},
          {"p99", s.p99},
          {"count", s.count},
          {"worst", {{"name", s.worst_name}, {"frame", s.worst_frame}}}};
}
}  // namespace

int eval_command(int argc, char** argv) {
  std::string paths[2];
  bool json = false;
  std::string up = "y";
  EvalOptions options;
  CLI::App app{"", "hanim eval"};
  setup_app(
      app,
      "usage: hanim eval REFERENCE.bvh DECODED.bvh [--json] [--height M] [--up x|y|z] "
      "[--scale S]",
      "Compares a decoded motion with its reference (same joints, parents and End Sites):\n"
      "  rotation     geodesic angle between local joint rotations, degrees (max, RMS, p99)\n"
      "  position     model-space distance after forward kinematics, mm, over joints and End\n"
      "               Sites, on the skeleton scaled so its rest pose is --height m tall\n"
      "  end effector the same over End Sites (leaf joints when there are none)\n"
      "  root         the root joint's position\n"
      "If the frame rates differ the reference is resampled at the decoded frame times.",
      "exit status: 0 compared, 1 an input did not load or the skeletons differ, 2 bad "
      "usage");
  app.add_option("REFERENCE", paths[0], "the original motion (BVH)")->required()->type_name("");
  app.add_option("DECODED", paths[1], "the motion to measure (BVH)")->required()->type_name("");
  app.add_flag("--json", json,
               "one JSON object (rotation_deg, position_mm, end_effector_mm,\n"
               "root_translation_mm, each with max, rms or mean, p99, count, worst)");
  app.add_option("--height", options.height_m, "rest-pose height in metres (default 1.75)")
      ->type_name("M")
      ->check(positive_number());
  app.add_option("--up", up, "vertical axis for that height (default y)")
      ->type_name("AXIS")
      ->check(CLI::IsMember({"x", "y", "z"}));
  app.add_option("--scale", options.scale, "metres per file unit, instead of --height")
      ->type_name("S")
      ->check(positive_number());
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  options.up_axis = up[0] - 'x';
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
    print_json({{"reference", paths[0]},
                {"decoded", paths[1]},
                {"joints", e.joints},
                {"rotation_joints", e.rotation_joints},
                {"end_sites", e.end_sites},
                {"frames", e.frames},
                {"resampled", e.resampled},
                {"metres_per_unit", e.metres_per_unit},
                {"rest_height_units", e.rest_height},
                {"rotation_deg", stats_json(e.rotation_deg, "rms")},
                {"position_mm", stats_json(e.position_mm, "mean")},
                {"end_effector_mm", stats_json(e.end_effector_mm, "mean")},
                {"root_translation_mm", stats_json(e.root_mm, "mean")},
                {"warnings", warnings}});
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
