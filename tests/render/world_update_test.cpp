// Field changes into a built World (world_update.hpp): Transforms, PROTO Joints, shared nodes,
// Materials, meshes rebuilt from Coordinate / Color / geometry fields, what is passed over; and
// the runtime's cascade carried through it. No GL.
#include "hanim/render/world_update.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "hanim/runtime/runtime.hpp"
#include "render_test_util.hpp"
#include "runtime_test_util.hpp"

namespace hanim::render {
namespace {

using test::step_bodies;
using test::TestWorld;
using test::values_of;
using test::world_from_text;

const vrml::Node* def(const vrml::Scene& scene, std::string_view name) {
  for (const vrml::Node* n : scene.reachable_nodes())
    if (n->def_name == name) return n;
  return nullptr;
}

// A lookup over values set by the test, per (node, field name).
struct Values {
  std::map<std::pair<const vrml::Node*, std::string>, vrml::Value> v;
  FieldLookup lookup() const {
    return [this](const vrml::Node* n, std::string_view name) -> const vrml::Value* {
      auto it = v.find({n, std::string(name)});
      return it == v.end() ? nullptr : &it->second;
    };
  }
};

void expect_near(Vec3 a, Vec3 b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

Vec3 model_point(const World& w, int node, Vec3 p) {
  std::vector<Mat4> m;
  compute_transforms(w, nullptr, m);
  return transform_point(m[static_cast<std::size_t>(node)], p);
}

TEST(WorldUpdate, ComposeMatchesBuildWorld) {
  // Every Transform field at once: the matrix build_world makes is the one apply() makes.
  auto t = world_from_text(R"(
    DEF X Transform { translation 1 2 3 rotation 0 1 0 0.7 scale 2 1 3
      scaleOrientation 1 0 0 0.4 center 0.5 -1 2 children Shape { geometry Box { } } })");
  const Mat4 built = t->world.nodes[0].local;
  const vrml::Node* x = def(*t->parsed.scene, "X");
  Values vals;
  vals.v[{x, "translation"}] = vrml::Vec3f{1, 2, 3};
  vals.v[{x, "rotation"}] = vrml::Rotation{0, 1, 0, 0.7f};
  vals.v[{x, "scale"}] = vrml::Vec3f{2, 1, 3};
  vals.v[{x, "scaleOrientation"}] = vrml::Rotation{1, 0, 0, 0.4f};
  vals.v[{x, "center"}] = vrml::Vec3f{0.5f, -1, 2};
  t->world.nodes[0].local = Mat4{};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {x};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).transforms, 1u);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(t->world.nodes[0].local[c][r], built[c][r], 1e-5f);
}

TEST(WorldUpdate, TranslationMovesTheTransformAndItsSubtree) {
  auto t = world_from_text(R"(
    DEF A Transform { children Transform { translation 0 1 0 children
      Shape { geometry Box { } } } })");
  const vrml::Node* a = def(*t->parsed.scene, "A");
  Values vals;
  vals.v[{a, "translation"}] = vrml::Vec3f{5, 0, 0};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {a};
  const WorldUpdateStats st = u.apply(t->world, changed, vals.lookup());
  EXPECT_EQ(st.transforms, 1u);
  EXPECT_EQ(st.materials, 0u);
  expect_near(model_point(t->world, 1, {0, 0, 0}), {5, 1, 0});
}

TEST(WorldUpdate, ASharedTransformMovesEverywhereItIsUsed) {
  auto t = world_from_text(R"(
    Transform { translation -3 0 0 children DEF S Transform { children Shape { geometry Box { } } } }
    Transform { translation 3 0 0 children USE S })");
  const vrml::Node* s = def(*t->parsed.scene, "S");
  Values vals;
  vals.v[{s, "translation"}] = vrml::Vec3f{0, 2, 0};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {s};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).transforms, 2u);
  std::vector<Mat4> m;
  compute_transforms(t->world, nullptr, m);
  int moved = 0;
  for (std::size_t i = 0; i < t->world.nodes.size(); ++i)
    if (t->world.nodes[i].source == s) {
      EXPECT_NEAR(transform_point(m[i], {0, 0, 0}).y, 2, 1e-6f);
      ++moved;
    }
  EXPECT_EQ(moved, 2);
}

TEST(WorldUpdate, AJointProtoInstanceTakesItsInterfaceFields) {
  // An H-Anim Joint: the instance is the WorldNode's source, and its rotation turns the
  // segment about the joint's center.
  auto t = world_from_text(R"(
    PROTO Joint [ exposedField SFVec3f translation 0 0 0  exposedField SFRotation rotation 0 0 1 0
                  exposedField SFVec3f scale 1 1 1  exposedField SFRotation scaleOrientation 0 0 1 0
                  exposedField SFVec3f center 0 0 0  exposedField MFNode children [] ] {
      Transform { translation IS translation rotation IS rotation scale IS scale
                  scaleOrientation IS scaleOrientation center IS center children IS children } }
    DEF J Joint { center 0 1 0 children Transform { translation 0 2 0 children
      Shape { geometry Box { } } } })");
  const vrml::Node* j = def(*t->parsed.scene, "J");
  ASSERT_EQ(t->world.nodes[0].source, j);
  Values vals;
  vals.v[{j, "center"}] = vrml::Vec3f{0, 1, 0};
  vals.v[{j, "rotation"}] = vrml::Rotation{0, 0, 1, 1.5707963f};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {j};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).transforms, 1u);
  // The child at (0 2 0), one unit above the centre, turns to (-1 1 0).
  expect_near(model_point(t->world, 1, {0, 0, 0}), {-1, 1, 0});
}

TEST(WorldUpdate, MaterialFieldsReachEveryShapeOfTheMaterial) {
  auto t = world_from_text(R"(
    Shape { appearance Appearance { material DEF M Material { diffuseColor 1 0 0 } }
            geometry Box { } }
    Transform { translation 3 0 0 children Shape {
      appearance Appearance { material USE M } geometry Sphere { } } }
    Shape { appearance Appearance { material Material { } } geometry Cone { } })");
  const vrml::Node* m = def(*t->parsed.scene, "M");
  ASSERT_EQ(t->world.shapes.size(), 3u);
  Values vals;
  vals.v[{m, "diffuseColor"}] = vrml::Color{0, 0, 1};
  vals.v[{m, "transparency"}] = 0.5f;
  vals.v[{m, "shininess"}] = 7.0f;  // out of range: clamped as build_world does
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {m};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).materials, 2u);
  for (int i : {0, 1}) {
    const MaterialData& d = t->world.shapes[static_cast<std::size_t>(i)].material;
    expect_near(d.diffuse, {0, 0, 1});
    EXPECT_FLOAT_EQ(d.transparency, 0.5f);
    EXPECT_FLOAT_EQ(d.shininess, 1.0f);
    EXPECT_FLOAT_EQ(d.ambient_intensity, 0.2f);  // not given: kept
  }
  expect_near(t->world.shapes[2].material.diffuse, {0.8f, 0.8f, 0.8f});
}

TEST(WorldUpdate, NodesThatDrawNothingArePassedOver) {
  auto t = world_from_text(R"(
    DEF T TimeSensor { }
    DEF G Transform { translation 1 0 0 children Shape { geometry Box { } } }
    DEF B Billboard { children Shape { geometry Box { } } })");
  const vrml::Node* ts = def(*t->parsed.scene, "T");
  const vrml::Node* g = def(*t->parsed.scene, "G");
  const vrml::Node* b = def(*t->parsed.scene, "B");
  const Mat4 before = t->world.nodes[0].local;
  Values vals;  // G changed, but no Transform field is known: its transform stays
  vals.v[{ts, "cycleInterval"}] = 2.0;
  const WorldUpdater u(t->world);
  EXPECT_FALSE(u.draws_from(ts));
  EXPECT_TRUE(u.draws_from(g));
  // A Billboard's children are drawn from (World::node_fields); its turn comes from the viewer,
  // never from fields.
  EXPECT_TRUE(u.draws_from(b));
  const vrml::Node* changed[] = {ts, g, b};
  EXPECT_FALSE(u.apply(t->world, changed, vals.lookup()).any());
  EXPECT_EQ(t->world.nodes[0].local, before);
}

TEST(WorldUpdate, TheRuntimeCascadeMovesAndPaintsTheWorld) {
  // TimeSensor -> interpolators -> Transform and Material, through hanim::runtime: at t = 1 of a
  // 4 s cycle the box is a quarter turn about Y and half way from red to blue.
  auto t = world_from_text(R"(
    DEF Spin Transform { children Shape {
      appearance Appearance { material DEF Paint Material { diffuseColor 1 0 0 } }
      geometry Box { } } }
    DEF Clock TimeSensor { cycleInterval 4 loop TRUE }
    DEF Turn OrientationInterpolator { key [0 0.25 0.5] keyValue [0 1 0 0, 0 1 0 1.5707963, 0 1 0 3] }
    DEF Tint ColorInterpolator { key [0 0.5] keyValue [1 0 0, 0 0 1] }
    ROUTE Clock.fraction_changed TO Turn.set_fraction
    ROUTE Clock.fraction_changed TO Tint.set_fraction
    ROUTE Turn.value_changed TO Spin.set_rotation
    ROUTE Tint.value_changed TO Paint.set_diffuseColor)");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const FieldLookup lookup = values_of(rt);
  rt.advance(0);
  u.apply(t->world, rt.changed(), lookup);
  expect_near(model_point(t->world, 0, {1, 0, 0}), {1, 0, 0});
  rt.advance(1);
  const WorldUpdateStats st = u.apply(t->world, rt.changed(), lookup);
  EXPECT_EQ(st.transforms, 1u);
  EXPECT_EQ(st.materials, 1u);
  expect_near(model_point(t->world, 0, {1, 0, 0}), {0, 0, -1}, 1e-4f);
  // Red to blue, half way: magenta (ColorInterpolator runs in HSV, clause 6.10).
  expect_near(t->world.shapes[0].material.diffuse, {1, 0, 1}, 1e-4f);
}

TEST(WorldUpdate, RoutesInsideProtoBodiesMoveEachInstanceOnItsOwn) {
  // A PROTO whose body animates its own first Transform (xj3d proto_route.wrl's shape), two
  // instances of it under Transforms, one started a second later than the other: the body
  // changes come with their expansion, and each reaches its own instance only.
  auto t = world_from_text(R"(
    PROTO Mover [ field SFTime start 0 ] {
      DEF Trans Transform { children Shape { geometry Box { } } }
      DEF Lift PositionInterpolator { key [0 1] keyValue [0 0 0, 0 4 0] }
      DEF Clock TimeSensor { cycleInterval 4 startTime IS start }
      ROUTE Clock.fraction_changed TO Lift.set_fraction
      ROUTE Lift.value_changed TO Trans.set_translation
    }
    Transform { translation -2 0 0 children Mover { } }
    Transform { translation 2 0 0 children Mover { start 1 } })");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const auto step = [&](double time) { return step_bodies(rt, u, t->world, time); };
  step(0);
  const WorldUpdateStats st = step(2);  // the first half way up (y 2), the second a quarter (1)
  EXPECT_EQ(st.transforms, 2u);
  std::vector<Mat4> m;
  compute_transforms(t->world, nullptr, m);
  ASSERT_EQ(t->world.shapes.size(), 2u);
  const Vec3 a = transform_point(m[std::size_t(t->world.shapes[0].node)], {0, 0, 0});
  const Vec3 b = transform_point(m[std::size_t(t->world.shapes[1].node)], {0, 0, 0});
  expect_near(a, {-2, 2, 0}, 1e-4f);
  expect_near(b, {2, 1, 0}, 1e-4f);
}

TEST(WorldUpdate, AJointInstanceIsDrawnOnceFromItsBodyWithWhatIsDoesNotPass) {
  // The body Transform has a scale of its own that the instance's interface does not carry:
  // drawn from the instance alone, the Joint would lose it.
  auto t = world_from_text(R"(
    PROTO Joint [ exposedField SFRotation rotation 0 0 1 0 exposedField MFNode children [] ] {
      Transform { rotation IS rotation scale 2 2 2 children IS children } }
    DEF J Joint { children Shape { geometry Box { } } })");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  rt.advance(0);
  ASSERT_TRUE(
      rt.post(def(*t->parsed.scene, "J"), "set_rotation", vrml::Rotation{0, 0, 1, 1.5707963f}));
  rt.advance(1);
  ASSERT_EQ(rt.changed().size(), 1u);            // the instance
  ASSERT_EQ(rt.changed_in_bodies().size(), 1u);  // and its body Transform
  std::vector<WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : rt.changed_in_bodies())
    bodies.push_back({b.node, b.frame});
  const WorldUpdateStats st = u.apply_all(
      t->world, rt.changed(), bodies,
      [&](const vrml::Node* n, std::string_view name) { return rt.value(n, name); },
      [&](const vrml::Node* n, const vrml::InstanceFrame* f, std::string_view name) {
        return rt.value(n, f, name);
      });
  EXPECT_EQ(st.transforms, 1u);  // once, not once per list
  ASSERT_EQ(t->world.shapes.size(), 1u);
  // (1, 0, 0) scaled by 2, then turned a quarter about z.
  expect_near(model_point(t->world, t->world.shapes[0].node, {1, 0, 0}), {0, 2, 0}, 1e-4f);
}

// The mesh of the first shape whose Shape node is `shape` (DEF name), or null.
const MeshData* mesh_of(const TestWorld& t, std::string_view shape) {
  const vrml::Node* s = def(*t.parsed.scene, shape);
  for (const ShapeData& d : t.world.shapes)
    if (d.shape_node == s) return &t.world.meshes[static_cast<std::size_t>(d.mesh)];
  return nullptr;
}

int mesh_index(const TestWorld& t, std::string_view shape) {
  const vrml::Node* s = def(*t.parsed.scene, shape);
  for (const ShapeData& d : t.world.shapes)
    if (d.shape_node == s) return d.mesh;
  return -1;
}

TEST(WorldUpdate, ACoordinateChangeRebuildsEveryMeshMadeFromItAndNoOther) {
  // One Coordinate under a face set, a line set and a point set; another face set of its own.
  auto t = world_from_text(R"(
    DEF F Shape { geometry IndexedFaceSet { coord DEF C Coordinate {
      point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } }
    DEF L Shape { geometry IndexedLineSet { coord USE C coordIndex [ 0 1 2 ] } }
    DEF P Shape { geometry PointSet { coord USE C } }
    DEF O Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
      coordIndex [ 0 1 2 -1 ] } })");
  const vrml::Node* c = def(*t->parsed.scene, "C");
  ASSERT_EQ(t->world.shapes.size(), 4u);
  ASSERT_EQ(t->world.mesh_revisions.size(), t->world.meshes.size());
  ASSERT_EQ(t->world.mesh_sources.size(), t->world.meshes.size());
  Values vals;
  vals.v[{c, "point"}] = std::vector<vrml::Vec3f>{{0, 0, 0}, {4, 0, 0}, {0, 3, 0}};
  const WorldUpdater u(t->world);
  EXPECT_TRUE(u.draws_from(c));
  const vrml::Node* changed[] = {c};
  const WorldUpdateStats st = u.apply(t->world, changed, vals.lookup());
  EXPECT_EQ(st.meshes, 3u);
  EXPECT_EQ(st.transforms + st.materials, 0u);
  for (const char* name : {"F", "L", "P"}) {
    const MeshData* m = mesh_of(*t, name);
    ASSERT_TRUE(m) << name;
    expect_near(m->bounds.max, {4, 3, 0});
    EXPECT_EQ(t->world.mesh_revisions[std::size_t(mesh_index(*t, name))], 1u) << name;
  }
  EXPECT_EQ(mesh_of(*t, "F")->primitive, Primitive::Triangles);
  EXPECT_EQ(mesh_of(*t, "L")->primitive, Primitive::Lines);
  EXPECT_EQ(mesh_of(*t, "P")->primitive, Primitive::Points);
  EXPECT_EQ(mesh_of(*t, "F")->triangle_count(), 1u);
  expect_near(mesh_of(*t, "O")->bounds.max, {1, 1, 0});  // not its Coordinate: kept
  EXPECT_EQ(t->world.mesh_revisions[std::size_t(mesh_index(*t, "O"))], 0u);
}

TEST(WorldUpdate, ColorNormalAndTexCoordChangesRebuildTheirMesh) {
  auto t = world_from_text(R"(
    DEF F Shape { appearance Appearance { texture PixelTexture { image 1 1 3 0xFF0000 } }
      geometry IndexedFaceSet {
      coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ]
      color DEF K Color { color [ 1 0 0, 1 0 0, 1 0 0 ] }
      normal DEF N Normal { vector [ 0 0 1, 0 0 1, 0 0 1 ] }
      texCoord DEF T TextureCoordinate { point [ 0 0, 1 0, 0 1 ] } } })");
  const vrml::Node* k = def(*t->parsed.scene, "K");
  const vrml::Node* n = def(*t->parsed.scene, "N");
  const vrml::Node* tc = def(*t->parsed.scene, "T");
  Values vals;
  vals.v[{k, "color"}] = std::vector<vrml::Color>{{0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  vals.v[{n, "vector"}] = std::vector<vrml::Vec3f>{{0, 1, 0}, {0, 1, 0}, {0, 1, 0}};
  vals.v[{tc, "point"}] = std::vector<vrml::Vec2f>{{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {k, n, tc};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).meshes, 1u);  // one mesh, built once
  const MeshData* m = mesh_of(*t, "F");
  ASSERT_TRUE(m);
  ASSERT_EQ(m->colors.size(), m->positions.size());
  ASSERT_EQ(m->normals.size(), m->positions.size());
  ASSERT_EQ(m->texcoords.size(), m->positions.size());
  for (std::size_t i = 0; i < m->positions.size(); ++i) {
    EXPECT_FLOAT_EQ(m->colors[i].g, 1.0f);
    EXPECT_FLOAT_EQ(m->colors[i].r, 0.0f);
    expect_near(m->normals[i], {0, 1, 0});
    EXPECT_FLOAT_EQ(m->texcoords[i].x, 0.5f);
  }
  EXPECT_EQ(t->world.mesh_revisions[std::size_t(mesh_index(*t, "F"))], 1u);
}

TEST(WorldUpdate, GeometryNodesOwnFieldsRebuildTheirMesh) {
  // ElevationGrid's height and Extrusion's spine (set_height, set_spine) are the node's own.
  auto t = world_from_text(R"(
    DEF E Shape { geometry DEF EG ElevationGrid { xDimension 2 zDimension 2
      height [ 0 0 0 0 ] } }
    DEF X Shape { geometry DEF XS Extrusion { spine [ 0 0 0, 0 1 0 ] } })");
  const vrml::Node* eg = def(*t->parsed.scene, "EG");
  const vrml::Node* xs = def(*t->parsed.scene, "XS");
  EXPECT_NEAR(mesh_of(*t, "E")->bounds.max.y, 0, 1e-6f);
  Values vals;
  vals.v[{eg, "height"}] = std::vector<float>{0, 2, 0, 0};
  vals.v[{xs, "spine"}] = std::vector<vrml::Vec3f>{{0, 0, 0}, {0, 5, 0}};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {eg, xs};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).meshes, 2u);
  EXPECT_NEAR(mesh_of(*t, "E")->bounds.max.y, 2, 1e-6f);
  EXPECT_NEAR(mesh_of(*t, "X")->bounds.max.y, 5, 1e-6f);
}

TEST(WorldUpdate, ATextureFontTextRebuiltBringsItsOwnAtlas) {
  // A Text drawn as a texture font, given another string: its mesh and its atlas are new (the
  // renderer uploads the atlas with the mesh), still a texture font (the updater's options).
  WorldOptions o;
  o.text_rendering = TextRendering::Texture;
  auto t = world_from_text(R"(DEF S Shape { geometry DEF T Text { string "i" } })", o);
  const vrml::Node* text = def(*t->parsed.scene, "T");
  const MeshData* before = mesh_of(*t, "S");
  ASSERT_TRUE(before && before->glyph_atlas);
  const std::shared_ptr<const Image> atlas = before->glyph_atlas;
  EXPECT_EQ(before->positions.size(), 4u);
  Values vals;
  vals.v[{text, "string"}] = std::vector<std::string>{"WWW"};
  const WorldUpdater u(t->world, o);
  const vrml::Node* changed[] = {text};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).meshes, 1u);
  const MeshData* after = mesh_of(*t, "S");
  ASSERT_TRUE(after && after->glyph_atlas);
  EXPECT_NE(after->glyph_atlas, atlas);
  EXPECT_EQ(after->positions.size(), 12u) << "three quads";
}

TEST(WorldUpdate, AMeshIsRebuiltWhenTheCallerFreedTheVertexData) {
  // hanim-view frees World::meshes after the upload: the rebuilt mesh comes back at its index,
  // the others stay empty (the Renderer uploads only the rebuilt one).
  auto t = world_from_text(R"(
    Shape { geometry Box { } }
    DEF F Shape { geometry IndexedFaceSet { coord DEF C Coordinate {
      point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } })");
  const int index = mesh_index(*t, "F");
  const std::size_t count = t->world.meshes.size();
  ASSERT_EQ(count, 2u);
  t->world.meshes.clear();
  const vrml::Node* c = def(*t->parsed.scene, "C");
  Values vals;
  vals.v[{c, "point"}] = std::vector<vrml::Vec3f>{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {c};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).meshes, 1u);
  ASSERT_EQ(t->world.meshes.size(), count);
  expect_near(t->world.meshes[std::size_t(index)].bounds.max, {2, 2, 0});
  EXPECT_TRUE(t->world.meshes[std::size_t(1 - index)].positions.empty());
}

TEST(WorldUpdate, TheRuntimeCascadeMorphsAFaceSet) {
  // coordmorph_ifs.wrl (xj3d): a CoordinateInterpolator into the Coordinate's point lifts the
  // pyramid's apex from y 0.5 at t = 0 to 3 at the end of its 5 s cycle.
  auto t = world_from_text(R"(
    DEF TS TimeSensor { cycleInterval 5 loop TRUE }
    DEF CI CoordinateInterpolator { key [ 0 1 ] keyValue [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0,
                                                           1 0 -1, -1 0 -1, 0 0 1, 0 3 0 ] }
    DEF S Shape { geometry IndexedFaceSet { coord DEF C Coordinate {
      point [ 1 0 -1, -1 0 -1, 0 0 1, 0 0.5 0 ] } coordIndex [ 0 1 3 -1 1 2 3 -1 2 0 3 ] } }
    ROUTE CI.value_changed TO C.point
    ROUTE TS.fraction_changed TO CI.set_fraction)");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const FieldLookup lookup = values_of(rt);
  for (double time : {0.0, 1.0, 2.5}) {
    rt.advance(time);
    u.apply(t->world, rt.changed(), lookup);
    EXPECT_NEAR(mesh_of(*t, "S")->bounds.max.y, 0.5 + 2.5 * time / 5, 1e-4) << "t " << time;
  }
  EXPECT_GE(t->world.mesh_revisions[std::size_t(mesh_index(*t, "S"))], 2u);
}

TEST(WorldUpdate, GeometryThatStartsEmptyIsDrawnOnceEventsFillIt) {
  // A Text with no string yet, a face set and a point set on a Coordinate with no points (what
  // a Script fills later): kept, empty, by the build, and drawn once their fields change.
  auto t = world_from_text(R"(
    DEF T Shape { geometry DEF TX Text { } }
    DEF F Shape { geometry IndexedFaceSet { coord DEF C Coordinate { } coordIndex [ 0 1 2 ] } }
    DEF P Shape { geometry PointSet { coord USE C } }
    DEF B Shape { geometry Box { } })");
  ASSERT_EQ(t->world.shapes.size(), 4u);
  for (const char* empty : {"T", "F", "P"}) {
    ASSERT_NE(mesh_of(*t, empty), nullptr) << empty;
    EXPECT_TRUE(mesh_of(*t, empty)->indices.empty()) << empty;
  }
  const vrml::Node* tx = def(*t->parsed.scene, "TX");
  const vrml::Node* c = def(*t->parsed.scene, "C");
  Values vals;
  vals.v[{tx, "string"}] = std::vector<std::string>{"Pass"};
  vals.v[{c, "point"}] = std::vector<vrml::Vec3f>{{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  const WorldUpdater u(t->world);
  const vrml::Node* changed[] = {tx, c};
  EXPECT_EQ(u.apply(t->world, changed, vals.lookup()).meshes, 3u);
  EXPECT_FALSE(mesh_of(*t, "T")->indices.empty());
  EXPECT_NEAR(mesh_of(*t, "F")->bounds.max.y, 3, 1e-5f);
  EXPECT_EQ(mesh_of(*t, "P")->positions.size(), 3u);
}

TEST(WorldUpdate, ACoordinateInAProtoBodyMorphsItsInstance) {
  // The body's own ROUTEs morph its Coordinate: the change comes with its expansion, and each
  // instance has a mesh of its own (the second starts a second later).
  auto t = world_from_text(R"(
    PROTO Morph [ field SFTime start 0 ] {
      DEF S Shape { geometry IndexedFaceSet { coord DEF C Coordinate {
        point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 -1 ] } }
      DEF TS TimeSensor { cycleInterval 4 startTime IS start }
      DEF CI CoordinateInterpolator { key [ 0 1 ] keyValue [ 0 0 0, 1 0 0, 0 1 0,
                                                             0 0 0, 1 0 0, 0 5 0 ] }
      ROUTE TS.fraction_changed TO CI.set_fraction
      ROUTE CI.value_changed TO C.point
    }
    Morph { }
    Morph { start 1 })");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const auto step = [&](double time) { return step_bodies(rt, u, t->world, time); };
  step(0);
  EXPECT_EQ(step(2).meshes, 2u);
  ASSERT_EQ(t->world.shapes.size(), 2u);
  ASSERT_NE(t->world.shapes[0].mesh, t->world.shapes[1].mesh);
  // Half way (y 1 + 4 / 2) and a quarter way (1 + 4 / 4) up.
  EXPECT_NEAR(t->world.meshes[std::size_t(t->world.shapes[0].mesh)].bounds.max.y, 3, 1e-4f);
  EXPECT_NEAR(t->world.meshes[std::size_t(t->world.shapes[1].mesh)].bounds.max.y, 2, 1e-4f);
}

TEST(WorldUpdate, WhichChoiceChangesTheSwitchedChoice) {
  // A posted set_whichChoice through the runtime: the Switch's WorldLod draws the new choice,
  // a nested Switch in a choice follows its parent, and -1 draws none.
  auto t = world_from_text(R"(
    DEF SW Switch { whichChoice 0 choice [
      DEF A Shape { geometry Box { } }
      DEF B Shape { geometry Sphere { } }
      Switch { whichChoice 0 choice DEF C Shape { geometry Cone { } } } ] })");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  const vrml::Node* sw = def(*t->parsed.scene, "SW");
  EXPECT_TRUE(u.draws_from(sw));
  const FieldLookup lookup = values_of(rt);
  const auto drawn = [&] {
    std::vector<Mat4> m;
    compute_transforms(t->world, nullptr, m);
    std::vector<int> levels;
    choose_lod_levels(t->world, m, {0, 0, 10}, levels);
    std::string names;
    for (const ShapeData& s : t->world.shapes)
      if (lod_drawn(s, levels)) names += s.shape_node->def_name;
    return names;
  };
  rt.advance(0);
  u.apply(t->world, rt.changed(), lookup);
  EXPECT_EQ(drawn(), "A");
  for (const auto& [which, expected] : std::initializer_list<std::pair<std::int32_t, const char*>>{
           {1, "B"}, {2, "C"}, {-1, ""}, {7, ""}, {0, "A"}}) {
    ASSERT_TRUE(rt.post(sw, "set_whichChoice", vrml::Value{which}));
    rt.advance(rt.now() + 0.1);
    EXPECT_EQ(u.apply(t->world, rt.changed(), lookup).switches, 1u) << which;
    EXPECT_EQ(drawn(), expected) << which;
  }
}

TEST(WorldUpdate, ASwitchInAProtoBodyFollowsItsInstance) {
  // Two instances; the body's Switch is set per instance through the PROTO's interface.
  auto t = world_from_text(R"(
    PROTO Pick [ exposedField SFInt32 which 0 ] {
      Switch { whichChoice IS which choice [ Shape { geometry Box { } }
                                             Shape { geometry Sphere { } } ] } }
    DEF P1 Pick { }
    DEF P2 Pick { })");
  runtime::Runtime rt(*t->parsed.scene);
  const WorldUpdater u(t->world);
  rt.advance(0);
  ASSERT_TRUE(rt.post(def(*t->parsed.scene, "P2"), "set_which", vrml::Value{std::int32_t{1}}));
  EXPECT_EQ(step_bodies(rt, u, t->world, 0.5).switches, 1u);
  ASSERT_EQ(t->world.lods.size(), 2u);
  EXPECT_EQ(t->world.lods[0].which, 0);
  EXPECT_EQ(t->world.lods[1].which, 1);
}

TEST(WorldUpdate, ANodeFieldGivenOtherNodesAsksForTheWorldBuiltAgain) {
  // A Shape given another geometry and a face set given another Coordinate: apply() counts a
  // structure change; the World built again with those node fields draws them (the new
  // Coordinate's points also in a later rebuild_mesh), and its own updater sees no change.
  auto t = world_from_text(R"(
      DEF S Shape { geometry Box { size 2 2 2 } }
      DEF F Shape { geometry DEF IFS IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
                                                      coordIndex [ 0 1 2 ] } }
      DEF G Group { }
      DEF Big Coordinate { point [ 0 0 0, 4 0 0, 0 4 0 ] }
      DEF Ball Sphere { radius 3 })");
  const vrml::Scene& scene = *t->parsed.scene;
  ASSERT_EQ(t->world.shapes.size(), 2u);
  WorldUpdater u(t->world);
  Values v;
  const std::vector<const vrml::Node*> changed{def(scene, "S"), def(scene, "IFS")};
  EXPECT_EQ(u.apply(t->world, changed, v.lookup()).structure, 0u);  // nothing new yet
  v.v[{def(scene, "S"), "geometry"}] = const_cast<vrml::Node*>(def(scene, "Ball"));
  v.v[{def(scene, "IFS"), "coord"}] = const_cast<vrml::Node*>(def(scene, "Big"));
  v.v[{def(scene, "G"), "children"}] =
      std::vector<vrml::Node*>{const_cast<vrml::Node*>(def(scene, "S"))};
  EXPECT_EQ(u.apply(t->world, changed, v.lookup()).structure, 2u);
  EXPECT_EQ(
      u.apply(t->world, std::vector<const vrml::Node*>{def(scene, "G")}, v.lookup()).structure, 1u);
  const FieldLookup top = v.lookup();
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(n, name);
  };
  World again;
  ASSERT_TRUE(rebuild_world(scene, {}, {}, {}, {}, top, body, again).ok());
  ASSERT_EQ(again.shapes.size(), 3u);  // S twice: at the top and in G
  std::vector<Mat4> transforms;
  compute_transforms(again, nullptr, transforms);
  const Bounds b = world_bounds(again, transforms);
  EXPECT_NEAR(b.max.x, 4, 1e-4);   // the big triangle
  EXPECT_NEAR(b.min.x, -3, 1e-3);  // the ball
  const WorldUpdater u2(again);
  EXPECT_EQ(u2.apply(again, changed, top).structure, 0u);
  // The new Coordinate is what the face set's mesh is rebuilt from.
  int mesh = -1;
  for (std::size_t i = 0; i < again.mesh_sources.size(); ++i)
    if (again.mesh_sources[i].geometry == def(scene, "IFS")) mesh = static_cast<int>(i);
  ASSERT_GE(mesh, 0);
  const MeshData m = rebuild_mesh(again, mesh, {},
                                  [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                      std::string_view name) { return body(n, f, name); });
  EXPECT_NEAR(m.bounds.max.x, 4, 1e-4);
}

TEST(WorldUpdate, BindingsChooseTheDrawnBackgroundFogAndHeadlight) {
  auto t = world_from_text(R"(
      DEF B1 Background { skyColor 1 0 0 }
      Transform { rotation 0 1 0 1 children DEF B2 Background { skyColor [ 0 0 1, 0 1 0 ] skyAngle 1 } }
      DEF F1 Fog { color 1 1 1 visibilityRange 5 }
      DEF F2 Fog { color 0 1 0 visibilityRange 7 fogType "EXPONENTIAL" }
      DEF N1 NavigationInfo { headlight FALSE avatarSize 1 }
      DEF N2 NavigationInfo { })");
  const vrml::Scene& scene = *t->parsed.scene;
  World& w = t->world;
  ASSERT_EQ(w.backgrounds.size(), 2u);
  ASSERT_EQ(w.fogs.size(), 2u);
  EXPECT_EQ(w.backdrop.source, def(scene, "B1"));
  EXPECT_FALSE(w.headlight);
  const WorldUpdater u(w);
  Values v;
  const FieldLookup top = v.lookup();
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(n, name);
  };
  WorldUpdater::Bindings bound{{def(scene, "B1")}, {def(scene, "F1")}, {def(scene, "N1")}, {}};
  EXPECT_EQ(u.apply_bindings(w, bound, {}, {}, body).environment, 0u);  // as built
  bound = {{def(scene, "B2")}, {def(scene, "F2")}, {def(scene, "N2")}, {}};
  EXPECT_EQ(u.apply_bindings(w, bound, {}, {}, body).environment, 3u);
  EXPECT_EQ(w.backdrop.source, def(scene, "B2"));
  EXPECT_EQ(w.backdrop.node, w.backgrounds[1].node);  // drawn in its Transform
  EXPECT_NE(w.backdrop.node, -1);
  ASSERT_EQ(w.backdrop.sky_color.size(), 2u);
  expect_near(w.background, {0, 0, 1});
  EXPECT_EQ(w.fog.type, FogData::Type::Exponential);
  EXPECT_FLOAT_EQ(w.fog.visibility_range, 7);
  EXPECT_TRUE(w.headlight);
  EXPECT_FLOAT_EQ(w.avatar_size, 0.25f);
  // A changed field of the bound one is read again; bad values are repaired with a warning.
  v.v[{def(scene, "B2"), "skyColor"}] = std::vector<vrml::Color>{{1, 1, 0}};
  v.v[{def(scene, "F2"), "visibilityRange"}] = -1.0f;
  v.v[{def(scene, "N2"), "headlight"}] = false;
  const std::vector<const vrml::Node*> changed{def(scene, "B2"), def(scene, "F2"),
                                               def(scene, "N2")};
  const std::size_t warnings = w.warnings.size();
  EXPECT_EQ(u.apply_bindings(w, bound, changed, {}, body).environment, 3u);
  ASSERT_EQ(w.backdrop.sky_color.size(), 1u);  // one colour for one skyAngle: repaired
  expect_near(w.background, {1, 1, 0});
  EXPECT_FLOAT_EQ(w.fog.visibility_range, 0);
  EXPECT_FALSE(w.headlight);
  EXPECT_EQ(w.warnings.size(), warnings + 2);  // BadBackground, BadFog
  // None bound: the defaults.
  EXPECT_EQ(u.apply_bindings(w, {}, {}, {}, body).environment, 3u);
  EXPECT_FALSE(w.backdrop.present);
  expect_near(w.background, {0, 0, 0});
  EXPECT_FLOAT_EQ(w.fog.visibility_range, 0);
  EXPECT_TRUE(w.headlight);
}

TEST(WorldUpdate, LightsViewpointsAndTextureTransformsFollowTheirFields) {
  auto t = world_from_text(R"(
    DEF VA Viewpoint { position 0 0 5 }
    DEF VB Viewpoint { position 1 2 3 description "b" }
    DEF L PointLight { on FALSE }
    DEF D DirectionalLight { }
    Shape { appearance Appearance { texture PixelTexture { image 1 1 3 0xff0000 }
                                    textureTransform DEF TT TextureTransform { } }
            geometry Box { } })");
  World& w = t->world;
  const vrml::Scene& scene = *t->parsed.scene;
  ASSERT_EQ(w.lights.size(), 2u);  // top-level DirectionalLights first
  EXPECT_EQ(w.lights[0].source, def(scene, "D"));
  EXPECT_EQ(w.lights[1].source, def(scene, "L"));
  EXPECT_FALSE(w.lights[1].on);
  const WorldUpdater u(w);
  EXPECT_TRUE(u.draws_from(def(scene, "L")) && u.draws_from(def(scene, "VB")) &&
              u.draws_from(def(scene, "TT")));
  Values v;
  v.v[{def(scene, "L"), "on"}] = true;
  v.v[{def(scene, "L"), "intensity"}] = 2.0f;  // clamped as build_world does
  v.v[{def(scene, "L"), "location"}] = vrml::Vec3f{1, 2, 3};
  v.v[{def(scene, "D"), "color"}] = vrml::Color{1, 0, 0};
  v.v[{def(scene, "VA"), "position"}] = vrml::Vec3f{0, 0, 9};
  v.v[{def(scene, "VB"), "fieldOfView"}] = 4.0f;  // out of (0, pi): the default
  v.v[{def(scene, "TT"), "translation"}] = vrml::Vec2f{0.5f, 0};
  const std::vector<const vrml::Node*> changed{def(scene, "L"), def(scene, "D"), def(scene, "VA"),
                                               def(scene, "VB"), def(scene, "TT")};
  const WorldUpdateStats st = u.apply(w, changed, v.lookup());
  EXPECT_EQ(st.lights, 2u);
  EXPECT_EQ(st.viewpoint, 1u);  // VA is the bound one
  EXPECT_EQ(st.texture_transforms, 1u);
  EXPECT_EQ(st.structure, 0u);
  EXPECT_TRUE(w.lights[1].on);
  EXPECT_FLOAT_EQ(w.lights[1].intensity, 1);
  expect_near(w.lights[1].location, {1, 2, 3});
  expect_near(w.lights[0].color, {1, 0, 0});
  expect_near(w.viewpoint.position, {0, 0, 9});
  expect_near(w.viewpoints[0].position, {0, 0, 9});
  EXPECT_FLOAT_EQ(w.viewpoints[1].field_of_view, 0.785398f);
  ASSERT_EQ(w.shapes.size(), 1u);
  EXPECT_FLOAT_EQ(w.shapes[0].texture_matrix[2][0], 0.5f);
  // VB bound: World::viewpoint is its entry; the same binding again changes nothing.
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : v.lookup()(n, name);
  };
  WorldUpdater::Bindings bound;
  bound.viewpoint = {def(scene, "VB")};
  EXPECT_EQ(u.apply_bindings(w, bound, {}, {}, body).viewpoint, 1u);
  EXPECT_EQ(w.viewpoint.description, "b");
  expect_near(w.viewpoint.position, {1, 2, 3});
  EXPECT_EQ(u.apply_bindings(w, bound, {}, {}, body).viewpoint, 0u);
  bound.viewpoint = {};  // the stack emptied: the view stays
  EXPECT_EQ(u.apply_bindings(w, bound, {}, {}, body).viewpoint, 0u);
  EXPECT_EQ(w.viewpoint.source, def(scene, "VB"));
}

TEST(WorldUpdate, ATextureSourceChangeAsksForTheWorldBuiltAgainWhichLoadsIt) {
  auto t = world_from_text(R"(
    Shape { appearance Appearance { texture DEF P PixelTexture { image 1 1 3 0xff0000 } }
            geometry Box { } }
    DEF B Background { frontUrl "none.png" })");
  World& w = t->world;
  const vrml::Scene& scene = *t->parsed.scene;
  const WorldUpdater u(w);
  Values v;
  vrml::Image blue;
  blue.width = blue.height = 1;
  blue.components = 3;
  blue.pixels = {0x0000ff};
  v.v[{def(scene, "P"), "image"}] = blue;
  // The Background's urls as loaded: nothing to do; another list: built again.
  v.v[{def(scene, "B"), "frontUrl"}] = std::vector<std::string>{"none.png"};
  const std::vector<const vrml::Node*> b{def(scene, "B")};
  EXPECT_EQ(u.apply(w, b, v.lookup()).structure, 0u);
  v.v[{def(scene, "B"), "frontUrl"}] = std::vector<std::string>{"other.png"};
  EXPECT_EQ(u.apply(w, b, v.lookup()).structure, 1u);
  const std::vector<const vrml::Node*> p{def(scene, "P")};
  EXPECT_EQ(u.apply(w, p, v.lookup()).structure, 1u);
  World next;
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : v.lookup()(n, name);
  };
  ASSERT_TRUE(rebuild_world(scene, {}, p, {}, {}, v.lookup(), body, next).ok());
  ASSERT_EQ(next.shapes.size(), 1u);
  ASSERT_GE(next.shapes[0].texture, 0);
  const Image& img = next.textures[static_cast<std::size_t>(next.shapes[0].texture)].image;
  ASSERT_EQ(img.width, 1);
  EXPECT_EQ(img.pixel(0, 0)[0], 0);
  EXPECT_EQ(img.pixel(0, 0)[2], 255);
  EXPECT_EQ(next.backgrounds[0].panorama_urls[0], std::vector<std::string>{"other.png"});
}

// A structural change built again from the World drawn before (rebuild_world with `previous`)
// and without it: the two draw the same (test::expect_same_world), and the stats of the first.
RebuildStats rebuild_both(const vrml::Scene& scene, const World& previous,
                          std::span<const vrml::Node* const> changed, const Values& v,
                          World* out = nullptr) {
  const FieldLookup top = v.lookup();
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(n, name);
  };
  World incremental, full;
  RebuildStats st;
  EXPECT_TRUE(
      rebuild_world(scene, {}, changed, {}, {}, top, body, previous, incremental, &st).ok());
  EXPECT_TRUE(rebuild_world(scene, {}, changed, {}, {}, top, body, full).ok());
  test::expect_same_world(incremental, full);
  EXPECT_EQ(st.meshes_built + st.meshes_reused, incremental.meshes.size());
  if (out) *out = std::move(incremental);
  return st;
}

vrml::Node* node(const vrml::Scene& scene, std::string_view name) {
  return const_cast<vrml::Node*>(def(scene, name));
}

// Five face sets: A in G1 and (USE) in G2, B in G2, C and D the choices of a Switch, E a LOD's
// first level; New a Shape no group holds yet (a Script's field keeps it, as a Script that
// made it by createVrmlFromString would), Big a Coordinate nothing draws.
const char* kGroups = R"(
    DEF Holder Group { }
    DEF G1 Transform { translation -2 0 0 children [
      DEF A Shape { geometry DEF IA IndexedFaceSet { coord DEF CA Coordinate {
        point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } } ] }
    DEF G2 Transform { translation 2 0 0 children [
      DEF B Shape { geometry IndexedFaceSet { coord Coordinate {
        point [ 0 0 0, 2 0 0, 0 2 0 ] } coordIndex [ 0 1 2 ] } }
      USE A ] }
    DEF SW Switch { whichChoice 0 choice [
      DEF C Shape { geometry IndexedFaceSet { coord Coordinate {
        point [ 0 0 0, 3 0 0, 0 3 0 ] } coordIndex [ 0 1 2 ] } }
      DEF D Shape { geometry IndexedFaceSet { coord Coordinate {
        point [ 0 0 0, 4 0 0, 0 4 0 ] } coordIndex [ 0 1 2 -1 0 1 3 ] } } ] }
    DEF L LOD { range [ 10 ] level [
      DEF E Shape { geometry IndexedLineSet { coord Coordinate {
        point [ 0 0 0, 5 0 0 ] } coordIndex [ 0 1 ] } }
      DEF Empty Group { } ] }
    DEF Spare Script { field SFNode keep DEF New Shape { geometry IndexedFaceSet { coord
      Coordinate { point [ 0 0 0, 6 0 0, 0 6 0 ] } coordIndex [ 0 1 2 ] } } }
    DEF Big Coordinate { point [ 0 0 0, 9 0 0, 0 9 0 ] })";

TEST(WorldUpdate, ARebuildFromTheDrawnWorldTakesTheMeshesTheChangeLeft) {
  auto t = world_from_text(kGroups);
  const vrml::Scene& scene = *t->parsed.scene;
  ASSERT_EQ(t->world.meshes.size(), 5u);
  ASSERT_EQ(t->world.warnings.size(), 1u);  // D's index 3: a bad face, carried with its mesh
  Values v;
  // Children added (a new Shape and a USE): only the new Shape's mesh is built.
  v.v[{def(scene, "Holder"), "children"}] =
      std::vector<vrml::Node*>{node(scene, "New"), node(scene, "B")};
  const std::vector<const vrml::Node*> holder{def(scene, "Holder")};
  World next;
  RebuildStats st = rebuild_both(scene, t->world, holder, v, &next);
  EXPECT_EQ(st.meshes_reused, 5u);
  EXPECT_EQ(st.meshes_built, 1u);
  EXPECT_EQ(next.shapes.size(), t->world.shapes.size() + 2);
  // Each mesh taken keeps its identity (a Renderer keeps its GPU copy); the new one (first: in
  // Holder) has its own.
  std::vector<std::uint64_t> before = t->world.mesh_ids, after = next.mesh_ids;
  ASSERT_EQ(after.size(), 6u);
  EXPECT_EQ(std::count(before.begin(), before.end(), after[0]), 0);
  EXPECT_NE(after[0], 0u);
  after.erase(after.begin());
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(after, before);
  // Built again from that World: children removed (B from G2; A stays in G1), nothing built.
  v.v[{def(scene, "G2"), "children"}] = std::vector<vrml::Node*>{node(scene, "A")};
  const std::vector<const vrml::Node*> both{def(scene, "Holder"), def(scene, "G2")};
  st = rebuild_both(scene, next, both, v);
  EXPECT_EQ(st.meshes_built, 0u);
  EXPECT_EQ(st.meshes_reused, 6u);
}

TEST(WorldUpdate, ARebuildTakesMovedSharedSwitchedAndLodChildrensMeshes) {
  auto t = world_from_text(kGroups);
  const vrml::Scene& scene = *t->parsed.scene;
  Values v;
  // A moved from G1 to G2 (where a USE of it is already), B dropped; the Switch's choices
  // reordered with New among them; the LOD's levels swapped.
  v.v[{def(scene, "G1"), "children"}] = std::vector<vrml::Node*>{};
  v.v[{def(scene, "G2"), "children"}] =
      std::vector<vrml::Node*>{node(scene, "A"), node(scene, "A")};
  v.v[{def(scene, "SW"), "choice"}] =
      std::vector<vrml::Node*>{node(scene, "D"), node(scene, "New"), node(scene, "C")};
  v.v[{def(scene, "L"), "level"}] =
      std::vector<vrml::Node*>{node(scene, "Empty"), node(scene, "E")};
  const std::vector<const vrml::Node*> changed{def(scene, "G1"), def(scene, "G2"), def(scene, "SW"),
                                               def(scene, "L")};
  World next;
  const RebuildStats st = rebuild_both(scene, t->world, changed, v, &next);
  EXPECT_EQ(st.meshes_reused, 4u);  // A, C, D, E
  EXPECT_EQ(st.meshes_built, 1u);   // New
  ASSERT_EQ(next.lods.size(), 2u);
  EXPECT_EQ(next.shapes.size(), 6u);  // A twice, D, New, C, E
}

TEST(WorldUpdate, ARebuildBuildsAgainAMeshGivenAnotherCoordinate) {
  auto t = world_from_text(kGroups);
  const vrml::Scene& scene = *t->parsed.scene;
  Values v;
  v.v[{def(scene, "IA"), "coord"}] = node(scene, "Big");
  const std::vector<const vrml::Node*> changed{def(scene, "IA")};
  World next;
  const RebuildStats st = rebuild_both(scene, t->world, changed, v, &next);
  EXPECT_EQ(st.meshes_reused, 4u);
  EXPECT_EQ(st.meshes_built, 1u);  // A's, from Big
  EXPECT_NEAR(next.meshes[0].bounds.max.x, 9, 1e-5);
}

TEST(WorldUpdate, ARebuildTakesAMeshAsTheRunningWorldMorphedIt) {
  // A's Coordinate changed since the load (its mesh rebuilt in the drawn World), then children
  // added: the mesh taken is the morphed one, as the full rebuild makes it from the changes.
  auto t = world_from_text(kGroups);
  const vrml::Scene& scene = *t->parsed.scene;
  Values v;
  v.v[{def(scene, "CA"), "point"}] = std::vector<vrml::Vec3f>{{0, 0, 0}, {7, 0, 0}, {0, 7, 0}};
  const WorldUpdater u(t->world);
  const std::vector<const vrml::Node*> ca{def(scene, "CA")};
  EXPECT_EQ(u.apply(t->world, ca, v.lookup()).meshes, 1u);
  v.v[{def(scene, "Holder"), "children"}] = std::vector<vrml::Node*>{node(scene, "A")};
  const std::vector<const vrml::Node*> since_load{def(scene, "CA"), def(scene, "Holder")};
  World next;
  const RebuildStats st = rebuild_both(scene, t->world, since_load, v, &next);
  EXPECT_EQ(st.meshes_reused, 5u);
  EXPECT_EQ(st.meshes_built, 0u);
  EXPECT_NEAR(next.meshes[0].bounds.max.x, 7, 1e-5);
}

TEST(WorldUpdate, ARebuildFromAWorldWhoseVertexDataWasFreedTakesItsIdentities) {
  auto t = world_from_text(kGroups);
  const vrml::Scene& scene = *t->parsed.scene;
  World drawn = t->world;
  drawn.meshes.clear();  // as hanim-view does after uploading
  Values v;
  v.v[{def(scene, "Holder"), "children"}] = std::vector<vrml::Node*>{node(scene, "New")};
  const FieldLookup top = v.lookup();
  const WorldUpdater::BodyLookup body = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                            std::string_view name) -> const vrml::Value* {
    return f ? nullptr : top(n, name);
  };
  const std::vector<const vrml::Node*> holder{def(scene, "Holder")};
  World next;
  RebuildStats st;
  ASSERT_TRUE(rebuild_world(scene, {}, holder, {}, {}, top, body, drawn, next, &st).ok());
  EXPECT_EQ(st.meshes_reused, 5u);
  ASSERT_EQ(next.meshes.size(), 6u);
  EXPECT_EQ(next.shapes.size(), t->world.shapes.size() + 1);  // none dropped for its empty data
  EXPECT_FALSE(next.meshes[0].indices.empty());               // New's, built (Holder is first)
  for (std::size_t i = 1; i < next.meshes.size(); ++i) {
    EXPECT_TRUE(next.meshes[i].indices.empty()) << i;  // taken: on the GPU
    EXPECT_EQ(next.mesh_ids[i], t->world.mesh_ids[i - 1]) << i;
  }
}

TEST(WorldUpdate, ARebuildOfProtoInstancesDrawsAsTheFullRebuild) {
  // A body's face set is one mesh for both instances (it depends on no IS), read in the last
  // instance's expansion; dropping or reordering instances changes which: built again then.
  auto t = world_from_text(R"(
    PROTO P [ field SFColor c 1 0 0 field MFNode extra [ ] ] {
      Group { children [
        Shape { appearance Appearance { material Material { diffuseColor IS c } }
                geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
                                          coordIndex [ 0 1 2 ] } }
        Group { children IS extra } ] } }
    DEF PG Group { children [ DEF P1 P { }, DEF P2 P { c 0 1 0 } ] }
    DEF Spare Script { field SFNode keep DEF New Shape { geometry Box { } } })");
  const vrml::Scene& scene = *t->parsed.scene;
  const std::vector<const vrml::Node*> pg{def(scene, "PG")};
  for (const auto& kids :
       {std::vector<vrml::Node*>{node(scene, "P1")},
        std::vector<vrml::Node*>{node(scene, "P2"), node(scene, "P1")},
        std::vector<vrml::Node*>{node(scene, "P1"), node(scene, "P2"), node(scene, "New")}}) {
    Values v;
    v.v[{def(scene, "PG"), "children"}] = kids;
    (void)rebuild_both(scene, t->world, pg, v);
  }
  Values v;
  v.v[{def(scene, "PG"), "children"}] =
      std::vector<vrml::Node*>{node(scene, "P1"), node(scene, "P2"), node(scene, "New")};
  EXPECT_EQ(rebuild_both(scene, t->world, pg, v).meshes_reused, 1u);  // P2's expansion still last
}

}  // namespace
}  // namespace hanim::render
