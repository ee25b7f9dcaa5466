#include "hanim/hanim/skeleton.hpp"

#include <cmath>
#include <unordered_set>

#include "hanim/hanim/joint_names.hpp"

namespace hanim {

namespace {

using vrml::Node;

bool finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

template <typename T>
const T* field(const Node& n, const char* name) {
  const vrml::Value* v = n.get(name);
  return v ? std::get_if<T>(v) : nullptr;
}

bool is_type(const Node& n, std::string_view a, std::string_view b) {
  return (n.type->kind == vrml::NodeKind::Proto || n.type->kind == vrml::NodeKind::ExternProto) &&
         (n.type->name == a || n.type->name == b);
}

class Builder {
 public:
  Builder(const HumanoidFound& h, const std::string& file) : humanoid_(h), file_(file) {}

  SkeletonResult run() {
    const Node& hn = *humanoid_.node;
    Skeleton& s = out_.skeleton;
    s.name = humanoid_.name;
    s.version = humanoid_.version;
    s.humanoid_node = &hn;
    if (const auto* info = field<std::vector<std::string>>(hn, "info")) s.info = *info;
    s.humanoid_transform = read_transform(hn, "the Humanoid");

    done_.insert(&hn);
    for (const char* root_field : {"humanoidBody", "skeleton"})
      if (const auto* roots = field<std::vector<Node*>>(hn, root_field))
        for (const Node* c : *roots) walk(c, -1);
    // H-Anim 1.0 files may give the hierarchy only through the joints list.
    if (s.joint_names.empty())
      if (const auto* roots = field<std::vector<Node*>>(hn, "joints"))
        for (const Node* c : *roots) walk(c, -1);
    close_lists();

    if (s.joint_names.empty()) {
      report(Severity::Error, ErrorCode::NoHumanoid, hn, "humanoid '" + s.name + "' has no joints");
      return std::move(out_);
    }
    check_roots();
    s.level_of_articulation = level_of_articulation(s.joint_names);
    out_.ok = true;
    return std::move(out_);
  }

 private:
  void report(Severity sev, ErrorCode code, const Node& at, const std::string& detail) {
    out_.diagnostics.push_back(
        {sev, code, file_, at.line, at.column, std::string(message_text(code)) + ": " + detail});
  }

  // The VRML Transform fields of a Joint or Humanoid, with bad values replaced.
  JointRest read_transform(const Node& n, const std::string& who) {
    JointRest r;
    auto vec = [&](const char* name, Vec3& out) {
      if (const auto* v = field<vrml::Vec3f>(n, name)) {
        Vec3 x{v->x, v->y, v->z};
        if (finite(x))
          out = x;
        else
          report(Severity::Warning, ErrorCode::BadJointValue, n, who + " " + name);
      }
    };
    auto rot = [&](const char* name, Quat& out) {
      const auto* v = field<vrml::Rotation>(n, name);
      if (!v) return;
      Vec3 axis{v->x, v->y, v->z};
      if (!finite(axis) || !std::isfinite(v->angle)) {
        report(Severity::Warning, ErrorCode::BadRotation, n, who + " " + name + " is not finite");
      } else if (length(axis) < 1e-12f) {
        // "0 0 0 0" is common and harmless; a zero axis with a real angle is a mistake.
        if (v->angle != 0)
          report(Severity::Warning, ErrorCode::BadRotation, n,
                 who + " " + name + " has a zero-length axis");
      } else {
        out = quat_from_axis_angle(axis, v->angle);
      }
    };
    vec("center", r.center);
    vec("translation", r.translation);
    rot("rotation", r.rotation);
    vec("scale", r.scale);
    rot("scaleOrientation", r.scale_orientation);
    return r;
  }

  std::string joint_name(const Node& n) {
    std::string name;
    if (const auto* s = field<std::string>(n, "name")) name = *s;
    if (name.empty()) name = n.def_name;
    if (name.empty()) name = "joint" + std::to_string(out_.skeleton.joint_names.size());
    return name;
  }

  void walk(const Node* n, int parent) {
    if (!n) return;
    const bool joint = is_joint_type(*n->type);
    if (on_path_.count(n)) {
      if (joint)
        report(Severity::Warning, ErrorCode::JointCycle, *n,
               "joint '" + joint_name(*n) + "' contains itself");
      return;
    }
    if (!done_.insert(n).second) {
      if (joint)
        report(Severity::Warning, ErrorCode::SharedJoint, *n, "joint '" + joint_name(*n) + "'");
      return;
    }
    Skeleton& s = out_.skeleton;
    int here = parent;
    if (joint) {
      std::string name = joint_name(*n);
      if (s.find_joint(name) >= 0) {
        std::string unique;
        for (int k = 2;; ++k)
          if (s.find_joint(unique = name + "#" + std::to_string(k)) < 0) break;
        report(Severity::Warning, ErrorCode::DuplicateJointName, *n,
               "'" + name + "' (renamed '" + unique + "')");
        name = unique;
      }
      s.joint_names.push_back(name);
      s.parents.push_back(parent);
      s.rest.push_back(read_transform(*n, "joint '" + name + "'"));
      JointLimits lim;
      if (const auto* u = field<std::vector<float>>(*n, "ulimit")) lim.upper = *u;
      if (const auto* l = field<std::vector<float>>(*n, "llimit")) lim.lower = *l;
      s.limits.push_back(std::move(lim));
      s.standard_name.push_back(find_standard_joint(name) != nullptr);
      s.joint_nodes.push_back(n);
      seg_of_.emplace_back();
      site_of_.emplace_back();
      here = static_cast<int>(s.joint_names.size()) - 1;
    } else if (parent >= 0 && is_type(*n, "Segment", "HAnimSegment")) {
      seg_of_[parent].push_back(n);
    } else if (parent >= 0 && is_type(*n, "Site", "HAnimSite")) {
      site_of_[parent].push_back(n);
    }
    on_path_.insert(n);
    const bool humanoid = is_humanoid_type(*n->type);
    for (const auto& f : n->fields) {
      const std::string& name = n->type->fields[f.index].name;
      if (humanoid || (joint && (name == "displacers")))
        continue;  // nested humanoids are their own skeletons
      if (const auto* sf = std::get_if<Node*>(&f.value)) walk(*sf, here);
      if (const auto* mf = std::get_if<std::vector<Node*>>(&f.value))
        for (const Node* c : *mf) walk(c, here);
    }
    on_path_.erase(n);
  }

  void close_lists() {
    Skeleton& s = out_.skeleton;
    auto name_of = [](const Node* n) {
      const auto* v = field<std::string>(*n, "name");
      return v && !v->empty() ? *v : n->def_name;
    };
    s.segment_begin.assign(1, 0);
    s.site_begin.assign(1, 0);
    for (std::size_t j = 0; j < seg_of_.size(); ++j) {
      for (const Node* n : seg_of_[j]) {
        s.segments.push_back(n);
        s.segment_names.push_back(name_of(n));
      }
      for (const Node* n : site_of_[j]) {
        s.sites.push_back(n);
        s.site_names.push_back(name_of(n));
      }
      s.segment_begin.push_back(static_cast<std::uint32_t>(s.segments.size()));
      s.site_begin.push_back(static_cast<std::uint32_t>(s.sites.size()));
    }
  }

  void check_roots() {
    const Skeleton& s = out_.skeleton;
    int roots = 0;
    for (int p : s.parents) roots += p < 0;
    if (roots > 1)
      report(Severity::Warning, ErrorCode::MultipleRootJoints, *humanoid_.node,
             std::to_string(roots) + " root joints; '" + s.joint_names[0] + "' is the root");
    bool has_root = false;
    for (const std::string& n : s.joint_names)
      if (const StandardJoint* j = find_standard_joint(n); j && j->loa == 0) has_root = true;
    if (!has_root)
      report(Severity::Warning, ErrorCode::MissingHumanoidRoot, *s.joint_nodes[0],
             "'" + s.joint_names[0] + "' is used as the root");
  }

  const HumanoidFound& humanoid_;
  const std::string& file_;
  SkeletonResult out_;
  std::unordered_set<const Node*> done_, on_path_;
  std::vector<std::vector<const Node*>> seg_of_, site_of_;
};

}  // namespace

int Skeleton::find_joint(std::string_view joint_name) const {
  for (std::size_t j = 0; j < joint_names.size(); ++j)
    if (joint_names[j] == joint_name) return static_cast<int>(j);
  return -1;
}

SkeletonResult build_skeleton(const HumanoidFound& humanoid, const std::string& file) {
  return Builder(humanoid, file).run();
}

std::vector<SkeletonResult> build_skeletons(const vrml::Scene& scene) {
  std::vector<SkeletonResult> out;
  for (const HumanoidFound& h : find_humanoids(scene)) out.push_back(build_skeleton(h, scene.url));
  return out;
}

}  // namespace hanim
