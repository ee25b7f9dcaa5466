// IndexedFaceSet, IndexedLineSet and PointSet to vertex arrays (clauses 6.23, 6.24, 6.36).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "hanim/render/mesh.hpp"

namespace hanim::render {

namespace {

Vec3 to_vec(vrml::Vec3f v) {
  return {v.x, v.y, v.z};
}

bool same_bits(Vec3 a, Vec3 b) {
  return std::memcmp(&a, &b, sizeof(Vec3)) == 0;
}

// The spec's default texture mapping: S along the box's longest side, T along the second,
// both scaled by the longest side.
struct DefaultTexMap {
  int s_axis = 0, t_axis = 1;
  float origin[3] = {0, 0, 0};
  float scale = 1;
  explicit DefaultTexMap(std::span<const vrml::Vec3f> coords) {
    Bounds b;
    for (auto c : coords) b.add(to_vec(c));
    if (b.empty()) return;
    const float size[3] = {b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z};
    origin[0] = b.min.x;
    origin[1] = b.min.y;
    origin[2] = b.min.z;
    int order[3] = {0, 1, 2};
    std::stable_sort(order, order + 3, [&](int a, int c) { return size[a] > size[c]; });
    s_axis = order[0];
    t_axis = order[1];
    scale = size[s_axis] > 0 ? 1.0f / size[s_axis] : 1.0f;
  }
  vrml::Vec2f operator()(vrml::Vec3f p) const {
    const float v[3] = {p.x, p.y, p.z};
    return {(v[s_axis] - origin[s_axis]) * scale, (v[t_axis] - origin[t_axis]) * scale};
  }
};

}  // namespace

MeshData build_face_set(const FaceSetInput& in, MeshIssues* issues) {
  MeshIssues local_issues;
  MeshIssues& iss = issues ? *issues : local_issues;
  MeshData m;
  m.primitive = Primitive::Triangles;
  m.solid = in.solid;
  const auto& ci = in.coord_index;
  const std::size_t coord_count = in.coords.size();
  const std::size_t slots = ci.size();

  // Faces: runs of coordIndex between -1s. `number` counts every face as written, since
  // per-face colours and normals are indexed by it, even when a face is skipped.
  struct Face {
    std::uint32_t start, count, number;
  };
  std::vector<Face> faces;
  faces.reserve(slots / 4 + 1);
  {
    std::uint32_t number = 0;
    std::size_t start = 0;
    for (std::size_t k = 0; k <= slots; ++k) {
      if (k < slots && ci[k] >= 0) continue;
      const std::size_t count = k - start;
      if (count > 0) {
        bool valid = count >= 3;
        for (std::size_t j = start; valid && j < k; ++j)
          if (static_cast<std::size_t>(ci[j]) >= coord_count) valid = false;
        if (valid)
          faces.push_back(
              {static_cast<std::uint32_t>(start), static_cast<std::uint32_t>(count), number});
        else
          ++iss.bad_faces;
        ++number;
      }
      start = k + 1;
    }
  }

  // Face normals (area-weighted, Newell) and their unit directions, facing the front side.
  std::vector<Vec3> face_normal(faces.size()), face_unit(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Face& face = faces[f];
    Vec3 n;
    if (face.count == 3) {
      const Vec3 a = to_vec(in.coords[ci[face.start]]), b = to_vec(in.coords[ci[face.start + 1]]),
                 c = to_vec(in.coords[ci[face.start + 2]]);
      n = cross(b - a, c - a);
    } else {
      double nx = 0, ny = 0, nz = 0;
      const Vec3 o = to_vec(in.coords[ci[face.start]]);
      for (std::uint32_t j = 0; j < face.count; ++j) {
        const Vec3 a = to_vec(in.coords[ci[face.start + j]]) - o;
        const Vec3 b = to_vec(in.coords[ci[face.start + (j + 1) % face.count]]) - o;
        nx += (double(a.y) - b.y) * (double(a.z) + b.z);
        ny += (double(a.z) - b.z) * (double(a.x) + b.x);
        nz += (double(a.x) - b.x) * (double(a.y) + b.y);
      }
      n = {float(nx), float(ny), float(nz)};
    }
    if (!in.ccw) n = -n;
    face_normal[f] = n;
    face_unit[f] = normalize(n);
  }

  // Corner normals.
  std::vector<Vec3> corner_normal(slots);
  std::vector<std::int32_t> corner_normal_key(slots, -1);  // given normal index, or -1: computed
  const bool given_normals = !in.normals.empty();
  bool need_computed = !given_normals;
  if (given_normals) {
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Face& face = faces[f];
      for (std::uint32_t j = 0; j < face.count; ++j) {
        const std::size_t k = face.start + j;
        std::int64_t idx;
        if (in.normal_per_vertex)
          idx = in.normal_index.empty() ? ci[k]
                                        : (k < in.normal_index.size() ? in.normal_index[k] : -1);
        else
          idx = in.normal_index.empty()
                    ? face.number
                    : (face.number < in.normal_index.size() ? in.normal_index[face.number] : -1);
        if (idx >= 0 && static_cast<std::size_t>(idx) < in.normals.size()) {
          corner_normal[k] = normalize(to_vec(in.normals[idx]));
          corner_normal_key[k] = static_cast<std::int32_t>(idx);
        } else {
          ++iss.bad_indices;
          need_computed = true;
        }
      }
    }
  }
  if (need_computed) {
    const float crease = in.crease_angle;
    const bool flat = !(crease > 1e-4f);
    const bool smooth_all = crease >= 3.14159f;
    const float cos_crease = std::cos(crease);
    // Faces around each coordinate (compressed rows), for the corners that compute normals.
    std::vector<std::uint32_t> offset, adjacent;
    if (!flat) {
      offset.assign(coord_count + 1, 0);
      for (const Face& face : faces)
        for (std::uint32_t j = 0; j < face.count; ++j) ++offset[ci[face.start + j] + 1];
      for (std::size_t v = 0; v < coord_count; ++v) offset[v + 1] += offset[v];
      adjacent.resize(offset[coord_count]);
      std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
      for (std::size_t f = 0; f < faces.size(); ++f)
        for (std::uint32_t j = 0; j < faces[f].count; ++j)
          adjacent[fill[ci[faces[f].start + j]]++] = static_cast<std::uint32_t>(f);
    }
    // Per coordinate: when every pair of faces around it is within the crease angle (the
    // common, smooth case), all its corners get one normal, summed once here. The sum runs over
    // the same faces in the same order as the per-corner loop below, so it is bit-identical.
    std::vector<Vec3> vertex_normal;
    std::vector<std::uint8_t> vertex_smooth;
    if (!flat) {
      vertex_normal.assign(coord_count, Vec3{});
      vertex_smooth.assign(coord_count, 0);
      for (std::size_t v = 0; v < coord_count; ++v) {
        const std::uint32_t begin = offset[v], end = offset[v + 1];
        bool smooth = true;
        for (std::uint32_t a = begin; smooth && !smooth_all && a < end; ++a) {
          const Vec3 ua = face_unit[adjacent[a]];
          if (ua == Vec3{}) smooth = false;
          for (std::uint32_t b = a + 1; smooth && b < end; ++b)
            if (dot(ua, face_unit[adjacent[b]]) < cos_crease) smooth = false;
        }
        if (!smooth) continue;
        Vec3 sum;
        for (std::uint32_t a = begin; a < end; ++a) sum = sum + face_normal[adjacent[a]];
        vertex_normal[v] = normalize(sum);
        vertex_smooth[v] = 1;
      }
    }
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Face& face = faces[f];
      for (std::uint32_t j = 0; j < face.count; ++j) {
        const std::size_t k = face.start + j;
        if (corner_normal_key[k] >= 0) continue;
        if (flat) {
          corner_normal[k] = face_unit[f];
          continue;
        }
        const std::uint32_t v = static_cast<std::uint32_t>(ci[k]);
        if (vertex_smooth[v] && !(vertex_normal[v] == Vec3{})) {
          corner_normal[k] = vertex_normal[v];
          continue;
        }
        const Vec3 u = face_unit[f];
        const bool degenerate = u == Vec3{};
        // Same order over the same faces gives bit-identical sums, so corners that smooth
        // together can share a vertex below.
        Vec3 sum;
        for (std::uint32_t a = offset[v]; a < offset[v + 1]; ++a) {
          const std::uint32_t g = adjacent[a];
          if (g == f || degenerate || dot(u, face_unit[g]) >= cos_crease)
            sum = sum + face_normal[g];
        }
        const Vec3 n = normalize(sum);
        corner_normal[k] = n == Vec3{} ? face_unit[f] : n;
      }
    }
  }

  // Colours and texture coordinates per corner, as indices into the given arrays.
  const bool has_colors = !in.colors.empty();
  const bool has_texcoords = !in.texcoords.empty();
  const bool gen_texcoords = !has_texcoords && in.generate_texcoords;
  std::vector<std::int32_t> corner_color, corner_tex;
  auto color_key = [&](const Face& face, std::size_t k) -> std::int32_t {
    std::int64_t idx;
    if (in.color_per_vertex)
      idx = in.color_index.empty() ? ci[k] : (k < in.color_index.size() ? in.color_index[k] : -1);
    else
      idx = in.color_index.empty()
                ? face.number
                : (face.number < in.color_index.size() ? in.color_index[face.number] : -1);
    if (idx < 0 || static_cast<std::size_t>(idx) >= in.colors.size()) {
      ++iss.bad_indices;
      return -1;
    }
    return static_cast<std::int32_t>(idx);
  };
  auto tex_key = [&](std::size_t k) -> std::int32_t {
    std::int64_t idx = in.texcoord_index.empty()
                           ? ci[k]
                           : (k < in.texcoord_index.size() ? in.texcoord_index[k] : -1);
    if (idx < 0 || static_cast<std::size_t>(idx) >= in.texcoords.size()) {
      ++iss.bad_indices;
      return -1;
    }
    return static_cast<std::int32_t>(idx);
  };
  const DefaultTexMap tex_map = gen_texcoords ? DefaultTexMap(in.coords) : DefaultTexMap({});

  // Vertices: one per distinct (coordinate, normal, colour, texCoord); chains per coordinate.
  std::vector<std::int32_t> head(coord_count, -1), chain;
  std::vector<std::int32_t> vertex_color, vertex_tex;
  std::vector<std::uint32_t> corner_vertex(slots, 0);
  m.positions.reserve(coord_count);
  m.normals.reserve(coord_count);
  chain.reserve(coord_count);
  for (const Face& face : faces) {
    for (std::uint32_t j = 0; j < face.count; ++j) {
      const std::size_t k = face.start + j;
      const std::int32_t v = ci[k];
      const Vec3 n = corner_normal[k];
      const std::int32_t ck = has_colors ? color_key(face, k) : -1;
      const std::int32_t tk = has_texcoords ? tex_key(k) : -1;
      std::int32_t o = head[v];
      for (; o >= 0; o = chain[o])
        if (same_bits(m.normals[o], n) && (!has_colors || vertex_color[o] == ck) &&
            (!has_texcoords || vertex_tex[o] == tk))
          break;
      if (o < 0) {
        o = static_cast<std::int32_t>(m.positions.size());
        m.positions.push_back(to_vec(in.coords[v]));
        m.normals.push_back(n);
        if (in.keep_points) m.points.push_back(static_cast<std::uint32_t>(v));
        chain.push_back(head[v]);
        head[v] = o;
        if (has_colors) {
          vertex_color.push_back(ck);
          m.colors.push_back(ck >= 0 ? in.colors[ck] : vrml::Color{1, 1, 1});
        }
        if (has_texcoords) {
          vertex_tex.push_back(tk);
          m.texcoords.push_back(tk >= 0 ? in.texcoords[tk] : vrml::Vec2f{});
        } else if (gen_texcoords) {
          m.texcoords.push_back(tex_map(in.coords[v]));
        }
      }
      corner_vertex[k] = static_cast<std::uint32_t>(o);
    }
  }

  // Triangles, wound counterclockwise from the front (ccw FALSE faces are reversed).
  std::size_t tri_estimate = 0;
  for (const Face& face : faces) tri_estimate += face.count - 2;
  m.indices.resize(tri_estimate * 3);
  std::uint32_t* out = m.indices.data();
  std::vector<Vec3> polygon;
  auto emit = [&](std::size_t a, std::size_t b, std::size_t c) {
    out[0] = corner_vertex[a];
    out[1] = corner_vertex[in.ccw ? b : c];
    out[2] = corner_vertex[in.ccw ? c : b];
    out += 3;
  };
  for (const Face& face : faces) {
    const std::size_t s = face.start;
    if (face.count == 3 || in.convex) {
      for (std::uint32_t j = 1; j + 1 < face.count; ++j) emit(s, s + j, s + j + 1);
      continue;
    }
    polygon.clear();
    for (std::uint32_t j = 0; j < face.count; ++j) polygon.push_back(to_vec(in.coords[ci[s + j]]));
    const std::vector<std::uint32_t> tris = triangulate_polygon(polygon);
    for (std::size_t t = 0; t + 2 < tris.size(); t += 3)
      emit(s + tris[t], s + tris[t + 1], s + tris[t + 2]);
  }
  m.indices.resize(static_cast<std::size_t>(out - m.indices.data()));
  for (const Vec3& p : m.positions) m.bounds.add(p);
  return m;
}

MeshData build_line_set(const LineSetInput& in, MeshIssues* issues) {
  MeshIssues local_issues;
  MeshIssues& iss = issues ? *issues : local_issues;
  MeshData m;
  m.primitive = Primitive::Lines;
  m.solid = false;
  const auto& ci = in.coord_index;
  const bool has_colors = !in.colors.empty();
  std::size_t start = 0, line = 0;
  for (std::size_t k = 0; k <= ci.size(); ++k) {
    if (k < ci.size() && ci[k] >= 0) continue;
    const std::size_t count = k - start;
    if (count >= 2) {
      const std::uint32_t first = static_cast<std::uint32_t>(m.positions.size());
      std::uint32_t kept = 0;
      for (std::size_t j = start; j < k; ++j) {
        if (static_cast<std::size_t>(ci[j]) >= in.coords.size()) {
          ++iss.bad_indices;
          continue;
        }
        m.positions.push_back(to_vec(in.coords[ci[j]]));
        if (has_colors) {
          std::int64_t idx;
          if (in.color_per_vertex)
            idx = in.color_index.empty() ? ci[j]
                                         : (j < in.color_index.size() ? in.color_index[j] : -1);
          else
            idx = in.color_index.empty()
                      ? static_cast<std::int64_t>(line)
                      : (line < in.color_index.size() ? in.color_index[line] : -1);
          if (idx < 0 || static_cast<std::size_t>(idx) >= in.colors.size()) {
            ++iss.bad_indices;
            m.colors.push_back({1, 1, 1});
          } else {
            m.colors.push_back(in.colors[idx]);
          }
        }
        ++kept;
      }
      for (std::uint32_t j = 0; j + 1 < kept; ++j) {
        m.indices.push_back(first + j);
        m.indices.push_back(first + j + 1);
      }
    } else if (count == 1) {
      ++iss.bad_faces;
    }
    if (count > 0) ++line;
    start = k + 1;
  }
  for (const Vec3& p : m.positions) m.bounds.add(p);
  return m;
}

MeshData build_point_set(std::span<const vrml::Vec3f> coords, std::span<const vrml::Color> colors) {
  MeshData m;
  m.primitive = Primitive::Points;
  m.solid = false;
  const bool has_colors = colors.size() >= coords.size() && !colors.empty();
  for (std::size_t i = 0; i < coords.size(); ++i) {
    m.positions.push_back(to_vec(coords[i]));
    if (has_colors) m.colors.push_back(colors[i]);
    m.indices.push_back(static_cast<std::uint32_t>(i));
    m.bounds.add(m.positions.back());
  }
  return m;
}

}  // namespace hanim::render
