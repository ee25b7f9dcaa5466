#include "hanim/hanim/motion_file.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <tuple>

#include "hanim/hanim/animation.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim {

namespace {
bool is_vrml_path(std::string p) {
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* ext : {".wrl", ".wrl.gz", ".wrz", ".vrml"})
    if (p.size() >= std::strlen(ext) &&
        p.compare(p.size() - std::strlen(ext), std::string::npos, ext) == 0)
      return true;
  return false;
}

Diagnostic note(Severity sev, ErrorCode code, const std::string& file, const std::string& detail) {
  return {sev, code, file, 0, 0, std::string(message_text(code)) + ": " + detail};
}
}  // namespace

MotionFile load_motion(const std::string& path, const MotionOptions& options) {
  MotionFile out;
  if (!is_vrml_path(path)) {
    out.kind = "bvh";
    BvhReadResult r = read_bvh_file(path);
    out.diagnostics = std::move(r.diagnostics);
    if (!r.ok) return out;
    out.clip = bvh_to_clip(r.document);
    out.skeleton = std::move(r.document.skeleton);
    out.ok = true;
    return out;
  }

  out.kind = "vrml";
  vrml::ParseResult parsed = vrml::parse_file(path);
  for (const vrml::Diagnostic& d : parsed.diagnostics)
    if (d.severity == vrml::Severity::Error) {
      out.diagnostics.push_back(note(Severity::Error, ErrorCode::NoAnimation, path,
                                     "the world does not load: " + vrml::format(d)));
      return out;
    }
  std::vector<SkeletonResult> skeletons = build_skeletons(*parsed.scene);
  if (skeletons.empty() || !skeletons[0].ok) {
    out.diagnostics.push_back(note(Severity::Error, ErrorCode::NoHumanoid, path, "no humanoid"));
    return out;
  }
  const Skeleton& s = skeletons[0].skeleton;
  out.diagnostics.insert(out.diagnostics.end(), skeletons[0].diagnostics.begin(),
                         skeletons[0].diagnostics.end());
  AnimationResult a = extract_animations(*parsed.scene, s, options.frame_rate);
  out.diagnostics.insert(out.diagnostics.end(), a.diagnostics.begin(), a.diagnostics.end());
  for (const WorldAnimation& w : a.animations) out.clip_names.push_back(w.name);
  const WorldAnimation* pick = pick_animation(a, options.clip);
  if (!pick) {
    std::string names;
    for (const std::string& n : out.clip_names) names += (names.empty() ? "" : ", ") + n;
    out.diagnostics.push_back(note(
        Severity::Error, ErrorCode::NoAnimation, path,
        options.clip.empty()
            ? "nothing to play"
            : "no clip '" + options.clip + "' (has: " + (names.empty() ? "none" : names) + ")"));
    return out;
  }
  out.skeleton = bvh_skeleton_of(s);
  out.clip = clip_in_bvh_terms(pick->clip, s);
  out.ok = true;
  return out;
}

}  // namespace hanim
