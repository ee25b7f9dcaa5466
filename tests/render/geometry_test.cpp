// CPU geometry: triangulation, face sets (normals, creaseAngle, colours, winding), primitives,
// bounds. No GL.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hanim/render/bounds.hpp"
#include "hanim/render/mesh.hpp"

namespace hanim::render {
namespace {

constexpr float kPi = 3.14159265f;

double signed_area_xy(const std::vector<Vec3>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 u = p[i], v = p[(i + 1) % p.size()];
    a += double(u.x) * v.y - double(v.x) * u.y;
  }
  return a / 2;
}

double triangle_area_xy(Vec3 a, Vec3 b, Vec3 c) {
  return ((double(b.x) - a.x) * (double(c.y) - a.y) - (double(c.x) - a.x) * (double(b.y) - a.y)) /
         2;
}

// Triangulates `poly` (in the z = 0 plane) and checks count, winding and total area.
void check_triangulation(const std::vector<Vec3>& poly) {
  const std::vector<std::uint32_t> tris = triangulate_polygon(poly);
  ASSERT_EQ(tris.size(), (poly.size() - 2) * 3);
  const double area = signed_area_xy(poly);
  double sum = 0;
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    const double a = triangle_area_xy(poly[tris[t]], poly[tris[t + 1]], poly[tris[t + 2]]);
    // Every triangle winds like the polygon (a sliver may be flat, never reversed).
    EXPECT_GE(a * (area > 0 ? 1 : -1), -1e-9) << "triangle " << t / 3 << " is reversed";
    sum += a;
  }
  EXPECT_NEAR(sum, area, 1e-6 * std::fabs(area) + 1e-9);
}

TEST(Triangulate, ConvexQuadAndTriangle) {
  check_triangulation({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  EXPECT_EQ(triangulate_polygon(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).size(), 3u);
  EXPECT_TRUE(triangulate_polygon(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}}).empty());
}

TEST(Triangulate, ConcaveLShape) {
  // An L of area 3: a fan from vertex 0 would cover the notch.
  const std::vector<Vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  EXPECT_NEAR(signed_area_xy(l), 3.0, 1e-9);
  check_triangulation(l);
}

TEST(Triangulate, ConcaveArrowStartingAtReflexVertex) {
  // Starts at the reflex vertex, where a fan is wrong from the first triangle.
  const std::vector<Vec3> arrow = {{1, 1, 0}, {0, 0, 0}, {1, 3, 0}, {2, 0, 0}};
  EXPECT_NEAR(signed_area_xy(arrow), -2.0, 1e-9);  // clockwise as written
  check_triangulation(arrow);
}

TEST(Triangulate, StarAndComb) {
  std::vector<Vec3> star;
  for (int i = 0; i < 10; ++i) {
    const float r = i % 2 ? 0.4f : 1.0f, a = 2 * kPi * i / 10;
    star.push_back({r * std::cos(a), r * std::sin(a), 0});
  }
  check_triangulation(star);
  std::vector<Vec3> comb = {{0, 0, 0}, {9, 0, 0}, {9, 3, 0}};
  for (int t = 4; t >= 0; --t) {
    comb.push_back({2.0f * t + 1, 3, 0});
    comb.push_back({2.0f * t + 0.5f, 1, 0});
    comb.push_back({2.0f * t, 3, 0});
  }
  check_triangulation(comb);
}

TEST(Triangulate, CollinearAndDuplicatePointsKeepTheCount) {
  check_triangulation(
      {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 2, 0}, {1, 2, 0}, {0, 2, 0}});
  // All points on a line: no area, but still n - 2 triangles and no hang.
  EXPECT_EQ(
      triangulate_polygon(std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}).size(),
      6u);
}

TEST(Triangulate, TiltedPlaneIn3D) {
  // The L shape rotated out of every coordinate plane: triangulated in its own plane.
  const std::vector<Vec3> flat = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const Quat q = quat_from_axis_angle({1, 2, 3}, 1.1f);
  std::vector<Vec3> tilted;
  for (Vec3 p : flat) tilted.push_back(rotate(q, p));
  const std::vector<std::uint32_t> tris = triangulate_polygon(tilted);
  ASSERT_EQ(tris.size(), 12u);
  const Vec3 n = normalize(polygon_normal(tilted));
  float area = 0;
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    const Vec3 c =
        cross(tilted[tris[t + 1]] - tilted[tris[t]], tilted[tris[t + 2]] - tilted[tris[t]]);
    EXPECT_GE(dot(c, n), -1e-5f);
    area += length(c) / 2;
  }
  EXPECT_NEAR(area, 3.0f, 1e-4f);
}

TEST(PolygonNormal, DirectionAndArea) {
  const Vec3 n = polygon_normal(std::vector<Vec3>{{0, 0, 0}, {2, 0, 0}, {2, 3, 0}, {0, 3, 0}});
  EXPECT_FLOAT_EQ(n.z, 12.0f);  // twice the area, +Z for counterclockwise
  EXPECT_FLOAT_EQ(n.x, 0.0f);
  EXPECT_FLOAT_EQ(n.y, 0.0f);
}

// A unit cube as 6 quads, counterclockwise seen from outside.
FaceSetInput cube(std::vector<vrml::Vec3f>& coords, std::vector<std::int32_t>& index) {
  coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  index = {0, 3, 2, 1, -1, 4, 5, 6, 7, -1, 0, 1, 5, 4, -1,
           2, 3, 7, 6, -1, 1, 2, 6, 5, -1, 0, 4, 7, 3, -1};
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  return in;
}

TEST(FaceSet, FlatCubeHasAVertexPerFaceCorner) {
  std::vector<vrml::Vec3f> c;
  std::vector<std::int32_t> i;
  FaceSetInput in = cube(c, i);
  in.crease_angle = 0;
  const MeshData m = build_face_set(in);
  EXPECT_EQ(m.triangle_count(), 12u);
  EXPECT_EQ(m.positions.size(), 24u);  // normals differ per face: no sharing across faces
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
               d = m.positions[m.indices[t + 2]];
    const Vec3 face = normalize(cross(b - a, d - a));
    const Vec3 centre = (a + b + d) * (1.0f / 3) - Vec3{0.5f, 0.5f, 0.5f};
    EXPECT_GT(dot(face, centre), 0) << "triangle " << t / 3 << " faces inward";
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(dot(m.normals[m.indices[t + k]], face), 1.0f, 1e-5f);
  }
  EXPECT_EQ(m.bounds.min, (Vec3{0, 0, 0}));
  EXPECT_EQ(m.bounds.max, (Vec3{1, 1, 1}));
}

TEST(FaceSet, CreaseAngleAboveNinetyDegreesSmoothsTheCube) {
  std::vector<vrml::Vec3f> c;
  std::vector<std::int32_t> i;
  FaceSetInput in = cube(c, i);
  in.crease_angle = 1.6f;  // > 90 degrees: the cube's edges are smoothed
  const MeshData m = build_face_set(in);
  EXPECT_EQ(m.positions.size(), 8u);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3 diagonal = normalize(m.positions[v] - Vec3{0.5f, 0.5f, 0.5f});
    EXPECT_NEAR(dot(m.normals[v], diagonal), 1.0f, 1e-5f);
  }
  in.crease_angle = 1.5f;  // just under 90 degrees: flat again
  EXPECT_EQ(build_face_set(in).positions.size(), 24u);
}

TEST(FaceSet, CreaseAngleSplitsOnlySharpEdges) {
  // A strip of three quads folded by 20 and 60 degrees: a crease of 30 degrees smooths the first
  // fold and keeps the second sharp.
  std::vector<vrml::Vec3f> coords;
  const float fold1 = 20 * kPi / 180, fold2 = 60 * kPi / 180;
  const float xs[4] = {0, 1, 1 + std::cos(fold1), 1 + std::cos(fold1) + std::cos(fold1 + fold2)};
  const float zs[4] = {0, 0, std::sin(fold1), std::sin(fold1) + std::sin(fold1 + fold2)};
  for (int k = 0; k < 4; ++k) {
    coords.push_back({xs[k], 0, zs[k]});
    coords.push_back({xs[k], 1, zs[k]});
  }
  std::vector<std::int32_t> index = {0, 2, 3, 1, -1, 2, 4, 5, 3, -1, 4, 6, 7, 5, -1};
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.crease_angle = 30 * kPi / 180;
  const MeshData m = build_face_set(in);
  // 8 coordinates; the 60-degree fold's two coordinates get two vertices each.
  EXPECT_EQ(m.positions.size(), 10u);
  // At the 20-degree fold the shared normal is halfway between the two faces.
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (std::fabs(m.positions[v].x - 1) < 1e-6f) {
      const float tilt = std::atan2(-m.normals[v].x, m.normals[v].z);
      EXPECT_NEAR(tilt, fold1 / 2, 1e-4f);
    }
}

TEST(FaceSet, ClockwiseFacesAreTurnedAround) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}};  // clockwise from +Z
  std::vector<std::int32_t> index = {0, 1, 2, -1};
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.ccw = false;
  const MeshData m = build_face_set(in);
  ASSERT_EQ(m.indices.size(), 3u);
  const Vec3 a = m.positions[m.indices[0]], b = m.positions[m.indices[1]],
             c = m.positions[m.indices[2]];
  EXPECT_GT(cross(b - a, c - a).z, 0);  // counterclockwise from the front (+Z) now
  EXPECT_NEAR(m.normals[0].z, 1.0f, 1e-6f);
}

TEST(FaceSet, ConcaveFaceWithConvexFalse) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0},
                                     {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  std::vector<std::int32_t> index = {0, 1, 2, 3, 4, 5};  // no final -1: still a face
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.convex = false;
  const MeshData m = build_face_set(in);
  ASSERT_EQ(m.triangle_count(), 4u);
  double area = 0;
  for (std::size_t t = 0; t < m.indices.size(); t += 3)
    area += triangle_area_xy(m.positions[m.indices[t]], m.positions[m.indices[t + 1]],
                             m.positions[m.indices[t + 2]]);
  EXPECT_NEAR(area, 3.0, 1e-6);
}

TEST(FaceSet, PerFaceAndPerVertexColours) {
  std::vector<vrml::Vec3f> c;
  std::vector<std::int32_t> i;
  FaceSetInput in = cube(c, i);
  std::vector<vrml::Color> colors = {{1, 0, 0}, {0, 1, 0}};
  std::vector<std::int32_t> color_index = {0, 1, 0, 1, 0, 1};
  in.colors = colors;
  in.color_index = color_index;
  in.color_per_vertex = false;
  in.crease_angle = 3.2f;  // smooth normals, but colour still splits faces of different colour
  MeshData m = build_face_set(in);
  ASSERT_EQ(m.colors.size(), m.positions.size());
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const vrml::Color want = colors[color_index[t / 6]];  // 2 triangles per face
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.colors[m.indices[t + k]], want);
  }
  // Per vertex, by coordIndex: one vertex per coordinate with a smooth crease.
  std::vector<vrml::Color> eight(8, {0, 0, 1});
  eight[6] = {1, 1, 1};
  in.colors = eight;
  in.color_index = {};
  in.color_per_vertex = true;
  m = build_face_set(in);
  EXPECT_EQ(m.positions.size(), 8u);
  for (std::size_t v = 0; v < 8; ++v) {
    const bool corner = m.positions[v] == Vec3{1, 1, 1};
    EXPECT_EQ(m.colors[v], (corner ? vrml::Color{1, 1, 1} : vrml::Color{0, 0, 1}));
  }
}

TEST(FaceSet, GivenNormalsPerFace) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::int32_t> index = {0, 1, 2, 3, -1};
  std::vector<vrml::Vec3f> normals = {{0, 0, 2}};  // normalised when used
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.normals = normals;
  in.normal_per_vertex = false;
  const MeshData m = build_face_set(in);
  EXPECT_EQ(m.positions.size(), 4u);
  for (const Vec3& n : m.normals) EXPECT_EQ(n, (Vec3{0, 0, 1}));
}

TEST(FaceSet, BadIndicesAreSkippedAndCounted) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  std::vector<std::int32_t> index = {0, 1, 2, -1, 0, 1, 7, -1, 0, 1, -1, 2, 1, 0};
  std::vector<vrml::Color> colors = {{1, 0, 0}};
  std::vector<std::int32_t> color_index = {0, 5, 0, 0};
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.colors = colors;
  in.color_index = color_index;
  in.color_per_vertex = false;
  MeshIssues issues;
  const MeshData m = build_face_set(in, &issues);
  EXPECT_EQ(m.triangle_count(), 2u);  // faces 0 and 3
  EXPECT_EQ(issues.bad_faces, 2u);    // index 7, and a face of 2 vertices
  EXPECT_EQ(issues.bad_indices, 0u);  // face 3's colour index 0 is fine; face 1 was skipped
}

TEST(FaceSet, DefaultTextureCoordinatesFollowTheBoundingBox) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {4, 0, 0}, {4, 2, 0}, {0, 2, 0}};
  std::vector<std::int32_t> index = {0, 1, 2, 3, -1};
  FaceSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.generate_texcoords = true;
  const MeshData m = build_face_set(in);
  ASSERT_EQ(m.texcoords.size(), m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    // S along X (the longest side), T along Y scaled by the same length.
    EXPECT_FLOAT_EQ(m.texcoords[v].x, m.positions[v].x / 4);
    EXPECT_FLOAT_EQ(m.texcoords[v].y, m.positions[v].y / 4);
  }
}

TEST(LineSet, PolylinesBecomeSegments) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::int32_t> index = {0, 1, 2, -1, 2, 3};
  std::vector<vrml::Color> colors = {{1, 0, 0}, {0, 1, 0}};
  LineSetInput in;
  in.coords = coords;
  in.coord_index = index;
  in.colors = colors;
  in.color_per_vertex = false;
  const MeshData m = build_line_set(in);
  EXPECT_EQ(m.primitive, Primitive::Lines);
  EXPECT_EQ(m.indices.size(), 6u);  // 2 + 1 segments
  ASSERT_EQ(m.colors.size(), m.positions.size());
  EXPECT_EQ(m.colors.front(), (vrml::Color{1, 0, 0}));
  EXPECT_EQ(m.colors.back(), (vrml::Color{0, 1, 0}));
}

TEST(PointSet, OnePointPerCoordinate) {
  std::vector<vrml::Vec3f> coords = {{0, 0, 0}, {1, 2, 3}};
  const MeshData m = build_point_set(coords, {});
  EXPECT_EQ(m.primitive, Primitive::Points);
  EXPECT_EQ(m.indices.size(), 2u);
  EXPECT_TRUE(m.colors.empty());
  EXPECT_EQ(m.bounds.max, (Vec3{1, 2, 3}));
}

// Every triangle of a closed primitive faces away from its centre, and normals are unit.
void check_outward(const MeshData& m) {
  ASSERT_FALSE(m.indices.empty());
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    const Vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
               c = m.positions[m.indices[t + 2]];
    const Vec3 n = cross(b - a, c - a);
    if (length(n) < 1e-9f) continue;  // the sphere's poles
    EXPECT_GT(dot(n, (a + b + c) * (1.0f / 3)), 0) << "triangle " << t / 3;
  }
  for (const Vec3& n : m.normals) EXPECT_NEAR(length(n), 1.0f, 1e-4f);
}

TEST(Primitives, BoxSphereCylinderCone) {
  const MeshData box = box_mesh({2, 4, 6});
  EXPECT_EQ(box.triangle_count(), 12u);
  EXPECT_EQ(box.positions.size(), 24u);
  EXPECT_EQ(box.bounds.min, (Vec3{-1, -2, -3}));
  EXPECT_EQ(box.bounds.max, (Vec3{1, 2, 3}));
  check_outward(box);
  const MeshData sphere = sphere_mesh(2, 16, 8);
  check_outward(sphere);
  for (std::size_t v = 0; v < sphere.positions.size(); ++v) {
    EXPECT_NEAR(length(sphere.positions[v]), 2.0f, 1e-5f);
    EXPECT_NEAR(dot(normalize(sphere.positions[v]), sphere.normals[v]), 1.0f, 1e-5f);
  }
  check_outward(cylinder_mesh(1, 2, true, true, true, 12));
  EXPECT_EQ(cylinder_mesh(1, 2, true, false, false, 12).triangle_count(), 24u);
  EXPECT_TRUE(cylinder_mesh(1, 2, false, false, false).indices.empty());
  const MeshData cone = cone_mesh(1, 2, true, true, 12);
  check_outward(cone);
  EXPECT_FLOAT_EQ(cone.bounds.max.y, 1.0f);
  EXPECT_FLOAT_EQ(cone.bounds.min.y, -1.0f);
}

TEST(Bounds, EmptyAddAndTransform) {
  Bounds b;
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.size(), (Vec3{}));
  b.add(Vec3{1, 2, 3});
  EXPECT_FALSE(b.empty());
  b.add(Vec3{-1, 0, 5});
  b.add(Vec3{NAN, 0, 0});  // ignored
  EXPECT_EQ(b.min, (Vec3{-1, 0, 3}));
  EXPECT_EQ(b.max, (Vec3{1, 2, 5}));
  EXPECT_EQ(b.center(), (Vec3{0, 1, 4}));
  // A quarter turn about Y maps x to -z and z to x.
  const Bounds t = transform_bounds(b, rigid(quat_from_axis_angle({0, 1, 0}, kPi / 2), {10, 0, 0}));
  EXPECT_NEAR(t.min.x, 13, 1e-5f);
  EXPECT_NEAR(t.max.x, 15, 1e-5f);
  EXPECT_NEAR(t.min.z, -1, 1e-5f);
  EXPECT_NEAR(t.max.z, 1, 1e-5f);
  EXPECT_TRUE(transform_bounds(Bounds{}, Mat4{}).empty());
}

}  // namespace
}  // namespace hanim::render
