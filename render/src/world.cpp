// Scene graph -> World: one depth-first walk that resolves IS bindings on the way (a Frame per
// PROTO instance), builds each geometry's mesh once, and records transforms, shapes and lights.
#include "hanim/render/world.hpp"
#include "hanim/render/world_update.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <system_error>
#include <thread>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "hanim/hanim/skeleton.hpp"
#include "hanim/hanim/skin.hpp"
#include "hanim/render/elevation_extrusion.hpp"
#include "hanim/render/text.hpp"
#include "hanim/vrml/instance.hpp"
#include "hanim/vrml/node_table.hpp"
#include "vrml_values.hpp"
#include "world_reuse.hpp"

namespace hanim::render {

namespace {

using vrml::Node;
using vrml::Value;

enum class Kind : std::uint8_t {
  Other,
  Transform,
  Group,
  Collision,
  Switch,
  LOD,
  Inline,
  Shape,
  IndexedFaceSet,
  IndexedLineSet,
  PointSet,
  Box,
  Sphere,
  Cylinder,
  Cone,
  Viewpoint,
  NavigationInfo,
  Background,
  Fog,
  TextureTransform,
  DirectionalLight,
  PointLight,
  SpotLight,
  ImageTexture,
  PixelTexture,
  ElevationGrid,
  Extrusion,
  Text,
  Billboard,
  MovieTexture,
  Unsupported,  // nodes that draw something we do not draw yet (warned)
};

Kind kind_of(const vrml::NodeType* type) {
  static const std::map<const vrml::NodeType*, Kind> kinds = [] {
    const std::pair<const char*, Kind> names[] = {
        {"Transform", Kind::Transform},
        {"Group", Kind::Group},
        {"Billboard", Kind::Billboard},
        // Collision draws its children; its proxy is for collisions only, never drawn (6.8).
        {"Collision", Kind::Collision},
        {"Anchor", Kind::Group},
        {"Switch", Kind::Switch},
        {"LOD", Kind::LOD},
        {"Inline", Kind::Inline},
        {"Shape", Kind::Shape},
        {"IndexedFaceSet", Kind::IndexedFaceSet},
        {"IndexedLineSet", Kind::IndexedLineSet},
        {"PointSet", Kind::PointSet},
        {"Box", Kind::Box},
        {"Sphere", Kind::Sphere},
        {"Cylinder", Kind::Cylinder},
        {"Cone", Kind::Cone},
        {"Viewpoint", Kind::Viewpoint},
        {"NavigationInfo", Kind::NavigationInfo},
        {"Background", Kind::Background},
        {"Fog", Kind::Fog},
        {"TextureTransform", Kind::TextureTransform},
        {"DirectionalLight", Kind::DirectionalLight},
        {"PointLight", Kind::PointLight},
        {"SpotLight", Kind::SpotLight},
        {"ImageTexture", Kind::ImageTexture},
        {"PixelTexture", Kind::PixelTexture},
        {"ElevationGrid", Kind::ElevationGrid},
        {"Extrusion", Kind::Extrusion},
        {"Text", Kind::Text},
        {"MovieTexture", Kind::MovieTexture},
    };
    std::map<const vrml::NodeType*, Kind> m;
    for (const auto& [name, kind] : names)
      if (const vrml::NodeType* t = vrml::builtin_node_type(name)) m[t] = kind;
    return m;
  }();
  auto it = kinds.find(type);
  return it == kinds.end() ? Kind::Other : it->second;
}

using vrml::is_proto_instance;
// IS bindings are resolved by vrml's instance-field view (shared with the runtime): a Frame is
// one PROTO instance being expanded, a Ref a field's value with the frame its nodes live in.
using Frame = vrml::InstanceFrame;
using Ref = vrml::FieldView;

const vrml::ProtoDecl* implementation(const Node* n) {
  return vrml::instance_implementation(n);
}

Ref resolve(const Node* n, int index, const Frame* f) {
  return vrml::field_view(n, index, f);
}

Ref field(const Node* n, std::string_view name, const Frame* f) {
  return vrml::field_view(n, name, f);
}

// The scene's values (the Builder's get and get_array below may read a running world's first).
template <class T>
T file_get(const Node* n, std::string_view name, const Frame* f, T fallback) {
  Ref r = field(n, name, f);
  if (r.value)
    if (const T* v = std::get_if<T>(r.value)) return *v;
  return fallback;
}

template <class T>
std::span<const T> file_array(const Node* n, std::string_view name, const Frame* f) {
  Ref r = field(n, name, f);
  if (r.value)
    if (const auto* v = std::get_if<std::vector<T>>(r.value)) return *v;
  return {};
}

struct NodeRef {
  const Node* node = nullptr;
  const Frame* frame = nullptr;
};

struct NodesRef {
  std::span<Node* const> nodes;
  const Frame* frame = nullptr;
};

// Whether two SFNode or two MFNode values hold the same nodes.
bool same_nodes(const vrml::Value& a, const vrml::Value& b) {
  if (const auto* x = std::get_if<Node*>(&a))
    if (const auto* y = std::get_if<Node*>(&b)) return *x == *y;
  if (const auto* x = std::get_if<std::vector<Node*>>(&a))
    if (const auto* y = std::get_if<std::vector<Node*>>(&b)) return *x == *y;
  return false;
}

Mat4 transform_matrix(Vec3 t, Quat r, Vec3 s, Quat so, Vec3 c) {
  return compose_transform(t, r, s, so, c);  // world_update.hpp
}

// Whether a body's geometry differs per expansion: its fields or its property nodes' are
// IS-bound, or the body's ROUTEs change them (each instance's running world morphs its own).
bool depends_on_frame(const Node* geometry, const Frame* f) {
  if (!f) return false;
  const auto routed = [&](const Node* n) {
    return f->decl && std::any_of(f->decl->routes.begin(), f->decl->routes.end(),
                                  [&](const vrml::Route& r) { return r.to == n; });
  };
  if (!geometry->is.empty() || routed(geometry)) return true;
  for (const auto& e : geometry->fields)
    if (const auto* sub = std::get_if<Node*>(&e.value))
      if (*sub && (!(*sub)->is.empty() || routed(*sub))) return true;
  return false;
}

std::string where(const Node* n) {
  std::string s = n->type ? n->type->name : "node";
  if (!n->def_name.empty()) s += " '" + n->def_name + "'";
  if (n->line) s += " (line " + std::to_string(n->line) + ")";
  return s;
}

struct Ctx {
  int parent = -1;
  std::uint32_t light_mask = 0;
  const vrml::Scene* scene = nullptr;
  const Node* source = nullptr;  // PROTO instance waiting for the transform that stands for it
  const Frame* source_frame = nullptr;  // the body expansion `source` is in (null: top level)
  bool in_inline = false;
  int lod = -1, lod_level = -1;  // the innermost LOD level being visited (World::lods)
  bool hidden = false;      // in a Switch choice not drawn at load: binds no Viewpoint, lights none
  bool no_collide = false;  // under a Collision with collide FALSE
};

class Builder {
 public:
  Builder(const WorldOptions& options, World& world)
      : opt_(options),
        w_(world),
        frames_(*(w_.frames = std::make_shared<vrml::InstanceFrames>())) {}

  Status run(const vrml::Scene& scene) {
    Ctx ctx;
    ctx.scene = &scene;
    find_skins(scene);
    std::vector<Node*> roots = scene.roots();
    visit_children(roots, nullptr, ctx);
    run_mesh_jobs();
    finish_skins();
    w_.mesh_sources.resize(w_.meshes.size());
    w_.mesh_revisions.assign(w_.meshes.size(), 0);
    w_.mesh_ids.resize(w_.meshes.size());
    reused_from_.resize(w_.meshes.size(), -1);
    for (std::size_t i = 0; i < w_.meshes.size(); ++i) {
      const int from = reused_from_[i];
      if (from < 0) {
        w_.mesh_ids[i] = new_mesh_id();
        continue;
      }
      const auto o = static_cast<std::size_t>(from);
      w_.mesh_ids[i] = previous_->mesh_ids[o];
      if (o < previous_->mesh_revisions.size()) w_.mesh_revisions[i] = previous_->mesh_revisions[o];
    }
    if (overflow_)
      return error(ErrorCode::TooManyNodes, "the world expands to more than " +
                                                std::to_string(opt_.max_nodes) +
                                                " transforms and shapes");
    return {};
  }

 private:
  const WorldOptions& opt_;
  World& w_;
  // One Frame per (instance, PROTO, outer frame): a USEd instance expands in the same frame, so
  // its IS-dependent geometry is still built once.
  vrml::InstanceFrames& frames_;  // the World's: its WorldNode::frame pointers live there
  std::vector<std::pair<const Node*, const Frame*>> stack_;  // a PROTO body recurs per frame
  std::map<std::tuple<const Node*, const Frame*, bool>, int> mesh_cache_;
  std::map<std::string, int> primitive_cache_;  // "Sphere 0.02": equal primitives share a mesh
  std::map<std::string, int> texture_cache_;
  std::uint64_t texture_bytes_ = 0;  // decoded bytes of w_.textures, against the world's budget
  // Resolved texture files refused for their size, and why: a file used by many shapes is read
  // (up to the cap) once, not once per shape.
  std::map<std::string, std::string> texture_refused_;
  std::map<std::string, vrml::FileResolver> resolvers_;
  std::set<std::string> warned_;
  // Face and line sets are built after the walk, in parallel: they are most of the work.
  struct MeshJob {
    int index = -1;
    const Node* node = nullptr;
    bool lines = false;
    FaceSetInput faces;
    LineSetInput line_set;
    MeshIssues issues;
  };
  std::vector<MeshJob> jobs_;
  std::map<const Node*, int> skin_of_coord_;                // skinCoord node -> World::skins
  std::vector<std::vector<const Node*>> skin_joint_nodes_;  // per skin: the Joint instances
  std::map<int, int> skin_of_mesh_;                         // World::meshes -> World::skins
  bool overflow_ = false;
  bool have_navigation_ = false, have_background_ = false, have_fog_ = false;
  const LiveFieldLookup* live_ = nullptr;        // rebuild(): a running world's values
  const LiveFieldLookup* nodes_live_ = nullptr;  // a running world's node-valued fields
  struct FieldKey {
    const Node* node;
    const Frame* frame;
    std::string_view name;
    bool operator==(const FieldKey&) const = default;
  };
  struct FieldKeyHash {
    std::size_t operator()(const FieldKey& k) const {
      const std::size_t a =
          std::hash<const void*>()(k.node) * 31 + std::hash<const void*>()(k.frame);
      return a * 31 + std::hash<std::string_view>()(k.name);
    }
  };
  std::unordered_set<FieldKey, FieldKeyHash> recorded_;  // World::node_fields already there
  bool keep_points_ = false;                             // rebuild(): the mesh was a skinned one
  // run_reusing(): the World built before, and its face and line set meshes that may be taken
  // (drawn by some unskinned shape, so not empty when built; with an identity) per geometry.
  const World* previous_ = nullptr;
  std::unordered_map<const Node*, std::vector<int>> previous_meshes_;
  std::vector<bool> previous_taken_;  // per mesh of previous_: taken by a mesh of w_ already
  std::unordered_map<const Node*, std::vector<std::size_t>> previous_warnings_;  // by node
  std::vector<bool> previous_warning_taken_;
  std::vector<int> reused_from_;  // per mesh of w_: the mesh of previous_ it is, -1 none

  // The mesh of previous_ that mesh `index` of w_ (a face or line set, its MeshSource complete:
  // the walk is over) would be built equal to: the same geometry node in the same expansion,
  // the same property nodes (Coordinate, Normal, Color, TextureCoordinate) in theirs and the
  // same texture-coordinate need. Its build then read the same values (the scene's, and the
  // node fields the running world gave, which have not changed since without a structure
  // change), so it was not empty either; a running world has kept it current since. -1: none.
  int reuse_of(int index) {
    if (!previous_ || live_ || index < 0 || skin_of_mesh_.contains(index) ||
        static_cast<std::size_t>(index) >= w_.mesh_sources.size())
      return -1;
    const MeshSource& s = w_.mesh_sources[static_cast<std::size_t>(index)];
    if (!s.geometry || s.keep_points) return -1;
    const auto it = previous_meshes_.find(s.geometry);
    if (it == previous_meshes_.end()) return -1;
    for (int o : it->second) {
      const MeshSource& p = previous_->mesh_sources[static_cast<std::size_t>(o)];
      if (previous_taken_[static_cast<std::size_t>(o)] || p.textured != s.textured ||
          !vrml::same_expansion(p.frame, s.frame) || p.inputs.size() != s.inputs.size())
        continue;
      bool same = true;
      for (std::size_t k = 0; same && k < s.inputs.size(); ++k)
        same = p.inputs[k].node == s.inputs[k].node &&
               vrml::same_expansion(p.inputs[k].frame, s.inputs[k].frame);
      if (!same) continue;
      previous_taken_[static_cast<std::size_t>(o)] = true;
      return o;
    }
    return -1;
  }

  // Mesh `index` of w_ taken from mesh `from` of previous_, with the warnings its build gave
  // (what building it again would give: the same values), each warning once.
  void take(int index, int from, const Node* geometry) {
    const auto i = static_cast<std::size_t>(index), o = static_cast<std::size_t>(from);
    if (reused_from_.size() <= i) reused_from_.resize(i + 1, -1);
    reused_from_[i] = from;
    // A caller that freed the previous World's vertex data has it on the GPU (World::mesh_ids).
    w_.meshes[i] = o < previous_->meshes.size() ? previous_->meshes[o] : MeshData{};
    const auto it = previous_warnings_.find(geometry);
    if (it == previous_warnings_.end()) return;
    for (WorldWarningCode code : {WorldWarningCode::BadFaces, WorldWarningCode::BadIndices})
      for (std::size_t k : it->second)
        if (!previous_warning_taken_[k] && previous_->warnings[k].code == code) {
          previous_warning_taken_[k] = true;
          w_.warnings.push_back(previous_->warnings[k]);
          break;
        }
  }
  bool reused(int mesh) const {
    return mesh >= 0 && static_cast<std::size_t>(mesh) < reused_from_.size() &&
           reused_from_[static_cast<std::size_t>(mesh)] >= 0;
  }

  // The skins of the scene's humanoids, before the walk, so that face sets on a skinCoord keep
  // the coordinate index of each vertex.
  void find_skins(const vrml::Scene& scene) {
    for (SkeletonResult& r : build_skeletons(scene)) {
      if (!r.ok) continue;
      SkinResult found = build_skin(r.skeleton);
      const SkinBinding& b = found.skin;
      if (!found.present || !b.coord || b.vertex_count == 0) continue;
      const Node* humanoid = r.skeleton.humanoid_node;
      const std::string who = "skin of humanoid '" + r.skeleton.name + "'";
      for (const Diagnostic& d : found.diagnostics)
        warn(humanoid, WorldWarningCode::SkinRepaired, who + ": " + format(d));
      if (r.skeleton.joint_count() > static_cast<std::size_t>(kMaxSkinJoints)) {
        warn(humanoid, WorldWarningCode::SkinTooManyJoints,
             who + ": " + std::to_string(r.skeleton.joint_count()) + " joints, more than the " +
                 std::to_string(kMaxSkinJoints) + " skinning takes");
        continue;
      }
      static_assert(SkinBinding::kInfluences == kSkinInfluences);
      SkinData d;
      d.humanoid = humanoid;
      d.coord = b.coord;
      d.joints = b.joints;
      d.weights = b.weights;
      skin_of_coord_[b.coord] = static_cast<int>(w_.skins.size());
      skin_joint_nodes_.push_back(r.skeleton.joint_nodes);
      w_.skins.push_back(std::move(d));
    }
  }

  // After the walk: where each skin's joints are, their rest transforms, and each skinned
  // shape's rest transform and per-joint boxes.
  void finish_skins() {
    if (w_.skins.empty()) return;
    std::vector<Mat4> rest;
    compute_transforms(w_, nullptr, rest);
    std::map<const Node*, int> first;
    for (std::size_t i = 0; i < w_.nodes.size(); ++i)
      if (w_.nodes[i].source) first.emplace(w_.nodes[i].source, static_cast<int>(i));
    for (std::size_t k = 0; k < w_.skins.size(); ++k) {
      SkinData& d = w_.skins[k];
      const std::vector<const Node*>& joints = skin_joint_nodes_[k];
      d.joint_nodes.assign(joints.size(), -1);
      d.inverse_rest.assign(joints.size(), Mat4{});
      for (std::size_t j = 0; j < joints.size(); ++j) {
        auto it = first.find(joints[j]);
        if (it == first.end()) continue;
        d.joint_nodes[j] = it->second;
        d.inverse_rest[j] = inverse_affine(rest[it->second]);
      }
    }
    for (ShapeData& s : w_.shapes) {
      if (s.skin < 0) continue;
      s.rest = s.node >= 0 ? rest[s.node] : Mat4{};
      const SkinData& d = w_.skins[s.skin];
      const MeshData& m = w_.meshes[s.mesh];
      std::map<int, Bounds> boxes;
      for (std::size_t v = 0; v < m.points.size(); ++v) {
        const std::size_t p = m.points[v];
        if ((p + 1) * kSkinInfluences > d.weights.size()) continue;
        const Vec3 at = transform_point(s.rest, m.positions[v]);
        for (int i = 0; i < kSkinInfluences; ++i)
          if (d.weights[p * kSkinInfluences + i] > 0)
            boxes[d.joints[p * kSkinInfluences + i]].add(at);
      }
      s.joint_boxes.assign(boxes.begin(), boxes.end());
    }
  }

  void warn(const Node* n, WorldWarningCode code, std::string detail, std::string once_key = {}) {
    if (!once_key.empty() && !warned_.insert(once_key).second) return;
    std::string message(message_text(code));
    if (!detail.empty()) message += ": " + detail;
    w_.warnings.push_back({code, std::move(detail), std::move(message), n});
  }

  const Frame* frame(const Node* instance, const vrml::ProtoDecl* decl, const Frame* outer) {
    return frames_.get(instance, decl, outer);
  }

  bool budget() {
    if (w_.nodes.size() + w_.shapes.size() >= opt_.max_nodes) overflow_ = true;
    return !overflow_;
  }

  // `frame`: the PROTO body expansion `source` is in, for a running world's body changes.
  int add_node(int parent, const Mat4& local, const Node* source, const Frame* frame) {
    w_.nodes.push_back({parent, local, source});
    w_.nodes.back().frame = frame;
    return static_cast<int>(w_.nodes.size() - 1);
  }

  void visit_children(std::span<Node* const> kids, const Frame* f, Ctx ctx) {
    // A DirectionalLight lights its siblings and their descendants only (clause 6.16).
    for (const Node* k : kids)
      if (k && !ctx.hidden && kind_of(k->type) == Kind::DirectionalLight)
        add_light(k, f, ctx, true, &ctx);
    for (const Node* k : kids) visit(k, f, ctx);
  }

  void visit(const Node* n, const Frame* f, Ctx ctx) {
    if (!n || !n->type || overflow_) return;
    for (const auto& [node, frame] : stack_)
      if (node == n && frame == f) {
        warn(n, WorldWarningCode::NodeCycle, where(n));
        return;
      }
    if (!budget()) return;
    stack_.emplace_back(n, f);
    visit_node(n, f, ctx);
    stack_.pop_back();
  }

  void visit_node(const Node* n, const Frame* f, Ctx ctx) {
    if (is_proto_instance(n)) return visit_instance(n, f, ctx);
    if (n->type->kind == vrml::NodeKind::Script) return;
    switch (kind_of(n->type)) {
      case Kind::Transform: {
        const Mat4 local = transform_matrix(vec(get(n, "translation", f, vrml::Vec3f{})),
                                            quat(get(n, "rotation", f, vrml::Rotation{})),
                                            vec(get(n, "scale", f, vrml::Vec3f{1, 1, 1})),
                                            quat(get(n, "scaleOrientation", f, vrml::Rotation{})),
                                            vec(get(n, "center", f, vrml::Vec3f{})));
        Ctx c = ctx;
        c.parent = add_node(ctx.parent, local, ctx.source ? ctx.source : n,
                            ctx.source ? ctx.source_frame : f);
        c.source = nullptr;
        NodesRef kids = get_nodes(n, "children", f);
        return visit_children(kids.nodes, kids.frame, c);
      }
      case Kind::Group: {
        NodesRef kids = get_nodes(n, "children", f);
        return visit_children(kids.nodes, kids.frame, ctx);
      }
      case Kind::Collision: {
        // Drawn as a Group. collide FALSE marks its shapes as ones a viewer walks through; a
        // proxy is collided with in their place, built but never drawn.
        Ctx c = ctx;
        const bool collide = get(n, "collide", f, true);
        const NodeRef proxy = get_node(n, "proxy", f);
        if (!collide || proxy.node) c.no_collide = true;
        NodesRef kids = get_nodes(n, "children", f);
        visit_children(kids.nodes, kids.frame, c);
        if (collide && proxy.node) {
          WorldLod p;
          p.is_switch = true;
          p.collision_proxy = true;
          p.node = ctx.parent;
          p.levels = 1;
          p.parent_lod = ctx.lod;
          p.parent_level = ctx.lod_level;
          Ctx pc = ctx;
          pc.lod = static_cast<int>(w_.lods.size());
          pc.lod_level = 0;
          pc.hidden = true;  // binds nothing, lights nothing
          w_.lods.push_back(std::move(p));
          visit(proxy.node, proxy.frame, pc);
        }
        return;
      }
      case Kind::Switch: {
        // Every choice is built, as LOD levels are; the one drawn is whichChoice, which a
        // running world may change (choose_lod_levels, world_update.hpp).
        WorldLod sw;
        sw.is_switch = true;
        sw.which = get(n, "whichChoice", f, std::int32_t{-1});
        sw.source = n;
        sw.frame = f;
        return add_levels(std::move(sw), get_nodes(n, "choice", f), ctx);
      }
      case Kind::LOD: {
        // Every level is built; which one is drawn depends on the viewer (choose_lod_levels).
        WorldLod lod;
        lod.center = vec(get(n, "center", f, vrml::Vec3f{}));
        const auto range = get_array<float>(n, "range", f);
        lod.range.assign(range.begin(), range.end());
        return add_levels(std::move(lod), get_nodes(n, "level", f), ctx);
      }
      case Kind::Billboard: {
        // An identity transform that compute_transforms turns toward the viewer each frame.
        Ctx c = ctx;
        c.parent = add_node(ctx.parent, Mat4{}, ctx.source ? ctx.source : n,
                            ctx.source ? ctx.source_frame : f);
        c.source = nullptr;
        w_.nodes[c.parent].billboard = static_cast<int>(w_.billboards.size());
        w_.billboards.push_back({c.parent, vec(get(n, "axisOfRotation", f, vrml::Vec3f{0, 1, 0}))});
        NodesRef kids = get_nodes(n, "children", f);
        return visit_children(kids.nodes, kids.frame, c);
      }
      case Kind::Inline: {
        if (!n->inline_scene) return;  // the parser reported why
        Ctx c = ctx;
        c.scene = n->inline_scene;
        c.in_inline = true;
        std::vector<Node*> roots = n->inline_scene->roots();
        return visit_children(roots, nullptr, c);
      }
      case Kind::Shape:
        return add_shape(n, f, ctx);
      case Kind::DirectionalLight:
        return;  // added by visit_children with its scope
      case Kind::PointLight:
      case Kind::SpotLight:
        if (ctx.hidden) return;
        return add_light(n, f, ctx, false, nullptr);
      case Kind::Viewpoint: {
        if (ctx.in_inline || ctx.hidden) return;
        ViewpointData vp;
        vp.present = true;
        vp.node = ctx.parent;
        vp.source = n;
        vp.frame = f;
        vp.position = vec(get(n, "position", f, vrml::Vec3f{0, 0, 10}));
        vp.orientation = quat(get(n, "orientation", f, vrml::Rotation{}));
        const float fov = get(n, "fieldOfView", f, 0.785398f);
        vp.field_of_view = fov > 0 && fov < 3.14159f ? fov : 0.785398f;
        vp.description = get(n, "description", f, std::string());
        if (!w_.viewpoint.present) w_.viewpoint = vp;  // the first is bound at load
        w_.viewpoints.push_back(std::move(vp));
        return;
      }
      case Kind::NavigationInfo: {
        if (have_navigation_ || ctx.in_inline || ctx.hidden) return;
        have_navigation_ = true;
        navigation(n, f);
        return;
      }
      case Kind::Background: {
        if (ctx.in_inline || ctx.hidden) return;
        BackgroundData b;
        b.node = ctx.parent;
        background(n, f, b);
        load_panorama(n, f, ctx, b);
        if (!have_background_) {
          w_.backdrop = b;
          w_.background = b.sky_color[0];
        }
        have_background_ = true;
        w_.backgrounds.push_back(std::move(b));
        return;
      }
      case Kind::Fog: {
        if (ctx.in_inline || ctx.hidden) return;
        FogData g;
        g.node = ctx.parent;
        fog(n, f, g);
        if (!have_fog_) w_.fog = g;
        have_fog_ = true;
        w_.fogs.push_back(g);
        return;
      }
      case Kind::Unsupported:
        return warn(n, WorldWarningCode::UnsupportedNode, n->type->name,
                    "unsupported " + n->type->name);
      default:
        return;
    }
  }

  // A LOD's levels or a Switch's choices, each visited as level i of `lod` (World::lods). A
  // Switch's choices other than its whichChoice are hidden (Ctx::hidden).
  void add_levels(WorldLod lod, NodesRef levels, const Ctx& ctx) {
    lod.node = ctx.parent;
    lod.levels = static_cast<int>(levels.nodes.size());
    lod.parent_lod = ctx.lod;
    lod.parent_level = ctx.lod_level;
    const int index = static_cast<int>(w_.lods.size());
    const bool is_switch = lod.is_switch;
    const int which = lod.which;
    w_.lods.push_back(std::move(lod));
    for (std::size_t i = 0; i < levels.nodes.size(); ++i) {
      Ctx c = ctx;
      c.lod = index;
      c.lod_level = static_cast<int>(i);
      c.hidden = ctx.hidden || (is_switch && static_cast<int>(i) != which);
      visit(levels.nodes[i], levels.frame, c);
    }
  }

  void visit_instance(const Node* n, const Frame* f, Ctx ctx) {
    const vrml::ProtoDecl* impl = implementation(n);
    const Node* body = impl ? impl->first_node() : nullptr;
    if (!body) return visit_unresolved(n, f, ctx);
    Ctx c = ctx;
    if (!c.source) {
      c.source = n;  // the outermost instance is the one callers know
      c.source_frame = f;
    }
    const Frame* inner = frame(n, impl, f);
    // Overrides replace a transform; when the body is not one, give the instance an identity
    // transform of its own so its subtree can still be moved.
    if (!is_proto_instance(body) && kind_of(body->type) != Kind::Transform) {
      c.parent = add_node(c.parent, Mat4{}, c.source, c.source_frame);
      c.source = nullptr;
    }
    visit(body, inner, c);
  }

  // An EXTERNPROTO whose file was not loaded: its body is unknown, but H-Anim nodes are
  // Transforms (Joint, Humanoid) and Groups (Segment, Site) of their node fields, so draw it as
  // a Transform of whichever of its fields hold children.
  void visit_unresolved(const Node* n, const Frame* f, Ctx ctx) {
    warn(n, WorldWarningCode::ExternProtoNotLoaded, n->type->name, "unresolved " + n->type->name);
    // An EXTERNPROTO interface declares no defaults: only values given (or IS-bound) count.
    auto given = [&]<class T>(std::string_view name, T fallback) {
      const int idx = n->type->find_exact(name);
      if (idx < 0) return fallback;
      const bool bound = f && std::any_of(n->is.begin(), n->is.end(),
                                          [&](const vrml::IsBinding& b) { return b.field == idx; });
      if (!bound && !n->explicit_field(idx)) return fallback;
      Ref r = resolve(n, idx, f);
      const T* v = r.value ? std::get_if<T>(r.value) : nullptr;
      return v ? *v : fallback;
    };
    const Mat4 local = transform_matrix(
        vec(given("translation", vrml::Vec3f{})), quat(given("rotation", vrml::Rotation{})),
        vec(given("scale", vrml::Vec3f{1, 1, 1})),
        quat(given("scaleOrientation", vrml::Rotation{})), vec(given("center", vrml::Vec3f{})));
    Ctx c = ctx;
    c.parent =
        add_node(ctx.parent, local, ctx.source ? ctx.source : n, ctx.source ? ctx.source_frame : f);
    c.source = nullptr;
    for (std::string_view name : {"children", "humanoidBody", "viewpoints", "skin"}) {
      NodesRef kids = get_nodes(n, name, f);
      visit_children(kids.nodes, kids.frame, c);
    }
  }

  // A PROTO instance used where a node of a given kind is expected stands for its body's first
  // node (geometry, appearance, material, texture).
  NodeRef expand(NodeRef r) {
    for (int guard = 0; r.node && is_proto_instance(r.node) && guard < 64; ++guard) {
      const vrml::ProtoDecl* impl = implementation(r.node);
      const Node* body = impl ? impl->first_node() : nullptr;
      if (!body) return {};
      r = {body, frame(r.node, impl, r.frame)};
    }
    return r;
  }

  void add_light(const Node* n, const Frame* f, const Ctx& ctx, bool scoped, Ctx* scope) {
    if (static_cast<int>(w_.lights.size()) >= kMaxLights - 1)
      return warn(n, WorldWarningCode::TooManyLights,
                  "more than " + std::to_string(kMaxLights - 1) + " lights", "too many lights");
    LightData l;
    const Kind k = kind_of(n->type);
    l.type = k == Kind::DirectionalLight ? LightData::Type::Directional
             : k == Kind::PointLight     ? LightData::Type::Point
                                         : LightData::Type::Spot;
    l.node = ctx.parent;
    l.color = vec(get(n, "color", f, vrml::Color{1, 1, 1}));
    l.intensity = std::clamp(get(n, "intensity", f, 1.0f), 0.0f, 1.0f);
    l.ambient_intensity = std::clamp(get(n, "ambientIntensity", f, 0.0f), 0.0f, 1.0f);
    l.direction = vec(get(n, "direction", f, vrml::Vec3f{0, 0, -1}));
    l.location = vec(get(n, "location", f, vrml::Vec3f{}));
    l.attenuation = vec(get(n, "attenuation", f, vrml::Vec3f{1, 0, 0}));
    l.radius = get(n, "radius", f, 100.0f);
    l.beam_width = get(n, "beamWidth", f, 1.570796f);
    l.cut_off_angle = get(n, "cutOffAngle", f, 0.785398f);
    l.scoped = scoped;
    l.on = get(n, "on", f, true);
    l.source = n;
    l.frame = f;
    if (scope) scope->light_mask |= 1u << w_.lights.size();
    w_.lights.push_back(l);
  }

  MaterialData material(NodeRef appearance) {
    MaterialData m;
    if (!appearance.node) {
      m.lit = false;
      return m;
    }
    NodeRef mat = expand(get_node(appearance.node, "material", appearance.frame));
    if (!mat.node) {
      m.lit = false;
      return m;
    }
    const Node* n = mat.node;
    const Frame* f = mat.frame;
    m.diffuse = vec(get(n, "diffuseColor", f, vrml::Color{0.8f, 0.8f, 0.8f}));
    m.ambient_intensity = std::clamp(get(n, "ambientIntensity", f, 0.2f), 0.0f, 1.0f);
    m.specular = vec(get(n, "specularColor", f, vrml::Color{}));
    m.emissive = vec(get(n, "emissiveColor", f, vrml::Color{}));
    m.shininess = std::clamp(get(n, "shininess", f, 0.2f), 0.0f, 1.0f);
    m.transparency = std::clamp(get(n, "transparency", f, 0.0f), 0.0f, 1.0f);
    return m;
  }

  // Reads a texture file through the resolver, at most opt_.textures.max_file_bytes of it: a
  // stream that knows its size (a regular file: fstat) and is over the cap is not read at all;
  // one that does not is read up to the cap and one byte more, to tell. `over`: the cap was why.
  bool read_url(const std::string& url, const vrml::Scene* scene, std::vector<std::uint8_t>& bytes,
                std::string& resolved, std::string& why, bool& over) {
    over = false;
    const std::string base = scene ? scene->url : std::string();
    vrml::ResolveResult r;
    if (opt_.resolver) {
      r = opt_.resolver(url, base);
    } else {
      const std::string dir = std::filesystem::path(base).parent_path().string();
      auto it = resolvers_.find(dir);
      if (it == resolvers_.end())
        it =
            resolvers_
                .emplace(dir, vrml::FileResolver(std::vector<std::string>{dir.empty() ? "." : dir}))
                .first;
      r = it->second(url, base);
    }
    if (!r.stream) {
      why = r.detail.empty() ? std::string(vrml::message_text(r.error)) : r.detail;
      return false;
    }
    resolved = r.url.empty() ? url : r.url;
    if (auto it = texture_refused_.find(resolved); it != texture_refused_.end()) {
      over = true;
      why = it->second;
      return false;
    }
    const std::uint64_t cap = opt_.textures.max_file_bytes;
    const std::string limit = ", over the limit of " + std::to_string(cap) + " bytes per file";
    const std::optional<std::uint64_t> size = r.stream->size();
    if (size && *size > cap) {
      over = true;
      why = std::to_string(*size) + " bytes" + limit;
      return false;
    }
    bytes.clear();
    if (size) bytes.reserve(static_cast<std::size_t>(*size));
    char buffer[65536];
    for (;;) {
      const std::uint64_t room = cap - bytes.size();
      const std::size_t want =
          room >= sizeof buffer ? sizeof buffer : static_cast<std::size_t>(room) + 1;
      const std::size_t got = r.stream->read(buffer, want);
      if (got == 0) break;
      if (got > room) {
        over = true;
        why = "more than " + std::to_string(cap) + " bytes" + limit;
        bytes.clear();
        return false;
      }
      bytes.insert(bytes.end(), buffer, buffer + got);
    }
    if (r.stream->failed()) {
      why = "read error";
      return false;
    }
    return true;
  }

  // Why a texture of w x h pixels may not be loaded (opt_.textures), or "" when it may.
  std::string over_texture_limits(std::int64_t w, std::int64_t h) const {
    const TextureLimits& lim = opt_.textures;
    const std::string size = std::to_string(w) + " x " + std::to_string(h) + " pixels";
    if (w > lim.max_dimension || h > lim.max_dimension)
      return size + ", over the limit of " + std::to_string(lim.max_dimension) + " pixels a side";
    const std::uint64_t decoded = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * 4;
    const std::string as = size + " (" + std::to_string(decoded) + " bytes decoded)";
    if (decoded > lim.max_decoded_bytes)
      return as + ", over the limit of " + std::to_string(lim.max_decoded_bytes) +
             " bytes per texture";
    if (decoded > lim.max_total_bytes || texture_bytes_ > lim.max_total_bytes - decoded)
      return as + ", over the world's texture budget of " + std::to_string(lim.max_total_bytes) +
             " bytes (" + std::to_string(texture_bytes_) + " used)";
    return {};
  }

  // Loads the first of `urls` that can be read and decoded within opt_.textures into
  // w_.textures (shared with every other user of the same file and wrap modes). -1 when none
  // could, with a TextureNotLoaded warning (or TextureTooLarge ones) whose detail starts with
  // `label` (empty for an ImageTexture, e.g. "Background (line 3) frontUrl " for a panorama).
  // A panorama face is never shared with a shape: the renderer stores it premultiplied.
  int load_url_texture(const Node* n, std::span<const std::string> urls, const vrml::Scene* scene,
                       TextureData t, const std::string& label, bool panorama = false) {
    if (urls.empty()) return -1;
    std::string key, why;
    bool too_large = false;  // some URL was refused for its size (and said so)
    for (const std::string& url : urls) {
      std::vector<std::uint8_t> bytes;
      std::string resolved;
      bool over = false;
      if (!read_url(url, scene, bytes, resolved, why, over)) {
        if (over) {
          too_large = true;
          texture_refused_.emplace(resolved, why);
          warn(n, WorldWarningCode::TextureTooLarge, label + "'" + resolved + "': " + why,
               "texture-too-large " + resolved);
        }
        continue;
      }
      key = resolved + (t.repeat_s ? "|S" : "|s") + (t.repeat_t ? "T" : "t") + "|" +
            char('0' + static_cast<int>(t.alpha)) + (panorama ? "|panorama" : "");
      if (auto it = texture_cache_.find(key); it != texture_cache_.end()) return it->second;
      // The header says what decoding would allocate: refuse before, not after.
      ImageInfo info;
      if (Status s = read_image_info(bytes, info); !s) {
        why = s.message;
        continue;
      }
      if (std::string limit = over_texture_limits(info.width, info.height); !limit.empty()) {
        too_large = true;
        texture_refused_.emplace(resolved, limit);
        warn(n, WorldWarningCode::TextureTooLarge, label + "'" + resolved + "': " + limit,
             "texture-too-large " + resolved);
        continue;
      }
      Status s = decode_image(bytes, t.image, &t.components);
      if (!s) {
        why = s.message;
        continue;
      }
      break;
    }
    if (t.image.empty()) {
      if (!too_large)
        warn(n, WorldWarningCode::TextureNotLoaded, label + "'" + urls[0] + "': " + why,
             "texture " + label + urls[0]);
      return -1;
    }
    return add_texture(std::move(t), key);
  }

  int add_texture(TextureData t, const std::string& key) {
    for (std::size_t i = 3; i < t.image.rgba.size(); i += 4)
      if (t.image.rgba[i] != 255) {
        t.has_alpha = true;
        break;
      }
    texture_bytes_ += t.image.rgba.size();
    w_.textures.push_back(std::move(t));
    const int index = static_cast<int>(w_.textures.size() - 1);
    if (!key.empty()) texture_cache_[key] = index;
    return index;
  }

  // The alphaChannel extension field (TextureAlpha); an unknown value warns and is AUTO.
  TextureAlpha texture_alpha(const Node* n, const Frame* f) {
    const std::string v = get(n, "alphaChannel", f, std::string("AUTO"));
    if (v == "AUTO") return TextureAlpha::Auto;
    if (v == "NONE") return TextureAlpha::None;
    if (v == "TEST") return TextureAlpha::Test;
    if (v == "BLENDING") return TextureAlpha::Blending;
    warn(n, WorldWarningCode::BadTextureField, where(n) + " alphaChannel \"" + v + "\"");
    return TextureAlpha::Auto;
  }

  int texture(NodeRef appearance, const Ctx& ctx) {
    if (!appearance.node || !opt_.load_textures) return -1;
    NodeRef tex = expand(get_node(appearance.node, "texture", appearance.frame));
    if (!tex.node) return -1;
    const Node* n = tex.node;
    const Frame* f = tex.frame;
    TextureData t;
    t.repeat_s = get(n, "repeatS", f, true);
    t.repeat_t = get(n, "repeatT", f, true);
    t.alpha = texture_alpha(n, f);
    const Kind k = kind_of(n->type);
    if (k == Kind::ImageTexture)
      return load_url_texture(n, media_array<std::string>(n, "url", f), ctx.scene, std::move(t),
                              {});
    if (k == Kind::MovieTexture) {
      // No video decoder here (none in the packages the project uses): the material shows.
      auto urls = get_array<std::string>(n, "url", f);
      warn(n, WorldWarningCode::MovieNotPlayed,
           where(n) + (urls.empty() ? std::string() : " '" + urls[0] + "'"), "movie " + where(n));
      return -1;
    }
    if (k != Kind::PixelTexture) {
      warn(n, WorldWarningCode::UnsupportedNode, n->type->name, "unsupported " + n->type->name);
      return -1;
    }
    const vrml::Image img = media_image(n, f);
    if (img.width <= 0 || img.height <= 0 || img.components < 1 || img.components > 4 ||
        img.pixels.size() < static_cast<std::size_t>(img.width) * img.height)
      return -1;
    if (std::string limit = over_texture_limits(img.width, img.height); !limit.empty()) {
      warn(n, WorldWarningCode::TextureTooLarge, where(n) + ": " + limit);
      return -1;
    }
    t.components = img.components;
    t.image = Image(img.width, img.height);
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        // SFImage rows run bottom to top; Image rows top to bottom.
        const std::uint32_t v = img.pixels[static_cast<std::size_t>(y) * img.width + x];
        std::uint8_t* p = t.image.pixel(x, img.height - 1 - y);
        switch (img.components) {
          case 1:
            p[0] = p[1] = p[2] = v & 0xff, p[3] = 255;
            break;
          case 2:
            p[0] = p[1] = p[2] = (v >> 8) & 0xff, p[3] = v & 0xff;
            break;
          case 3:
            p[0] = (v >> 16) & 0xff, p[1] = (v >> 8) & 0xff, p[2] = v & 0xff, p[3] = 255;
            break;
          default:
            p[0] = (v >> 24) & 0xff, p[1] = (v >> 16) & 0xff, p[2] = (v >> 8) & 0xff,
            p[3] = v & 0xff;
        }
      }
    return add_texture(std::move(t), {});
  }

  // Clause 6.53: Tc' = -C x S x R x C x T x Tc with Tc a column vector, as the spec writes
  // Transform's matrices (the rightmost applies first) and as its prose orders the steps: the
  // translation, then the centre added, the rotation, the scale, the centre taken off again.
  // view3dscene 4.2.0 reads it the same way.
  glm::mat3 texture_transform(NodeRef appearance) {
    if (!appearance.node) return glm::mat3(1.0f);
    NodeRef tt = expand(get_node(appearance.node, "textureTransform", appearance.frame));
    if (!tt.node || kind_of(tt.node->type) != Kind::TextureTransform) return glm::mat3(1.0f);
    return texture_transform_matrix(get(tt.node, "center", tt.frame, vrml::Vec2f{}),
                                    get(tt.node, "rotation", tt.frame, 0.0f),
                                    get(tt.node, "scale", tt.frame, vrml::Vec2f{1, 1}),
                                    get(tt.node, "translation", tt.frame, vrml::Vec2f{}));
  }

  // Clause 6.5. Colours beyond their angles are dropped, angles beyond their colours ignored,
  // angles out of range clamped and decreasing ones raised to their predecessor; one
  // BadBackground warning says what was repaired. Panorama faces load as ImageTextures do.
  void background(const Node* n, const Frame* f, BackgroundData& b) {
    b.present = true;
    b.source = n;
    b.frame = f;
    std::string problems;
    auto problem = [&](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
    auto band = [&](const char* colour_field, const char* angle_field, float max_angle,
                    std::vector<Vec3>& colours, std::vector<float>& angles) {
      colours.clear();
      for (const vrml::Color& c : get_array<vrml::Color>(n, colour_field, f))
        colours.push_back(vec(c));
      const auto given = get_array<float>(n, angle_field, f);
      angles.assign(given.begin(), given.end());
      bool range = false, order = false;
      for (std::size_t i = 0; i < angles.size(); ++i) {
        float& a = angles[i];
        if (!(a >= 0 && a <= max_angle)) {  // NaN too
          range = true;
          a = a > max_angle ? max_angle : 0;
        }
        if (i > 0 && a < angles[i - 1]) {
          order = true;
          a = angles[i - 1];
        }
      }
      const std::string bound = max_angle > 2 ? "pi" : "pi/2";
      if (range) problem(std::string(angle_field) + " outside [0, " + bound + "] clamped");
      if (order) problem(std::string(angle_field) + " decreasing: raised to the angle before");
      if (!angles.empty() && colours.size() != angles.size() + 1) {
        problem(std::to_string(colours.size()) + " " + colour_field + " for " +
                std::to_string(angles.size()) + " " + angle_field + " (" +
                std::to_string(angles.size() + 1) + " expected)");
        if (colours.size() > angles.size() + 1)
          colours.resize(angles.size() + 1);
        else
          angles.resize(colours.empty() ? 0 : colours.size() - 1);
      } else if (angles.empty() && colours.size() > 1) {
        problem(std::to_string(colours.size()) + " " + colour_field + " without " + angle_field +
                " (1 expected)");
        colours.resize(1);
      }
      if (colours.size() > static_cast<std::size_t>(kMaxBackgroundColors)) {
        problem(std::to_string(colours.size()) + " " + colour_field + ", the first " +
                std::to_string(kMaxBackgroundColors) + " drawn");
        colours.resize(kMaxBackgroundColors);
        angles.resize(kMaxBackgroundColors - 1);
      }
    };
    band("skyColor", "skyAngle", 3.14159265f, b.sky_color, b.sky_angle);
    if (b.sky_color.empty()) b.sky_color = {{0, 0, 0}};
    band("groundColor", "groundAngle", 1.57079633f, b.ground_color, b.ground_angle);
    if (!problems.empty()) warn(n, WorldWarningCode::BadBackground, where(n) + ": " + problems);
  }

  void load_panorama(const Node* n, const Frame* f, const Ctx& ctx, BackgroundData& b) {
    if (!opt_.load_textures) return;
    static constexpr const char* kFaces[6] = {"frontUrl", "backUrl", "leftUrl",
                                              "rightUrl", "topUrl",  "bottomUrl"};
    for (int i = 0; i < 6; ++i) {
      TextureData t;
      t.repeat_s = t.repeat_t = false;  // each image covers its face edge to edge
      const std::span<const std::string> urls = media_array<std::string>(n, kFaces[i], f);
      b.panorama_urls[i].assign(urls.begin(), urls.end());
      b.panorama[i] = load_url_texture(n, urls, ctx.scene, std::move(t),
                                       where(n) + " " + kFaces[i] + " ", true);
    }
  }

  // Clause 6.19.
  void fog(const Node* n, const Frame* f, FogData& g) {
    g.source = n;
    g.frame = f;
    g.color = vec(get(n, "color", f, vrml::Color{1, 1, 1}));
    const std::string type = get(n, "fogType", f, std::string("LINEAR"));
    if (type == "EXPONENTIAL")
      g.type = FogData::Type::Exponential;
    else if (type != "LINEAR")
      warn(n, WorldWarningCode::BadFog, where(n) + ": fogType '" + type + "', LINEAR used");
    const float range = get(n, "visibilityRange", f, 0.0f);
    if (!(range >= 0))
      warn(n, WorldWarningCode::BadFog,
           where(n) + ": visibilityRange " + std::to_string(range) + ", no fog");
    g.visibility_range = range >= 0 && std::isfinite(range) ? range : 0;
  }

  // Clause 6.29: what the drawing takes of the bound NavigationInfo.
  void navigation(const Node* n, const Frame* f) {
    w_.navigation = n;
    w_.navigation_frame = f;
    w_.headlight = get(n, "headlight", f, true);
    auto avatar = get_array<float>(n, "avatarSize", f);
    w_.avatar_size = !avatar.empty() && avatar[0] > 0 ? avatar[0] : 0.25f;
    w_.visibility_limit = std::max(0.0f, get(n, "visibilityLimit", f, 0.0f));
  }

  void add_shape(const Node* n, const Frame* f, const Ctx& ctx) {
    NodeRef app = expand(get_node(n, "appearance", f));
    NodeRef geo = expand(get_node(n, "geometry", f));
    if (!geo.node) return;
    ShapeData s;
    s.node = ctx.parent;
    s.shape_node = n;
    s.material = material(app);
    if (app.node) s.material_node = expand(get_node(app.node, "material", app.frame)).node;
    s.texture = texture(app, ctx);
    if (s.texture >= 0) s.texture_matrix = texture_transform(app);
    if (app.node && opt_.load_textures) {
      const NodeRef tex = expand(get_node(app.node, "texture", app.frame));
      s.texture_node = tex.node;
      s.texture_frame = tex.frame;
      const NodeRef tt = expand(get_node(app.node, "textureTransform", app.frame));
      s.texture_transform_node = tt.node;
      s.texture_transform_frame = tt.frame;
    }
    s.light_mask = ctx.light_mask;
    s.collide = !ctx.no_collide;
    s.lod = ctx.lod;
    s.lod_level = ctx.lod_level;
    s.mesh = mesh(geo, s.texture >= 0);
    if (s.mesh < 0) return;
    if (auto it = skin_of_mesh_.find(s.mesh); it != skin_of_mesh_.end()) s.skin = it->second;
    w_.shapes.push_back(std::move(s));
  }

 public:
  // `source`'s mesh built again from the values `live` gives (rebuild_mesh); -1 when none.
  int rebuild(const MeshSource& source, const LiveFieldLookup& live) {
    live_ = &live;
    nodes_live_ = &live;
    keep_points_ = source.keep_points;
    const int index = mesh({source.geometry, source.frame}, source.textured);
    run_mesh_jobs();
    return index;
  }
  // A running world's values of one Background, Fog or NavigationInfo (read_background, ...).
  void read_live(const Node* n, const Frame* f, const LiveFieldLookup& live, BackgroundData& b) {
    live_ = &live;
    background(n, f, b);
  }
  void read_live(const Node* n, const Frame* f, const LiveFieldLookup& live, FogData& g) {
    live_ = &live;
    fog(n, f, g);
  }
  // build_world with node-valued fields from `nodes` first.
  Status run_live(const vrml::Scene& scene, const LiveFieldLookup& nodes) {
    nodes_live_ = &nodes;
    return run(scene);
  }
  // run_live taking the face and line set meshes `previous` has (detail::build_world_reusing).
  Status run_reusing(const vrml::Scene& scene, const LiveFieldLookup& nodes, const World& previous,
                     std::vector<bool>& reused) {
    previous_ = &previous;
    std::vector<bool> drawn(previous.mesh_sources.size(), false);
    for (const ShapeData& s : previous.shapes)
      if (s.mesh >= 0 && s.skin < 0 && static_cast<std::size_t>(s.mesh) < drawn.size())
        drawn[static_cast<std::size_t>(s.mesh)] = true;
    for (std::size_t o = 0; o < previous.mesh_sources.size(); ++o) {
      const MeshSource& m = previous.mesh_sources[o];
      if (m.geometry && !m.keep_points && drawn[o] && o < previous.mesh_ids.size() &&
          previous.mesh_ids[o] != 0)
        previous_meshes_[m.geometry].push_back(static_cast<int>(o));
    }
    previous_taken_.assign(previous.mesh_sources.size(), false);
    for (std::size_t k = 0; k < previous.warnings.size(); ++k)
      if (previous.warnings[k].node) previous_warnings_[previous.warnings[k].node].push_back(k);
    previous_warning_taken_.assign(previous.warnings.size(), false);
    const Status s = run_live(scene, nodes);
    reused.assign(w_.meshes.size(), false);
    for (std::size_t i = 0; i < w_.meshes.size(); ++i)
      reused[i] = this->reused(static_cast<int>(i));
    return s;
  }

 private:
  // Field reads. With a running world's values (rebuild), those win over the scene's; node
  // fields (which Coordinate, which Color) are always the scene's.
  template <class T>
  T get(const Node* n, std::string_view name, const Frame* f, T fallback) const {
    if (live_)
      if (const vrml::Value* v = (*live_)(n, f, name))
        if (const T* t = std::get_if<T>(v)) return *t;
    return file_get(n, name, f, fallback);
  }
  template <class T>
  std::span<const T> get_array(const Node* n, std::string_view name, const Frame* f) const {
    if (live_)
      if (const vrml::Value* v = (*live_)(n, f, name))
        if (const auto* a = std::get_if<std::vector<T>>(v)) return *a;
    return file_array<T>(n, name, f);
  }

  // What textures are loaded from (url lists, a PixelTexture's image): when the World is built
  // again for a running world (run_live), its values first, so that a changed url is loaded.
  template <class T>
  std::span<const T> media_array(const Node* n, std::string_view name, const Frame* f) const {
    if (nodes_live_ && !live_)
      if (const vrml::Value* v = (*nodes_live_)(n, f, name))
        if (const auto* a = std::get_if<std::vector<T>>(v)) return *a;
    return get_array<T>(n, name, f);
  }
  vrml::Image media_image(const Node* n, const Frame* f) const {
    if (nodes_live_ && !live_)
      if (const vrml::Value* v = (*nodes_live_)(n, f, "image"))
        if (const auto* i = std::get_if<vrml::Image>(v)) return *i;
    return get(n, "image", f, vrml::Image{});
  }

  // Node-valued fields: a running world's first (nodes_live_), each recorded once per node and
  // expansion in World::node_fields with the nodes it held (not in a mesh rebuild).
  const vrml::Value* live_nodes(const Node* n, std::string_view name, const Frame* f,
                                const vrml::Value* file_value, const Frame*& frame) const {
    if (!nodes_live_) return file_value;
    const vrml::Value* v = (*nodes_live_)(n, f, name);
    if (!v || (file_value && same_nodes(*v, *file_value))) return file_value;
    frame = nullptr;  // nodes a running world gave: read at the top level
    return v;
  }
  void record(const Node* n, std::string_view name, const Frame* f, std::span<Node* const> nodes) {
    if (live_ || !opt_.record_node_fields || !recorded_.insert({n, f, name}).second) return;
    w_.node_fields.push_back({n, f, name, {nodes.begin(), nodes.end()}});
  }
  NodeRef get_node(const Node* n, std::string_view name, const Frame* f) {
    Ref r = field(n, name, f);
    const Frame* frame = r.frame;
    const vrml::Value* v = live_nodes(n, name, f, r.value, frame);
    const auto* one = v ? std::get_if<Node*>(v) : nullptr;
    Node* node = one ? *one : nullptr;
    record(n, name, f, std::span<Node* const>(&node, node ? 1 : 0));
    return node ? NodeRef{node, frame} : NodeRef{};
  }
  NodesRef get_nodes(const Node* n, std::string_view name, const Frame* f) {
    Ref r = field(n, name, f);
    const Frame* frame = r.frame;
    const vrml::Value* v = live_nodes(n, name, f, r.value, frame);
    const auto* many = v ? std::get_if<std::vector<Node*>>(v) : nullptr;
    if (!many) {
      record(n, name, f, {});
      return {};
    }
    record(n, name, f, *many);
    return {*many, frame};
  }

  // What a rebuildable mesh is made of (World::mesh_sources).
  void record_source(int index, NodeRef geo, bool textured, bool keep_points) {
    if (index < 0 || live_) return;
    if (w_.mesh_sources.size() <= static_cast<std::size_t>(index))
      w_.mesh_sources.resize(static_cast<std::size_t>(index) + 1);
    MeshSource& s = w_.mesh_sources[static_cast<std::size_t>(index)];
    s.geometry = geo.node;
    s.frame = geo.frame;
    s.textured = textured;
    s.keep_points = keep_points;
    s.inputs = {{geo.node, geo.frame}};
    for (std::string_view name : {"coord", "normal", "color", "texCoord"})
      if (const NodeRef r = expand(get_node(geo.node, name, geo.frame)); r.node)
        s.inputs.push_back({r.node, r.frame});
  }

  // The geometry nodes a mesh is rebuilt for when their fields (or their coord, color, ...)
  // change while the world runs (World::mesh_sources).
  static bool rebuildable(Kind k) {
    return k == Kind::IndexedFaceSet || k == Kind::IndexedLineSet || k == Kind::PointSet ||
           k == Kind::ElevationGrid || k == Kind::Extrusion || k == Kind::Text;
  }

  int mesh(NodeRef geo, bool textured) {
    const int index = build_mesh(geo, textured);
    const Kind k = kind_of(geo.node->type);
    if (rebuildable(k))
      record_source(
          index, geo,
          textured && k != Kind::IndexedLineSet && k != Kind::PointSet && k != Kind::Extrusion,
          index >= 0 && skin_of_mesh_.contains(index));
    return index;
  }

  int build_mesh(NodeRef geo, bool textured) {
    const Node* n = geo.node;
    const Frame* f = geo.frame;
    const Kind k = kind_of(n->type);
    const bool uses_tex =
        textured && (k == Kind::IndexedFaceSet || k == Kind::ElevationGrid || k == Kind::Text);
    const auto key = std::make_tuple(n, depends_on_frame(n, f) ? f : nullptr, uses_tex);
    if (auto it = mesh_cache_.find(key); it != mesh_cache_.end()) return it->second;
    // Primitives are shared by their parameters, not only by node: many files repeat
    // `Sphere { radius 0.02 }` per joint.
    std::string primitive_key;
    auto param = [&](const char* name, float fallback) {
      return std::to_string(get(n, name, f, fallback)) + " ";
    };
    auto flag = [&](const char* name) { return get(n, name, f, true) ? "1" : "0"; };
    if (k == Kind::Box) {
      const vrml::Vec3f size = get(n, "size", f, vrml::Vec3f{2, 2, 2});
      primitive_key = "Box " + std::to_string(size.x) + " " + std::to_string(size.y) + " " +
                      std::to_string(size.z);
    } else if (k == Kind::Sphere) {
      primitive_key = "Sphere " + param("radius", 1);
    } else if (k == Kind::Cylinder) {
      primitive_key = "Cylinder " + param("radius", 1) + param("height", 2) + flag("side") +
                      flag("top") + flag("bottom");
    } else if (k == Kind::Cone) {
      primitive_key =
          "Cone " + param("bottomRadius", 1) + param("height", 2) + flag("side") + flag("bottom");
    }
    if (!primitive_key.empty())
      if (auto it = primitive_cache_.find(primitive_key); it != primitive_cache_.end()) {
        mesh_cache_[key] = it->second;
        return it->second;
      }
    MeshData m;  // primitives and point sets, built now; face and line sets are deferred
    auto points = [&](std::string_view field_name, std::string_view array_name) {
      NodeRef c = expand(get_node(n, field_name, f));
      return c.node ? get_array<vrml::Vec3f>(c.node, array_name, c.frame)
                    : std::span<const vrml::Vec3f>{};
    };
    auto colors = [&]() {
      NodeRef c = expand(get_node(n, "color", f));
      return c.node ? get_array<vrml::Color>(c.node, "color", c.frame)
                    : std::span<const vrml::Color>{};
    };
    switch (k) {
      case Kind::IndexedFaceSet: {
        FaceSetInput in;
        in.coords = points("coord", "point");
        in.coord_index = get_array<std::int32_t>(n, "coordIndex", f);
        in.colors = colors();
        in.color_index = get_array<std::int32_t>(n, "colorIndex", f);
        in.color_per_vertex = get(n, "colorPerVertex", f, true);
        in.normals = points("normal", "vector");
        in.normal_index = get_array<std::int32_t>(n, "normalIndex", f);
        in.normal_per_vertex = get(n, "normalPerVertex", f, true);
        NodeRef tc = expand(get_node(n, "texCoord", f));
        if (tc.node) in.texcoords = get_array<vrml::Vec2f>(tc.node, "point", tc.frame);
        in.texcoord_index = get_array<std::int32_t>(n, "texCoordIndex", f);
        in.ccw = get(n, "ccw", f, true);
        in.convex = get(n, "convex", f, true);
        in.solid = get(n, "solid", f, true);
        in.crease_angle = get(n, "creaseAngle", f, 0.0f);
        in.generate_texcoords = uses_tex;
        // A face set on a humanoid's skinCoord is skinned: its vertices remember their point.
        const NodeRef coord = expand(get_node(n, "coord", f));
        const auto skin = coord.node ? skin_of_coord_.find(coord.node) : skin_of_coord_.end();
        in.keep_points = skin != skin_of_coord_.end() || keep_points_;
        const int index = defer(key, n, &in, nullptr);
        if (skin != skin_of_coord_.end()) skin_of_mesh_[index] = skin->second;
        return index;
      }
      case Kind::IndexedLineSet: {
        LineSetInput in;
        in.coords = points("coord", "point");
        in.coord_index = get_array<std::int32_t>(n, "coordIndex", f);
        in.colors = colors();
        in.color_index = get_array<std::int32_t>(n, "colorIndex", f);
        in.color_per_vertex = get(n, "colorPerVertex", f, true);
        return defer(key, n, nullptr, &in);
      }
      case Kind::PointSet:
        m = build_point_set(points("coord", "point"), colors());
        break;
      case Kind::Box: {
        const vrml::Vec3f size = get(n, "size", f, vrml::Vec3f{2, 2, 2});
        m = box_mesh({std::fabs(size.x), std::fabs(size.y), std::fabs(size.z)});
        break;
      }
      case Kind::Sphere:
        m = sphere_mesh(std::fabs(get(n, "radius", f, 1.0f)), opt_.sphere_segments,
                        std::max(2, opt_.sphere_segments / 2));
        break;
      case Kind::Cylinder:
        m = cylinder_mesh(std::fabs(get(n, "radius", f, 1.0f)),
                          std::fabs(get(n, "height", f, 2.0f)), get(n, "side", f, true),
                          get(n, "top", f, true), get(n, "bottom", f, true), opt_.sphere_segments);
        break;
      case Kind::Cone:
        m = cone_mesh(std::fabs(get(n, "bottomRadius", f, 1.0f)),
                      std::fabs(get(n, "height", f, 2.0f)), get(n, "side", f, true),
                      get(n, "bottom", f, true), opt_.sphere_segments);
        break;
      case Kind::ElevationGrid:
      case Kind::Extrusion: {
        GeometryResult g =
            k == Kind::ElevationGrid ? elevation_grid(n, f, uses_tex) : extrusion(n, f);
        for (const GeometryDiagnostic& d : g.diagnostics)
          warn(n, WorldWarningCode::BadGeometry, where(n) + ": " + d.message);
        m = std::move(g.mesh);
        break;
      }
      case Kind::Text: {  // clauses 6.47 and 6.20; text.hpp builds the mesh
        TextInput in;
        in.strings = get_array<std::string>(n, "string", f);
        in.length = get_array<float>(n, "length", f);
        in.max_extent = get(n, "maxExtent", f, 0.0f);
        in.max_vertices = opt_.max_geometry_vertices;
        in.texture_coordinates = uses_tex;
        in.rendering = opt_.text_rendering;
        if (const NodeRef s = expand(get_node(n, "fontStyle", f)); s.node) {
          FontStyleInput& fs = in.font_style;
          fs.family = get_array<std::string>(s.node, "family", s.frame);
          fs.style = get(s.node, "style", s.frame, std::string("PLAIN"));
          fs.size = get(s.node, "size", s.frame, 1.0f);
          fs.spacing = get(s.node, "spacing", s.frame, 1.0f);
          fs.justify = get_array<std::string>(s.node, "justify", s.frame);
          fs.horizontal = get(s.node, "horizontal", s.frame, true);
          fs.left_to_right = get(s.node, "leftToRight", s.frame, true);
          fs.top_to_bottom = get(s.node, "topToBottom", s.frame, true);
        }
        TextResult t = build_text(in);
        for (const TextDiagnostic& d : t.diagnostics) warn(n, d.code, where(n) + ": " + d.message);
        m = std::move(t.mesh);
        break;
      }
      default:
        warn(n, WorldWarningCode::UnsupportedNode, n->type->name, "unsupported " + n->type->name);
        mesh_cache_[key] = -1;
        return -1;
    }
    int index = -1;
    // An empty rebuildable geometry keeps its (empty) mesh: events may fill it later, e.g. a
    // Text whose string a Script sets, or a PointSet on a Coordinate an interpolator morphs.
    if (!m.indices.empty() || rebuildable(k)) {
      w_.meshes.push_back(std::move(m));
      index = static_cast<int>(w_.meshes.size() - 1);
    }
    mesh_cache_[key] = index;
    if (!primitive_key.empty()) primitive_cache_[primitive_key] = index;
    return index;
  }

  // Clauses 6.17 and 6.18: the fields, then elevation_extrusion.hpp builds the mesh.
  GeometryResult elevation_grid(const Node* n, const Frame* f, bool textured) {
    ElevationGridInput in;
    in.texture_coordinates = textured;
    in.x_dimension = get(n, "xDimension", f, std::int32_t{0});
    in.z_dimension = get(n, "zDimension", f, std::int32_t{0});
    in.x_spacing = get(n, "xSpacing", f, 1.0f);
    in.z_spacing = get(n, "zSpacing", f, 1.0f);
    in.height = get_array<float>(n, "height", f);
    NodeRef c = expand(get_node(n, "color", f)), nv = expand(get_node(n, "normal", f)),
            tc = expand(get_node(n, "texCoord", f));
    if (c.node) in.colors = get_array<vrml::Color>(c.node, "color", c.frame);
    if (nv.node) in.normals = get_array<vrml::Vec3f>(nv.node, "vector", nv.frame);
    if (tc.node) in.texcoords = get_array<vrml::Vec2f>(tc.node, "point", tc.frame);
    in.color_per_vertex = get(n, "colorPerVertex", f, true);
    in.normal_per_vertex = get(n, "normalPerVertex", f, true);
    in.ccw = get(n, "ccw", f, true);
    in.solid = get(n, "solid", f, true);
    in.crease_angle = get(n, "creaseAngle", f, 0.0f);
    in.max_vertices = opt_.max_geometry_vertices;
    return build_elevation_grid(in);
  }

  GeometryResult extrusion(const Node* n, const Frame* f) {
    ExtrusionInput in;
    in.spine = get_array<vrml::Vec3f>(n, "spine", f);
    in.cross_section = get_array<vrml::Vec2f>(n, "crossSection", f);
    in.scale = get_array<vrml::Vec2f>(n, "scale", f);
    in.orientation = get_array<vrml::Rotation>(n, "orientation", f);
    in.begin_cap = get(n, "beginCap", f, true);
    in.end_cap = get(n, "endCap", f, true);
    in.ccw = get(n, "ccw", f, true);
    in.convex = get(n, "convex", f, true);
    in.solid = get(n, "solid", f, true);
    in.crease_angle = get(n, "creaseAngle", f, 0.0f);
    in.max_vertices = opt_.max_geometry_vertices;
    return build_extrusion(in);
  }

  template <class Key>
  int defer(const Key& key, const Node* n, const FaceSetInput* faces, const LineSetInput* lines) {
    MeshJob job;
    job.index = static_cast<int>(w_.meshes.size());
    job.node = n;
    job.lines = lines != nullptr;
    if (faces) job.faces = *faces;
    if (lines) job.line_set = *lines;
    w_.meshes.emplace_back();  // filled by run_mesh_jobs
    jobs_.push_back(std::move(job));
    mesh_cache_[key] = jobs_.back().index;
    return jobs_.back().index;
  }

  void run_mesh_jobs() {
    // Meshes a previous World has (run_reusing) are taken, not built.
    std::vector<int> from(jobs_.size(), -1);
    std::vector<std::size_t> todo;
    todo.reserve(jobs_.size());
    for (std::size_t k = 0; k < jobs_.size(); ++k)
      if ((from[k] = reuse_of(jobs_[k].index)) < 0) todo.push_back(k);
    std::size_t work = 0;
    for (std::size_t k : todo) {
      const MeshJob& j = jobs_[k];
      work += j.lines ? j.line_set.coord_index.size() : j.faces.coord_index.size();
    }
    unsigned threads = opt_.threads > 0 ? static_cast<unsigned>(opt_.threads)
                                        : std::max(1u, std::thread::hardware_concurrency());
    // Threads pay off only for big worlds; small ones are done before a thread starts.
    if (work < 200'000) threads = 1;
#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
    threads = 1;  // no threads in a wasm build without them (std::thread would fail, untrapped)
#endif
    threads = std::min<unsigned>({threads, 16u, static_cast<unsigned>(todo.size())});
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i; (i = next.fetch_add(1)) < todo.size();) {
        MeshJob& j = jobs_[todo[i]];
        w_.meshes[j.index] =
            j.lines ? build_line_set(j.line_set, &j.issues) : build_face_set(j.faces, &j.issues);
      }
    };
    std::vector<std::thread> pool;
    try {
      for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
    } catch (const std::system_error&) {
      // No more threads to be had: the ones started and this one share the work.
    }
    worker();
    for (std::thread& t : pool) t.join();
    for (std::size_t k = 0; k < jobs_.size(); ++k) {
      const MeshJob& j = jobs_[k];
      if (from[k] >= 0) {
        take(j.index, from[k], j.node);
        continue;
      }
      if (j.issues.bad_faces)
        warn(j.node, WorldWarningCode::BadFaces,
             where(j.node) + ": " + std::to_string(j.issues.bad_faces) + " face(s)");
      if (j.issues.bad_indices)
        warn(j.node, WorldWarningCode::BadIndices,
             where(j.node) + ": " + std::to_string(j.issues.bad_indices) + " index(es)");
    }
    // Shapes whose geometry came out empty draw nothing (a mesh taken was not empty when built),
    // unless the mesh is rebuilt when its fields change: they are kept, empty, for the events
    // that fill them (a face set on a Coordinate with no points yet).
    std::erase_if(w_.shapes, [&](const ShapeData& s) {
      const auto m = static_cast<std::size_t>(s.mesh);
      const bool refillable = m < w_.mesh_sources.size() && w_.mesh_sources[m].geometry;
      return !reused(s.mesh) && w_.meshes[m].indices.empty() && !refillable;
    });
    jobs_.clear();
  }
};

}  // namespace

Status build_world(const vrml::Scene& scene, const WorldOptions& options, World& out) {
  out = World();
  Builder b(options, out);
  return b.run(scene);
}

Status build_world(const vrml::Scene& scene, const WorldOptions& options,
                   const LiveFieldLookup& nodes, World& out) {
  out = World();
  Builder b(options, out);
  return b.run_live(scene, nodes);
}

Status detail::build_world_reusing(const vrml::Scene& scene, const WorldOptions& options,
                                   const LiveFieldLookup& nodes, const World& previous, World& out,
                                   std::vector<bool>& reused) {
  out = World();
  Builder b(options, out);
  return b.run_reusing(scene, nodes, previous, reused);
}

std::uint64_t new_mesh_id() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}

glm::mat3 texture_transform_matrix(vrml::Vec2f c, float r, vrml::Vec2f sc, vrml::Vec2f t) {
  const float cs = std::cos(r), sn = std::sin(r);
  glm::mat3 m(1.0f);  // m[column][row]; the linear part is S x R
  m[0][0] = sc.x * cs;
  m[1][0] = -sc.x * sn;
  m[0][1] = sc.y * sn;
  m[1][1] = sc.y * cs;
  const float ox = t.x + c.x, oy = t.y + c.y;  // T, then C
  m[2][0] = m[0][0] * ox + m[1][0] * oy - c.x;
  m[2][1] = m[0][1] * ox + m[1][1] * oy - c.y;
  return m;
}

BackgroundData read_background(const World& world, const vrml::Node* node,
                               const vrml::InstanceFrame* frame, const LiveFieldLookup& live,
                               std::vector<WorldWarning>* warnings) {
  BackgroundData b;
  if (!node) return b;
  for (const BackgroundData& built : world.backgrounds)
    if (built.source == node && vrml::same_expansion(built.frame, frame)) {
      b.node = built.node;
      b.panorama = built.panorama;
      break;
    }
  World scratch;
  const WorldOptions options;  // the Builder keeps a reference
  Builder builder(options, scratch);
  builder.read_live(node, frame, live, b);
  if (warnings)
    for (WorldWarning& w : scratch.warnings) warnings->push_back(std::move(w));
  return b;
}

FogData read_fog(const World& world, const vrml::Node* node, const vrml::InstanceFrame* frame,
                 const LiveFieldLookup& live, std::vector<WorldWarning>* warnings) {
  FogData g;
  if (!node) return g;
  for (const FogData& built : world.fogs)
    if (built.source == node && vrml::same_expansion(built.frame, frame)) {
      g.node = built.node;
      break;
    }
  World scratch;
  const WorldOptions options;
  Builder builder(options, scratch);
  builder.read_live(node, frame, live, g);
  if (warnings)
    for (WorldWarning& w : scratch.warnings) warnings->push_back(std::move(w));
  return g;
}

MeshData rebuild_mesh(const World& world, int mesh, const WorldOptions& options,
                      const LiveFieldLookup& live, std::vector<WorldWarning>* warnings) {
  if (mesh < 0 || static_cast<std::size_t>(mesh) >= world.mesh_sources.size()) return {};
  const MeshSource& source = world.mesh_sources[static_cast<std::size_t>(mesh)];
  if (!source.geometry) return {};
  // A scratch World: the Builder's frames are its own, which live lookups match by
  // vrml::same_expansion like the World's.
  World scratch;
  Builder b(options, scratch);
  const int index = b.rebuild(source, live);
  if (warnings)
    for (WorldWarning& w : scratch.warnings) warnings->push_back(std::move(w));
  if (index < 0) return {};
  return std::move(scratch.meshes[static_cast<std::size_t>(index)]);
}

namespace {

// The rotation that turns a Billboard whose coordinate system is `parent` (model space) toward
// `viewer` (clause 6.6), or identity where the spec leaves it undefined (the viewer on the axis).
Mat4 billboard_rotation(const Mat4& parent, Vec3 axis, const Viewer& viewer) {
  const Mat4 inv = inverse_affine(parent);
  const Vec3 v = transform_point(inv, viewer.position);  // the viewer, from the origin
  constexpr float kTiny = 1e-12f;
  if (dot(axis, axis) > kTiny) {
    // About the axis: the local Z axis, seen across the axis, onto the viewer's direction.
    const Vec3 a = normalize(axis);
    const Vec3 to = v - a * dot(v, a);
    const Vec3 z0 = Vec3{0, 0, 1} - a * a.z;
    if (dot(to, to) <= kTiny || dot(z0, z0) <= kTiny) return Mat4{};
    const Vec3 zt = normalize(to), zs = normalize(z0);
    const float angle = std::atan2(dot(a, cross(zs, zt)), dot(zs, zt));
    return rigid(quat_from_axis_angle(a, angle), {});
  }
  // Axis 0 0 0: Z toward the viewer, Y as close to the viewer's up as Z leaves it.
  if (dot(v, v) <= kTiny) return Mat4{};
  const Vec3 z = normalize(v);
  const Vec3 up = glm::mat3(inv) * rotate(viewer.orientation, Vec3{0, 1, 0});
  const Vec3 y0 = up - z * dot(up, z);
  if (dot(y0, y0) <= kTiny) return Mat4{};
  const Vec3 y = normalize(y0);
  Mat4 m;
  m[0] = glm::vec4(cross(y, z), 0);
  m[1] = glm::vec4(y, 0);
  m[2] = glm::vec4(z, 0);
  return m;
}

}  // namespace

void compute_transforms(const World& world, const TransformOverrides* overrides,
                        const Viewer* viewer, std::vector<Mat4>& out) {
  out.resize(world.nodes.size());
  const bool any = overrides && !overrides->empty();
  for (std::size_t i = 0; i < world.nodes.size(); ++i) {
    const WorldNode& n = world.nodes[i];
    if (any && n.source) {
      auto it = overrides->find(n.source);
      if (it != overrides->end()) {
        out[i] = it->second;
        continue;
      }
    }
    const Mat4 parent = n.parent < 0 ? Mat4{} : out[n.parent];
    if (viewer && n.billboard >= 0 &&
        static_cast<std::size_t>(n.billboard) < world.billboards.size())
      out[i] = mul_affine(
          parent,
          mul_affine(billboard_rotation(parent, world.billboards[n.billboard].axis, *viewer),
                     n.local));
    else
      out[i] = n.parent < 0 ? n.local : mul_affine(parent, n.local);
  }
}

void compute_transforms(const World& world, const TransformOverrides* overrides,
                        std::vector<Mat4>& out) {
  compute_transforms(world, overrides, nullptr, out);
}

void choose_lod_levels(const World& world, const std::vector<Mat4>& transforms,
                       Vec3 viewer_position, std::vector<int>& out) {
  out.assign(world.lods.size(), -1);
  for (std::size_t i = 0; i < world.lods.size(); ++i) {
    const WorldLod& l = world.lods[i];
    if (l.levels <= 0) continue;
    // Enclosing LODs come first, so their choice is known.
    if (l.parent_lod >= 0 && out[l.parent_lod] != l.parent_level) continue;
    if (l.is_switch) {  // its whichChoice, not a distance
      out[i] = l.which >= 0 && l.which < l.levels ? l.which : -1;
      continue;
    }
    Vec3 local = viewer_position;
    if (l.node >= 0 && static_cast<std::size_t>(l.node) < transforms.size())
      local = transform_point(inverse_affine(transforms[l.node]), viewer_position);
    const float d = length(local - l.center);
    // Level i from range[i - 1] on; levels past range.size() are never drawn, and with too few
    // levels the last one stands in (clause 6.26). A NaN distance compares false: level 0.
    std::size_t level = 0;
    while (level < l.range.size() && d >= l.range[level]) ++level;
    out[i] = static_cast<int>(std::min<std::size_t>(level, static_cast<std::size_t>(l.levels - 1)));
  }
}

void skin_matrices(const SkinData& skin, const std::vector<Mat4>& transforms,
                   std::vector<Mat4>& out) {
  out.resize(skin.joint_nodes.size());
  for (std::size_t j = 0; j < out.size(); ++j) {
    const int n = skin.joint_nodes[j];
    out[j] = n >= 0 && static_cast<std::size_t>(n) < transforms.size()
                 ? mul_affine(transforms[n], skin.inverse_rest[j])
                 : Mat4{};
  }
}

namespace {

Bounds shape_bounds(const World& world, const ShapeData& s, const std::vector<Mat4>& transforms) {
  const Bounds& mb = world.meshes[s.mesh].bounds;
  if (s.skin < 0) return s.node >= 0 ? transform_bounds(mb, transforms[s.node]) : mb;
  const SkinData& skin = world.skins[s.skin];
  Bounds b;
  for (const auto& [joint, box] : s.joint_boxes) {
    const int n = skin.joint_nodes[joint];
    b.merge(n >= 0 ? transform_bounds(box, mul_affine(transforms[n], skin.inverse_rest[joint]))
                   : box);
  }
  return b;
}

}  // namespace

bool switched_off(const World& world, const ShapeData& shape) {
  for (int lod = shape.lod, level = shape.lod_level;
       lod >= 0 && static_cast<std::size_t>(lod) < world.lods.size();) {
    const WorldLod& l = world.lods[static_cast<std::size_t>(lod)];
    if (l.is_switch && l.which != level) return true;
    level = l.parent_level;
    lod = l.parent_lod;
  }
  return false;
}

Bounds world_bounds(const World& world, const std::vector<Mat4>& transforms) {
  Bounds b;
  for (const ShapeData& s : world.shapes)
    if (!switched_off(world, s)) b.merge(shape_bounds(world, s, transforms));
  return b;
}

Bounds subtree_bounds(const World& world, const std::vector<Mat4>& transforms,
                      const vrml::Node* source) {
  // Parents come before children, so one pass marks every subtree of a node for `source`.
  std::vector<char> inside(world.nodes.size(), 0);
  for (std::size_t i = 0; i < world.nodes.size(); ++i) {
    const WorldNode& n = world.nodes[i];
    inside[i] = n.source == source || (n.parent >= 0 && inside[n.parent]);
  }
  Bounds b;
  for (const ShapeData& s : world.shapes)
    if (s.node >= 0 && inside[s.node] && !switched_off(world, s))
      b.merge(shape_bounds(world, s, transforms));
  return b;
}

bool find_node_transform(const World& world, const std::vector<Mat4>& transforms,
                         const vrml::Node* node, Mat4& out) {
  for (std::size_t i = 0; i < world.nodes.size() && i < transforms.size(); ++i)
    if (world.nodes[i].source == node) {
      out = transforms[i];
      return true;
    }
  return false;
}

std::vector<Vec3> joint_centers(const World& world, const std::vector<Mat4>& transforms,
                                std::span<const vrml::Node* const> joints,
                                std::vector<bool>* found) {
  std::map<const vrml::Node*, std::size_t> first;
  for (std::size_t i = 0; i < world.nodes.size() && i < transforms.size(); ++i)
    if (world.nodes[i].source) first.emplace(world.nodes[i].source, i);
  std::vector<Vec3> out(joints.size());
  if (found) found->assign(joints.size(), false);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    auto it = first.find(joints[j]);
    if (it == first.end()) continue;
    vrml::Vec3f c{};
    if (const vrml::Value* v = joints[j]->get("center"))
      if (const auto* p = std::get_if<vrml::Vec3f>(v)) c = *p;
    out[j] = transform_point(transforms[it->second], vec(c));
    if (found) (*found)[j] = true;
  }
  return out;
}

}  // namespace hanim::render
