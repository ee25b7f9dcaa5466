#include "hanim/hanim/animation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace hanim {

namespace {
using vrml::Node;

template <typename T>
const T* field(const Node& n, const char* name) {
  const vrml::Value* v = n.get(name);
  return v ? std::get_if<T>(v) : nullptr;
}

const std::string& member(const Node* n, std::uint16_t index) {
  return n->type->fields[index].name;
}

bool builtin(const Node* n, std::string_view name) {
  return n->type->kind == vrml::NodeKind::Builtin && n->type->name == name;
}

void gather_routes(const vrml::Scene& s, std::vector<const vrml::Route*>& out) {
  for (const vrml::Route& r : s.routes) out.push_back(&r);
  for (const auto& sub : s.subscenes()) gather_routes(*sub, out);
}

// An interpolator and the joint field it drives.
struct Channel {
  const Node* interp = nullptr;
  int joint = -1;
  bool rotation = true;  // else translation
};

// Key index and blend for fraction f over ascending keys (held outside the key range).
void locate(const std::vector<float>& key, std::size_t n, float f, std::size_t& i, float& t) {
  if (n <= 1 || f <= key[0]) {
    i = 0;
    t = 0;
    return;
  }
  if (f >= key[n - 1]) {
    i = n - 2;
    t = 1;
    return;
  }
  i = static_cast<std::size_t>(std::upper_bound(key.begin(), key.begin() + n, f) - key.begin()) - 1;
  float span = key[i + 1] - key[i];
  t = span > 0 ? (f - key[i]) / span : 0;
}
}  // namespace

AnimationResult extract_animations(const vrml::Scene& scene, const Skeleton& skeleton,
                                   double frame_rate) {
  AnimationResult out;
  if (!(frame_rate > 0)) return out;
  std::map<const Node*, int> joint_of;
  for (std::size_t j = 0; j < skeleton.joint_nodes.size(); ++j)
    joint_of[skeleton.joint_nodes[j]] = static_cast<int>(j);

  std::vector<const vrml::Route*> routes;
  gather_routes(scene, routes);
  // interpolator -> joint fields, and TimeSensor -> interpolators, in route order.
  std::map<const Node*, std::vector<Channel>> targets;
  std::vector<std::pair<const Node*, const Node*>> drives;  // (TimeSensor, interpolator)
  for (const vrml::Route* r : routes) {
    const bool orient = builtin(r->from, "OrientationInterpolator");
    if ((orient || builtin(r->from, "PositionInterpolator")) &&
        member(r->from, r->from_field) == "value_changed") {
      auto j = joint_of.find(r->to);
      const std::string& to = member(r->to, r->to_field);
      if (j != joint_of.end() && ((orient && to == "rotation") || (!orient && to == "translation")))
        targets[r->from].push_back({r->from, j->second, orient});
    }
    if (builtin(r->from, "TimeSensor") && member(r->from, r->from_field) == "fraction_changed" &&
        member(r->to, r->to_field) == "set_fraction")
      drives.push_back({r->from, r->to});
  }

  std::vector<const Node*> sensors;
  for (const auto& d : drives)
    if (std::find(sensors.begin(), sensors.end(), d.first) == sensors.end())
      sensors.push_back(d.first);

  const std::size_t nj = skeleton.joint_count();
  for (const Node* ts : sensors) {
    std::vector<Channel> channels;
    for (const auto& d : drives)
      if (d.first == ts)
        if (auto t = targets.find(d.second); t != targets.end())
          channels.insert(channels.end(), t->second.begin(), t->second.end());
    if (channels.empty()) continue;

    WorldAnimation a;
    a.name = ts->def_name.empty() ? "TimeSensor#" + std::to_string(out.animations.size() + 1)
                                  : ts->def_name;
    if (const auto* c = field<double>(*ts, "cycleInterval"); c && *c > 0) a.cycle_interval = *c;
    if (const auto* l = field<bool>(*ts, "loop")) a.loop = *l;
    std::vector<bool> driven(nj, false);

    // Validate each interpolator once: usable key count, ascending keys.
    struct Prepared {
      Channel ch;
      const std::vector<float>* key;
      std::size_t n;
    };
    std::vector<Prepared> prepared;
    for (const Channel& ch : channels) {
      const auto* key = field<std::vector<float>>(*ch.interp, "key");
      std::size_t values = 0;
      if (ch.rotation) {
        if (const auto* kv = field<std::vector<vrml::Rotation>>(*ch.interp, "keyValue"))
          values = kv->size();
      } else if (const auto* kv = field<std::vector<vrml::Vec3f>>(*ch.interp, "keyValue")) {
        values = kv->size();
      }
      std::size_t n = key ? std::min(key->size(), values) : 0;
      const std::string who =
          "'" + (ch.interp->def_name.empty() ? ch.interp->type->name : ch.interp->def_name) + "'";
      if (!key || key->size() != values)
        out.diagnostics.push_back(
            {Severity::Warning, ErrorCode::InterpolatorBadKeys, scene.url, ch.interp->line,
             ch.interp->column,
             std::string(message_text(ErrorCode::InterpolatorBadKeys)) + ": " + who + " has " +
                 std::to_string(key ? key->size() : 0) + " keys and " + std::to_string(values) +
                 " values (" + std::to_string(n) + " used)"});
      if (n && !std::is_sorted(key->begin(), key->begin() + n))
        out.diagnostics.push_back({Severity::Warning, ErrorCode::InterpolatorBadKeys, scene.url,
                                   ch.interp->line, ch.interp->column,
                                   std::string(message_text(ErrorCode::InterpolatorBadKeys)) +
                                       ": " + who + " keys are not ascending"});
      if (n == 0) continue;
      prepared.push_back({ch, key, n});
      if (ch.rotation) driven[ch.joint] = true;
    }
    a.driven_joints = static_cast<std::size_t>(std::count(driven.begin(), driven.end(), true));

    Clip& c = a.clip;
    c.name = a.name;
    c.joint_names = skeleton.joint_names;
    c.joint_parents = skeleton.parents;
    c.frame_rate = frame_rate;
    c.frame_count = static_cast<std::size_t>(std::llround(a.cycle_interval * frame_rate)) + 1;
    c.root_translation.assign(c.frame_count, nj ? skeleton.rest[0].translation : Vec3{});
    c.rotations.resize(c.frame_count * nj);
    bool moves_others = false;
    for (const Prepared& p : prepared) moves_others |= !p.ch.rotation && p.ch.joint != 0;
    if (moves_others) c.translations.resize(c.frame_count * nj);
    for (std::size_t f = 0; f < c.frame_count; ++f) {
      Quat* q = c.frame_rotations(f);
      for (std::size_t j = 0; j < nj; ++j) q[j] = skeleton.rest[j].rotation;
      if (moves_others)
        for (std::size_t j = 0; j < nj; ++j)
          c.translations[f * nj + j] = skeleton.rest[j].translation;
      const float fraction = static_cast<float>(std::min(1.0, (f / frame_rate) / a.cycle_interval));
      for (const Prepared& p : prepared) {
        std::size_t i;
        float t;
        locate(*p.key, p.n, fraction, i, t);
        const std::size_t i1 = std::min(i + 1, p.n - 1);
        if (p.ch.rotation) {
          const auto& kv = *field<std::vector<vrml::Rotation>>(*p.ch.interp, "keyValue");
          auto to_q = [](const vrml::Rotation& r) {
            return quat_from_axis_angle({r.x, r.y, r.z}, r.angle);
          };
          q[p.ch.joint] = slerp(to_q(kv[i]), to_q(kv[i1]), t);
        } else {
          const auto& kv = *field<std::vector<vrml::Vec3f>>(*p.ch.interp, "keyValue");
          Vec3 a0{kv[i].x, kv[i].y, kv[i].z}, a1{kv[i1].x, kv[i1].y, kv[i1].z};
          Vec3 v = a0 + (a1 - a0) * t;
          if (p.ch.joint == 0) c.root_translation[f] = v;
          if (moves_others) c.translations[f * nj + p.ch.joint] = v;
        }
      }
    }
    out.animations.push_back(std::move(a));
  }
  if (out.animations.empty())
    out.diagnostics.push_back({Severity::Warning, ErrorCode::NoAnimation, scene.url, 0, 0,
                               std::string(message_text(ErrorCode::NoAnimation))});
  return out;
}

const WorldAnimation* pick_animation(const AnimationResult& result, const std::string& name) {
  const WorldAnimation* pick = nullptr;
  auto rank = [](const WorldAnimation& x) {
    return std::tuple(x.driven_joints, x.loop, x.cycle_interval);
  };
  for (const WorldAnimation& w : result.animations)
    if (name.empty() ? (!pick || rank(w) > rank(*pick)) : w.name == name) pick = &w;
  return pick;
}

}  // namespace hanim
