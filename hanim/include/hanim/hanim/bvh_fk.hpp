// Forward kinematics of a BVH skeleton in double precision: the positions of every joint and End
// Site that the motion metric measures. One implementation for `hanim eval` (compare_motion) and
// the keyed encoder's measurement (hanim::stream), so the two cannot drift apart. A job over
// caller-owned buffers: no allocation, no failure once the skeleton is accepted.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/math.hpp"

namespace hanim {

// The points of a skeleton: joints (each after its parent) then End Sites. Owns its arrays.
struct BvhPoints {
  std::vector<int> parent;      // per joint: the parent joint, -1 for a root
  std::vector<DVec3> offset;    // per joint: OFFSET, source units
  std::vector<int> end_parent;  // per End Site: its joint
  std::vector<DVec3> end_offset;
  std::size_t joints() const { return parent.size(); }
  std::size_t points() const { return parent.size() + end_parent.size(); }
};

// False (out unspecified) when a joint's parent does not come before it or an End Site's joint
// does not exist.
bool make_bvh_points(const BvhSkeleton& skeleton, BvhPoints& out);

// The rest pose (OFFSETs only): `out` has points() entries, source units.
void bvh_rest_points(const BvhPoints& s, std::span<DVec3> out);

// Model-space positions (source units) of joints then End Sites from local rotations `q` and
// translations `t` per joint (a root's t is its position; others' their OFFSET or their own
// position channels). `world` is scratch for the joints' world rotations. False, with nothing
// written, unless q, t and world have joints() entries and out points().
bool bvh_points(const BvhPoints& s, std::span<const DQuat> q, std::span<const DVec3> t,
                std::span<DQuat> world, std::span<DVec3> out);

// The extent of points along axis 0 (x), 1 (y) or 2 (z): max minus min; 0 for none.
double extent_along(std::span<const DVec3> points, int axis);

}  // namespace hanim
