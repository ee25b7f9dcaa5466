#include "hanim/hanim/bvh_fk.hpp"

#include <algorithm>

namespace hanim {

namespace {
DVec3 d3(Vec3 v) {
  return {v.x, v.y, v.z};
}
}  // namespace

bool make_bvh_points(const BvhSkeleton& s, BvhPoints& out) {
  out = {};
  const std::size_t n = s.joints.size();
  for (std::size_t j = 0; j < n; ++j) {
    if (s.joints[j].parent >= int(j) || s.joints[j].parent < -1) return false;
    out.parent.push_back(s.joints[j].parent);
    out.offset.push_back(d3(s.joints[j].offset));
  }
  for (const BvhEndSite& e : s.end_sites) {
    if (e.parent < 0 || std::size_t(e.parent) >= n) return false;
    out.end_parent.push_back(e.parent);
    out.end_offset.push_back(d3(e.offset));
  }
  return true;
}

void bvh_rest_points(const BvhPoints& s, std::span<DVec3> out) {
  const std::size_t n = s.joints();
  if (out.size() < s.points()) return;
  for (std::size_t j = 0; j < n; ++j)
    out[j] = s.offset[j] + (s.parent[j] >= 0 ? out[std::size_t(s.parent[j])] : DVec3{});
  for (std::size_t e = 0; e < s.end_parent.size(); ++e)
    out[n + e] = out[std::size_t(s.end_parent[e])] + s.end_offset[e];
}

bool bvh_points(const BvhPoints& s, std::span<const DQuat> q, std::span<const DVec3> t,
                std::span<DQuat> world, std::span<DVec3> out) {
  const std::size_t n = s.joints();
  if (q.size() != n || t.size() != n || world.size() != n || out.size() != s.points()) return false;
  for (std::size_t j = 0; j < n; ++j) {
    const int p = s.parent[j];
    if (p < 0) {
      world[j] = q[j];
      out[j] = t[j];
    } else {
      world[j] = world[std::size_t(p)] * q[j];
      out[j] = out[std::size_t(p)] + rotate(world[std::size_t(p)], t[j]);
    }
  }
  for (std::size_t e = 0; e < s.end_parent.size(); ++e) {
    const std::size_t p = std::size_t(s.end_parent[e]);
    out[n + e] = out[p] + rotate(world[p], s.end_offset[e]);
  }
  return true;
}

double extent_along(std::span<const DVec3> points, int axis) {
  if (points.empty()) return 0;
  double lo = points[0][axis], hi = lo;
  for (const DVec3& p : points) lo = std::min(lo, p[axis]), hi = std::max(hi, p[axis]);
  return hi - lo;
}

}  // namespace hanim
