// Field changes of a running world carried into its World (world_update.hpp).
#include "hanim/render/world_update.hpp"

#include <algorithm>
#include <initializer_list>

#include "vrml_values.hpp"
#include "world_reuse.hpp"

namespace hanim::render {

namespace {

template <class T>
const T* field_of(const FieldLookup& lookup, const vrml::Node* n, std::string_view name) {
  const vrml::Value* v = lookup(n, name);
  return v ? std::get_if<T>(v) : nullptr;
}

}  // namespace

Mat4 compose_transform(Vec3 t, Quat r, Vec3 s, Quat so, Vec3 c) {
  Mat4 scale;
  scale[0][0] = s.x;
  scale[1][1] = s.y;
  scale[2][2] = s.z;
  Mat4 a = mul_affine(rigid(r, {}),
                      mul_affine(rigid(so, {}), mul_affine(scale, rigid(conjugate(so), {}))));
  const Vec3 ac = transform_point(a, c);
  a[3][0] = t.x + c.x - ac.x;
  a[3][1] = t.y + c.y - ac.y;
  a[3][2] = t.z + c.z - ac.z;
  return a;
}

WorldUpdater::WorldUpdater(const World& world, const WorldOptions& options) : options_(options) {
  options_.threads = 1;  // one changed mesh is small work; no thread start per frame
  for (std::size_t i = 0; i < world.lods.size(); ++i)
    if (world.lods[i].is_switch && world.lods[i].source)
      switches_[world.lods[i].source].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < world.mesh_sources.size(); ++i)
    for (const MeshSource::Input& in : world.mesh_sources[i].inputs) {
      std::vector<MeshUse>& uses = meshes_[in.node];
      if (std::none_of(uses.begin(), uses.end(), [&](const MeshUse& u) {
            return u.mesh == static_cast<int>(i) && u.frame == in.frame;
          }))
        uses.push_back({static_cast<int>(i), in.frame});
    }
  for (std::size_t i = 0; i < world.nodes.size(); ++i) {
    const WorldNode& n = world.nodes[i];
    // A Billboard's local is turned per frame from the viewer, never from fields.
    if (n.source && n.billboard < 0) transforms_[n.source].push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < world.shapes.size(); ++i)
    if (const vrml::Node* m = world.shapes[i].material_node)
      materials_[m].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < world.node_fields.size(); ++i)
    node_fields_[world.node_fields[i].node].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < world.lights.size(); ++i)
    if (world.lights[i].source) lights_[world.lights[i].source].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < world.viewpoints.size(); ++i)
    if (world.viewpoints[i].source)
      viewpoints_[world.viewpoints[i].source].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < world.shapes.size(); ++i) {
    const ShapeData& sh = world.shapes[i];
    if (sh.texture_transform_node && sh.texture >= 0)
      texture_transforms_[sh.texture_transform_node].push_back(static_cast<int>(i));
    if (sh.texture_node) media_[sh.texture_node].push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < world.backgrounds.size(); ++i)
    if (world.backgrounds[i].source)
      media_[world.backgrounds[i].source].push_back(-1 - static_cast<int>(i));
}

void WorldUpdater::refresh(World& world, const vrml::Node* n, const vrml::InstanceFrame* frame,
                           const FieldLookup& lookup, WorldUpdateStats& st) const {
  if (const auto it = lights_.find(n); it != lights_.end())
    for (int i : it->second) {
      LightData& l = world.lights[static_cast<std::size_t>(i)];
      if (!vrml::same_expansion(l.frame, frame)) continue;
      // As build_world reads them; a field the lookup does not know keeps its value.
      if (const auto* v = field_of<bool>(lookup, n, "on")) l.on = *v;
      if (const auto* v = field_of<float>(lookup, n, "intensity"))
        l.intensity = std::clamp(*v, 0.0f, 1.0f);
      if (const auto* v = field_of<float>(lookup, n, "ambientIntensity"))
        l.ambient_intensity = std::clamp(*v, 0.0f, 1.0f);
      if (const auto* v = field_of<vrml::Color>(lookup, n, "color")) l.color = vec(*v);
      if (const auto* v = field_of<vrml::Vec3f>(lookup, n, "location")) l.location = vec(*v);
      if (const auto* v = field_of<vrml::Vec3f>(lookup, n, "direction")) l.direction = vec(*v);
      if (const auto* v = field_of<vrml::Vec3f>(lookup, n, "attenuation")) l.attenuation = vec(*v);
      if (const auto* v = field_of<float>(lookup, n, "radius")) l.radius = *v;
      if (const auto* v = field_of<float>(lookup, n, "beamWidth")) l.beam_width = *v;
      if (const auto* v = field_of<float>(lookup, n, "cutOffAngle")) l.cut_off_angle = *v;
      ++st.lights;
    }
  if (const auto it = viewpoints_.find(n); it != viewpoints_.end())
    for (int i : it->second) {
      ViewpointData& vp = world.viewpoints[static_cast<std::size_t>(i)];
      if (!vrml::same_expansion(vp.frame, frame)) continue;
      if (const auto* v = field_of<vrml::Vec3f>(lookup, n, "position")) vp.position = vec(*v);
      if (const auto* v = field_of<vrml::Rotation>(lookup, n, "orientation"))
        vp.orientation = quat(*v);
      if (const auto* v = field_of<float>(lookup, n, "fieldOfView"))
        vp.field_of_view = *v > 0 && *v < 3.14159f ? *v : 0.785398f;
      if (const auto* v = field_of<std::string>(lookup, n, "description")) vp.description = *v;
      if (world.viewpoint.source == vp.source &&
          vrml::same_expansion(world.viewpoint.frame, vp.frame)) {
        world.viewpoint = vp;
        ++st.viewpoint;
      }
    }
  if (const auto it = texture_transforms_.find(n); it != texture_transforms_.end())
    for (int i : it->second) {
      ShapeData& sh = world.shapes[static_cast<std::size_t>(i)];
      if (!vrml::same_expansion(sh.texture_transform_frame, frame)) continue;
      const auto* c = field_of<vrml::Vec2f>(lookup, n, "center");
      const auto* r = field_of<float>(lookup, n, "rotation");
      const auto* sc = field_of<vrml::Vec2f>(lookup, n, "scale");
      const auto* t = field_of<vrml::Vec2f>(lookup, n, "translation");
      sh.texture_matrix =
          texture_transform_matrix(c ? *c : vrml::Vec2f{}, r ? *r : 0.0f,
                                   sc ? *sc : vrml::Vec2f{1, 1}, t ? *t : vrml::Vec2f{});
      ++st.texture_transforms;
    }
  if (const auto it = media_.find(n); it != media_.end())
    for (int i : it->second) {
      if (i >= 0) {
        // An ImageTexture's only exposedField is url, a PixelTexture's image: either changed.
        if (vrml::same_expansion(world.shapes[static_cast<std::size_t>(i)].texture_frame, frame)) {
          ++st.structure;
          break;
        }
        continue;
      }
      const BackgroundData& b = world.backgrounds[static_cast<std::size_t>(-1 - i)];
      if (!vrml::same_expansion(b.frame, frame)) continue;
      static constexpr const char* kFaces[6] = {"frontUrl", "backUrl", "leftUrl",
                                                "rightUrl", "topUrl",  "bottomUrl"};
      for (int face = 0; face < 6; ++face)
        if (const auto* urls = field_of<std::vector<std::string>>(lookup, n, kFaces[face]);
            urls && *urls != b.panorama_urls[static_cast<std::size_t>(face)]) {
          ++st.structure;
          break;
        }
    }
}

std::size_t WorldUpdater::restructured(const World& world, const vrml::Node* n,
                                       const vrml::InstanceFrame* frame,
                                       const FieldLookup& lookup) const {
  const auto it = node_fields_.find(n);
  if (it == node_fields_.end()) return 0;
  std::size_t count = 0;
  for (int i : it->second) {
    const World::NodeField& nf = world.node_fields[static_cast<std::size_t>(i)];
    if (!vrml::same_expansion(nf.frame, frame)) continue;
    const vrml::Value* v = lookup(n, nf.name);
    if (!v) continue;  // a field the caller does not know: the scene's, as built
    bool same = false;
    if (const auto* one = std::get_if<vrml::Node*>(v))
      same = *one ? nf.nodes.size() == 1 && nf.nodes[0] == *one : nf.nodes.empty();
    else if (const auto* many = std::get_if<std::vector<vrml::Node*>>(v))
      same = std::equal(many->begin(), many->end(), nf.nodes.begin(), nf.nodes.end());
    else
      same = true;  // not a node field after all
    count += !same;
  }
  return count;
}

WorldUpdateStats WorldUpdater::apply_bindings(World& world, const Bindings& bound,
                                              std::span<const vrml::Node* const> changed,
                                              std::span<const BodyChange> bodies,
                                              const BodyLookup& lookup) const {
  WorldUpdateStats st;
  // Whether `b` is not what the World draws from (node and expansion), or changed.
  const auto stale = [&](const Bound& b, const vrml::Node* drawn,
                         const vrml::InstanceFrame* drawn_frame) {
    if (b.node != drawn || (b.node && !vrml::same_expansion(b.frame, drawn_frame))) return true;
    if (!b.node) return false;
    if (!b.frame) return std::find(changed.begin(), changed.end(), b.node) != changed.end();
    return std::any_of(bodies.begin(), bodies.end(), [&](const BodyChange& c) {
      return c.node == b.node && vrml::same_expansion(c.frame, b.frame);
    });
  };
  const LiveFieldLookup live = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                   std::string_view name) { return lookup(n, f, name); };
  if (stale(bound.background, world.backdrop.source, world.backdrop.frame)) {
    world.backdrop = read_background(world, bound.background.node, bound.background.frame, live,
                                     &world.warnings);
    world.background = world.backdrop.sky_color[0];
    ++st.environment;
  }
  if (stale(bound.fog, world.fog.source, world.fog.frame)) {
    world.fog = read_fog(world, bound.fog.node, bound.fog.frame, live, &world.warnings);
    ++st.environment;
  }
  if (stale(bound.navigation, world.navigation, world.navigation_frame)) {
    // Clause 6.29; none bound: the defaults.
    const vrml::Node* n = world.navigation = bound.navigation.node;
    const vrml::InstanceFrame* f = world.navigation_frame = bound.navigation.frame;
    const vrml::Value* headlight = n ? lookup(n, f, "headlight") : nullptr;
    const vrml::Value* avatar = n ? lookup(n, f, "avatarSize") : nullptr;
    const vrml::Value* limit = n ? lookup(n, f, "visibilityLimit") : nullptr;
    const auto* h = headlight ? std::get_if<bool>(headlight) : nullptr;
    const auto* a = avatar ? std::get_if<std::vector<float>>(avatar) : nullptr;
    const auto* l = limit ? std::get_if<float>(limit) : nullptr;
    world.headlight = h ? *h : true;
    world.avatar_size = a && !a->empty() && (*a)[0] > 0 ? (*a)[0] : 0.25f;
    world.visibility_limit = l ? std::max(0.0f, *l) : 0.0f;
    ++st.environment;
  }
  // Another Viewpoint bound: its entry (kept current by apply) is drawn from (clause 6.53).
  if (const Bound& v = bound.viewpoint;
      v.node &&
      (v.node != world.viewpoint.source || !vrml::same_expansion(v.frame, world.viewpoint.frame)))
    for (const ViewpointData& vp : world.viewpoints)
      if (vp.source == v.node && vrml::same_expansion(vp.frame, v.frame)) {
        world.viewpoint = vp;
        ++st.viewpoint;
        break;
      }
  return st;
}

namespace {

// The local transform `n`'s current fields make; false for a node with none of them (a
// Group-like PROTO instance keeps the transform it was built with).
bool transform_from(const FieldLookup& lookup, const vrml::Node* n, Mat4& local) {
  const auto* t = field_of<vrml::Vec3f>(lookup, n, "translation");
  const auto* r = field_of<vrml::Rotation>(lookup, n, "rotation");
  const auto* s = field_of<vrml::Vec3f>(lookup, n, "scale");
  const auto* so = field_of<vrml::Rotation>(lookup, n, "scaleOrientation");
  const auto* c = field_of<vrml::Vec3f>(lookup, n, "center");
  if (!(t || r || s || so || c)) return false;
  local =
      compose_transform(t ? vec(*t) : Vec3{}, r ? quat(*r) : Quat{}, s ? vec(*s) : Vec3{1, 1, 1},
                        so ? quat(*so) : Quat{}, c ? vec(*c) : Vec3{});
  return true;
}

}  // namespace

void WorldUpdater::rebuild(World& world, int mesh, const LiveFieldLookup& live,
                           WorldUpdateStats& st) const {
  MeshData m = rebuild_mesh(world, mesh, options_, live);
  // A caller that freed the vertex data after uploading (hanim-view) gets back empty meshes
  // around the rebuilt one; only the rebuilt ones are uploaded again.
  const std::size_t count = world.mesh_sources.size();
  if (world.meshes.size() < count) world.meshes.resize(count);
  if (world.mesh_revisions.size() < count) world.mesh_revisions.resize(count, 0);
  if (world.mesh_ids.size() < count) world.mesh_ids.resize(count, 0);
  world.meshes[static_cast<std::size_t>(mesh)] = std::move(m);
  ++world.mesh_revisions[static_cast<std::size_t>(mesh)];
  world.mesh_ids[static_cast<std::size_t>(mesh)] = new_mesh_id();  // other vertex data now
  ++st.meshes;
}

WorldUpdateStats WorldUpdater::apply_in_bodies(World& world, std::span<const BodyChange> changed,
                                               const BodyLookup& lookup) const {
  WorldUpdateStats stats;
  for (const BodyChange& b : changed) {
    const FieldLookup in_frame = [&](const vrml::Node* n, std::string_view name) {
      return lookup(n, b.frame, name);
    };
    Mat4 local;
    bool made = false;
    const auto update = [&](const vrml::Node* source, const vrml::InstanceFrame* frame) {
      const auto it = transforms_.find(source);
      if (it == transforms_.end()) return;
      if (!made && !(made = transform_from(in_frame, b.node, local))) return;
      for (int i : it->second) {
        WorldNode& w = world.nodes[static_cast<std::size_t>(i)];
        if (!vrml::same_expansion(w.frame, frame)) continue;  // another instance's body
        w.local = local;
        ++stats.transforms;
      }
    };
    update(b.node, b.frame);
    stats.structure += restructured(world, b.node, b.frame, in_frame);
    refresh(world, b.node, b.frame, in_frame, stats);
    if (const auto it = switches_.find(b.node); it != switches_.end())
      if (const auto* which = field_of<std::int32_t>(in_frame, b.node, "whichChoice"))
        for (int i : it->second) {
          WorldLod& l = world.lods[static_cast<std::size_t>(i)];
          if (!vrml::same_expansion(l.frame, b.frame)) continue;
          l.which = *which;
          ++stats.switches;
        }
    // A body's first node is drawn as its instance (the WorldNode's source is the instance, in
    // the frame around it).
    if (b.frame && b.frame->decl && b.frame->decl->first_node() == b.node)
      update(b.frame->instance, b.frame->parent);
  }
  // Meshes last, each once, with the expansion of the first change that named it.
  std::vector<std::pair<int, const vrml::InstanceFrame*>> todo;
  for (const BodyChange& b : changed)
    if (const auto it = meshes_.find(b.node); it != meshes_.end())
      for (const MeshUse& u : it->second)
        if (vrml::same_expansion(u.frame, b.frame) &&
            std::none_of(todo.begin(), todo.end(),
                         [&](const auto& t) { return t.first == u.mesh; }))
          todo.emplace_back(u.mesh, b.frame);
  for (const auto& [mesh, frame] : todo) {
    const LiveFieldLookup live = [&, frame = frame](const vrml::Node* n,
                                                    const vrml::InstanceFrame* f,
                                                    std::string_view name) -> const vrml::Value* {
      if (vrml::same_expansion(f, frame)) return lookup(n, frame, name);
      return f ? nullptr : lookup(n, nullptr, name);
    };
    rebuild(world, mesh, live, stats);
  }
  return stats;
}

WorldUpdateStats WorldUpdater::apply(World& world, std::span<const vrml::Node* const> changed,
                                     const FieldLookup& lookup) const {
  WorldUpdateStats stats;
  for (const vrml::Node* n : changed) {
    stats.structure += restructured(world, n, nullptr, lookup);
    refresh(world, n, nullptr, lookup, stats);
    if (auto it = transforms_.find(n); it != transforms_.end()) {
      Mat4 local;
      if (transform_from(lookup, n, local)) {
        for (int i : it->second) world.nodes[static_cast<std::size_t>(i)].local = local;
        stats.transforms += it->second.size();
      }
    }
    if (auto it = materials_.find(n); it != materials_.end()) {
      for (int i : it->second) {
        MaterialData& m = world.shapes[static_cast<std::size_t>(i)].material;
        if (const auto* v = field_of<vrml::Color>(lookup, n, "diffuseColor")) m.diffuse = vec(*v);
        if (const auto* v = field_of<vrml::Color>(lookup, n, "emissiveColor")) m.emissive = vec(*v);
        if (const auto* v = field_of<vrml::Color>(lookup, n, "specularColor")) m.specular = vec(*v);
        if (const auto* v = field_of<float>(lookup, n, "ambientIntensity"))
          m.ambient_intensity = std::clamp(*v, 0.0f, 1.0f);
        if (const auto* v = field_of<float>(lookup, n, "shininess"))
          m.shininess = std::clamp(*v, 0.0f, 1.0f);
        if (const auto* v = field_of<float>(lookup, n, "transparency"))
          m.transparency = std::clamp(*v, 0.0f, 1.0f);
      }
      stats.materials += it->second.size();
    }
  }
  for (const vrml::Node* n : changed)
    if (const auto it = switches_.find(n); it != switches_.end())
      if (const auto* which = field_of<std::int32_t>(lookup, n, "whichChoice"))
        for (int i : it->second) {
          WorldLod& l = world.lods[static_cast<std::size_t>(i)];
          if (l.frame) continue;  // a body's: apply_in_bodies
          l.which = *which;
          ++stats.switches;
        }
  // Meshes last, each once however many of its nodes changed (top-level nodes: frame null).
  std::vector<int> todo;
  for (const vrml::Node* n : changed)
    if (const auto it = meshes_.find(n); it != meshes_.end())
      for (const MeshUse& u : it->second)
        if (!u.frame && std::find(todo.begin(), todo.end(), u.mesh) == todo.end())
          todo.push_back(u.mesh);
  if (!todo.empty()) {
    const LiveFieldLookup live = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                     std::string_view name) -> const vrml::Value* {
      return f ? nullptr : lookup(n, name);
    };
    for (int mesh : todo) rebuild(world, mesh, live, stats);
  }
  return stats;
}

WorldUpdateStats WorldUpdater::apply_all(World& world, std::span<const vrml::Node* const> changed,
                                         std::span<const BodyChange> bodies,
                                         const FieldLookup& lookup,
                                         const BodyLookup& body_lookup) const {
  std::vector<const vrml::Node*> first;  // instances drawn from their changed first body node
  for (const BodyChange& b : bodies)
    if (b.frame && !b.frame->parent && b.frame->decl && b.frame->decl->first_node() == b.node)
      first.push_back(b.frame->instance);
  std::sort(first.begin(), first.end());
  std::vector<const vrml::Node*> top;
  top.reserve(changed.size());
  for (const vrml::Node* n : changed)
    if (!std::binary_search(first.begin(), first.end(), n) || materials_.contains(n))
      top.push_back(n);
  WorldUpdateStats st = apply(world, top, lookup);
  const WorldUpdateStats sb = apply_in_bodies(world, bodies, body_lookup);
  st += sb;
  return st;
}

Status rebuild_world(const vrml::Scene& scene, const WorldOptions& options,
                     std::span<const vrml::Node* const> changed,
                     std::span<const WorldUpdater::BodyChange> bodies,
                     const WorldUpdater::Bindings& bound, const FieldLookup& lookup,
                     const WorldUpdater::BodyLookup& body_lookup, World& out) {
  const LiveFieldLookup nodes = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                    std::string_view name) { return body_lookup(n, f, name); };
  if (Status s = build_world(scene, options, nodes, out); !s) return s;
  const WorldUpdater u(out, options);
  (void)u.apply_all(out, changed, bodies, lookup, body_lookup);
  (void)u.apply_bindings(out, bound, changed, bodies, body_lookup);
  return {};
}

Status rebuild_world(const vrml::Scene& scene, const WorldOptions& options,
                     std::span<const vrml::Node* const> changed,
                     std::span<const WorldUpdater::BodyChange> bodies,
                     const WorldUpdater::Bindings& bound, const FieldLookup& lookup,
                     const WorldUpdater::BodyLookup& body_lookup, const World& previous, World& out,
                     RebuildStats* stats) {
  if (&previous == &out) {  // nothing to reuse from: `out` is replaced first
    const Status s =
        rebuild_world(scene, options, changed, bodies, bound, lookup, body_lookup, out);
    if (stats) *stats = {out.meshes.size(), 0};
    return s;
  }
  const LiveFieldLookup nodes = [&](const vrml::Node* n, const vrml::InstanceFrame* f,
                                    std::string_view name) { return body_lookup(n, f, name); };
  std::vector<bool> reused;
  if (Status s = detail::build_world_reusing(scene, options, nodes, previous, out, reused); !s)
    return s;
  // The meshes taken are what the running world made of them already: hidden from the updater
  // that carries the changes since the load in, so that they are not built again.
  std::vector<MeshSource> hidden(out.mesh_sources.size());
  std::size_t taken = 0;
  for (std::size_t i = 0; i < hidden.size() && i < reused.size(); ++i)
    if (reused[i]) {
      std::swap(hidden[i], out.mesh_sources[i]);
      ++taken;
    }
  {
    const WorldUpdater u(out, options);
    (void)u.apply_all(out, changed, bodies, lookup, body_lookup);
    (void)u.apply_bindings(out, bound, changed, bodies, body_lookup);
  }
  for (std::size_t i = 0; i < hidden.size() && i < reused.size(); ++i)
    if (reused[i]) std::swap(hidden[i], out.mesh_sources[i]);
  if (stats) *stats = {out.meshes.size() - taken, taken};
  return {};
}

}  // namespace hanim::render
