// A running world's field changes carried into a built World: what a VRML97 runtime (or anything
// else that holds current field values) changed in the scene's nodes, applied to the flattened
// tree that a Renderer draws. GL-free and runtime-free: the values come through a lookup the
// caller gives (hanim-view passes hanim::runtime::Runtime::value), so render does not depend on
// the runtime and the runtime knows nothing of render.
//
// What it carries today:
// - Transform fields (translation, rotation, scale, scaleOrientation, center) into
//   WorldNode::local, for every WorldNode whose source is the changed node: plain Transforms,
//   and PROTO instances that stand for a transform (H-Anim Joints and Humanoids, whose skin then
//   follows their joints). A PROTO instance's own interface fields of those names are read.
// - Material fields (diffuseColor, emissiveColor, specularColor, ambientIntensity, shininess,
//   transparency) into ShapeData::material of every shape whose Material it is
//   (ShapeData::material_node).
// - The fields meshes are made of (World::mesh_sources): a change to a Coordinate's point, a
//   Normal's vector, a Color's color, a TextureCoordinate's point, or to the IndexedFaceSet,
//   IndexedLineSet, PointSet, ElevationGrid, Extrusion or Text node itself, rebuilds each mesh
//   made from that node (render::rebuild_mesh, build_world's own code) into World::meshes and
//   counts up its World::mesh_revisions; Renderer::update_state uploads those meshes again.
//   Only the meshes of changed nodes are rebuilt, each once per apply().
// - The bound Background, Fog and NavigationInfo (apply_bindings): which one is drawn, and its
//   fields (skyColor, groundAngle, color, visibilityRange, fogType, headlight, ...).
// - Node-valued fields are not carried but seen: a changed grouping node whose children (a Shape
//   whose geometry, a face set whose coord, ...) are other nodes than the World was built with
//   counts in WorldUpdateStats::structure, and the caller builds the World again
//   (rebuild_world: build_world with the running world's node fields, then a new WorldUpdater
//   applying every node the runtime changed since load; given the World drawn before, the face
//   and line set meshes the change did not touch are taken from it, not built or uploaded again).
// - Switch whichChoice into WorldLod::which of the Switch's WorldLod (build_world builds every
//   choice, drawn as chosen): the drawn choice changes, picking and world_bounds follow. A
//   choice not drawn at load has no Viewpoint, NavigationInfo, Background, Fog or lights built.
// apply_all() takes a runtime's two lists of one timestamp (top-level nodes, PROTO body nodes)
// together, without drawing a Joint instance twice.
// - Lights (DirectionalLight, PointLight, SpotLight: on, intensity, ambientIntensity, color,
//   location, direction, attenuation, radius, beamWidth, cutOffAngle) into World::lights.
// - Viewpoints' position, orientation, fieldOfView and description into World::viewpoints, and
//   the bound one into World::viewpoint (apply_bindings binds another;
//   WorldUpdateStats::viewpoint).
// - TextureTransform fields into ShapeData::texture_matrix.
// - Texture sources (an ImageTexture's url, a PixelTexture's image, a Background's panorama
//   urls) are loaded at build: a change counts in WorldUpdateStats::structure, and the World
//   built again (rebuild_world) loads the new ones.
// Not yet: a skinned mesh's rest boxes
// (ShapeData::joint_boxes) after a rebuild. A PROTO body's geometry gets a mesh per instance when
// its fields are IS-bound or a ROUTE of the body changes it or its property nodes; one changed
// otherwise (by a Script's directOutput) is one mesh for all instances, which follows the first.
//
// Ownership: a WorldUpdater holds indices into the World it was made from and pointers to the
// scene's nodes (owned by the Scene); it is valid while that World keeps its node, shape, LOD
// and mesh_sources lists. Nothing here throws except std::bad_alloc, nothing prints.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "hanim/render/world.hpp"
#include "hanim/vrml/scene.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::render {

// The current value of `node`'s field or exposedField `name`, or null when the node has none of
// that name (or is not known to the caller). The pointer is read at once, not kept.
using FieldLookup =
    std::function<const vrml::Value*(const vrml::Node* node, std::string_view name)>;

// What one apply() changed in the World.
struct WorldUpdateStats {
  std::size_t transforms = 0;  // WorldNode::local values recomputed
  std::size_t materials = 0;   // ShapeData::material values rewritten
  std::size_t meshes = 0;      // World::meshes rebuilt (their World::mesh_revisions counted up)
  std::size_t switches = 0;    // WorldLod::which values of Switches rewritten
  // World::backdrop, fog and the NavigationInfo values (headlight, ...) rewritten
  // (apply_bindings).
  std::size_t environment = 0;
  std::size_t lights = 0;  // World::lights values rewritten (on, intensity, color, location, ...)
  // World::viewpoint rewritten: the bound Viewpoint's position, orientation or fieldOfView
  // changed, or another one was bound (apply_bindings). A viewer moves its camera there (the
  // jump of clause 6.53).
  std::size_t viewpoint = 0;
  std::size_t texture_transforms = 0;  // ShapeData::texture_matrix values rewritten
  // Node-valued fields (World::node_fields) that hold other nodes now, and textures whose source
  // changed (an ImageTexture's url, a PixelTexture's image, a Background's panorama urls): the
  // World no longer shows the scene and must be built again (build_world with the running
  // world's node fields and texture sources), which apply() does not do.
  std::size_t structure = 0;
  [[nodiscard]] bool any() const {
    return transforms + materials + meshes + switches + environment + lights + viewpoint +
               texture_transforms + structure >
           0;
  }
  WorldUpdateStats& operator+=(const WorldUpdateStats& o) {
    transforms += o.transforms;
    materials += o.materials;
    meshes += o.meshes;
    switches += o.switches;
    environment += o.environment;
    lights += o.lights;
    viewpoint += o.viewpoint;
    texture_transforms += o.texture_transforms;
    structure += o.structure;
    return *this;
  }
};

class WorldUpdater {
 public:
  // Indexes `world`: which WorldNodes, shapes and meshes stand for which scene node. `options`
  // give the limits meshes are rebuilt under (those `world` was built with).
  explicit WorldUpdater(const World& world, const WorldOptions& options = {});

  // Reads the current fields of each `changed` node through `lookup` and rewrites what they
  // determine in `world` (the World this updater was made from). Nodes it does not draw from
  // (sensors, interpolators, nodes of other types) are passed over. A field `lookup` does not
  // know keeps the VRML97 default for a Transform (the file's value is what a runtime reports
  // for a field nothing changed) and the World's current value for a Material.
  WorldUpdateStats apply(World& world, std::span<const vrml::Node* const> changed,
                         const FieldLookup& lookup) const;

  // The same for nodes of PROTO bodies, each with its expansion (a runtime's, matched to the
  // World's WorldNode::frame by vrml::same_expansion): `lookup` reads that expansion's fields.
  // Transforms, Switches and meshes (a body's Materials are not matched to their expansion yet). A
  // rebuilt mesh reads the fields of its own expansion through `lookup`, those of the top level
  // with a null frame, and the scene's for any other frame.
  struct BodyChange {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
  };
  using BodyLookup = std::function<const vrml::Value*(
      const vrml::Node* node, const vrml::InstanceFrame* frame, std::string_view name)>;
  WorldUpdateStats apply_in_bodies(World& world, std::span<const BodyChange> changed,
                                   const BodyLookup& lookup) const;

  // apply() and apply_in_bodies() together, as a runtime's changes of one timestamp come. A
  // top-level PROTO instance drawn as its body's first node (an H-Anim Joint), whose body node
  // changed too, is drawn from that body node alone: it has the fields the instance does not
  // pass through IS, and reading the instance as well would be the same work twice.
  WorldUpdateStats apply_all(World& world, std::span<const vrml::Node* const> changed,
                             std::span<const BodyChange> bodies, const FieldLookup& lookup,
                             const BodyLookup& body_lookup) const;

  // The bound Background, Fog and NavigationInfo (a runtime's tops of their stacks, clause
  // 4.6.10; a null node: none bound, so the defaults: a black sky, no fog, the headlight on).
  struct Bound {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
  };
  struct Bindings {
    Bound background, fog, navigation;
    // The bound Viewpoint: World::viewpoint becomes its entry of World::viewpoints. Null (the
    // stack emptied, or a caller that leaves the camera alone) and one the World does not have
    // (inside an Inline, a hidden choice) leave World::viewpoint as it is.
    Bound viewpoint;
  };
  // Makes `world` draw `bound`: World::backdrop (and World::background), World::fog, and
  // headlight, avatar_size and visibility_limit, each read through `lookup` (read_background,
  // read_fog) when the bound node is not the one the World draws now or is among `changed` /
  // `bodies` (its skyColor, visibilityRange, ... changed). A Background keeps the panorama
  // faces build_world loaded for it (apply() counts a changed url in `structure`). And
  // World::viewpoint: the bound Viewpoint's entry of World::viewpoints when it is another one.
  // BadBackground and BadFog warnings of the new values go to world.warnings.
  WorldUpdateStats apply_bindings(World& world, const Bindings& bound,
                                  std::span<const vrml::Node* const> changed,
                                  std::span<const BodyChange> bodies,
                                  const BodyLookup& lookup) const;

  // True when some WorldNode or shape of the World stands for `node`.
  [[nodiscard]] bool draws_from(const vrml::Node* node) const {
    return transforms_.contains(node) || materials_.contains(node) || meshes_.contains(node) ||
           switches_.contains(node) || node_fields_.contains(node) || lights_.contains(node) ||
           viewpoints_.contains(node) || texture_transforms_.contains(node) ||
           media_.contains(node);
  }

 private:
  struct MeshUse {
    int mesh = -1;                               // World::meshes
    const vrml::InstanceFrame* frame = nullptr;  // the expansion the node is read in there
  };
  void rebuild(World& world, int mesh, const LiveFieldLookup& live, WorldUpdateStats& st) const;

  std::unordered_map<const vrml::Node*, std::vector<int>> transforms_;   // -> World::nodes
  std::unordered_map<const vrml::Node*, std::vector<int>> materials_;    // -> World::shapes
  std::unordered_map<const vrml::Node*, std::vector<MeshUse>> meshes_;   // MeshSource::inputs
  std::unordered_map<const vrml::Node*, std::vector<int>> switches_;     // -> World::lods
  std::unordered_map<const vrml::Node*, std::vector<int>> node_fields_;  // World::node_fields
  std::unordered_map<const vrml::Node*, std::vector<int>> lights_;       // -> World::lights
  std::unordered_map<const vrml::Node*, std::vector<int>> viewpoints_;   // -> World::viewpoints
  // TextureTransform nodes -> World::shapes whose texture_matrix they make.
  std::unordered_map<const vrml::Node*, std::vector<int>> texture_transforms_;
  // What textures were loaded from: ImageTexture / PixelTexture nodes (-> World::shapes) and
  // Backgrounds with a panorama (-> -1 - World::backgrounds index).
  std::unordered_map<const vrml::Node*, std::vector<int>> media_;
  // Lights, Viewpoints, TextureTransforms and texture sources of `n` in `frame` read again.
  void refresh(World& world, const vrml::Node* n, const vrml::InstanceFrame* frame,
               const FieldLookup& lookup, WorldUpdateStats& st) const;
  // Whether `n`'s node-valued fields (in `frame`) hold other nodes than the World was built with.
  std::size_t restructured(const World& world, const vrml::Node* n,
                           const vrml::InstanceFrame* frame, const FieldLookup& lookup) const;
  WorldOptions options_;
};

// `out` built again for a running world whose node-valued fields changed
// (WorldUpdateStats::structure): build_world with the node fields `body_lookup` gives, then
// every node the runtime changed since the load (`changed`, `bodies`: e.g.
// runtime::Runtime::changed_since_load) applied by a WorldUpdater of the new World, and `bound`.
// `out` is replaced (also on failure: TooManyNodes, as build_world); the caller uploads it and
// makes a new WorldUpdater for it. The whole world is built: a cost of load time, not of a frame.
[[nodiscard]] Status rebuild_world(const vrml::Scene& scene, const WorldOptions& options,
                                   std::span<const vrml::Node* const> changed,
                                   std::span<const WorldUpdater::BodyChange> bodies,
                                   const WorldUpdater::Bindings& bound, const FieldLookup& lookup,
                                   const WorldUpdater::BodyLookup& body_lookup, World& out);

// What a rebuild_world from a previous World built and took.
struct RebuildStats {
  std::size_t meshes_built = 0;   // built from the scene (and the running world's values)
  std::size_t meshes_reused = 0;  // taken from the previous World, neither built nor uploaded again
};

// rebuild_world for a structural change of a running world drawn as `previous` (the World of
// the same scene built with the same options, by build_world or rebuild_world, that this
// running world's WorldUpdater has kept current; it is read, not changed, and must not be
// `out`): the same World as the rebuild_world above draws, but each face and line set mesh
// `previous` has from the same geometry node, PROTO expansion, Coordinate, Normal, Color and
// TextureCoordinate (and the same need of texture coordinates) is taken from it, with its
// World::mesh_ids, instead of being built again: the meshes of the subtrees a change did not
// touch. A Renderer that has `previous` uploaded (and each mesh WorldUpdater rebuilt since,
// Renderer::update_state) then uploads only the meshes built anew; a mesh taken has no vertex
// data in `out` when the caller freed `previous`'s. Built anew: the other meshes (primitives,
// ElevationGrid, Extrusion, PointSet, Text; skinned face sets; a geometry given other property
// nodes), the node, shape, light and LOD lists and the textures. `stats` (when given) counts.
[[nodiscard]] Status rebuild_world(const vrml::Scene& scene, const WorldOptions& options,
                                   std::span<const vrml::Node* const> changed,
                                   std::span<const WorldUpdater::BodyChange> bodies,
                                   const WorldUpdater::Bindings& bound, const FieldLookup& lookup,
                                   const WorldUpdater::BodyLookup& body_lookup,
                                   const World& previous, World& out,
                                   RebuildStats* stats = nullptr);

// T * C * R * SR * S * -SR * -C (clause 6.52): a Transform's matrix, as build_world composes it.
[[nodiscard]] Mat4 compose_transform(Vec3 translation, Quat rotation, Vec3 scale,
                                     Quat scale_orientation, Vec3 center);

}  // namespace hanim::render
