// Glyph outlines (contours with holes) to triangles: holes bridged into their outer contour,
// then the one polygon ear-clipped by triangulate_polygon (triangulate.cpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "hanim/render/mesh.hpp"
#include "text_internal.hpp"

namespace hanim::render::text_detail {

namespace {

double signed_area(const std::vector<P2>& pts, const std::vector<std::uint32_t>& c) {
  double a = 0;
  for (std::size_t i = 0, n = c.size(); i < n; ++i) {
    const P2 p = pts[c[i]], q = pts[c[(i + 1) % n]];
    a += p.x * q.y - q.x * p.y;
  }
  return a / 2;
}

// Even-odd point in polygon.
bool contains(const std::vector<P2>& pts, const std::vector<std::uint32_t>& c, P2 p) {
  bool in = false;
  for (std::size_t i = 0, n = c.size(), j = n - 1; i < n; j = i++) {
    const P2 a = pts[c[i]], b = pts[c[j]];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double cross(P2 o, P2 a, P2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool same(P2 a, P2 b) {
  return a.x == b.x && a.y == b.y;
}

// Is direction m - v inside the polygon's (counterclockwise) interior wedge at v?
bool in_wedge(P2 prev, P2 v, P2 next, P2 m) {
  const bool left_in = cross(prev, v, m) >= 0, left_out = cross(v, next, m) >= 0;
  return cross(prev, v, next) >= 0 ? left_in && left_out : left_in || left_out;
}

// Splices `hole` (clockwise) into `poly` (counterclockwise) through a bridge from the hole's
// rightmost vertex M to a vertex of poly that M sees (Eberly, "Triangulation by ear clipping").
void bridge(const std::vector<P2>& pts, std::vector<std::uint32_t>& poly,
            const std::vector<std::uint32_t>& hole) {
  std::size_t m = 0;
  for (std::size_t i = 1; i < hole.size(); ++i)
    if (pts[hole[i]].x > pts[hole[m]].x) m = i;
  const P2 M = pts[hole[m]];
  const std::size_t n = poly.size();
  // The nearest edge the ray from M along +X hits.
  double best_x = std::numeric_limits<double>::infinity();
  std::size_t edge = n;
  for (std::size_t i = 0; i < n; ++i) {
    const P2 a = pts[poly[i]], b = pts[poly[(i + 1) % n]];
    if ((a.y < M.y && b.y < M.y) || (a.y > M.y && b.y > M.y)) continue;
    double x;
    if (a.y == b.y)
      x = std::max(std::min(a.x, b.x), M.x);
    else
      x = a.x + (M.y - a.y) * (b.x - a.x) / (b.y - a.y);
    if (x >= M.x && x < best_x) best_x = x, edge = i;
  }
  if (edge == n) return;  // not inside after all: leave the hole out
  const P2 I{best_x, M.y};
  const std::size_t ea = edge, eb = (edge + 1) % n;
  std::size_t k = pts[poly[ea]].x > pts[poly[eb]].x ? ea : eb;
  if (same(pts[poly[ea]], I)) k = ea;
  if (same(pts[poly[eb]], I)) k = eb;
  if (!same(pts[poly[k]], I)) {
    // A reflex vertex inside triangle M I P may block the view of P: take the one nearest in
    // angle to the ray instead.
    const P2 P = pts[poly[k]];
    const double s = cross(M, I, P) >= 0 ? 1 : -1;
    double best_angle = std::numeric_limits<double>::infinity(), best_d = best_angle;
    for (std::size_t i = 0; i < n; ++i) {
      const P2 r = pts[poly[i]];
      if (same(r, P)) continue;
      const P2 prev = pts[poly[(i + n - 1) % n]], next = pts[poly[(i + 1) % n]];
      if (cross(prev, r, next) > 0) continue;  // convex
      if (s * cross(M, I, r) < 0 || s * cross(I, P, r) < 0 || s * cross(P, M, r) < 0) continue;
      const double angle = std::atan2(std::fabs(r.y - M.y), r.x - M.x);
      const double d = (r.x - M.x) * (r.x - M.x) + (r.y - M.y) * (r.y - M.y);
      if (angle < best_angle || (angle == best_angle && d < best_d))
        best_angle = angle, best_d = d, k = i;
    }
  }
  // A vertex a previous bridge doubled: take the copy whose interior wedge faces M.
  const P2 V = pts[poly[k]];
  for (std::size_t i = 0; i < n; ++i) {
    if (!same(pts[poly[i]], V)) continue;
    if (in_wedge(pts[poly[(i + n - 1) % n]], V, pts[poly[(i + 1) % n]], M)) {
      k = i;
      break;
    }
  }
  std::vector<std::uint32_t> spliced;
  spliced.reserve(n + hole.size() + 2);
  spliced.insert(spliced.end(), poly.begin(), poly.begin() + static_cast<std::ptrdiff_t>(k) + 1);
  for (std::size_t i = 0; i <= hole.size(); ++i) spliced.push_back(hole[(m + i) % hole.size()]);
  spliced.insert(spliced.end(), poly.begin() + static_cast<std::ptrdiff_t>(k), poly.end());
  poly = std::move(spliced);
}

}  // namespace

OutlineMesh triangulate_contours(std::vector<std::vector<P2>> contours) {
  OutlineMesh out;
  std::vector<P2> pts;
  std::vector<std::vector<std::uint32_t>> rings;
  for (std::vector<P2>& c : contours) {
    std::vector<std::uint32_t> ring;
    for (const P2& p : c) {
      if (!ring.empty() && same(pts[ring.back()], p)) continue;
      ring.push_back(static_cast<std::uint32_t>(pts.size()));
      pts.push_back(p);
    }
    while (ring.size() > 1 && same(pts[ring.front()], pts[ring.back()])) ring.pop_back();
    if (ring.size() >= 3) rings.push_back(std::move(ring));
  }
  std::vector<double> area(rings.size());
  std::size_t largest = 0;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    area[i] = signed_area(pts, rings[i]);
    if (std::fabs(area[i]) > std::fabs(area[largest])) largest = i;
  }
  if (rings.empty() || area[largest] == 0) return out;
  const double outer_sign = area[largest] > 0 ? 1 : -1;
  std::vector<int> owner(rings.size(), -1);  // a hole's outer; -1 for outers
  std::vector<char> is_outer(rings.size(), 0);
  for (std::size_t i = 0; i < rings.size(); ++i) is_outer[i] = area[i] * outer_sign > 0;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (is_outer[i] || area[i] == 0) continue;
    // The hole's first vertex may touch its outer; the midpoint of its first edge rarely does.
    const P2 a = pts[rings[i][0]], b = pts[rings[i][1]];
    const P2 probe{(a.x + b.x) / 2, (a.y + b.y) / 2};
    int best = -1;
    for (std::size_t j = 0; j < rings.size(); ++j)
      if (is_outer[j] && contains(pts, rings[j], probe) &&
          (best < 0 || std::fabs(area[j]) < std::fabs(area[best])))
        best = static_cast<int>(j);
    owner[i] = best;
    if (best < 0) is_outer[i] = 1;  // a hole in nothing: filled, as nonzero winding fills it
  }
  std::vector<Vec3> poly_points;
  for (std::size_t i = 0; i < rings.size(); ++i) {
    if (!is_outer[i] || area[i] == 0) continue;
    std::vector<std::uint32_t> poly = rings[i];
    if (area[i] < 0) std::reverse(poly.begin(), poly.end());
    out.area += std::fabs(area[i]);
    std::vector<std::size_t> holes;
    for (std::size_t j = 0; j < rings.size(); ++j)
      if (owner[j] == static_cast<int>(i)) holes.push_back(j);
    auto max_x = [&](std::size_t h) {
      double x = -std::numeric_limits<double>::infinity();
      for (std::uint32_t v : rings[h]) x = std::max(x, pts[v].x);
      return x;
    };
    std::sort(holes.begin(), holes.end(),
              [&](std::size_t a, std::size_t b) { return max_x(a) > max_x(b); });
    for (std::size_t h : holes) {
      std::vector<std::uint32_t> hole = rings[h];
      if (area[h] > 0) std::reverse(hole.begin(), hole.end());
      const std::size_t before = poly.size();
      bridge(pts, poly, hole);
      if (poly.size() != before) out.area -= std::fabs(area[h]);
    }
    poly_points.clear();
    for (std::uint32_t v : poly) poly_points.push_back({float(pts[v].x), float(pts[v].y), 0});
    for (std::uint32_t t : triangulate_polygon(poly_points)) out.indices.push_back(poly[t]);
  }
  // Only the points some triangle uses, renumbered.
  std::vector<std::uint32_t> remap(pts.size(), ~0u);
  for (std::uint32_t& v : out.indices) {
    if (remap[v] == ~0u) {
      remap[v] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back({float(pts[v].x), float(pts[v].y)});
    }
    v = remap[v];
  }
  return out;
}

}  // namespace hanim::render::text_detail
