// A pose: what the stream reader writes every frame. One translation for the root joint and one
// local rotation per joint, replacing the Joint's rotation field (translations of other joints,
// centers, scales stay those of the rest pose, as in the 1998 stream).
#pragma once

#include <string_view>
#include <vector>

#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/skeleton.hpp"

namespace hanim {

struct Pose {
  Vec3 root_translation;        // the root Joint's translation field, in the skeleton's units
  std::vector<Quat> rotations;  // joint_count entries, local rotations (unit quaternions)
  // Optional per-joint translations (size joint_count, or empty): sources that move joints
  // other than the root (BVH position channels) set them; empty means the rest translations.
  std::vector<Vec3> translations;

  // The rest pose of a skeleton: its own translation and rotation fields.
  static Pose rest(const Skeleton& skeleton);

  // Setters by index or joint name; false when the index/name is unknown or the rotation is not
  // finite (the pose is then unchanged).
  bool set_rotation(std::size_t joint, Quat q);
  bool set_rotation(const Skeleton& skeleton, std::string_view joint_name, Quat q);
};

// Copies frame `frame` of a clip whose joints are the skeleton's (same count and order, as
// bind_clip guarantees) into `pose`, which must be sized for that skeleton. No allocation once
// `pose` has its size.
void sample_clip_frame(const Clip& clip, std::size_t frame, Pose& pose);

}  // namespace hanim
