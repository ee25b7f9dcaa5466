// Field changes of a running world carried into its World (world_update.hpp).
#include "hanim/render/world_update.hpp"

#include <algorithm>
#include <initializer_list>

#include "vrml_values.hpp"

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

WorldUpdater::WorldUpdater(const World& world) {
  for (std::size_t i = 0; i < world.nodes.size(); ++i) {
    const WorldNode& n = world.nodes[i];
    // A Billboard's local is turned per frame from the viewer, never from fields.
    if (n.source && n.billboard < 0) transforms_[n.source].push_back(static_cast<int>(i));
  }
  for (std::size_t i = 0; i < world.shapes.size(); ++i)
    if (const vrml::Node* m = world.shapes[i].material_node)
      materials_[m].push_back(static_cast<int>(i));
}

WorldUpdateStats WorldUpdater::apply(World& world, std::span<const vrml::Node* const> changed,
                                     const FieldLookup& lookup) const {
  WorldUpdateStats stats;
  for (const vrml::Node* n : changed) {
    if (auto it = transforms_.find(n); it != transforms_.end()) {
      const auto* t = field_of<vrml::Vec3f>(lookup, n, "translation");
      const auto* r = field_of<vrml::Rotation>(lookup, n, "rotation");
      const auto* s = field_of<vrml::Vec3f>(lookup, n, "scale");
      const auto* so = field_of<vrml::Rotation>(lookup, n, "scaleOrientation");
      const auto* c = field_of<vrml::Vec3f>(lookup, n, "center");
      // A node with none of them (a Group-like PROTO instance) keeps the transform it was
      // built with.
      if (t || r || s || so || c) {
        const Mat4 local = compose_transform(t ? vec(*t) : Vec3{}, r ? quat(*r) : Quat{},
                                             s ? vec(*s) : Vec3{1, 1, 1}, so ? quat(*so) : Quat{},
                                             c ? vec(*c) : Vec3{});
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
  return stats;
}

}  // namespace hanim::render
