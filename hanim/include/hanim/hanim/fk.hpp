// Forward kinematics: pose -> model-space matrices, with exact VRML Transform semantics
//   M_local = T * C * R * SR * S * -SR * -C
// (clause 6.52), composed from the root down. A job over caller-owned buffers: it never
// allocates, fails only on wrongly sized buffers, and is safe to run on many threads over
// different outputs.
#pragma once

#include <span>

#include "hanim/hanim/pose.hpp"
#include "hanim/hanim/skeleton.hpp"

namespace hanim {

// Precomputed per-joint constants of a skeleton, so that each pose costs one rigid multiply per
// joint when scales are one (the common case). Immutable; built once per skeleton.
struct FkSetup {
  std::vector<int> parents;
  std::vector<Vec3> center;
  std::vector<Vec3> translation;
  // The rest S part (SR * S * -SR) folded with C, only for joints whose scale is not one.
  std::vector<unsigned char> has_scale;
  std::vector<Mat4> scale_part;  // C * SR * S * -SR * -C (identity when !has_scale)
  Mat4 base;                     // the humanoid's own transform
  std::size_t joint_count() const { return parents.size(); }
};

FkSetup make_fk_setup(const Skeleton& skeleton);

// model[j] = base * ... * M_local(parent) * M_local(j). False, with `model` untouched, unless
// `model` and pose.rotations have joint_count entries, pose.translations is empty or has them
// too, and setup is consistent (every array joint_count long, each parent before its joint).
[[nodiscard]] bool compute_model_matrices(const FkSetup& setup, const Pose& pose,
                                          std::span<Mat4> model);

// Model-space joint centres (the point each joint rotates about) from model matrices.
void joint_positions(const FkSetup& setup, std::span<const Mat4> model, std::span<Vec3> out);

}  // namespace hanim
