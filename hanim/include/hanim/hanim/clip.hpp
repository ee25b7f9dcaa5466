// A motion clip: what every motion source (BVH, VRML interpolators, a live feed) produces and
// what the stream encoder consumes. Raw data, owned by value; no behaviour beyond accessors.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hanim/hanim/math.hpp"

namespace hanim {

struct Clip {
  std::string name;
  // Joints in skeleton order; joint 0 is the root. parents[j] < j, -1 for the root.
  std::vector<std::string> joint_names;
  std::vector<int> joint_parents;
  double frame_rate = 30;  // frames per second, > 0
  std::size_t frame_count = 0;
  // One per frame: the root joint's translation in its parent's space, in source units (BVH:
  // the file's units, usually cm; VRML: metres).
  std::vector<Vec3> root_translation;
  // frame_count * joint_count, frame-major: the local rotation of joint j at frame f is
  // rotations[f * joint_count + j]. Unit quaternions.
  std::vector<Quat> rotations;
  // Optional, same layout as rotations: per-joint local translations, for sources that animate
  // them (BVH position channels on non-root joints). Empty when only the root translates.
  std::vector<Vec3> translations;

  std::size_t joint_count() const { return joint_names.size(); }
  double duration() const { return frame_count > 1 ? (frame_count - 1) / frame_rate : 0.0; }
  const Quat* frame_rotations(std::size_t f) const { return rotations.data() + f * joint_count(); }
  Quat* frame_rotations(std::size_t f) { return rotations.data() + f * joint_count(); }
  // Index of a joint by name, -1 if none.
  int find_joint(const std::string& joint_name) const;
};

// The clip sampled at `frame_rate` frames per second over the same span (frames at k /
// frame_rate for k = 0 .. floor(duration * frame_rate + 0.01)): slerp between the two nearest
// source frames for rotations, lerp for translations (as the error metric resamples). A clip
// within 1e-4 of that rate (BVH's rounded Frame Time) is only relabelled; an empty one stays.
Clip resample(const Clip& clip, double frame_rate);

}  // namespace hanim
