// ElevationGrid and Extrusion meshes (elevation_extrusion.hpp): counts, normals, creaseAngle,
// colours, texture coordinates, the spine-aligned cross-section planes, caps, scale and
// orientation, and bad input. No GL.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hanim/render/elevation_extrusion.hpp"
#include "render_test_util.hpp"

namespace hanim::render {
namespace {

constexpr float kPi = 3.14159265f;

bool near3(Vec3 a, Vec3 b, float eps = 1e-5f) {
  return std::fabs(a.x - b.x) <= eps && std::fabs(a.y - b.y) <= eps && std::fabs(a.z - b.z) <= eps;
}

std::string str(Vec3 v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

// Indices of the vertices at `p`.
std::vector<std::size_t> vertices_at(const MeshData& m, Vec3 p) {
  std::vector<std::size_t> out;
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (near3(m.positions[v], p)) out.push_back(v);
  return out;
}

Vec3 triangle_normal(const MeshData& m, std::size_t t) {
  const Vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
             c = m.positions[m.indices[3 * t + 2]];
  return cross(b - a, c - a);
}

bool has_code(const GeometryResult& r, GeometryIssue code) {
  for (const GeometryDiagnostic& d : r.diagnostics)
    if (d.code == code) return true;
  return false;
}

ElevationGridInput grid(std::int32_t nx, std::int32_t nz, const std::vector<float>& height) {
  ElevationGridInput in;
  in.x_dimension = nx;
  in.z_dimension = nz;
  in.height = height;
  return in;
}

// ---------------------------------------------------------------- ElevationGrid

TEST(ElevationGrid, FlatGridCountsNormalsAndDefaultTexcoords) {
  const std::vector<float> h(12, 0.0f);
  ElevationGridInput in = grid(4, 3, h);
  in.x_spacing = 0.5f;
  in.z_spacing = 2;
  GeometryResult r = build_elevation_grid(in);
  EXPECT_TRUE(r.diagnostics.empty());
  const MeshData& m = r.mesh;
  EXPECT_EQ(m.positions.size(), 12u);         // smooth and flat: one vertex per grid point
  EXPECT_EQ(m.triangle_count(), 3u * 2 * 2);  // two triangles per cell
  for (Vec3 n : m.normals) EXPECT_TRUE(near3(n, {0, 1, 0})) << str(n);
  for (std::size_t t = 0; t < m.triangle_count(); ++t)
    EXPECT_GT(triangle_normal(m, t).y, 0) << "triangle " << t << " faces down";
  EXPECT_TRUE(near3(m.bounds.min, {0, 0, 0}));
  EXPECT_TRUE(near3(m.bounds.max, {1.5f, 0, 4}));
  ASSERT_EQ(m.texcoords.size(), m.positions.size());
  // (0, 0) at the first vertex, s along +X, t along +Z, (1, 1) at the last.
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_NEAR(m.texcoords[v].x, m.positions[v].x / 1.5f, 1e-6f);
    EXPECT_NEAR(m.texcoords[v].y, m.positions[v].z / 4.0f, 1e-6f);
  }
  EXPECT_TRUE(m.solid);
}

TEST(ElevationGrid, ClockwiseFacesDownAndSolidIsKept) {
  const std::vector<float> h(4, 0.0f);
  ElevationGridInput in = grid(2, 2, h);
  in.ccw = false;
  in.solid = false;
  GeometryResult r = build_elevation_grid(in);
  ASSERT_EQ(r.mesh.triangle_count(), 2u);
  for (Vec3 n : r.mesh.normals) EXPECT_TRUE(near3(n, {0, -1, 0})) << str(n);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_LT(triangle_normal(r.mesh, t).y, 0);
  EXPECT_FALSE(r.mesh.solid);
}

TEST(ElevationGrid, CreaseAngleSplitsARidgeOnlyAboveIt) {
  // Two cells meeting at a ridge along x = 1; their normals are 90 degrees apart.
  const std::vector<float> h = {0, 1, 0, 0, 1, 0};
  ElevationGridInput in = grid(3, 2, h);
  in.crease_angle = 1.0f;  // under 90 degrees: faceted
  GeometryResult faceted = build_elevation_grid(in);
  EXPECT_EQ(faceted.mesh.positions.size(), 8u);
  const std::vector<std::size_t> ridge = vertices_at(faceted.mesh, {1, 1, 0});
  ASSERT_EQ(ridge.size(), 2u);
  const float s = std::sqrt(0.5f);
  for (std::size_t v : ridge) {
    const Vec3 n = faceted.mesh.normals[v];
    EXPECT_TRUE(near3(n, {-s, s, 0}) || near3(n, {s, s, 0})) << str(n);
  }
  in.crease_angle = 2.0f;  // over 90 degrees: smooth
  GeometryResult smooth = build_elevation_grid(in);
  EXPECT_EQ(smooth.mesh.positions.size(), 6u);
  const std::vector<std::size_t> top = vertices_at(smooth.mesh, {1, 1, 0});
  ASSERT_EQ(top.size(), 1u);
  EXPECT_TRUE(near3(smooth.mesh.normals[top[0]], {0, 1, 0})) << str(smooth.mesh.normals[top[0]]);
  // The outer edges keep their cell's normal either way.
  const std::vector<std::size_t> edge = vertices_at(smooth.mesh, {0, 0, 0});
  ASSERT_EQ(edge.size(), 1u);
  EXPECT_TRUE(near3(smooth.mesh.normals[edge[0]], {-s, s, 0}));
}

TEST(ElevationGrid, ColoursPerVertexAndPerQuad) {
  const std::vector<float> h(6, 0.0f);
  const std::vector<vrml::Color> per_vertex = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1},
                                               {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};
  ElevationGridInput in = grid(3, 2, h);
  in.colors = per_vertex;
  GeometryResult v = build_elevation_grid(in);
  EXPECT_TRUE(v.diagnostics.empty());
  ASSERT_EQ(v.mesh.colors.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) {
    const std::vector<std::size_t> at = vertices_at(v.mesh, {float(k % 3), 0, float(k / 3)});
    ASSERT_EQ(at.size(), 1u);
    EXPECT_EQ(v.mesh.colors[at[0]].r, per_vertex[k].r);
    EXPECT_EQ(v.mesh.colors[at[0]].b, per_vertex[k].b);
  }
  const std::vector<vrml::Color> per_quad = {{1, 0, 0}, {0, 0, 1}};
  in.colors = per_quad;
  in.color_per_vertex = false;
  GeometryResult q = build_elevation_grid(in);
  EXPECT_TRUE(q.diagnostics.empty());
  // The middle column is split: each quad colours its own corners.
  EXPECT_EQ(q.mesh.positions.size(), 8u);
  for (std::size_t t = 0; t < q.mesh.triangle_count(); ++t) {
    float cx = 0;
    for (int c = 0; c < 3; ++c) cx += q.mesh.positions[q.mesh.indices[3 * t + c]].x / 3;
    const vrml::Color want = cx < 1 ? per_quad[0] : per_quad[1];
    for (int c = 0; c < 3; ++c) {
      const vrml::Color got = q.mesh.colors[q.mesh.indices[3 * t + c]];
      EXPECT_EQ(got.r, want.r);
      EXPECT_EQ(got.b, want.b);
    }
  }
}

TEST(ElevationGrid, GivenNormalsPerVertexAndPerQuad) {
  const std::vector<float> h(6, 0.0f);
  const std::vector<vrml::Vec3f> quad_normals = {{1, 1, 0}, {-1, 1, 0}};
  ElevationGridInput in = grid(3, 2, h);
  in.normals = quad_normals;
  in.normal_per_vertex = false;
  GeometryResult r = build_elevation_grid(in);
  const float s = std::sqrt(0.5f);
  ASSERT_EQ(r.mesh.triangle_count(), 4u);
  for (std::size_t t = 0; t < r.mesh.triangle_count(); ++t) {
    float cx = 0;
    for (int c = 0; c < 3; ++c) cx += r.mesh.positions[r.mesh.indices[3 * t + c]].x / 3;
    const Vec3 want = cx < 1 ? Vec3{s, s, 0} : Vec3{-s, s, 0};  // quad 0, then quad 1
    for (int c = 0; c < 3; ++c) {
      const Vec3 n = r.mesh.normals[r.mesh.indices[3 * t + c]];
      EXPECT_TRUE(near3(n, want)) << "triangle " << t << " " << str(n);
    }
  }
  const std::vector<vrml::Vec3f> vertex_normals(6, vrml::Vec3f{0, 0, 1});
  in.normals = vertex_normals;
  in.normal_per_vertex = true;
  GeometryResult v = build_elevation_grid(in);
  EXPECT_EQ(v.mesh.positions.size(), 6u);
  for (Vec3 n : v.mesh.normals) EXPECT_TRUE(near3(n, {0, 0, 1}));
}

TEST(ElevationGrid, GivenTexcoordsReplaceTheDefault) {
  const std::vector<float> h(4, 0.0f);
  const std::vector<vrml::Vec2f> tc = {{0.5f, 0.5f}, {0.6f, 0.5f}, {0.5f, 0.7f}, {0.6f, 0.7f}};
  ElevationGridInput in = grid(2, 2, h);
  in.texcoords = tc;
  GeometryResult r = build_elevation_grid(in);
  const std::vector<std::size_t> last = vertices_at(r.mesh, {1, 0, 1});
  ASSERT_EQ(last.size(), 1u);
  EXPECT_FLOAT_EQ(r.mesh.texcoords[last[0]].x, 0.6f);
  EXPECT_FLOAT_EQ(r.mesh.texcoords[last[0]].y, 0.7f);
}

TEST(ElevationGrid, BadInputWarnsAndDrawsWhatIsComplete) {
  // 7 heights for 3 x 3: two complete rows.
  std::vector<float> h(7, 0.0f);
  GeometryResult r = build_elevation_grid(grid(3, 3, h));
  EXPECT_TRUE(has_code(r, GeometryIssue::HeightCountMismatch));
  EXPECT_EQ(r.mesh.triangle_count(), 4u);
  EXPECT_NEAR(r.mesh.bounds.max.z, 1, 1e-6);
  // Default texture t still spans the declared grid: the drawn rows reach t = 0.5.
  for (const vrml::Vec2f& t : r.mesh.texcoords) EXPECT_LE(t.y, 0.5f + 1e-6f);
  // Under two rows: nothing.
  h.assign(5, 0.0f);
  r = build_elevation_grid(grid(3, 3, h));
  EXPECT_TRUE(has_code(r, GeometryIssue::HeightCountMismatch));
  EXPECT_TRUE(r.mesh.indices.empty());
  // Too many heights: the extra ones ignored.
  h.assign(10, 0.0f);
  r = build_elevation_grid(grid(3, 3, h));
  EXPECT_TRUE(has_code(r, GeometryIssue::HeightCountMismatch));
  EXPECT_EQ(r.mesh.triangle_count(), 8u);
  // Dimensions under 2, and negative ones.
  for (auto [x, z] : {std::pair{1, 5}, {5, 1}, {0, 0}, {-3, 4}}) {
    h.assign(5, 0.0f);
    r = build_elevation_grid(grid(x, z, h));
    EXPECT_TRUE(has_code(r, GeometryIssue::BadDimensions)) << x << " x " << z;
    EXPECT_TRUE(r.mesh.indices.empty());
  }
  // A huge declared grid with few heights: no allocation for the declared size.
  h.assign(4, 0.0f);
  r = build_elevation_grid(grid(2'000'000'000, 2'000'000'000, h));
  EXPECT_TRUE(has_code(r, GeometryIssue::HeightCountMismatch));
  EXPECT_TRUE(r.mesh.indices.empty());
  // Short colours: a warning, the rest white.
  const std::vector<vrml::Color> two = {{1, 0, 0}, {0, 1, 0}};
  h.assign(9, 0.0f);
  ElevationGridInput in = grid(3, 3, h);
  in.colors = two;
  r = build_elevation_grid(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::ShortAttribute));
  EXPECT_EQ(r.mesh.triangle_count(), 8u);
}

TEST(ElevationGrid, OverBudgetDrawsTheRowsThatFit) {
  const std::vector<float> h(5 * 10, 0.0f);
  ElevationGridInput in = grid(5, 10, h);
  in.max_vertices = 23;  // 4 rows of 5
  GeometryResult r = build_elevation_grid(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::OverBudget));
  EXPECT_EQ(r.mesh.positions.size(), 20u);
  EXPECT_EQ(r.mesh.triangle_count(), 4u * 3 * 2);
  in.max_vertices = 9;  // not two rows
  r = build_elevation_grid(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::OverBudget));
  EXPECT_TRUE(r.mesh.indices.empty());
}

// The direct grid builder against the same grid written out as an IndexedFaceSet of one quad
// per cell: triangle by triangle the same corners, normals, colours and texture coordinates.
void expect_same_as_face_set(const ElevationGridInput& in, const char* what) {
  SCOPED_TRACE(what);
  const std::size_t nx = in.x_dimension, nz = in.z_dimension;
  std::vector<vrml::Vec3f> coords;
  std::vector<vrml::Vec2f> tex;
  for (std::size_t j = 0; j < nz; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      coords.push_back({i * in.x_spacing, in.height[j * nx + i], j * in.z_spacing});
      tex.push_back({float(i) / float(nx - 1), float(j) / float(nz - 1)});
    }
  std::vector<std::int32_t> index;
  for (std::size_t j = 0; j + 1 < nz; ++j)
    for (std::size_t i = 0; i + 1 < nx; ++i) {
      const auto a = std::int32_t(j * nx + i), row = std::int32_t(nx);
      index.insert(index.end(), {a, a + row, a + row + 1, a + 1, -1});
    }
  FaceSetInput f;
  f.coords = coords;
  f.coord_index = index;
  f.colors = in.colors;
  f.color_per_vertex = in.color_per_vertex;
  f.normals = in.normals;
  f.normal_per_vertex = in.normal_per_vertex;
  f.texcoords = tex;
  f.ccw = in.ccw;
  f.crease_angle = in.crease_angle;
  const MeshData want = build_face_set(f);
  const MeshData got = build_elevation_grid(in).mesh;
  ASSERT_EQ(got.triangle_count(), want.triangle_count());
  EXPECT_EQ(got.positions.size(), want.positions.size());
  EXPECT_EQ(got.colors.empty(), want.colors.empty());
  for (std::size_t c = 0; c < got.indices.size(); ++c) {
    const std::uint32_t g = got.indices[c], w = want.indices[c];
    ASSERT_TRUE(near3(got.positions[g], want.positions[w], 0)) << "corner " << c;
    ASSERT_TRUE(near3(got.normals[g], want.normals[w], 1e-5f))
        << "corner " << c << " " << str(got.normals[g]) << " vs " << str(want.normals[w]);
    ASSERT_EQ(got.texcoords[g].x, want.texcoords[w].x);
    ASSERT_EQ(got.texcoords[g].y, want.texcoords[w].y);
    if (!got.colors.empty()) {
      ASSERT_EQ(got.colors[g].r, want.colors[w].r) << "corner " << c;
      ASSERT_EQ(got.colors[g].g, want.colors[w].g) << "corner " << c;
    }
  }
}

TEST(ElevationGrid, SameMeshAsTheEquivalentFaceSet) {
  const std::size_t n = 7;
  std::vector<float> h;
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < n; ++i)
      h.push_back(std::sin(float(i) * 1.3f) * std::cos(float(j) * 0.9f) + (i == 3 ? 1.5f : 0));
  std::vector<vrml::Color> per_vertex, per_quad;
  for (std::size_t k = 0; k < n * n; ++k)
    per_vertex.push_back({float(k % 3) / 2, float(k % 5) / 4, 0});
  for (std::size_t k = 0; k < (n - 1) * (n - 1); ++k) per_quad.push_back({float(k % 2), 0, 1});
  std::vector<vrml::Vec3f> quad_normals((n - 1) * (n - 1), vrml::Vec3f{0.2f, 1, 0.1f});
  ElevationGridInput in = grid(n, n, h);
  in.x_spacing = 0.7f;
  in.z_spacing = 1.1f;
  for (float crease : {0.0f, 0.5f, 1.2f, 3.0f}) {
    in.crease_angle = crease;
    expect_same_as_face_set(in, ("crease " + std::to_string(crease)).c_str());
  }
  in.crease_angle = 0.8f;
  in.ccw = false;
  expect_same_as_face_set(in, "ccw FALSE");
  in.ccw = true;
  in.colors = per_vertex;
  expect_same_as_face_set(in, "colour per vertex");
  in.colors = per_quad;
  in.color_per_vertex = false;
  expect_same_as_face_set(in, "colour per quad");
  in.normals = quad_normals;
  in.normal_per_vertex = false;
  expect_same_as_face_set(in, "normal per quad");
}

// ---------------------------------------------------------------- spine frames

void expect_frame(const SpineFrame& f, Vec3 x, Vec3 y, Vec3 z, const char* what) {
  EXPECT_TRUE(near3(f.x, x)) << what << " X " << str(f.x) << " want " << str(x);
  EXPECT_TRUE(near3(f.y, y)) << what << " Y " << str(f.y) << " want " << str(y);
  EXPECT_TRUE(near3(f.z, z)) << what << " Z " << str(f.z) << " want " << str(z);
}

TEST(SpineFrames, StraightSpinesRotatePlusYOntoTheSpine) {
  const std::vector<vrml::Vec3f> up = {{0, 0, 0}, {0, 1, 0}, {0, 3, 0}};
  for (const SpineFrame& f : spine_frames(up))
    expect_frame(f, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, "up");
  // Along +X: a quarter turn about -Z, so Z stays (0, 0, 1).
  const std::vector<vrml::Vec3f> along_x = {{0, 0, 0}, {2, 0, 0}};
  for (const SpineFrame& f : spine_frames(along_x))
    expect_frame(f, {0, -1, 0}, {1, 0, 0}, {0, 0, 1}, "x");
  // Along +Z: a quarter turn about +X, so Z becomes (0, -1, 0).
  const std::vector<vrml::Vec3f> along_z = {{0, 0, 0}, {0, 0, 1}};
  for (const SpineFrame& f : spine_frames(along_z))
    expect_frame(f, {1, 0, 0}, {0, 0, 1}, {0, -1, 0}, "z");
  // Down -Y: a half turn about X.
  const std::vector<vrml::Vec3f> down = {{0, 0, 0}, {0, -1, 0}};
  for (const SpineFrame& f : spine_frames(down))
    expect_frame(f, {1, 0, 0}, {0, -1, 0}, {0, 0, -1}, "down");
}

TEST(SpineFrames, BentSpineUsesTheCrossProductAndTheEndsCopyTheirNeighbour) {
  const std::vector<vrml::Vec3f> bent = {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<SpineFrame> f = spine_frames(bent);
  ASSERT_EQ(f.size(), 3u);
  // Z at the bend: (next - this) x (previous - this) = (1,0,0) x (0,-1,0) = (0,0,-1).
  const float s = std::sqrt(0.5f);
  expect_frame(f[0], {-1, 0, 0}, {0, 1, 0}, {0, 0, -1}, "first");
  expect_frame(f[1], {-s, s, 0}, {s, s, 0}, {0, 0, -1}, "bend");
  expect_frame(f[2], {0, 1, 0}, {1, 0, 0}, {0, 0, -1}, "last");
}

TEST(SpineFrames, ClosedSpineWrapsItsTangents) {
  // A circle in the XZ plane, first point repeated at the end.
  std::vector<vrml::Vec3f> circle;
  const int k = 8;
  for (int i = 0; i <= k; ++i) {
    const float a = 2 * kPi * float(i % k) / k;
    circle.push_back({std::cos(a), 0, std::sin(a)});
  }
  const std::vector<SpineFrame> f = spine_frames(circle);
  ASSERT_EQ(f.size(), circle.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 p{circle[i].x, circle[i].y, circle[i].z};
    // Y is the tangent (square to the radius) at every point, the first included: a closed
    // spine's first tangent is (second - second to last), not (second - first).
    EXPECT_NEAR(dot(f[i].y, p), 0, 1e-5) << i;
    EXPECT_NEAR(std::fabs(f[i].z.y), 1, 1e-5) << i;  // Z square to the circle's plane
    EXPECT_TRUE(near3(f[i].z, f[0].z)) << i;         // never reversed
  }
  expect_frame(f.back(), f[0].x, f[0].y, f[0].z, "seam");
  EXPECT_TRUE(near3(f[0].y, {0, 0, 1})) << str(f[0].y);
}

TEST(SpineFrames, CollinearStartTakesTheFirstDefinedZ) {
  const std::vector<vrml::Vec3f> spine = {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}, {1, 2, 0}};
  const std::vector<SpineFrame> f = spine_frames(spine);
  ASSERT_EQ(f.size(), 4u);
  for (const SpineFrame& fr : f) EXPECT_TRUE(near3(fr.z, {0, 0, -1})) << str(fr.z);
  expect_frame(f[0], {-1, 0, 0}, {0, 1, 0}, {0, 0, -1}, "first");
}

TEST(SpineFrames, ZigzagZIsFlippedToAgreeWithThePreviousOne) {
  const std::vector<vrml::Vec3f> zigzag = {{0, 0, 0}, {0, 1, 0}, {1, 2, 0}, {0, 3, 0}, {1, 4, 0}};
  const std::vector<SpineFrame> f = spine_frames(zigzag);
  ASSERT_EQ(f.size(), 5u);
  // The raw cross product alternates sign at each turn; flipped, all agree.
  for (const SpineFrame& fr : f) EXPECT_TRUE(near3(fr.z, {0, 0, -1})) << str(fr.z);
  for (const SpineFrame& fr : f) {
    EXPECT_NEAR(dot(fr.x, fr.y), 0, 1e-6);
    EXPECT_TRUE(near3(cross(fr.y, fr.z), fr.x));
  }
}

TEST(SpineFrames, CoincidentPointsShareTheirNeighboursFrame) {
  const std::vector<vrml::Vec3f> spine = {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<SpineFrame> f = spine_frames(spine);
  ASSERT_EQ(f.size(), 5u);
  expect_frame(f[1], f[0].x, f[0].y, f[0].z, "start pair");
  expect_frame(f[3], f[2].x, f[2].y, f[2].z, "bend pair");
  const float s = std::sqrt(0.5f);
  EXPECT_TRUE(near3(f[2].y, {s, s, 0})) << str(f[2].y);
  EXPECT_TRUE(near3(f[0].y, {0, 1, 0})) << str(f[0].y);
}

TEST(SpineFrames, SpinesThatTurnStraightBackStillHaveFrames) {
  // Closed and collinear: there and back again, with a doubled point.
  for (const std::vector<vrml::Vec3f>& spine :
       {std::vector<vrml::Vec3f>{{0, 0, 0}, {0, 1, 0}, {0, 0, 0}},
        std::vector<vrml::Vec3f>{{0, 0, 0}, {0, 0, 0}, {2, 0, 0}, {0, 0, 0}},
        std::vector<vrml::Vec3f>{{0, 0, 0}, {0, 1, 0}, {0, 2, 0}, {0, 1, 0}}}) {
    const std::vector<SpineFrame> f = spine_frames(spine);
    ASSERT_EQ(f.size(), spine.size());
    for (const SpineFrame& fr : f) {
      EXPECT_NEAR(glm::length(fr.x), 1, 1e-5);
      EXPECT_NEAR(glm::length(fr.y), 1, 1e-5);
      EXPECT_NEAR(glm::length(fr.z), 1, 1e-5);
      EXPECT_NEAR(dot(fr.x, fr.z), 0, 1e-5);
    }
  }
}

TEST(SpineFrames, DegenerateSpinesHaveNoFrames) {
  EXPECT_TRUE(spine_frames(std::vector<vrml::Vec3f>{}).empty());
  EXPECT_TRUE(spine_frames(std::vector<vrml::Vec3f>{{1, 2, 3}}).empty());
  EXPECT_TRUE(spine_frames(std::vector<vrml::Vec3f>{{1, 2, 3}, {1, 2, 3}, {1, 2, 3}}).empty());
}

// ---------------------------------------------------------------- Extrusion

const std::vector<vrml::Vec2f> kSquare = {{1, 1}, {1, -1}, {-1, -1}, {-1, 1}, {1, 1}};
const std::vector<vrml::Vec3f> kUp = {{0, 0, 0}, {0, 1, 0}};

ExtrusionInput extrusion(std::span<const vrml::Vec3f> spine, std::span<const vrml::Vec2f> cs) {
  ExtrusionInput in;
  in.spine = spine;
  in.cross_section = cs;
  return in;
}

TEST(Extrusion, DefaultBoxFacesOutward) {
  GeometryResult r = build_extrusion(extrusion(kUp, kSquare));
  EXPECT_TRUE(r.diagnostics.empty());
  const MeshData& m = r.mesh;
  EXPECT_EQ(m.triangle_count(), 4u * 2 + 2 * 2);
  EXPECT_TRUE(near3(m.bounds.min, {-1, 0, -1}));
  EXPECT_TRUE(near3(m.bounds.max, {1, 1, 1}));
  const Vec3 centre{0, 0.5f, 0};
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
               c = m.positions[m.indices[3 * t + 2]];
    const Vec3 mid = (a + b + c) * (1.0f / 3);
    EXPECT_GT(dot(triangle_normal(m, t), mid - centre), 0) << "triangle " << t << " faces in";
    for (int k = 0; k < 3; ++k)
      EXPECT_GT(dot(m.normals[m.indices[3 * t + k]], mid - centre), 0) << "normal of " << t;
  }
  // ccw FALSE turns every face inward.
  ExtrusionInput in = extrusion(kUp, kSquare);
  in.ccw = false;
  GeometryResult cw = build_extrusion(in);
  for (std::size_t t = 0; t < cw.mesh.triangle_count(); ++t) {
    const Vec3 a = cw.mesh.positions[cw.mesh.indices[3 * t]];
    EXPECT_LT(dot(triangle_normal(cw.mesh, t), a - centre), 0.0f + 1e-6f);
  }
}

TEST(Extrusion, TexcoordsFollowCrossSectionAndSpineLength) {
  const std::vector<vrml::Vec3f> spine = {{0, 0, 0}, {0, 1, 0}, {0, 4, 0}};
  ExtrusionInput in = extrusion(spine, kSquare);
  in.begin_cap = in.end_cap = false;
  GeometryResult r = build_extrusion(in);
  const MeshData& m = r.mesh;
  ASSERT_EQ(m.texcoords.size(), m.positions.size());
  // Sides only: corner (1, y, 1) is crossSection point 0 (s = 0) and, on the seam, point 4 (s = 1).
  for (float y : {0.0f, 1.0f, 4.0f}) {
    const std::vector<std::size_t> at = vertices_at(m, {1, y, 1});
    ASSERT_EQ(at.size(), 2u) << y;
    float s0 = m.texcoords[at[0]].x, s1 = m.texcoords[at[1]].x;
    if (s0 > s1) std::swap(s0, s1);
    EXPECT_FLOAT_EQ(s0, 0);
    EXPECT_FLOAT_EQ(s1, 1);
    EXPECT_FLOAT_EQ(m.texcoords[at[0]].y, y / 4);  // by length: the second point at t = 0.25
  }
  // CrossSection point 1, by length a quarter of the way round.
  const std::vector<std::size_t> second = vertices_at(m, {1, 1, -1});
  ASSERT_FALSE(second.empty());
  for (std::size_t v : second) EXPECT_FLOAT_EQ(m.texcoords[v].x, 0.25f);
  // Caps: s from x, t from z over the larger side of the box (here 2 x 2, from -1).
  GeometryResult capped = build_extrusion(extrusion(kUp, kSquare));
  bool found = false;
  for (std::size_t v = 0; v < capped.mesh.positions.size(); ++v)
    if (near3(capped.mesh.positions[v], {-1, 1, 1}) && near3(capped.mesh.normals[v], {0, 1, 0})) {
      EXPECT_FLOAT_EQ(capped.mesh.texcoords[v].x, 0);
      EXPECT_FLOAT_EQ(capped.mesh.texcoords[v].y, 1);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(Extrusion, CylinderLikeIsSmoothUnderCreaseAngleAndFacetedWithout) {
  std::vector<vrml::Vec2f> circle;
  const int k = 16;
  for (int i = 0; i <= k; ++i) {
    const float a = 2 * kPi * float(i % k) / k;
    circle.push_back({std::cos(a), -std::sin(a)});  // counterclockwise seen from +Y
  }
  ExtrusionInput in = extrusion(kUp, circle);
  in.crease_angle = 1.0f;
  GeometryResult r = build_extrusion(in);
  EXPECT_EQ(r.mesh.triangle_count(), std::size_t(2 * k + 2 * (k - 2)));
  // A side vertex's normal is radial, across the crossSection's seam too.
  for (std::size_t v = 0; v < r.mesh.positions.size(); ++v) {
    const Vec3 p = r.mesh.positions[v], n = r.mesh.normals[v];
    if (std::fabs(n.y) > 0.5f) continue;  // a cap vertex
    EXPECT_TRUE(near3(n, normalize(Vec3{p.x, 0, p.z}), 1e-4f)) << str(p) << " " << str(n);
  }
  in.crease_angle = 0;
  GeometryResult flat = build_extrusion(in);
  std::size_t radial = 0;
  for (std::size_t v = 0; v < flat.mesh.positions.size(); ++v) {
    const Vec3 p = flat.mesh.positions[v];
    if (near3(flat.mesh.normals[v], normalize(Vec3{p.x, 0, p.z}), 1e-4f)) ++radial;
  }
  EXPECT_EQ(radial, 0u);  // faceted: each side quad's normal is its middle's, never a corner's
  EXPECT_GT(flat.mesh.positions.size(), r.mesh.positions.size());
}

double cap_area(const MeshData& m, Vec3 facing) {
  double area = 0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3 n = triangle_normal(m, t);
    if (glm::length(n) > 0 && near3(normalize(n), facing, 1e-4f)) area += glm::length(n) / 2;
  }
  return area;
}

TEST(Extrusion, ConcaveCapsAreEarClippedWhenConvexIsFalse) {
  // An L of area 3 (counterclockwise seen from +Y: x right, z toward the viewer is down).
  const std::vector<vrml::Vec2f> l = {{0, 0}, {0, -2}, {-1, -2}, {-1, -1}, {-2, -1}, {-2, 0}};
  ExtrusionInput in = extrusion(kUp, l);
  in.convex = false;
  GeometryResult r = build_extrusion(in);
  // Sides: 5 quads (the L is not closed, so its last edge is open); caps: 4 triangles each.
  EXPECT_EQ(r.mesh.triangle_count(), 5u * 2 + 2 * 4);
  EXPECT_NEAR(cap_area(r.mesh, {0, 1, 0}), 3.0, 1e-5);
  EXPECT_NEAR(cap_area(r.mesh, {0, -1, 0}), 3.0, 1e-5);
  // The same L said to be convex is fanned from its first point; the fan covers the notch
  // twice (once each way), which is what convex TRUE allows.
  in.convex = true;
  GeometryResult fan = build_extrusion(in);
  EXPECT_EQ(fan.mesh.triangle_count(), 5u * 2 + 2 * 4);
  // A convex cap: n - 2 triangles per cap.
  GeometryResult box = build_extrusion(extrusion(kUp, kSquare));
  EXPECT_NEAR(cap_area(box.mesh, {0, 1, 0}), 4.0, 1e-5);
  EXPECT_NEAR(cap_area(box.mesh, {0, -1, 0}), 4.0, 1e-5);
}

TEST(Extrusion, ScaleAndOrientationPerSpinePoint) {
  const std::vector<vrml::Vec2f> scale = {{1, 1}, {2, 3}};
  const std::vector<vrml::Rotation> orientation = {{0, 1, 0, 0}, {0, 1, 0, kPi / 2}};
  const std::vector<vrml::Vec2f> point = {{1, 0}, {0, 1}, {-1, 0}};
  ExtrusionInput in = extrusion(kUp, point);
  in.scale = scale;
  in.orientation = orientation;
  in.begin_cap = in.end_cap = false;
  GeometryResult r = build_extrusion(in);
  EXPECT_TRUE(r.diagnostics.empty());
  // Bottom ring as given; top ring scaled (2 in x, 3 in z), then turned a quarter about Y:
  // (2, 0, 0) -> (0, 0, -2), (0, 0, 3) -> (3, 0, 0).
  EXPECT_FALSE(vertices_at(r.mesh, {1, 0, 0}).empty());
  EXPECT_FALSE(vertices_at(r.mesh, {0, 0, 1}).empty());
  EXPECT_FALSE(vertices_at(r.mesh, {0, 1, -2}).empty());
  EXPECT_FALSE(vertices_at(r.mesh, {3, 1, 0}).empty());
  EXPECT_FALSE(vertices_at(r.mesh, {0, 1, 2}).empty());
  // One value applies to every point.
  const std::vector<vrml::Vec2f> half = {{0.5f, 0.5f}};
  in.scale = half;
  in.orientation = {};
  const std::vector<vrml::Vec3f> three = {{0, 0, 0}, {0, 1, 0}, {0, 2, 0}};
  in.spine = three;
  r = build_extrusion(in);
  EXPECT_NEAR(r.mesh.bounds.max.x, 0.5, 1e-6);
  EXPECT_NEAR(r.mesh.bounds.max.y, 2, 1e-6);
  // Fewer values than points: warned, the last one applies.
  const std::vector<vrml::Vec2f> two = {{1, 1}, {2, 2}};
  in.scale = two;
  r = build_extrusion(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::ShortAttribute));
  EXPECT_FALSE(vertices_at(r.mesh, {2, 2, 0}).empty());
}

TEST(Extrusion, BentSpinePlacesCrossSectionsInTheirPlanes) {
  const std::vector<vrml::Vec3f> bent = {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<vrml::Vec2f> point = {{0.5f, 0}, {0, 0.5f}, {-0.5f, 0}, {0, -0.5f}, {0.5f, 0}};
  GeometryResult r = build_extrusion(extrusion(bent, point));
  const std::vector<SpineFrame> f = spine_frames(bent);
  for (std::size_t i = 0; i < bent.size(); ++i) {
    const Vec3 p{bent[i].x, bent[i].y, bent[i].z};
    for (const vrml::Vec2f& c : point)
      EXPECT_FALSE(vertices_at(r.mesh, p + f[i].x * c.x + f[i].z * c.y).empty())
          << "spine point " << i;
  }
}

TEST(Extrusion, ClosedSpineTorusHasNoSeam) {
  std::vector<vrml::Vec3f> ring;
  std::vector<vrml::Vec2f> circle;
  const int k = 12;
  for (int i = 0; i <= k; ++i) {
    const float a = 2 * kPi * float(i % k) / k;
    ring.push_back({2 * std::cos(a), 0, -2 * std::sin(a)});
    circle.push_back({0.5f * std::cos(a), -0.5f * std::sin(a)});
  }
  ExtrusionInput in = extrusion(ring, circle);
  in.crease_angle = 1.0f;
  in.begin_cap = in.end_cap = false;
  GeometryResult r = build_extrusion(in);
  EXPECT_EQ(r.mesh.triangle_count(), std::size_t(k * k * 2));
  // Smooth everywhere, the seams included: each normal points away from the tube's centre line.
  for (std::size_t v = 0; v < r.mesh.positions.size(); ++v) {
    const Vec3 p = r.mesh.positions[v];
    const Vec3 axis = normalize(Vec3{p.x, 0, p.z}) * 2.0f;
    EXPECT_GT(dot(r.mesh.normals[v], normalize(p - axis)), 0.97f) << str(p);
  }
}

TEST(Extrusion, BadInputWarnsAndDrawsWhatItCan) {
  const std::vector<vrml::Vec3f> one = {{0, 0, 0}};
  GeometryResult r = build_extrusion(extrusion(one, kSquare));
  EXPECT_TRUE(has_code(r, GeometryIssue::DegenerateSpine));
  EXPECT_TRUE(r.mesh.indices.empty());
  const std::vector<vrml::Vec3f> same = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  r = build_extrusion(extrusion(same, kSquare));
  EXPECT_TRUE(has_code(r, GeometryIssue::DegenerateSpine));
  const std::vector<vrml::Vec2f> dot_cs = {{1, 1}, {1, 1}};
  r = build_extrusion(extrusion(kUp, dot_cs));
  EXPECT_TRUE(has_code(r, GeometryIssue::DegenerateCrossSection));
  EXPECT_TRUE(r.mesh.indices.empty());
  // A two-point crossSection is a ribbon: drawn, no caps.
  const std::vector<vrml::Vec2f> line = {{-1, 0}, {1, 0}};
  r = build_extrusion(extrusion(kUp, line));
  EXPECT_TRUE(r.diagnostics.empty());
  EXPECT_EQ(r.mesh.triangle_count(), 2u);
  // Over budget: the first spine points that fit.
  std::vector<vrml::Vec3f> tall;
  for (int i = 0; i < 10; ++i) tall.push_back({0, float(i), 0});
  ExtrusionInput in = extrusion(tall, kSquare);
  in.max_vertices = 20;  // 4 spine points of 5 crossSection points
  r = build_extrusion(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::OverBudget));
  EXPECT_NEAR(r.mesh.bounds.max.y, 3, 1e-6);
  in.max_vertices = 9;
  r = build_extrusion(in);
  EXPECT_TRUE(has_code(r, GeometryIssue::OverBudget));
  EXPECT_TRUE(r.mesh.indices.empty());
  // Coincident spine points in the middle make no empty quads.
  const std::vector<vrml::Vec3f> doubled = {{0, 0, 0}, {0, 1, 0}, {0, 1, 0}, {0, 2, 0}};
  ExtrusionInput d = extrusion(doubled, kSquare);
  d.begin_cap = d.end_cap = false;
  r = build_extrusion(d);
  EXPECT_EQ(r.mesh.triangle_count(), 2u * 4 * 2);
}

TEST(ElevationExtrusion, NonFiniteAndExtremeValuesDoNotCrash) {
  const float nan = std::nanf(""), inf = INFINITY;
  const std::vector<float> h = {0, nan, inf, -inf, 1e30f, -1e30f, 0, 0, 0};
  for (float spacing : {1.0f, -1.0f, 0.0f, nan}) {
    ElevationGridInput in = grid(3, 3, h);
    in.x_spacing = spacing;
    in.crease_angle = 1;
    const GeometryResult r = build_elevation_grid(in);
    EXPECT_EQ(r.mesh.triangle_count(), 8u);
    for (std::uint32_t i : r.mesh.indices) ASSERT_LT(i, r.mesh.positions.size());
  }
  const std::vector<vrml::Vec3f> spine = {
      {0, 0, 0}, {nan, 1, 0}, {0, inf, 0}, {1e30f, 0, 0}, {0, 0, 0}};
  const std::vector<vrml::Vec2f> cs = {{0, 0}, {nan, 1}, {1, inf}, {1, 0}, {0.5f, 0.5f}};
  const std::vector<vrml::Vec2f> zero_scale = {{0, 0}};
  const std::vector<vrml::Rotation> bad_rotation = {{0, 0, 0, 1}, {nan, 1, 0, 2}};
  for (bool convex : {true, false}) {
    ExtrusionInput in = extrusion(spine, cs);
    in.convex = convex;
    in.crease_angle = 2;
    GeometryResult r = build_extrusion(in);
    for (std::uint32_t i : r.mesh.indices) ASSERT_LT(i, r.mesh.positions.size());
    in.scale = zero_scale;
    in.orientation = bad_rotation;
    r = build_extrusion(in);
    for (std::uint32_t i : r.mesh.indices) ASSERT_LT(i, r.mesh.positions.size());
  }
}

// ---------------------------------------------------------------- in a world

TEST(ElevationExtrusionWorld, BothAreDrawnAndBadOnesAreWarned) {
  auto t = test::world_from_text(R"(
    Shape { geometry ElevationGrid { xDimension 3 zDimension 2 height [ 0 0 0 0 0 0 ] } }
    Shape { geometry Extrusion { } }
    Shape { geometry DEF BAD ElevationGrid { xDimension 3 zDimension 3 height [ 0 0 0 0 ] } }
    Shape { geometry Extrusion { spine [ 1 1 1 ] } })");
  const World& w = t->world;
  // The bad ones draw nothing (their shapes are kept, empty, for events that may mend them).
  const auto drawn = [](const World& x) {
    return std::count_if(x.shapes.begin(), x.shapes.end(), [&](const ShapeData& s) {
      return !x.meshes[static_cast<std::size_t>(s.mesh)].indices.empty();
    });
  };
  EXPECT_EQ(w.shapes.size(), 4u);
  EXPECT_EQ(drawn(w), 2);
  bool grid_warned = false, spine_warned = false;
  for (const WorldWarning& warning : w.warnings) {
    EXPECT_EQ(warning.message.find("not drawn yet"), std::string::npos) << warning.message;
    EXPECT_EQ(warning.code, WorldWarningCode::BadGeometry) << warning.message;
    if (warning.message.find("ElevationGrid 'BAD'") != std::string::npos &&
        warning.message.find("4 height values") != std::string::npos)
      grid_warned = true;
    if (warning.message.find("Extrusion") != std::string::npos &&
        warning.message.find("spine") != std::string::npos)
      spine_warned = true;
  }
  EXPECT_TRUE(grid_warned);
  EXPECT_TRUE(spine_warned);
  // Texture coordinates only for a textured grid (as for a face set).
  auto tex = test::world_from_text(R"(
    Shape { geometry DEF G ElevationGrid { xDimension 2 zDimension 2 height [ 0 0 0 0 ] } }
    Shape { appearance Appearance { texture PixelTexture { image 1 1 1 0xff } } geometry USE G })");
  ASSERT_EQ(tex->world.shapes.size(), 2u);
  EXPECT_TRUE(tex->world.meshes[tex->world.shapes[0].mesh].texcoords.empty());
  EXPECT_EQ(tex->world.meshes[tex->world.shapes[1].mesh].texcoords.size(), 4u);
  WorldOptions small;
  small.max_geometry_vertices = 4;
  auto s = test::world_from_text(
      "Shape { geometry ElevationGrid { xDimension 3 zDimension 2 height [ 0 0 0 0 0 0 ] } }",
      small);
  EXPECT_EQ(drawn(s->world), 0);
  ASSERT_FALSE(s->world.warnings.empty());
  EXPECT_NE(s->world.warnings[0].message.find("budget"), std::string::npos);
}

}  // namespace
}  // namespace hanim::render
