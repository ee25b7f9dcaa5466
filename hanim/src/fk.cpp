#include "hanim/hanim/fk.hpp"

namespace hanim {

namespace {
Mat4 translate(Vec3 t) {
  return rigid(Quat{}, t);
}
Mat4 scaling(Vec3 s) {
  Mat4 m;
  m[0][0] = s.x;
  m[1][1] = s.y;
  m[2][2] = s.z;
  return m;
}
bool is_one(Vec3 s) {
  return s.x == 1 && s.y == 1 && s.z == 1;
}

// T * C * R * SR * S * -SR * -C as a matrix, for the humanoid's own transform.
Mat4 full_transform(const JointRest& r) {
  Mat4 m = mul_affine(translate(r.translation), translate(r.center));
  m = mul_affine(m, rigid(r.rotation, {}));
  m = mul_affine(m, rigid(r.scale_orientation, {}));
  m = mul_affine(m, scaling(r.scale));
  m = mul_affine(m, rigid(conjugate(r.scale_orientation), {}));
  return mul_affine(m, translate(-r.center));
}
}  // namespace

FkSetup make_fk_setup(const Skeleton& s) {
  FkSetup f;
  const std::size_t n = s.joint_count();
  f.parents = s.parents;
  f.center.resize(n);
  f.translation.resize(n);
  f.has_scale.assign(n, 0);
  f.scale_part.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const JointRest& r = s.rest[j];
    f.center[j] = r.center;
    f.translation[j] = r.translation;
    if (!is_one(r.scale)) {
      // C * SR * S * -SR * -C: the part of the local transform after R.
      f.has_scale[j] = 1;
      Mat4 m = mul_affine(translate(r.center), rigid(r.scale_orientation, {}));
      m = mul_affine(m, scaling(r.scale));
      m = mul_affine(m, rigid(conjugate(r.scale_orientation), {}));
      f.scale_part[j] = mul_affine(m, translate(-r.center));
    }
  }
  f.base = full_transform(s.humanoid_transform);
  return f;
}

bool compute_model_matrices(const FkSetup& setup, const Pose& pose, std::span<Mat4> model) {
  const std::size_t n = setup.joint_count();
  const bool own_translations = !pose.translations.empty();
  if (model.size() != n || pose.rotations.size() != n ||
      (own_translations && pose.translations.size() != n) || setup.center.size() != n ||
      setup.translation.size() != n || setup.has_scale.size() != n || setup.scale_part.size() != n)
    return false;
  for (std::size_t j = 0; j < n; ++j)
    if (setup.parents[j] >= int(j)) return false;
  for (std::size_t j = 0; j < n; ++j) {
    const Quat q = pose.rotations[j];
    const Vec3 c = setup.center[j];
    Vec3 t = j == 0 ? pose.root_translation
                    : (own_translations ? pose.translations[j] : setup.translation[j]);
    // T * C * R * -C is the rigid map p -> R p + (t + c - R c).
    Mat4 local = rigid(q, t + c - rotate(q, c));
    if (setup.has_scale[j]) local = mul_affine(local, setup.scale_part[j]);
    const int p = setup.parents[j];
    model[j] = mul_affine(p >= 0 ? model[static_cast<std::size_t>(p)] : setup.base, local);
  }
  return true;
}

void joint_positions(const FkSetup& setup, std::span<const Mat4> model, std::span<Vec3> out) {
  for (std::size_t j = 0; j < setup.joint_count(); ++j)
    out[j] = transform_point(model[j], setup.center[j]);
}

}  // namespace hanim
