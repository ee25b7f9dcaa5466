#include "hanim/hanim/pose.hpp"

#include <algorithm>
#include <cmath>

namespace hanim {

Pose Pose::rest(const Skeleton& skeleton) {
  Pose p;
  p.rotations.reserve(skeleton.joint_count());
  for (const JointRest& r : skeleton.rest) p.rotations.push_back(r.rotation);
  if (!skeleton.rest.empty()) p.root_translation = skeleton.rest[0].translation;
  return p;
}

bool Pose::set_rotation(std::size_t joint, Quat q) {
  if (joint >= rotations.size()) return false;
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
    return false;
  rotations[joint] = q;
  return true;
}

bool Pose::set_rotation(const Skeleton& skeleton, std::string_view joint_name, Quat q) {
  int j = skeleton.find_joint(joint_name);
  return j >= 0 && set_rotation(static_cast<std::size_t>(j), q);
}

void sample_clip_frame(const Clip& clip, std::size_t frame, Pose& pose) {
  const std::size_t n = std::min(clip.joint_count(), pose.rotations.size());
  if (clip.frame_count == 0) return;
  frame = std::min(frame, clip.frame_count - 1);
  const Quat* q = clip.frame_rotations(frame);
  std::copy(q, q + n, pose.rotations.begin());
  pose.root_translation = clip.root_translation[frame];
  if (!clip.translations.empty()) {
    pose.translations.resize(pose.rotations.size());
    const Vec3* t = clip.translations.data() + frame * clip.joint_count();
    std::copy(t, t + n, pose.translations.begin());
  } else {
    pose.translations.clear();
  }
}

}  // namespace hanim
