#include "hanim/hanim/clip.hpp"

#include <algorithm>
#include <cmath>

namespace hanim {

int Clip::find_joint(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joint_names.size(); ++i)
    if (joint_names[i] == joint_name) return static_cast<int>(i);
  return -1;
}

Clip resample(const Clip& clip, double frame_rate) {
  if (!(frame_rate > 0) || clip.frame_count == 0) return clip;
  // BVH writes Frame Time with 6-7 digits (0.0333333 s is 30.00003 fps): a rate that close is
  // the same rate, relabelled exactly rather than resampled.
  if (std::fabs(frame_rate - clip.frame_rate) <= 1e-4 * frame_rate) {
    Clip same = clip;
    same.frame_rate = frame_rate;
    return same;
  }
  Clip out = clip;
  const std::size_t nj = clip.joint_count();
  const std::size_t n =
      static_cast<std::size_t>(std::floor(clip.duration() * frame_rate + 0.01)) + 1;
  out.frame_rate = frame_rate;
  out.frame_count = n;
  out.root_translation.assign(n, {});
  out.rotations.assign(n * nj, {});
  if (!clip.translations.empty()) out.translations.assign(n * nj, {});
  for (std::size_t f = 0; f < n; ++f) {
    const double u = std::min(f / frame_rate * clip.frame_rate, double(clip.frame_count - 1));
    const std::size_t i0 =
        clip.frame_count > 1 ? std::min(static_cast<std::size_t>(u), clip.frame_count - 2) : 0;
    const std::size_t i1 = clip.frame_count > 1 ? i0 + 1 : 0;
    const float t = clip.frame_count > 1 ? static_cast<float>(u - double(i0)) : 0.0f;
    auto lerp = [t](Vec3 a, Vec3 b) { return a + (b - a) * t; };
    out.root_translation[f] = lerp(clip.root_translation[i0], clip.root_translation[i1]);
    for (std::size_t j = 0; j < nj; ++j) {
      out.rotations[f * nj + j] =
          slerp(clip.rotations[i0 * nj + j], clip.rotations[i1 * nj + j], t);
      if (!clip.translations.empty())
        out.translations[f * nj + j] =
            lerp(clip.translations[i0 * nj + j], clip.translations[i1 * nj + j]);
    }
  }
  return out;
}

}  // namespace hanim
