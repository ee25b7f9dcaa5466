// A parsed VRML97 scene flattened for drawing: a transform tree, the shapes hanging off it (each
// referring to a shared mesh), lights, the bound Viewpoint, NavigationInfo and Background.
// Built once on the CPU (no GL); a Renderer uploads it; per frame only transforms change, and
// what a running world changes in it (world_update.hpp: WorldNode::local, ShapeData::material
// and texture_matrix, meshes rebuilt from their MeshSource, a Switch's WorldLod::which, lights,
// the bound Viewpoint).
//
// Nodes covered: Transform, Group, Switch (every choice is built, the one whichChoice names is
// drawn: a WorldLod whose level is not chosen by distance), LOD (every level is built; the level
// drawn is chosen per frame from the viewer's distance, see WorldLod), Billboard (turned toward
// the viewer per frame, see WorldBillboard), Collision (its children; never its proxy), Anchor
// (as a group), Inline (the parsed inline_scene), PROTO instances (the body's first node
// with IS resolved; an EXTERNPROTO that was not loaded is drawn as a Transform of its children /
// humanoidBody, which keeps H-Anim skeletons visible), Shape with Appearance / Material /
// ImageTexture / PixelTexture (a MovieTexture is not played: the shape is drawn with its material
// and a MovieNotPlayed warning) / TextureTransform, IndexedFaceSet, IndexedLineSet, PointSet, Box,
// Sphere, Cylinder, Cone, ElevationGrid, Extrusion, Text with FontStyle (text.hpp),
// DirectionalLight (scoped to its group), PointLight, SpotLight, the first Viewpoint,
// NavigationInfo, Background and Fog. The rest draw nothing in a still picture (sensors,
// interpolators, Script, Sound, WorldInfo) and are passed over (render::node_coverage lists
// each node and what becomes of it).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "hanim/hanim/math.hpp"
#include "hanim/render/bounds.hpp"
#include "hanim/render/elevation_extrusion.hpp"
#include "hanim/render/image.hpp"
#include "hanim/render/mesh.hpp"
#include "hanim/render/status.hpp"
#include "hanim/vrml/instance.hpp"
#include "hanim/vrml/resolver.hpp"
#include "hanim/vrml/scene.hpp"

namespace hanim::render {

// One transform in the flattened tree. A node shared by DEF/USE appears once per path.
struct WorldNode {
  int parent = -1;  // index into World::nodes, always smaller than this node's; -1: root
  Mat4 local;       // relative to the parent
  // The VRML node this transform stands for, for per-node overrides: for a PROTO instance (e.g.
  // an H-Anim Joint) the instance node, else the Transform itself. Owned by the Scene.
  const vrml::Node* source = nullptr;
  int billboard = -1;  // index into World::billboards when this node is one (local is identity)
  // The PROTO body expansion `source` is in (owned by the World's builder registry, which the
  // World keeps); null for a node at the top level. A running world's changes to body nodes
  // come with their expansion (vrml::same_expansion matches the two registries').
  const vrml::InstanceFrame* frame = nullptr;
};

// A VRML97 Billboard (clause 6.6): its WorldNode turns, each frame, about `axis` (in its parent's
// coordinates) so that its local Z axis points at the viewer; axis 0 0 0 turns it fully toward
// the viewer with its local Y along the viewer's up. compute_transforms with a Viewer applies it.
struct WorldBillboard {
  int node = -1;  // the WorldNode standing for the Billboard
  Vec3 axis{0, 1, 0};
};

// A VRML97 LOD (clause 6.26). Every level's shapes are in the World; each frame the level drawn
// is chosen from d, the viewer's distance to `center` in the LOD's coordinate system (`node`'s,
// scale included): level i for range[i-1] <= d < range[i] (level 0 below range[0], the last
// level from the last range on, and level 0 when range is empty, as the spec leaves that to the
// browser). A LOD inside a level of another one is drawn only while that level is.
struct WorldLod {
  int node = -1;  // the WorldNode whose coordinate system the LOD is in (-1: the root)
  Vec3 center{0, 0, 0};
  std::vector<float> range;
  int levels = 0;         // level count (a level that draws nothing still counts)
  int parent_lod = -1;    // the enclosing LOD (index into World::lods, smaller), -1 none
  int parent_level = -1;  // the level of parent_lod this LOD is in
  // A Switch (clause 6.46) is a WorldLod too: its choices are its levels, every one built, and
  // the level drawn is `which` (its whichChoice; none when out of range) whatever the viewer's
  // distance, so that a running world can change it (world_update.hpp). Choices not drawn do not
  // count in world_bounds. `source`: the Switch node (owned by the Scene), `frame` the body
  // expansion it is in (null: top level).
  bool is_switch = false;
  int which = -1;
  const vrml::Node* source = nullptr;
  const vrml::InstanceFrame* frame = nullptr;
  // A Collision's proxy (6.8), built as a Switch whose one choice is never drawn (which -1, no
  // source): what a navigating viewer collides with instead of the Collision's children.
  bool collision_proxy = false;
};

// VRML97 Material (clause 6.27); `lit` is false when the Appearance has no Material (then the
// spec draws unlit white, or the texture / vertex colours).
struct MaterialData {
  Vec3 diffuse{0.8f, 0.8f, 0.8f};
  float ambient_intensity = 0.2f;
  Vec3 specular{0, 0, 0};
  Vec3 emissive{0, 0, 0};
  float shininess = 0.2f;  // 0..1, times 128 for the exponent
  float transparency = 0;  // 0 opaque .. 1 clear
  bool lit = true;
};

// How a texture's alpha is drawn: the texture node's alphaChannel, an extension of Castle Game
// Engine (view3dscene) that this browser accepts on ImageTexture, MovieTexture and PixelTexture
// (docs/NODES.md). Auto is VRML97's behaviour: texture alpha blends (6.22, 4.14).
enum class TextureAlpha : std::uint8_t {
  Auto,      // blended when some texel is not opaque
  None,      // the alpha channel ignored: opaque
  Test,      // alpha tested: fragments under 0.5 alpha discarded, the rest opaque (no blending)
  Blending,  // blended
};

struct TextureData {
  Image image;         // RGBA, rows top to bottom
  int components = 4;  // as stored: 1-2 modulate the material colour, 3-4 replace it
  bool repeat_s = true, repeat_t = true;
  bool has_alpha = false;  // some pixel not opaque (the shape is drawn as transparent)
  TextureAlpha alpha = TextureAlpha::Auto;
};

struct ShapeData {
  int node = -1;     // index into World::nodes: the shape's transform
  int mesh = -1;     // index into World::meshes
  int texture = -1;  // index into World::textures, -1 none
  MaterialData material;
  std::uint32_t light_mask = 0;  // bit i: World::lights[i] (a scoped DirectionalLight) applies
  // False under a Collision whose collide is FALSE, or whose proxy stands for its children
  // (6.8): a navigating viewer does not collide with it.
  bool collide = true;
  // Skinned shapes: the index into World::skins whose joints move the mesh's vertices, and the
  // shape's model-space transform in the file's pose, where skinning starts from.
  int skin = -1;
  Mat4 rest;
  // The Appearance's TextureTransform (clause 6.53) as one matrix on (s, t, 1), column-major:
  // identity without one. Applied to texture coordinates in mesh.vert.
  glm::mat3 texture_matrix{1.0f};
  // Per joint that moves some of its vertices: the joint and the model-space box of those
  // vertices at rest. Each skinned vertex stays inside the union of these boxes moved by their
  // joints' skinning matrices (it is a weighted mean of such points), which bounds the shape.
  std::vector<std::pair<int, Bounds>> joint_boxes;
  // The innermost LOD level the shape is in (World::lods index and level), -1: none; the
  // enclosing ones follow from WorldLod::parent_lod.
  int lod = -1, lod_level = -1;
  // The Material node `material` was read from (owned by the Scene; a PROTO instance's body
  // node when the Material is one), null without one: what world_update.hpp rewrites it from.
  const vrml::Node* material_node = nullptr;
  // The Shape node itself (owned by the Scene), for picking: what the runtime's pointing
  // sensors are found from.
  const vrml::Node* shape_node = nullptr;
  // The ImageTexture or PixelTexture `texture` was loaded from and the TextureTransform
  // `texture_matrix` was made from (owned by the Scene; body nodes for a PROTO's), each with its
  // expansion; null without one: what world_update.hpp follows them by.
  const vrml::Node* texture_node = nullptr;
  const vrml::InstanceFrame* texture_frame = nullptr;
  const vrml::Node* texture_transform_node = nullptr;
  const vrml::InstanceFrame* texture_transform_frame = nullptr;
};

inline constexpr int kSkinInfluences = 4;   // joints per skin point (hanim::SkinBinding's)
inline constexpr int kMaxSkinJoints = 128;  // per skin: H-Anim LOA 4 has 94 joints

// An H-Anim 1.1 / 200x skin (hanim::build_skin): the face sets whose coord is the humanoid's
// skinCoord are drawn by linear blend skinning. For joint j the skinning matrix is its model
// transform now times the inverse of its transform in the file's pose (skin_matrices), so the
// file's pose draws the skin exactly where the file put it.
struct SkinData {
  const vrml::Node* humanoid = nullptr;  // the Humanoid instance (owned by the Scene)
  const vrml::Node* coord = nullptr;     // its skinCoord node (owned by the Scene)
  std::vector<int> joint_nodes;          // per skeleton joint: its WorldNode, -1: not drawn
  std::vector<Mat4> inverse_rest;        // per joint: inverse of its model transform at rest
  std::vector<std::uint16_t> joints;     // per skinCoord point, kSkinInfluences joint indices
  std::vector<float> weights;            // same layout; per point they sum to one
};

struct LightData {
  enum class Type : std::uint8_t { Directional, Point, Spot } type = Type::Directional;
  int node = -1;  // the transform the light is in (-1: world root)
  Vec3 color{1, 1, 1};
  float intensity = 1, ambient_intensity = 0;
  Vec3 location{0, 0, 0};           // point, spot (local)
  Vec3 direction{0, 0, -1};         // directional, spot (local): where the light travels
  Vec3 attenuation{1, 0, 0};        // point, spot: 1 / (a0 + a1 d + a2 d^2)
  float radius = 100;               // point, spot (local units)
  float beam_width = 1.570796f;     // spot, radians
  float cut_off_angle = 0.785398f;  // spot, radians
  bool scoped = false;              // DirectionalLight: only shapes with its bit in light_mask
  // FALSE: built (its slot and scope kept, so a running world can turn it on) but lights nothing.
  bool on = true;
  // The light node (owned by the Scene) and its PROTO body expansion (null: top level), what a
  // running world's changes to it are matched by (world_update.hpp).
  const vrml::Node* source = nullptr;
  const vrml::InstanceFrame* frame = nullptr;
};

struct ViewpointData {
  bool present = false;
  int node = -1;                               // its transform (-1: world root)
  const vrml::Node* source = nullptr;          // the Viewpoint node (owned by the Scene)
  const vrml::InstanceFrame* frame = nullptr;  // the PROTO body expansion it is in, if any
  Vec3 position{0, 0, 10};
  Quat orientation;
  float field_of_view = 0.785398f;  // radians, of the smaller viewport side
  std::string description;
};

// The bound Background (clause 6.5): the first one in the file, not inside an Inline. Angles
// are radians, checked (build_world repairs what is out of range or order, with a BadBackground
// warning): sky_angle non-decreasing in [0, pi] with one colour fewer than sky_color, ground_angle
// non-decreasing in [0, pi/2] with one colour fewer than ground_color; at most
// kMaxBackgroundColors colours each.
inline constexpr int kMaxBackgroundColors = 32;  // per band (sky, ground): the rest dropped, warned

struct BackgroundData {
  bool present = false;
  int node = -1;  // its transform (-1: world root); only the rotation of it applies
  // The Background node (owned by the Scene) and the PROTO body expansion it is in (null: top
  // level); both null for the default black sky.
  const vrml::Node* source = nullptr;
  const vrml::InstanceFrame* frame = nullptr;
  std::vector<Vec3> sky_color{{0, 0, 0}};  // [0] at the zenith; never empty
  std::vector<float> sky_angle;            // from straight up, for sky_color[1..]
  std::vector<Vec3> ground_color;          // [0] at the nadir; empty: no ground
  std::vector<float> ground_angle;         // from straight down, for ground_color[1..]
  // The panorama cube's faces, indices into World::textures (-1: none), in this order.
  enum Face : std::uint8_t { Front, Back, Left, Right, Top, Bottom };
  std::array<int, 6> panorama{-1, -1, -1, -1, -1, -1};
  // The url lists the faces were loaded from (a running world that changes one needs the World
  // built again: world_update.hpp).
  std::array<std::vector<std::string>, 6> panorama_urls;
  // True when drawing it takes more than clearing to sky_color[0]: a gradient, ground or images.
  [[nodiscard]] bool needs_drawing() const {
    if (sky_color.size() > 1 || !ground_angle.empty()) return true;
    for (int t : panorama)
      if (t >= 0) return true;
    return false;
  }
};

// The bound Fog (clause 6.19): the first one in the file, not inside an Inline.
struct FogData {
  enum class Type : std::uint8_t { Linear, Exponential } type = Type::Linear;
  int node = -1;  // its transform (-1: world root): distances are measured in its units
  const vrml::Node* source = nullptr;          // the Fog node (owned by the Scene); null: none
  const vrml::InstanceFrame* frame = nullptr;  // its PROTO body expansion (null: top level)
  Vec3 color{1, 1, 1};
  float visibility_range = 0;  // 0: no fog
};

// Every warning build_world gives: a closed set, each code with a stable name and a fixed text
// (the table in src/world_warnings.cpp, looked up through hanim::core). Append only; the
// numeric values are stable. A warning means part of the picture is lost or repaired.
enum class WorldWarningCode : std::uint16_t {
  SkinRepaired = 1,   // hanim::build_skin repaired the humanoid's skin (its diagnostic in detail)
  SkinTooManyJoints,  // more joints than kMaxSkinJoints: the skin is drawn as the file poses it
  NodeCycle,          // a node contains itself (through USE): the repeat is not drawn
  UnsupportedNode,    // a node type not drawn (one warning per type)
  ExternProtoNotLoaded,  // an EXTERNPROTO not loaded: drawn as a Transform of its children
  TooManyLights,         // more than kMaxLights - 1 lights: the rest are off
  TextureNotLoaded,      // no URL of an ImageTexture (or panorama face) could be read or decoded
  TextureTooLarge,       // a texture over WorldOptions::textures: not loaded, not read past the cap
  BadFaces,              // faces with bad coordinate indices or under 3 vertices: skipped
  BadIndices,            // colour, normal, texCoord or line indices out of range: ignored
  BadGeometry,  // ElevationGrid/Extrusion fields that do not fit or are over budget: drawn in part

  // Text and FontStyle (text.hpp):
  FontNotFound,    // fontconfig finds no outline font: the Text is not drawn
  GlyphMissing,    // characters in no installed font: drawn as the missing-glyph box
  InvalidUtf8,     // a Text string that is not UTF-8: the bad bytes drawn as U+FFFD
  TextOverBudget,  // more glyphs or vertices than the budget: the first ones drawn
  BadTextField,    // a Text / FontStyle value out of range or unknown: its default used
  MovieNotPlayed,  // a MovieTexture (no video decoder): the shape is drawn untextured

  // Background and Fog:
  BadBackground,  // Background colours that do not fit their angles, angles out of order or range
  BadFog,         // Fog with an unknown fogType or a negative visibilityRange

  BadTextureField,  // an alphaChannel value other than AUTO, NONE, TEST, BLENDING: AUTO used
  // A Text in a build without FreeType (HANIM_RENDER_TEXT=OFF, e.g. the web): not drawn.
  TextWithoutFreeType,
};

// The code's stable identifier, e.g. "texture-too-large" ("unknown" for a value not in the set).
[[nodiscard]] std::string_view code_name(WorldWarningCode code);
// The code's fixed text, e.g. "texture over its size limit; not loaded".
[[nodiscard]] std::string_view message_text(WorldWarningCode code);

struct WorldWarning {
  WorldWarningCode code{};
  std::string detail;   // which node, file, limit or count, e.g. "'skin.png': ..."
  std::string message;  // message_text(code), then ": " and the detail when there is one
  const vrml::Node* node = nullptr;  // the node concerned (owned by the Scene), or null
};

// What a mesh was built from, so that a running world's field changes can rebuild it
// (rebuild_mesh, world_update.hpp). Pointers are the Scene's nodes and the World's frames.
struct MeshSource {
  // The IndexedFaceSet, IndexedLineSet, PointSet, ElevationGrid, Extrusion or Text node, null
  // for a mesh that is never rebuilt (a primitive: its fields are not exposed).
  const vrml::Node* geometry = nullptr;
  const vrml::InstanceFrame* frame = nullptr;  // the body expansion it was read in (null: top)
  bool textured = false;                       // built with the texture coordinates a texture needs
  bool keep_points = false;                    // a skinned face set: MeshData::points kept
  // The nodes whose fields the mesh is made of: the geometry node, then its Coordinate,
  // Normal, Color and TextureCoordinate (each a body's node when given by a PROTO instance),
  // each with the frame it is read in.
  struct Input {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
  };
  std::vector<Input> inputs;
};

struct World {
  std::vector<WorldNode> nodes;
  // The PROTO body expansions WorldNode::frame points to (shared by copies of the World).
  std::shared_ptr<vrml::InstanceFrames> frames;
  std::vector<MeshData> meshes;  // shared: one per geometry node (and IS context)
  // Per mesh (same count as meshes had when built, kept when a caller frees the vertex data):
  // what it was built from, and how often it was rebuilt since (a WorldUpdater counts up; a
  // Renderer uploads a mesh again when its count is not the one it uploaded).
  std::vector<MeshSource> mesh_sources;
  std::vector<std::uint32_t> mesh_revisions;
  // Per mesh (same count as mesh_sources): an identity of its vertex data, unique in the process
  // (build_world and a WorldUpdater's rebuild give a new one; 0: none). A World built again from
  // another (rebuild_world with the previous World) keeps the identity of each mesh it reuses,
  // and a Renderer uploading it keeps the GPU copy it holds of that identity. Who changes
  // World::meshes in place otherwise sets the mesh's entry to 0 (or a new_mesh_id()).
  std::vector<std::uint64_t> mesh_ids;
  // Every node-valued field the World was built through (a grouping node's children, a
  // Shape's geometry, a face set's coord, ...) with the nodes it held then, once per node and
  // expansion: a running world that changes one of them needs the World built again
  // (WorldUpdateStats::structure, world_update.hpp).
  struct NodeField {
    const vrml::Node* node = nullptr;
    const vrml::InstanceFrame* frame = nullptr;
    std::string_view name;  // a static string (the Builder's field names)
    std::vector<const vrml::Node*> nodes;
  };
  std::vector<NodeField> node_fields;
  std::vector<TextureData> textures;
  std::vector<ShapeData> shapes;
  std::vector<LightData> lights;  // at most kMaxLights - 1 (the headlight takes one slot)
  std::vector<SkinData> skins;
  std::vector<WorldLod> lods;  // parents before the LODs nested in their levels
  std::vector<WorldBillboard> billboards;
  ViewpointData viewpoint;
  // Every Viewpoint outside Inlines and hidden Switch choices, in file order (the first is
  // `viewpoint`): what a runtime's set_bind may bind later.
  std::vector<ViewpointData> viewpoints;
  bool headlight = true;       // NavigationInfo.headlight of the bound NavigationInfo
  float avatar_size = 0.25f;   // NavigationInfo.avatarSize[0]: the near plane is half of it
  float visibility_limit = 0;  // NavigationInfo.visibilityLimit: the far plane; 0: none
  Vec3 background{0, 0, 0};    // Background.skyColor[0]
  BackgroundData backdrop;     // the whole bound Background (drawn when needs_drawing())
  FogData fog;
  // The NavigationInfo headlight, avatar_size and visibility_limit come from (owned by the
  // Scene; null: none, the defaults) and its body expansion.
  const vrml::Node* navigation = nullptr;
  const vrml::InstanceFrame* navigation_frame = nullptr;
  // Every Background and Fog outside Inlines and hidden Switch choices, in file order (the
  // first of each is `backdrop` and `fog` at load): what a runtime's set_bind may bind later
  // (WorldUpdater::apply_bindings). Each Background's panorama faces are loaded at build.
  std::vector<BackgroundData> backgrounds;
  std::vector<FogData> fogs;
  std::vector<WorldWarning> warnings;
};

inline constexpr int kMaxLights = 8;

// What one world's textures may cost in memory. A texture over a limit is not loaded (a
// TextureTooLarge warning names the file and the limit) and no byte of a file past
// max_file_bytes is read: a file whose size is known (a regular file, fstat) is not read at all.
struct TextureLimits {
  // One ImageTexture or Background panorama file as stored (64 MiB).
  std::uint64_t max_file_bytes = 64ull << 20;
  int max_dimension = 16384;  // width and height, in pixels
  // Decoded, each texture is width x height x 4 bytes (RGBA, whatever the file stores): one
  // texture at most (1 GiB, 16384 x 16384), and all the world's textures together (1 GiB,
  // PixelTextures included; a texture shared by several shapes counts once).
  std::uint64_t max_decoded_bytes = 1ull << 30;
  std::uint64_t max_total_bytes = 1ull << 30;
};

// How Text nodes are drawn (text.hpp). Outline: the glyphs' outlines triangulated, sharp at any
// size. Texture: a texture font, each glyph rasterised by FreeType (hinted, antialiased) at
// kTextTexturePixels to the em into an atlas and drawn as a textured quad, bilinear-filtered
// and blended, as view3dscene draws Text; a Text whose Appearance has a texture is drawn as
// outlines either way (the texture needs the spec's texture coordinates).
enum class TextRendering : std::uint8_t { Outline, Texture };
inline constexpr int kTextTexturePixels = 20;

struct WorldOptions {
  // Reads ImageTexture files; empty: a vrml::FileResolver rooted at each scene's directory.
  vrml::Resolver resolver;
  bool load_textures = true;
  TextureLimits textures;
  std::size_t max_nodes = 4'000'000;  // transforms + shapes after DEF/USE expansion
  // Per ElevationGrid / Extrusion: grid points, spine x crossSection points (beyond: truncated).
  std::size_t max_geometry_vertices = kDefaultMaxGeometryVertices;
  int sphere_segments = 48;  // tessellation of Sphere, Cylinder, Cone
  TextRendering text_rendering = TextRendering::Outline;
  int threads = 0;  // for building face sets: 0 = one per core, 1 = the calling thread only
  // Record World::node_fields (what a running world's node-valued field changes are seen by).
  // A caller whose world cannot change them (no Script: nothing else makes node values) may
  // leave them out; they cost memory in proportion to the shapes and groups.
  bool record_node_fields = true;
};

// A new World::mesh_ids value (thread-safe, never 0).
[[nodiscard]] std::uint64_t new_mesh_id();

// Flattens `scene` (and its Inline worlds) into `out`, which is replaced. The World keeps
// pointers to the scene's nodes (WorldNode::source), so the scene must outlive their use.
// Problems that lose part of the picture (unreadable textures, bad indices, unsupported nodes)
// are warnings in out.warnings; TooManyNodes is the only failure (out then holds what was built).
// Big worlds build their meshes on options.threads threads; the result does not depend on it.
[[nodiscard]] Status build_world(const vrml::Scene& scene, const WorldOptions& options, World& out);

// The current value of field `name` of `node` as expanded in `frame` (null: the top level; a
// frame of any registry naming the same expansion, vrml::same_expansion), or null to read the
// scene's value. The pointer is read during the call that asked, not kept.
using LiveFieldLookup = std::function<const vrml::Value*(
    const vrml::Node* node, const vrml::InstanceFrame* frame, std::string_view name)>;

// build_world with the node-valued fields of a running world (which children a group has now,
// which Coordinate a face set, ...): `nodes` gives them first, the scene the rest. Nodes a
// running world put into a field are read at the top level (null frame) unless the field still
// holds what the scene gave it. Every other field is the scene's: a WorldUpdater carries the
// running world's values in afterwards (skins keep the file's rest pose that way).
[[nodiscard]] Status build_world(const vrml::Scene& scene, const WorldOptions& options,
                                 const LiveFieldLookup& nodes, World& out);

// The Background `node` (in `frame`) with its fields as `live` gives them (the scene's where
// it gives none), checked and repaired as build_world does (BadBackground warnings into
// `warnings` when given); its transform and panorama faces are those of its entry in
// world.backgrounds (none there: the root, no panorama; image urls are not read again).
[[nodiscard]] BackgroundData read_background(const World& world, const vrml::Node* node,
                                             const vrml::InstanceFrame* frame,
                                             const LiveFieldLookup& live,
                                             std::vector<WorldWarning>* warnings = nullptr);
// The same for a Fog (BadFog warnings), its transform that of its entry in world.fogs.
[[nodiscard]] FogData read_fog(const World& world, const vrml::Node* node,
                               const vrml::InstanceFrame* frame, const LiveFieldLookup& live,
                               std::vector<WorldWarning>* warnings = nullptr);

// Clause 6.53: a TextureTransform's Tc' = -C x S x R x C x T x Tc as one matrix on (s, t, 1)
// (ShapeData::texture_matrix), from its center, rotation (radians), scale and translation.
[[nodiscard]] glm::mat3 texture_transform_matrix(vrml::Vec2f center, float rotation,
                                                 vrml::Vec2f scale, vrml::Vec2f translation);

// Mesh `mesh` of `world` built again, by the code build_world builds it with, from its
// MeshSource's fields as `live` gives them (node-valued fields too: a face set given another
// Coordinate is made of it). `options` give the limits (max_geometry_vertices, threads). The mesh
// is empty when the fields now make none (and for a mesh without a rebuildable source); warnings
// about the new values (bad indices, ...) go to `warnings` when given. Nothing is changed in
// `world`.
[[nodiscard]] MeshData rebuild_mesh(const World& world, int mesh, const WorldOptions& options,
                                    const LiveFieldLookup& live,
                                    std::vector<WorldWarning>* warnings = nullptr);

// Per-node transforms that replace the model-space transform computed from the file: the value
// for a WorldNode::source replaces the product of all transforms down to and including that node
// (its subtree follows it). Model space is the world's root coordinate system (for a humanoid
// at the top level of its file, the humanoid's parent space). Pointers are the caller's nodes.
using TransformOverrides = std::unordered_map<const vrml::Node*, Mat4>;

// Where the viewer is, for what depends on it (Billboards, LOD levels): model space.
struct Viewer {
  Vec3 position{0, 0, 10};
  Quat orientation;  // rotates the default view (down -Z, +Y up) into place
};

// Model-space transform of every WorldNode (out is resized to world.nodes.size()). Billboards
// turn toward `viewer`; without one (null, or the overload without it) they stay unturned.
void compute_transforms(const World& world, const TransformOverrides* overrides,
                        const Viewer* viewer, std::vector<Mat4>& out);
void compute_transforms(const World& world, const TransformOverrides* overrides,
                        std::vector<Mat4>& out);
// The level each of world.lods draws for a viewer at `viewer_position` (model space) with
// `transforms` from compute_transforms: out[i] is the level index, or -1 when LOD i is not drawn
// at all (it has no levels, or the level of an enclosing LOD it is in is not the one drawn).
void choose_lod_levels(const World& world, const std::vector<Mat4>& transforms,
                       Vec3 viewer_position, std::vector<int>& out);
// Whether `shape` is drawn with the LOD levels `levels` (from choose_lod_levels): it is in a
// chosen level of its innermost LOD (whose own level is then chosen too), or in no LOD.
// Whether `shape` is in a choice of some Switch other than the one its whichChoice names.
[[nodiscard]] bool switched_off(const World& world, const ShapeData& shape);
[[nodiscard]] inline bool lod_drawn(const ShapeData& shape, const std::vector<int>& levels) {
  return shape.lod < 0 || (static_cast<std::size_t>(shape.lod) < levels.size() &&
                           levels[shape.lod] == shape.lod_level);
}
// The skinning matrix of every joint of `skin` (out is resized to its joint count) for
// `transforms` from compute_transforms: identity for a joint that is not drawn.
void skin_matrices(const SkinData& skin, const std::vector<Mat4>& transforms,
                   std::vector<Mat4>& out);
// The model-space box around every shape (empty for a world without geometry), the shapes of
// every LOD level included (so that framing and depth planes do not jump when a level changes),
// those of a Switch's choices other than its whichChoice left out.
// A skinned shape's box holds its rest box moved by each of its skin's joints, which holds it.
[[nodiscard]] Bounds world_bounds(const World& world, const std::vector<Mat4>& transforms);
// The model-space box around the shapes below `source` (every place a WorldNode stands for it,
// e.g. one Humanoid instance of several), for framing one figure. Empty when it draws nothing.
[[nodiscard]] Bounds subtree_bounds(const World& world, const std::vector<Mat4>& transforms,
                                    const vrml::Node* source);
// The model-space transform of `node` when it is a WorldNode::source (the first one, when a
// USE puts it in several places); false if it is not.
[[nodiscard]] bool find_node_transform(const World& world, const std::vector<Mat4>& transforms,
                                       const vrml::Node* node, Mat4& out);

// Model-space centres of H-Anim joints (instance nodes, e.g. HumanoidFound::joints): the joint's
// transform applied to its `center` field. One result per joint; a joint that is not a
// WorldNode::source (not drawn) gets the origin and false in `found` (when given).
[[nodiscard]] std::vector<Vec3> joint_centers(const World& world,
                                              const std::vector<Mat4>& transforms,
                                              std::span<const vrml::Node* const> joints,
                                              std::vector<bool>* found = nullptr);

}  // namespace hanim::render
