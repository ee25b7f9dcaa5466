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

// HSV with the hue in [0, 6) (a sextant per unit) and saturation and value in [0, 1].
struct Hsv {
  float h = 0, s = 0, v = 0;
};

Hsv hsv(const vrml::Color& c) {
  const float mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b});
  const float d = mx - mn;
  Hsv out{0, mx > 0 ? d / mx : 0, mx};
  if (d > 0) {
    if (mx == c.r)
      out.h = (c.g - c.b) / d;
    else if (mx == c.g)
      out.h = 2 + (c.b - c.r) / d;
    else
      out.h = 4 + (c.r - c.g) / d;
    if (out.h < 0) out.h += 6;
  }
  return out;
}

vrml::Color rgb(const Hsv& c) {
  const float h = c.h - 6 * std::floor(c.h / 6);
  const int sextant = std::min(5, static_cast<int>(h));
  const float f = h - float(sextant);
  const float p = c.v * (1 - c.s), q = c.v * (1 - c.s * f), t = c.v * (1 - c.s * (1 - f));
  switch (sextant) {
    case 0:
      return {c.v, t, p};
    case 1:
      return {q, c.v, p};
    case 2:
      return {p, c.v, t};
    case 3:
      return {p, q, c.v};
    case 4:
      return {t, p, c.v};
    default:
      return {c.v, p, q};
  }
}

// ColorInterpolator (clause 6.10): linear in HSV, the hue the shorter way round (the spec leaves
// complementary hues undefined: here the hue increases). A grey has no hue and takes the other
// key's, so white to blue stays blue. view3dscene interpolates the same way (checked: red to blue,
// white to blue, black to green, green to magenta at 1/4 and 1/2).
vrml::Color mix_hsv(const vrml::Color& a, const vrml::Color& b, float t) {
  Hsv x = hsv(a), y = hsv(b);
  if (x.s == 0) x.h = y.h;
  if (y.s == 0) y.h = x.h;
  float dh = y.h - x.h;
  if (dh > 3)
    dh -= 6;
  else if (dh < -3)
    dh += 6;
  return rgb({x.h + dh * t, x.s + (y.s - x.s) * t, x.v + (y.v - x.v) * t});
}

template <class T, class Mix>
T mix_at(const std::vector<T>& values, const Segment& s, std::size_t per, std::size_t k, Mix mix) {
  const T& a = values[std::min(values.size() - 1, s.i * per + k)];
  const T& b = values[std::min(values.size() - 1, s.j * per + k)];
  return s.t == 0 ? a : mix(a, b, s.t);
}

}  // namespace

bool key_values_misfit(const Runtime::NodeState& s, std::size_t& keys, std::size_t& values) {
  const vrml::NodeType& type = *s.node->type;
  const int ki = type.find_exact("key"), vi = type.find_exact("keyValue");
  if (ki < 0 || vi < 0) return false;
  keys = std::get<std::vector<float>>(s.fields[std::size_t(ki)]).size();
  const vrml::Value& kv = s.fields[std::size_t(vi)];
  switch (s.kind) {
    case Kind::ScalarInterpolator:
      values = std::get<std::vector<float>>(kv).size();
      break;
    case Kind::ColorInterpolator:
      values = std::get<std::vector<vrml::Color>>(kv).size();
      break;
    case Kind::OrientationInterpolator:
      values = std::get<std::vector<vrml::Rotation>>(kv).size();
      break;
    case Kind::PositionInterpolator:
    case Kind::CoordinateInterpolator:
    case Kind::NormalInterpolator:
      values = std::get<std::vector<vrml::Vec3f>>(kv).size();
      break;
    default:
      return false;
  }
  if (keys == 0 || values == 0) return false;
  const bool per_key_set =
      s.kind == Kind::CoordinateInterpolator || s.kind == Kind::NormalInterpolator;
  return per_key_set ? values % keys != 0 : values != keys;
}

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
      out = mix_at(v, seg, 1, 0, mix_hsv);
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

void Runtime::time_sensor_tick(std::uint32_t node, bool load) {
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
    // The load is not a simulation tick: a sensor active at read time is active from it, but
    // its time events start at the first tick after (6.50), so the first frame shows the
    // world as read, as view3dscene's picture at time 0 does.
    if (load) return;
    send(node, f("fraction_changed"), vrml::Value(float(cycle_fraction(now, start, ci))));
    send(node, f("time"), vrml::Value(now));
    return;
  }
  if (s.restart) {
    // Stopped and started again in this timestamp: a run that begins now goes on with isActive
    // TRUE (an eventOut sends once a timestamp: FALSE then TRUE could not both be seen) from a
    // new cycle; one that begins later ends the old run now, as its stopTime said.
    s.restart = false;
    if (now >= start && !(stops && now >= stop) && (loop || now < start + ci)) {
      s.cycle_start = start + std::floor((now - start) / ci) * ci;
      send(node, f("cycleTime"), vrml::Value(s.cycle_start));
      send(node, f("fraction_changed"), vrml::Value(float(cycle_fraction(now, start, ci))));
      send(node, f("time"), vrml::Value(now));
      return;
    }
    send(node, f("fraction_changed"),
         vrml::Value(float(cycle_fraction(std::min(now, stop), s.cycle_start, ci))));
    send(node, f("time"), vrml::Value(now));
    s.active = false;
    send(node, f("isActive"), vrml::Value(false));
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
