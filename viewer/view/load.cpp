// Loading the world for hanim-view: parse, flatten, find the humanoid; frame path patterns.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "hanim/core/diagnostics.hpp"
#include "hanim/render/camera.hpp"
#include "view.hpp"

namespace hanim::view {

namespace {

// One %d / %Nd / %0Nd conversion at pattern[i] ('%'); sets its end and width. False otherwise.
bool conversion_at(const std::string& p, std::size_t i, std::size_t& end, int& width, bool& zero) {
  std::size_t j = i + 1;
  zero = j < p.size() && p[j] == '0';
  if (zero) ++j;
  width = 0;
  while (j < p.size() && p[j] >= '0' && p[j] <= '9' && width < 100)
    width = width * 10 + (p[j++] - '0');
  if (j >= p.size() || p[j] != 'd' || width > 32) return false;
  end = j + 1;
  return true;
}

// Walks `pattern`; counts conversions and, with frame >= 0, writes the expansion.
int expand(const std::string& pattern, int frame, std::string* out) {
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      if (out) *out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      if (out) *out += '%';
      ++i;
      continue;
    }
    std::size_t end;
    int width;
    bool zero;
    if (!conversion_at(pattern, i, end, width, zero)) return -1;
    ++conversions;
    if (out) {
      char buf[64];
      std::snprintf(buf, sizeof buf, zero ? "%0*d" : "%*d", width, frame);
      *out += buf;
    }
    i = end - 1;
  }
  return conversions;
}

}  // namespace

bool has_frame_field(const std::string& pattern) {
  return expand(pattern, 0, nullptr) == 1;
}

bool format_frame_path(const std::string& pattern, int frame, std::string& out) {
  out.clear();
  const int n = expand(pattern, frame, &out);
  if (n == 0) {
    out = pattern;  // one frame: the name as given
    return true;
  }
  return n == 1;
}

namespace {

bool any_node_below(const vrml::Scene& scene, bool (*is)(const vrml::Node& n), int depth) {
  for (const vrml::Node& n : scene.all_nodes())
    if (n.type &&
        (is(n) || (n.inline_scene && depth < 64 && any_node_below(*n.inline_scene, is, depth + 1))))
      return true;
  return false;
}

}  // namespace

bool any_node(const vrml::Scene& scene, bool (*is)(const vrml::Node& n)) {
  return any_node_below(scene, is, 0);
}

std::vector<std::string> world_roots(const Options& opt) {
  std::vector<std::string> roots = opt.allow;
  std::error_code ec;
  const auto dir = std::filesystem::absolute(opt.world, ec).parent_path();
  roots.push_back(dir.empty() ? "." : dir.string());
  return roots;
}

int load_world(const Options& opt, Loaded& loaded) {
  const double t0 = now_seconds();
  vrml::ParseOptions po;
  if (!opt.allow.empty()) po.resolver = vrml::FileResolver(world_roots(opt));
  loaded.parsed = vrml::parse_file(opt.world, po);
  const double t1 = now_seconds();
  const bool errors = !loaded.parsed.ok();
  for (const vrml::Diagnostic& d : loaded.parsed.diagnostics)
    if (!opt.quiet || d.severity == vrml::Severity::Error)
      std::fprintf(stderr, "%s\n", vrml::format(d).c_str());
  if (!viewer::parse_usable(loaded.parsed)) {
    std::fprintf(stderr, "hanim-view: cannot load '%s'\n", opt.world.c_str());
    return 1;
  }
  if (errors && opt.strict) {
    std::fprintf(stderr, "hanim-view: '%s' has errors (--strict)\n", opt.world.c_str());
    return 1;
  }
  if (errors && !opt.quiet)
    std::fprintf(stderr, "hanim-view: drawing what was read of '%s' despite the errors\n",
                 opt.world.c_str());

  render::WorldOptions wo;
  if (po.resolver) wo.resolver = po.resolver;
  if (opt.text == "outline") wo.text_rendering = render::TextRendering::Outline;
  if (opt.text == "texture") wo.text_rendering = render::TextRendering::Texture;
  // Only a Script makes node values (children, geometry) that the World must follow.
  wo.record_node_fields = any_node(*loaded.parsed.scene, [](const vrml::Node& n) {
    return n.type->kind == vrml::NodeKind::Script;
  });
  render::Status s = viewer::build_loaded_world(loaded, wo);
  const double t2 = now_seconds();
  if (!opt.quiet)
    for (const render::WorldWarning& w : loaded.world.warnings)
      std::fprintf(stderr, "%s\n",
                   core::format(core::Severity::Warning, {opt.world}, w.message).c_str());
  if (!s) {
    std::fprintf(stderr, "hanim-view: %s\n", render::format(s).c_str());
    return 1;
  }
  // A humanoid world without a Viewpoint is seen from the spec's default place (0 0 10), where
  // a figure at the origin looks small: say how to frame it.
  if (!opt.quiet && opt.camera == CameraChoice::Viewpoint && !loaded.world.viewpoint.present &&
      loaded.humanoid && !loaded.world.shapes.empty())
    std::fprintf(stderr,
                 "hanim-view: '%s' has no Viewpoint: seen from the VRML default one (0 0 10); "
                 "--camera humanoid (key h) frames the humanoid\n",
                 opt.world.c_str());
  if (opt.timing) {
    std::size_t triangles = 0;
    for (const auto& m : loaded.world.meshes) triangles += m.triangle_count();
    std::fprintf(stderr,
                 "timing: parse %.1f ms (%llu bytes), world %.1f ms (%zu transforms, %zu shapes, "
                 "%zu meshes, %zu triangles)\n",
                 (t1 - t0) * 1e3, static_cast<unsigned long long>(loaded.parsed.bytes_read),
                 (t2 - t1) * 1e3, loaded.world.nodes.size(), loaded.world.shapes.size(),
                 loaded.world.meshes.size(), triangles);
  }
  return 0;
}

std::vector<Vec3> skeleton_positions(const Loaded& loaded) {
  if (loaded.joints.empty()) return {};
  std::vector<Mat4> transforms;
  render::compute_transforms(loaded.world, nullptr, transforms);
  return render::joint_centers(loaded.world, transforms, loaded.joints);
}

OverlayJoints overlay_joints(const Loaded& loaded, const Animator& animator) {
  std::vector<std::size_t> hs;
  if (animator.active) {
    hs.push_back(animator.humanoid);
    for (const Animator::Other& o : animator.others) hs.push_back(o.humanoid);
  } else {
    for (std::size_t h = 0; h < loaded.humanoids.size(); ++h) hs.push_back(h);
  }
  OverlayJoints out;
  for (const std::size_t h : hs) {
    if (h >= loaded.humanoids.size()) continue;
    const HumanoidFound& f = loaded.humanoids[h];
    const int offset = int(out.joints.size());
    out.joints.insert(out.joints.end(), f.joints.begin(), f.joints.end());
    for (const int p : f.joint_parents) out.parents.push_back(p < 0 ? p : p + offset);
  }
  return out;
}

std::vector<Vec3> skeleton_positions(const Loaded& loaded, const OverlayJoints& joints) {
  if (joints.joints.empty()) return {};
  std::vector<Mat4> transforms;
  render::compute_transforms(loaded.world, nullptr, transforms);
  return render::joint_centers(loaded.world, transforms, joints.joints);
}

bool humanoid_without_geometry(const Loaded& loaded, const render::Renderer& renderer) {
  return loaded.humanoid && !loaded.joints.empty() &&
         renderer.subtree_bounds(loaded.humanoid).empty();
}

render::Camera choose_camera(const Options& opt, const Loaded& loaded,
                             const render::Renderer& renderer, float aspect,
                             const std::vector<Vec3>& joints) {
  render::Bounds skeleton;
  for (const Vec3& p : joints) skeleton.add(p);
  if (!skeleton.empty()) {
    // Room for the joint dots, and a box with some depth when the joints lie in a plane.
    const float pad = 0.05f * std::max(1.0f, length(skeleton.size()));
    skeleton.add(skeleton.min - Vec3{pad, pad, pad});
    skeleton.add(skeleton.max + Vec3{pad, pad, pad});
  }
  const render::Bounds all = renderer.bounds();
  if (opt.camera == CameraChoice::Frame)
    return render::frame_bounds(all.empty() ? skeleton : all, aspect);
  if (opt.camera == CameraChoice::Humanoid) {
    const render::Bounds b =
        loaded.humanoid ? renderer.subtree_bounds(loaded.humanoid) : render::Bounds{};
    return render::frame_bounds(!b.empty() ? b : !skeleton.empty() ? skeleton : all, aspect);
  }
  if (!loaded.world.viewpoint.present && all.empty() && !skeleton.empty())
    return render::frame_bounds(skeleton, aspect);
  return renderer.default_camera(aspect);
}

}  // namespace hanim::view
