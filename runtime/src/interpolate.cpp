// The six interpolators and the TimeSensor's clock (interpolate.hpp, runtime.hpp).
#include "interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>

namespace hanim::runtime {

double cycle_fraction(double now, double start, double ci) {
  if (!(ci > 0) || now <= start) return 0;
  const double f = (now - start) / ci;
  const double part = f - std::floor(f);
  return part == 0 ? 1 : part;
}

namespace {

using Kind = Runtime::NodeState::Kind;

// The segment [i, i + 1] and the weight of i + 1 for `f` among `keys` (n >= 1); i + 1 == i at
// the ends.
struct Segment {
  std::size_t i = 0, j = 0;
  float t = 0;
};

Segment segment(const std::vector<float>& keys, float f) {
  const std::size_t n = keys.size();
  if (f <= keys.front()) {
    // At or before the first key; with the first key repeated, the value after the repeats.
    std::size_t i = 0;
    while (i + 1 < n && keys[i + 1] <= f) ++i;
    return {i, i, 0};
  }
  if (f >= keys.back()) return {n - 1, n - 1, 0};
  // The largest i with keys[i] <= f: keys[i + 1] > f >= keys[i], so the span is not empty.
  const std::size_t i =
      std::size_t(std::upper_bound(keys.begin(), keys.end(), f) - keys.begin()) - 1;
  return {i, i + 1, (f - keys[i]) / (keys[i + 1] - keys[i])};
}

glm::quat quat(const vrml::Rotation& r) {
  const glm::vec3 axis(r.x, r.y, r.z);
  const float len = glm::length(axis);
  if (!(len > 0)) return glm::quat(1, 0, 0, 0);
  return glm::angleAxis(r.angle, axis / len);
}

vrml::Rotation rotation(const glm::quat& q0) {
  glm::quat q = glm::normalize(q0);
  if (q.w < 0) q = -q;
  const float s = std::sqrt(std::max(0.0f, 1 - q.w * q.w));
  if (s < 1e-7f) return {0, 0, 1, 0};
  return {q.x / s, q.y / s, q.z / s, 2 * std::acos(std::clamp(q.w, -1.0f, 1.0f))};
}

vrml::Vec3f slerp_normal(const vrml::Vec3f& a, const vrml::Vec3f& b, float t) {
  glm::vec3 u(a.x, a.y, a.z), v(b.x, b.y, b.z);
  const float lu = glm::length(u), lv = glm::length(v);
  if (!(lu > 0) || !(lv > 0)) {
    const glm::vec3 w = glm::mix(u, v, t);
    return {w.x, w.y, w.z};
  }
  u /= lu, v /= lv;
  const float angle = std::acos(std::clamp(glm::dot(u, v), -1.0f, 1.0f));
  glm::vec3 w;
  if (angle < 1e-6f)
    w = glm::normalize(glm::mix(u, v, t));
  else
    w = (std::sin((1 - t) * angle) * u + std::sin(t * angle) * v) / std::sin(angle);
  return {w.x, w.y, w.z};
}

template <class T, class Mix>
T mix_at(const std::vector<T>& values, const Segment& s, std::size_t per, std::size_t k, Mix mix) {
  const T& a = values[std::min(values.size() - 1, s.i * per + k)];
  const T& b = values[std::min(values.size() - 1, s.j * per + k)];
  return s.t == 0 ? a : mix(a, b, s.t);
}

}  // namespace

bool interpolate(const Runtime::NodeState& s, float fraction, vrml::Value& out) {
  const vrml::NodeType& type = *s.node->type;
  const int ki = type.find_exact("key"), vi = type.find_exact("keyValue");
  if (ki < 0 || vi < 0) return false;
  const auto& keys = std::get<std::vector<float>>(s.fields[std::size_t(ki)]);
  if (keys.empty()) return false;
  const Segment seg = segment(keys, fraction);
  const vrml::Value& kv = s.fields[std::size_t(vi)];
  const auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  switch (s.kind) {
    case Kind::ScalarInterpolator: {
      const auto& v = std::get<std::vector<float>>(kv);
      if (v.empty()) return false;
      out = mix_at(v, seg, 1, 0, lerp);
      return true;
    }
    case Kind::ColorInterpolator: {
      const auto& v = std::get<std::vector<vrml::Color>>(kv);
      if (v.empty()) return false;
      out = mix_at(v, seg, 1, 0, [&](const vrml::Color& a, const vrml::Color& b, float t) {
        return vrml::Color{lerp(a.r, b.r, t), lerp(a.g, b.g, t), lerp(a.b, b.b, t)};
      });
      return true;
    }
    case Kind::PositionInterpolator: {
      const auto& v = std::get<std::vector<vrml::Vec3f>>(kv);
      if (v.empty()) return false;
      out = mix_at(v, seg, 1, 0, [&](const vrml::Vec3f& a, const vrml::Vec3f& b, float t) {
        return vrml::Vec3f{lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
      });
      return true;
    }
    case Kind::OrientationInterpolator: {
      const auto& v = std::get<std::vector<vrml::Rotation>>(kv);
      if (v.empty()) return false;
      out = mix_at(v, seg, 1, 0, [&](const vrml::Rotation& a, const vrml::Rotation& b, float t) {
        return rotation(glm::slerp(quat(a), quat(b), t));  // glm takes the shorter arc
      });
      return true;
    }
    case Kind::CoordinateInterpolator:
    case Kind::NormalInterpolator: {
      const auto& v = std::get<std::vector<vrml::Vec3f>>(kv);
      const std::size_t per = v.size() / keys.size();  // values per key
      std::vector<vrml::Vec3f> r(per);
      for (std::size_t k = 0; k < per; ++k)
        r[k] = mix_at(v, seg, per, k, [&](const vrml::Vec3f& a, const vrml::Vec3f& b, float t) {
          return s.kind == Kind::NormalInterpolator
                     ? slerp_normal(a, b, t)
                     : vrml::Vec3f{lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t)};
        });
      out = std::move(r);
      return true;
    }
    default:
      return false;
  }
}

void Runtime::time_sensor_tick(std::uint32_t node) {
  NodeState& s = nodes_[node];
  const vrml::Node* n = s.node;
  const vrml::NodeType& type = *n->type;
  const auto f = [&](const char* name) {
    return std::uint16_t(std::max(0, type.find_exact(name)));
  };
  const double ci = std::get<double>(s.fields[f("cycleInterval")]);
  const bool enabled = std::get<bool>(s.fields[f("enabled")]);
  const bool loop = std::get<bool>(s.fields[f("loop")]);
  const double start = std::get<double>(s.fields[f("startTime")]);
  const double stop = std::get<double>(s.fields[f("stopTime")]);
  const double now = now_;
  if (!enabled || !(ci > 0)) return;
  const bool stops = stop > start;  // a stopTime at or before startTime is ignored
  if (!s.active) {
    // Inactive until startTime; one whose run ended before now (its single cycle, or its
    // stopTime, in the past: e.g. at load) stays so.
    if (now < start || (stops && now >= stop) || (!loop && now >= start + ci)) return;
    s.active = true;
    s.cycle_start = start + std::floor((now - start) / ci) * ci;
    send(node, f("isActive"), vrml::Value(true));
    send(node, f("cycleTime"), vrml::Value(s.cycle_start));
    send(node, f("fraction_changed"), vrml::Value(float(cycle_fraction(now, start, ci))));
    send(node, f("time"), vrml::Value(now));
    return;
  }
  // Running: it ends at the end of the current cycle without loop (set_loop FALSE lets the
  // current one finish), or at stopTime.
  double end = loop ? INFINITY : s.cycle_start + ci;
  if (stops) end = std::min(end, stop);
  if (now >= end) {
    send(node, f("fraction_changed"), vrml::Value(float(cycle_fraction(end, start, ci))));
    send(node, f("time"), vrml::Value(now));
    s.active = false;
    send(node, f("isActive"), vrml::Value(false));
    return;
  }
  const double cycle = start + std::floor((now - start) / ci) * ci;
  if (cycle > s.cycle_start) {
    s.cycle_start = cycle;
    send(node, f("cycleTime"), vrml::Value(cycle));
  }
  send(node, f("fraction_changed"), vrml::Value(float(cycle_fraction(now, start, ci))));
  send(node, f("time"), vrml::Value(now));
}

}  // namespace hanim::runtime
