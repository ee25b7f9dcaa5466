// A hanim::runtime::Runtime's values carried into a World by a WorldUpdater, for the tests of
// world_update.hpp (the Runtime and the updater are the caller's; nothing is kept).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "hanim/render/world_update.hpp"
#include "hanim/runtime/runtime.hpp"

namespace hanim::render::test {

// A lookup of `rt`'s current top-level values (rt must outlive it).
inline FieldLookup values_of(const runtime::Runtime& rt) {
  return [&rt](const vrml::Node* n, std::string_view f) { return rt.value(n, f); };
}

// Advances `rt` to `time` and carries its PROTO body changes into `world`.
inline WorldUpdateStats step_bodies(runtime::Runtime& rt, const WorldUpdater& u, World& world,
                                    double time) {
  rt.advance(time);
  std::vector<WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : rt.changed_in_bodies())
    bodies.push_back({b.node, b.frame});
  return u.apply_in_bodies(world, bodies,
                           [&rt](const vrml::Node* n, const vrml::InstanceFrame* f,
                                 std::string_view name) { return rt.value(n, f, name); });
}

// A lookup of `rt`'s values in PROTO bodies and at the top level (null frame).
inline WorldUpdater::BodyLookup body_values_of(const runtime::Runtime& rt) {
  return [&rt](const vrml::Node* n, const vrml::InstanceFrame* f, std::string_view name) {
    return rt.value(n, f, name);
  };
}

// `rt`'s bound Background, Fog, NavigationInfo and Viewpoint.
inline WorldUpdater::Bindings bindings_of(const runtime::Runtime& rt) {
  const auto bound = [&rt](std::string_view type) {
    const runtime::Runtime::BoundNode b = rt.bound(type);
    return WorldUpdater::Bound{b.node, b.frame};
  };
  return {bound("Background"), bound("Fog"), bound("NavigationInfo"), bound("Viewpoint")};
}

// Whether two Worlds of one scene draw the same: the same node, shape, LOD, light, skin and
// node-field lists, the same meshes (vertex data where both have it) and warnings. Frames are
// compared by expansion; mesh identities and revisions are not compared.
inline void expect_same_world(const World& a, const World& b) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].parent, b.nodes[i].parent) << "node " << i;
    EXPECT_EQ(a.nodes[i].source, b.nodes[i].source) << "node " << i;
    EXPECT_EQ(a.nodes[i].local, b.nodes[i].local) << "node " << i;
    EXPECT_EQ(a.nodes[i].billboard, b.nodes[i].billboard) << "node " << i;
    EXPECT_TRUE(vrml::same_expansion(a.nodes[i].frame, b.nodes[i].frame)) << "node " << i;
  }
  ASSERT_EQ(a.shapes.size(), b.shapes.size());
  for (std::size_t i = 0; i < a.shapes.size(); ++i) {
    const ShapeData &x = a.shapes[i], &y = b.shapes[i];
    EXPECT_EQ(x.node, y.node) << "shape " << i;
    EXPECT_EQ(x.mesh, y.mesh) << "shape " << i;
    EXPECT_EQ(x.texture, y.texture) << "shape " << i;
    EXPECT_EQ(x.material.diffuse, y.material.diffuse) << "shape " << i;
    EXPECT_EQ(x.material.emissive, y.material.emissive) << "shape " << i;
    EXPECT_EQ(x.material.transparency, y.material.transparency) << "shape " << i;
    EXPECT_EQ(x.light_mask, y.light_mask) << "shape " << i;
    EXPECT_EQ(x.collide, y.collide) << "shape " << i;
    EXPECT_EQ(x.skin, y.skin) << "shape " << i;
    EXPECT_EQ(x.lod, y.lod) << "shape " << i;
    EXPECT_EQ(x.lod_level, y.lod_level) << "shape " << i;
    EXPECT_EQ(x.shape_node, y.shape_node) << "shape " << i;
    EXPECT_EQ(x.material_node, y.material_node) << "shape " << i;
    EXPECT_EQ(x.texture_matrix, y.texture_matrix) << "shape " << i;
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  ASSERT_EQ(a.mesh_sources.size(), b.mesh_sources.size());
  for (std::size_t i = 0; i < a.meshes.size(); ++i) {
    const MeshData &x = a.meshes[i], &y = b.meshes[i];
    EXPECT_EQ(x.primitive, y.primitive) << "mesh " << i;
    EXPECT_EQ(x.positions, y.positions) << "mesh " << i;
    EXPECT_EQ(x.normals, y.normals) << "mesh " << i;
    EXPECT_EQ(x.colors, y.colors) << "mesh " << i;
    EXPECT_EQ(x.texcoords, y.texcoords) << "mesh " << i;
    EXPECT_EQ(x.indices, y.indices) << "mesh " << i;
    EXPECT_EQ(x.points, y.points) << "mesh " << i;
    EXPECT_EQ(x.solid, y.solid) << "mesh " << i;
    const MeshSource &p = a.mesh_sources[i], &q = b.mesh_sources[i];
    EXPECT_EQ(p.geometry, q.geometry) << "mesh " << i;
    EXPECT_EQ(p.textured, q.textured) << "mesh " << i;
    EXPECT_EQ(p.keep_points, q.keep_points) << "mesh " << i;
    ASSERT_EQ(p.inputs.size(), q.inputs.size()) << "mesh " << i;
    for (std::size_t k = 0; k < p.inputs.size(); ++k) {
      EXPECT_EQ(p.inputs[k].node, q.inputs[k].node) << "mesh " << i;
      EXPECT_TRUE(vrml::same_expansion(p.inputs[k].frame, q.inputs[k].frame)) << "mesh " << i;
    }
  }
  ASSERT_EQ(a.lods.size(), b.lods.size());
  for (std::size_t i = 0; i < a.lods.size(); ++i) {
    EXPECT_EQ(a.lods[i].node, b.lods[i].node) << "lod " << i;
    EXPECT_EQ(a.lods[i].which, b.lods[i].which) << "lod " << i;
    EXPECT_EQ(a.lods[i].levels, b.lods[i].levels) << "lod " << i;
    EXPECT_EQ(a.lods[i].parent_lod, b.lods[i].parent_lod) << "lod " << i;
    EXPECT_EQ(a.lods[i].range, b.lods[i].range) << "lod " << i;
  }
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    EXPECT_EQ(a.lights[i].node, b.lights[i].node) << "light " << i;
    EXPECT_EQ(a.lights[i].on, b.lights[i].on) << "light " << i;
    EXPECT_EQ(a.lights[i].color, b.lights[i].color) << "light " << i;
  }
  ASSERT_EQ(a.skins.size(), b.skins.size());
  for (std::size_t i = 0; i < a.skins.size(); ++i)
    EXPECT_EQ(a.skins[i].joint_nodes, b.skins[i].joint_nodes) << "skin " << i;
  ASSERT_EQ(a.node_fields.size(), b.node_fields.size());
  for (std::size_t i = 0; i < a.node_fields.size(); ++i) {
    EXPECT_EQ(a.node_fields[i].node, b.node_fields[i].node) << "node field " << i;
    EXPECT_EQ(a.node_fields[i].name, b.node_fields[i].name) << "node field " << i;
    EXPECT_EQ(a.node_fields[i].nodes, b.node_fields[i].nodes) << "node field " << i;
  }
  ASSERT_EQ(a.warnings.size(), b.warnings.size());
  for (std::size_t i = 0; i < a.warnings.size(); ++i)
    EXPECT_EQ(a.warnings[i].message, b.warnings[i].message) << "warning " << i;
  EXPECT_EQ(a.textures.size(), b.textures.size());
  EXPECT_EQ(a.viewpoint.source, b.viewpoint.source);
  EXPECT_EQ(a.background, b.background);
  EXPECT_EQ(a.headlight, b.headlight);
}

// Advances `rt` to `time` and carries all of it into `world` as hanim-view does: fields
// (apply_all), the bound Background, Fog and NavigationInfo (apply_bindings), and, when a
// node-valued field changed, the World built again (rebuild_world from the World it had, whose
// meshes the change did not touch are taken; `u` is then a new updater of it and `rebuilt`
// true), checked against the World built again without the previous one (expect_same_world).
// The stats of apply_all and apply_bindings; `rebuild` (when given) the rebuild's.
inline WorldUpdateStats step_all(runtime::Runtime& rt, std::unique_ptr<WorldUpdater>& u,
                                 const vrml::Scene& scene, World& world, bool* rebuilt = nullptr,
                                 RebuildStats* rebuild = nullptr) {
  std::vector<WorldUpdater::BodyChange> bodies;
  for (const runtime::Runtime::BodyNode& b : rt.changed_in_bodies())
    bodies.push_back({b.node, b.frame});
  WorldUpdateStats st =
      u->apply_all(world, rt.changed(), bodies, values_of(rt), body_values_of(rt));
  st += u->apply_bindings(world, bindings_of(rt), rt.changed(), bodies, body_values_of(rt));
  if (rebuilt) *rebuilt = st.structure > 0;
  if (st.structure == 0) return st;
  std::vector<const vrml::Node*> top;
  std::vector<runtime::Runtime::BodyNode> body_nodes;
  rt.changed_since_load(top, body_nodes);
  bodies.clear();
  for (const runtime::Runtime::BodyNode& b : body_nodes) bodies.push_back({b.node, b.frame});
  World next, full;
  RebuildStats stats;
  EXPECT_TRUE(rebuild_world(scene, {}, top, bodies, bindings_of(rt), values_of(rt),
                            body_values_of(rt), world, next, &stats)
                  .ok());
  EXPECT_EQ(stats.meshes_built + stats.meshes_reused, next.meshes.size());
  if (rebuild) *rebuild = stats;
  EXPECT_TRUE(rebuild_world(scene, {}, top, bodies, bindings_of(rt), values_of(rt),
                            body_values_of(rt), full)
                  .ok());
  expect_same_world(next, full);
  world = std::move(next);
  u = std::make_unique<WorldUpdater>(world);
  return st;
}

}  // namespace hanim::render::test
