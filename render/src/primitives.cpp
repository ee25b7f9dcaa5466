// Box, Sphere, Cylinder, Cone tessellated with normals and the spec's texture mapping: around
// the Y axis the texture starts at the back (-Z) and wraps counterclockwise seen from above.
#include <algorithm>
#include <cmath>

#include "hanim/render/mesh.hpp"

namespace hanim::render {

namespace {

constexpr float kPi = 3.14159265358979f;

// Unit direction around Y for texture coordinate s in [0, 1] (s = 0 at -Z).
Vec3 around(float s) {
  const float a = 2 * kPi * s;
  return {-std::sin(a), 0, -std::cos(a)};
}

struct Builder {
  MeshData m;
  std::uint32_t add(Vec3 p, Vec3 n, float s, float t) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    m.texcoords.push_back({s, t});
    m.bounds.add(p);
    return static_cast<std::uint32_t>(m.positions.size() - 1);
  }
  void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m.indices.insert(m.indices.end(), {a, b, c});
  }
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    tri(a, b, c);
    tri(a, c, d);
  }
  // A disc at height y facing +Y (up) or -Y.
  void cap(float radius, float y, bool up, int segments) {
    const Vec3 n{0, up ? 1.0f : -1.0f, 0};
    const std::uint32_t centre = add({0, y, 0}, n, 0.5f, 0.5f);
    for (int j = 0; j <= segments; ++j) {
      const Vec3 d = around(float(j) / segments);
      // Seen from above with +Z toward the viewer on top, from below on the bottom.
      const float s = 0.5f + d.x * 0.5f, t = up ? 0.5f - d.z * 0.5f : 0.5f + d.z * 0.5f;
      const std::uint32_t v = add(d * radius + Vec3{0, y, 0}, n, s, t);
      if (j == 0) continue;
      if (up)
        tri(centre, v - 1, v);
      else
        tri(centre, v, v - 1);
    }
  }
};

}  // namespace

MeshData box_mesh(Vec3 size) {
  Builder b;
  const Vec3 h = size * 0.5f;
  // Each face: outward normal n, texture s along u, t along v, with cross(u, v) == n.
  struct Face {
    Vec3 n, u, v;
  };
  const Face faces[6] = {
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},    // front
      {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},  // back
      {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},   // right
      {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},   // left
      {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},   // top
      {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},   // bottom
  };
  auto scale = [&](Vec3 axis) { return Vec3{axis.x * h.x, axis.y * h.y, axis.z * h.z}; };
  for (const Face& f : faces) {
    const Vec3 c = scale(f.n), u = scale(f.u), v = scale(f.v);
    const std::uint32_t a = b.add(c - u - v, f.n, 0, 0);
    b.add(c + u - v, f.n, 1, 0);
    b.add(c + u + v, f.n, 1, 1);
    b.add(c - u + v, f.n, 0, 1);
    b.quad(a, a + 1, a + 2, a + 3);
  }
  return std::move(b.m);
}

MeshData sphere_mesh(float radius, int segments, int rings) {
  segments = std::max(segments, 3);
  rings = std::max(rings, 2);
  Builder b;
  for (int i = 0; i <= rings; ++i) {
    const float t = float(i) / rings;
    const float polar = kPi * (1 - t);  // from +Y
    const bool pole = i == 0 || i == rings;
    const float ring = pole ? 0 : std::sin(polar),
                y = pole ? (i == 0 ? -1.0f : 1.0f) : std::cos(polar);
    for (int j = 0; j <= segments; ++j) {
      const float s = float(j) / segments;
      const Vec3 d = around(s);
      const Vec3 n{d.x * ring, y, d.z * ring};
      b.add(n * radius, n, s, t);
    }
  }
  const std::uint32_t row = static_cast<std::uint32_t>(segments + 1);
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = static_cast<std::uint32_t>(i) * row + j;
      // At the poles one of the quad's triangles has no area: leave it out.
      if (i == 0)
        b.tri(a, a + 1 + row, a + row);
      else if (i == rings - 1)
        b.tri(a, a + 1, a + 1 + row);
      else
        b.quad(a, a + 1, a + 1 + row, a + row);
    }
  return std::move(b.m);
}

MeshData cylinder_mesh(float radius, float height, bool side, bool top, bool bottom, int segments) {
  segments = std::max(segments, 3);
  Builder b;
  const float h = height * 0.5f;
  if (side) {
    const std::uint32_t first = static_cast<std::uint32_t>(b.m.positions.size());
    for (int j = 0; j <= segments; ++j) {
      const float s = float(j) / segments;
      const Vec3 d = around(s);
      b.add(d * radius + Vec3{0, -h, 0}, d, s, 0);
      b.add(d * radius + Vec3{0, h, 0}, d, s, 1);
    }
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = first + 2 * j;
      b.quad(a, a + 2, a + 3, a + 1);
    }
  }
  if (top) b.cap(radius, h, true, segments);
  if (bottom) b.cap(radius, -h, false, segments);
  return std::move(b.m);
}

MeshData cone_mesh(float bottom_radius, float height, bool side, bool bottom, int segments) {
  segments = std::max(segments, 3);
  Builder b;
  const float h = height * 0.5f;
  if (side) {
    // The side's normal leans up by the slope: proportional to (height * d, radius).
    auto normal = [&](float s) {
      const Vec3 d = around(s);
      return normalize(Vec3{d.x * height, bottom_radius, d.z * height});
    };
    for (int j = 0; j < segments; ++j) {
      const float s0 = float(j) / segments, s1 = float(j + 1) / segments, sm = (s0 + s1) / 2;
      const std::uint32_t a = b.add(around(s0) * bottom_radius + Vec3{0, -h, 0}, normal(s0), s0, 0);
      const std::uint32_t c = b.add(around(s1) * bottom_radius + Vec3{0, -h, 0}, normal(s1), s1, 0);
      const std::uint32_t apex = b.add({0, h, 0}, normal(sm), sm, 1);
      b.tri(a, c, apex);
    }
  }
  if (bottom) b.cap(bottom_radius, -h, false, segments);
  return std::move(b.m);
}

}  // namespace hanim::render
