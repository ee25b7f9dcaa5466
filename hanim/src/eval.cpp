#include "hanim/hanim/eval.hpp"

#include <algorithm>
#include <cmath>

#include "hanim/hanim/bvh_fk.hpp"

namespace hanim {

namespace {

using Q = DQuat;
using V = DVec3;

double dist(const V& a, const V& b) {
  return glm::distance(a, b);
}
V from(Vec3 v) {
  return {v.x, v.y, v.z};
}

double angle_deg(const Q& a, const Q& b) {
  return angle_between(a, b) * 180.0 / M_PI;
}

// motion_error.py's resampling: slerp without a linear shortcut (only a degenerate arc is
// blended linearly), renormalised.
Q slerp(const Q& a, Q b, double t) {
  double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (d < 0) b = -b, d = -d;
  double theta = std::acos(std::clamp(d, -1.0, 1.0)), s = std::sin(theta);
  double wa = 1 - t, wb = t;
  if (s >= 1e-9) wa = std::sin((1 - t) * theta) / s, wb = std::sin(t * theta) / s;
  const Q q = wa * a + wb * b;
  return q / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
}

// Local rotations and translations per frame and joint: frame-major arrays.
struct Local {
  std::size_t frames = 0, joints = 0;
  std::vector<Q> q;
  std::vector<V> t;
};

Local local_transforms(const BvhDocument& d) {
  Local l;
  const auto& js = d.skeleton.joints;
  l.frames = d.frame_count;
  l.joints = js.size();
  l.q.resize(l.frames * l.joints);
  l.t.resize(l.frames * l.joints);
  const std::size_t nc = d.skeleton.channel_count();
  for (std::size_t f = 0; f < l.frames; ++f) {
    std::size_t col = f * nc;
    for (std::size_t j = 0; j < l.joints; ++j) {
      Q q;
      V t = from(js[j].offset);
      for (BvhChannel c : js[j].channels) {
        const double v = d.values[col++];
        const int axis = static_cast<int>(c) % 3;
        if (c <= BvhChannel::Zposition) {
          (axis == 0 ? t.x : axis == 1 ? t.y : t.z) = v;
        } else {
          q = q * axis_rotation_deg(axis, v);
        }
      }
      l.q[f * l.joints + j] = q;
      l.t[f * l.joints + j] = t;
    }
  }
  return l;
}

// World positions of joints then End Sites for every frame: (frames, J + E), by the one FK of
// the metric (bvh_fk.hpp). `points` is the skeleton as make_bvh_points gives it.
std::vector<V> forward_kinematics(const BvhPoints& points, const Local& l) {
  const std::size_t nj = points.joints(), np = points.points();
  std::vector<V> out(l.frames * np);
  std::vector<Q> world(nj);
  for (std::size_t f = 0; f < l.frames; ++f)
    bvh_points(points, std::span(l.q).subspan(f * nj, nj), std::span(l.t).subspan(f * nj, nj),
               world, std::span(out).subspan(f * np, np));
  return out;
}

// Stats over a (frames x names) array, as numpy computes max / mean or RMS / percentile 99.
ErrorStats stats(const std::vector<double>& x, std::size_t width,
                 const std::vector<std::string>& names, bool rms) {
  ErrorStats s;
  s.count = x.size();
  if (x.empty()) return s;
  double sum = 0;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sum += rms ? x[i] * x[i] : x[i];
    if (x[i] > x[worst]) worst = i;
  }
  s.max = x[worst];
  s.central = rms ? std::sqrt(sum / x.size()) : sum / x.size();
  std::vector<double> sorted = x;
  const double rank = 0.99 * (sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  std::nth_element(sorted.begin(), sorted.begin() + lo, sorted.end());
  const double a = sorted[lo];
  const double b = hi == lo ? a : *std::min_element(sorted.begin() + lo + 1, sorted.end());
  s.p99 = a + (b - a) * (rank - lo);
  s.worst_frame = worst / width;
  s.worst_name = names[worst % width];
  return s;
}

}  // namespace

bool compare_motion(const BvhDocument& ref, const BvhDocument& dec, const EvalOptions& options,
                    MotionError& out, std::string& error) {
  out = {};
  const BvhSkeleton& rs = ref.skeleton;
  const BvhSkeleton& ds = dec.skeleton;
  if (rs.joints.size() != ds.joints.size()) {
    error = "joint count differs: " + std::to_string(rs.joints.size()) + " vs " +
            std::to_string(ds.joints.size());
    return false;
  }
  std::size_t renamed = 0;
  std::string first_renamed;
  for (std::size_t j = 0; j < rs.joints.size(); ++j) {
    if (rs.joints[j].parent != ds.joints[j].parent) {
      error = "joint hierarchy differs";
      return false;
    }
    if (rs.joints[j].name != ds.joints[j].name && renamed++ == 0)
      first_renamed = "'" + rs.joints[j].name + "' vs '" + ds.joints[j].name + "'";
  }
  if (rs.end_sites.size() != ds.end_sites.size()) {
    error = "End Site layout differs";
    return false;
  }
  for (std::size_t e = 0; e < rs.end_sites.size(); ++e)
    if (rs.end_sites[e].parent != ds.end_sites[e].parent) {
      error = "End Site layout differs";
      return false;
    }
  if (renamed)
    out.warnings.push_back(std::to_string(renamed) +
                           " joint names differ (first: " + first_renamed + ")");
  if (ref.frame_count == 0 || dec.frame_count == 0) {
    error = "no frames";
    return false;
  }

  const std::size_t nj = rs.joints.size(), ne = rs.end_sites.size();
  const int up = options.up_axis;
  BvhPoints rpoints, dpoints;
  if (!make_bvh_points(rs, rpoints) || !make_bvh_points(ds, dpoints)) {
    error = "a joint comes before its parent";
    return false;
  }
  // Rest pose (OFFSETs only): its height gives the scale.
  std::vector<V> rest(nj + ne);
  bvh_rest_points(rpoints, rest);
  auto extent = [&](const V* p, std::size_t n) { return extent_along(std::span(p, n), up); };
  out.rest_height = extent(rest.data(), rest.size());
  double scale = options.scale;
  if (scale <= 0) {
    if (out.rest_height <= 1e-12) {
      error = "reference rest pose has zero height; give a scale";
      return false;
    }
    scale = options.height_m / out.rest_height;
  }
  out.metres_per_unit = scale;

  Local rl = local_transforms(ref), dl = local_transforms(dec);
  {
    Local first = rl;
    first.frames = 1;
    std::vector<V> p0 = forward_kinematics(rpoints, first);
    out.first_frame_height = extent(p0.data(), nj + ne);
    const double ratio = out.first_frame_height / out.rest_height;
    if (out.rest_height > 0 && !(ratio >= 0.8 && ratio <= 1.25))
      out.warnings.push_back(
          "rest-pose and first-frame heights differ by more than 25%; the rest pose may not be "
          "upright");
  }

  const double rdt = ref.frame_time, ddt = dec.frame_time;
  const bool same_timing =
      ref.frame_count == dec.frame_count &&
      std::fabs(rdt - ddt) * std::max<double>(double(ref.frame_count) - 1, 1) <=
          0.01 * std::min(rdt, ddt);
  if (!same_timing) {
    const double span_r = (ref.frame_count - 1) * rdt, span_d = (dec.frame_count - 1) * ddt;
    if (std::fabs(span_r - span_d) > std::max(rdt, ddt) + 1e-9) {
      error = "durations differ by more than one frame";
      return false;
    }
    Local r2;
    r2.frames = dec.frame_count;
    r2.joints = nj;
    r2.q.resize(r2.frames * nj);
    r2.t.resize(r2.frames * nj);
    const std::size_t n = ref.frame_count;
    for (std::size_t f = 0; f < r2.frames; ++f) {
      std::size_t i0 = 0;
      double t = 0;
      if (n > 1) {
        const double u = std::clamp(f * ddt / rdt, 0.0, double(n - 1));
        i0 = std::min<std::size_t>(static_cast<std::size_t>(std::floor(u)), n - 2);
        t = u - i0;
      }
      for (std::size_t j = 0; j < nj; ++j) {
        if (n == 1) {
          r2.q[f * nj + j] = rl.q[j];
          r2.t[f * nj + j] = rl.t[j];
          continue;
        }
        r2.q[f * nj + j] = slerp(rl.q[i0 * nj + j], rl.q[(i0 + 1) * nj + j], t);
        const V& a = rl.t[i0 * nj + j];
        const V& b = rl.t[(i0 + 1) * nj + j];
        r2.t[f * nj + j] = {a.x * (1 - t) + b.x * t, a.y * (1 - t) + b.y * t,
                            a.z * (1 - t) + b.z * t};
      }
    }
    rl = std::move(r2);
    out.resampled = true;
  }
  const std::size_t frames = dec.frame_count;
  out.frames = frames;
  out.joints = nj;
  out.end_sites = ne;

  // (a) rotations of joints with a rotation channel.
  std::vector<std::size_t> rot_joints;
  std::vector<std::string> rot_names;
  for (std::size_t j = 0; j < nj; ++j)
    for (BvhChannel c : rs.joints[j].channels)
      if (c >= BvhChannel::Xrotation) {
        rot_joints.push_back(j);
        rot_names.push_back(rs.joints[j].name);
        break;
      }
  out.rotation_joints = rot_joints.size();
  std::vector<double> ang;
  ang.reserve(frames * rot_joints.size());
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j : rot_joints) ang.push_back(angle_deg(rl.q[f * nj + j], dl.q[f * nj + j]));
  out.rotation_deg = stats(ang, std::max<std::size_t>(rot_joints.size(), 1), rot_names, true);

  // (b) positions.
  std::vector<V> rp = forward_kinematics(rpoints, rl), dp = forward_kinematics(dpoints, dl);
  const double mm = scale * 1000.0;
  std::vector<std::string> names;
  for (const BvhJoint& j : rs.joints) names.push_back(j.name);
  for (const BvhEndSite& e : rs.end_sites) names.push_back(rs.joints[e.parent].name + "/End Site");
  std::vector<double> all(frames * (nj + ne));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = dist(rp[i], dp[i]) * mm;
  out.position_mm = stats(all, nj + ne, names, false);

  auto columns = [&](const std::vector<std::size_t>& cols) {
    std::vector<double> v;
    std::vector<std::string> n;
    for (std::size_t f = 0; f < frames; ++f)
      for (std::size_t c : cols) v.push_back(all[f * (nj + ne) + c]);
    for (std::size_t c : cols) n.push_back(names[c]);
    return stats(v, std::max<std::size_t>(cols.size(), 1),
                 n.empty() ? std::vector<std::string>{""} : n, false);
  };
  std::vector<std::size_t> eff, roots;
  if (ne) {
    for (std::size_t e = 0; e < ne; ++e) eff.push_back(nj + e);
    out.end_effector_kind = "End Sites";
  } else {
    for (std::size_t j = 0; j < nj; ++j) {
      bool leaf = true;
      for (const BvhJoint& k : rs.joints) leaf = leaf && k.parent != int(j);
      if (leaf) eff.push_back(j);
    }
    out.end_effector_kind = "leaf joints (no End Site in file)";
  }
  for (std::size_t j = 0; j < nj; ++j)
    if (rs.joints[j].parent < 0) roots.push_back(j);
  out.end_effector_mm = columns(eff);
  out.root_mm = columns(roots);
  return true;
}

}  // namespace hanim
