// Ear clipping of one polygon in its own plane (VRML97 convex FALSE faces).
#include <cmath>
#include <cstdlib>

#include "hanim/render/mesh.hpp"

namespace hanim::render {

namespace {

struct P2 {
  double x, y;
};

double cross(P2 a, P2 b, P2 c) {
  return (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
}

bool same(P2 a, P2 b) {
  return a.x == b.x && a.y == b.y;
}

// Is p inside or on triangle abc, which winds with sign `s`?
bool inside(P2 p, P2 a, P2 b, P2 c, double s) {
  return s * cross(a, b, p) >= 0 && s * cross(b, c, p) >= 0 && s * cross(c, a, p) >= 0;
}

}  // namespace

Vec3 polygon_normal(std::span<const Vec3> p) {
  // Newell's method, relative to the first point so large coordinates keep their precision.
  double nx = 0, ny = 0, nz = 0;
  const std::size_t n = p.size();
  if (n < 3) return {};
  const Vec3 o = p[0];
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = p[i] - o, b = p[(i + 1) % n] - o;
    nx += (double(a.y) - b.y) * (double(a.z) + b.z);
    ny += (double(a.z) - b.z) * (double(a.x) + b.x);
    nz += (double(a.x) - b.x) * (double(a.y) + b.y);
  }
  return {float(nx), float(ny), float(nz)};
}

std::vector<std::uint32_t> triangulate_polygon(std::span<const Vec3> points) {
  std::vector<std::uint32_t> out;
  const int n = static_cast<int>(points.size());
  if (n < 3) return out;
  out.reserve(static_cast<std::size_t>(n - 2) * 3);
  auto fan = [&](std::uint32_t first, std::span<const int> order) {
    for (std::size_t i = 1; i + 1 < order.size(); ++i) {
      out.push_back(first);
      out.push_back(static_cast<std::uint32_t>(order[i]));
      out.push_back(static_cast<std::uint32_t>(order[i + 1]));
    }
  };
  if (n == 3) return {0, 1, 2};

  // Project onto the coordinate plane most nearly parallel to the polygon, keeping orientation:
  // the sign of the dropped normal component says which way the projection winds.
  const Vec3 normal = polygon_normal(points);
  const float ax = std::fabs(normal.x), ay = std::fabs(normal.y), az = std::fabs(normal.z);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  if (ax == 0 && ay == 0 && az == 0) {
    fan(0, order);
    return out;
  }
  std::vector<P2> q(n);
  double s;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = points[i];
    if (az >= ax && az >= ay)
      q[i] = {p.x, p.y};
    else if (ax >= ay)
      q[i] = {p.y, p.z};
    else
      q[i] = {p.z, p.x};
  }
  if (az >= ax && az >= ay)
    s = normal.z > 0 ? 1 : -1;
  else if (ax >= ay)
    s = normal.x > 0 ? 1 : -1;
  else
    s = normal.y > 0 ? 1 : -1;

  std::vector<int> prev(n), next(n);
  for (int i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  auto is_ear = [&](int a, int b, int c) {
    if (s * cross(q[a], q[b], q[c]) <= 0) return false;  // reflex or collinear
    for (int p = next[c]; p != a; p = next[p]) {
      if (same(q[p], q[a]) || same(q[p], q[b]) || same(q[p], q[c])) continue;
      if (inside(q[p], q[a], q[b], q[c], s)) return false;
    }
    return true;
  };
  auto clip = [&](int b) {
    const int a = prev[b], c = next[b];
    out.push_back(static_cast<std::uint32_t>(a));
    out.push_back(static_cast<std::uint32_t>(b));
    out.push_back(static_cast<std::uint32_t>(c));
    next[a] = c;
    prev[c] = a;
    return a;  // look for the next ear beside the one just cut: usually found at once
  };

  int remaining = n, i = 0, misses = 0;
  while (remaining > 3) {
    if (is_ear(prev[i], i, next[i])) {
      i = clip(i);
      --remaining;
      misses = 0;
      continue;
    }
    i = next[i];
    if (++misses < remaining) continue;
    // A whole lap without an ear: the rest is degenerate or self-intersecting. Cut a corner
    // that is at least not reflex, else any, so the triangle count stays n - 2.
    int pick = i;
    for (int k = 0, j = i; k < remaining; ++k, j = next[j])
      if (s * cross(q[prev[j]], q[j], q[next[j]]) >= 0) {
        pick = j;
        break;
      }
    i = clip(pick);
    --remaining;
    misses = 0;
  }
  out.push_back(static_cast<std::uint32_t>(prev[i]));
  out.push_back(static_cast<std::uint32_t>(i));
  out.push_back(static_cast<std::uint32_t>(next[i]));
  return out;
}

}  // namespace hanim::render
