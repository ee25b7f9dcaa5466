#include "hanim/stream/recorder.hpp"

#include <algorithm>

#include "hanim/codec/format.hpp"

namespace hanim::stream {

void PoseRecorder::add(const Pose& pose) {
  if (!pose.def) return;
  const codec::StreamDefinition& d = *pose.def;
  Clip& c = clip_;
  if (!have_first_) {
    have_first_ = true;
    first_frame_ = pose.frame;
    for (const codec::Channel& ch : d.channels) {
      if (ch.type == codec::ChannelType::SFRotation) c.joint_names.push_back(ch.name);
      if (ch.channel_class == codec::ChannelClass::RootPosition) position_joint_ = ch.name;
    }
    c.joint_parents.assign(c.joint_names.size(), -1);
    c.frame_rate = d.rate.fps();
  }
  if (pose.frame < first_frame_) return;
  const std::size_t nj = c.joint_count(), at = std::size_t(pose.frame - first_frame_);
  if (nj == 0 || at > (1u << 24)) return;
  if (at + 1 > c.frame_count) {
    // Grow to frame `at`, holding the last frame over any gap.
    const std::size_t old = c.frame_count;
    c.root_translation.resize(at + 1, old ? c.root_translation[old - 1] : Vec3{});
    c.rotations.resize((at + 1) * nj);
    for (std::size_t f = std::max<std::size_t>(old, 1); f <= at && old; ++f)
      std::copy_n(c.rotations.begin() + std::ptrdiff_t((old - 1) * nj), nj,
                  c.rotations.begin() + std::ptrdiff_t(f * nj));
    if (!c.translations.empty()) {
      c.translations.resize((at + 1) * nj);
      for (std::size_t f = old; f <= at && old; ++f)
        std::copy_n(c.translations.begin() + std::ptrdiff_t((old - 1) * nj), nj,
                    c.translations.begin() + std::ptrdiff_t(f * nj));
    }
    c.frame_count = at + 1;
  }
  std::size_t k = 0;
  for (const codec::Channel& ch : d.channels) {
    if (k + codec::value_count(ch.type) > pose.values.size()) return;
    const float* v = pose.values.data() + k;
    k += codec::value_count(ch.type);
    if (ch.channel_class == codec::ChannelClass::RootPosition) {
      c.root_translation[at] = {v[0], v[1], v[2]};
      continue;
    }
    const int j = c.find_joint(ch.name);
    if (j < 0) continue;
    if (ch.channel_class == codec::ChannelClass::JointTranslation) {
      if (c.translations.empty()) c.translations.assign(c.frame_count * nj, Vec3{});
      c.translations[at * nj + std::size_t(j)] = {v[0], v[1], v[2]};
      if (std::find(translated_.begin(), translated_.end(), ch.name) == translated_.end())
        translated_.push_back(ch.name);
    } else {
      c.rotations[at * nj + std::size_t(j)] = quat_from_axis_angle({v[0], v[1], v[2]}, v[3]);
    }
  }
}

}  // namespace hanim::stream
