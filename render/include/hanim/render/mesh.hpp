// Geometry as the GPU takes it, built on the CPU from VRML97 geometry fields: polygons
// triangulated, creaseAngle normals, per-vertex / per-face colours and normals, texture
// coordinates, primitives tessellated. No GL and no scene graph here, so it is unit-testable.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hanim/render/bounds.hpp"
#include "hanim/render/image.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::render {

enum class Primitive : std::uint8_t { Triangles, Lines, Points };

// Indexed vertex arrays. Attribute arrays are either empty or have one entry per vertex.
// Triangles wind counterclockwise seen from the front (the side the normals face).
struct MeshData {
  Primitive primitive = Primitive::Triangles;
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;           // triangles only; unit length (zero for degenerate faces)
  std::vector<vrml::Color> colors;     // empty: the material's colour applies
  std::vector<vrml::Vec2f> texcoords;  // empty: no texture coordinates
  std::vector<std::uint32_t> indices;  // 3 per triangle, 2 per line, 1 per point
  // Per vertex, the coordinate index it was made from; filled only when asked (a skinned face
  // set, whose vertices take their joint weights from the skin's points).
  std::vector<std::uint32_t> points;
  bool solid = true;  // back faces may be culled
  Bounds bounds;      // of positions
  // Text drawn as a texture font (TextRendering::Texture): its glyphs' coverage (white, alpha =
  // coverage), which `texcoords` index. A renderer draws the mesh with it, modulating the
  // material colour, blended, in place of the shape's texture. Null for every other mesh.
  std::shared_ptr<const Image> glyph_atlas;

  std::size_t triangle_count() const {
    return primitive == Primitive::Triangles ? indices.size() / 3 : 0;
  }
};

// What an IndexedFaceSet gave (clause 6.23). Spans point into the caller's arrays for the call.
struct FaceSetInput {
  std::span<const vrml::Vec3f> coords;
  std::span<const std::int32_t> coord_index;
  std::span<const vrml::Color> colors;
  std::span<const std::int32_t> color_index;
  bool color_per_vertex = true;
  std::span<const vrml::Vec3f> normals;
  std::span<const std::int32_t> normal_index;
  bool normal_per_vertex = true;
  std::span<const vrml::Vec2f> texcoords;
  std::span<const std::int32_t> texcoord_index;
  bool ccw = true;
  bool convex = true;
  bool solid = true;
  float crease_angle = 0;           // radians
  bool generate_texcoords = false;  // no texCoord but a texture: the spec's bounding-box mapping
  bool keep_points = false;         // fill MeshData::points
};

// Counts of what was skipped while building, so callers can warn.
struct MeshIssues {
  std::size_t bad_faces = 0;    // fewer than 3 vertices, or an index out of range
  std::size_t bad_indices = 0;  // colour/normal/texCoord indices out of range (attribute dropped)
};

// The triangle mesh of an IndexedFaceSet. Faces whose coordinate indices are out of range or
// that have fewer than 3 vertices are skipped (counted in `issues`); out-of-range attribute
// indices fall back to white / a computed normal / (0, 0). Corners that agree on position,
// normal, colour and texture coordinate share one vertex.
[[nodiscard]] MeshData build_face_set(const FaceSetInput& in, MeshIssues* issues = nullptr);

// Triangulates one simple polygon (convex or not, any orientation in 3-D) by ear clipping in
// its plane. Returns 3 indices into `points` per triangle, n - 2 triangles for n >= 3 points,
// wound the same way as the polygon. Degenerate or self-intersecting input falls back to a fan
// for what remains, so the count stays n - 2.
std::vector<std::uint32_t> triangulate_polygon(std::span<const Vec3> points);

// Newell's normal of a polygon: direction of the counterclockwise side, length twice the area.
Vec3 polygon_normal(std::span<const Vec3> points);

// IndexedLineSet (clause 6.24): polylines split at -1, as line segments.
struct LineSetInput {
  std::span<const vrml::Vec3f> coords;
  std::span<const std::int32_t> coord_index;
  std::span<const vrml::Color> colors;
  std::span<const std::int32_t> color_index;
  bool color_per_vertex = true;
};
[[nodiscard]] MeshData build_line_set(const LineSetInput& in, MeshIssues* issues = nullptr);
// PointSet (clause 6.36): one point per coordinate, coloured per point when colors cover them.
[[nodiscard]] MeshData build_point_set(std::span<const vrml::Vec3f> coords,
                                       std::span<const vrml::Color> colors);

// Primitives (clauses 6.4, 6.42, 6.17, 6.11), centred on the origin, Y up, with normals and the
// spec's texture coordinates. `segments` is the number of divisions around the Y axis.
[[nodiscard]] MeshData box_mesh(Vec3 size);
[[nodiscard]] MeshData sphere_mesh(float radius, int segments = 48, int rings = 24);
[[nodiscard]] MeshData cylinder_mesh(float radius, float height, bool side, bool top, bool bottom,
                                     int segments = 48);
[[nodiscard]] MeshData cone_mesh(float bottom_radius, float height, bool side, bool bottom,
                                 int segments = 48);

}  // namespace hanim::render
