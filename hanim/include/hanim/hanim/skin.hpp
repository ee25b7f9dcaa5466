// H-Anim 1.1 / 200x skin: the Humanoid's skinCoord vertices, moved by the Joints that list them
// in skinCoordIndex with skinCoordWeight. Gathered per vertex into a fixed number of influences,
// normalised and validated, ready for linear blend skinning on the GPU.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/fk.hpp"
#include "hanim/hanim/skeleton.hpp"

namespace hanim {

struct SkinBinding {
  static constexpr int kInfluences = 4;  // per vertex, as a vec4 attribute pair on the GPU
  std::size_t vertex_count = 0;
  std::vector<Vec3> rest_positions;   // skinCoord points, in the humanoid's coordinate system
  std::vector<std::uint16_t> joints;  // vertex_count * kInfluences joint indices
  std::vector<float> weights;         // same layout; per vertex they sum to one (unused: 0)
  // Per joint: humanoid space -> the joint's rest frame (inverse rest model matrix x the
  // humanoid's own transform), so model[j] * inverse_bind[j] maps a skin point to model space.
  std::vector<Mat4> inverse_bind;
  const vrml::Node* coord = nullptr;  // the skinCoord node (owned by the Scene)
};

struct [[nodiscard]] SkinResult {
  SkinBinding skin;
  std::vector<Diagnostic> diagnostics;  // aggregated per problem: count and first vertex/joint
  bool present = false;                 // the humanoid has a skin (skinCoord or weights)
};

// Gathers the skin of a skeleton's humanoid. Indices beyond skinCoord are dropped, bad weights
// dropped, weights renormalised, vertices without weight bound to the root, and more than
// kInfluences influences cut to the largest ones; each with a diagnostic naming a joint.
SkinResult build_skin(const Skeleton& skeleton, const std::string& file = {});

// Reference CPU skinning (the GPU does the same): out[v] = sum_i w_i * model[j_i] *
// inverse_bind[j_i] * rest[v]. `out` must have vertex_count entries. No allocation.
void skin_vertices(const SkinBinding& skin, std::span<const Mat4> model, std::span<Vec3> out);

}  // namespace hanim
