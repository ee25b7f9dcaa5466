#include "hanim/stream/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <new>

#include "hanim/codec/format.hpp"
#include "hanim/core/growth.hpp"

namespace hanim::stream {

std::size_t PoseRecorder::max_frames() const {
  const Clip& c = clip_;
  if (!have_first_ || c.joint_count() == 0) return 0;
  // Bytes per frame: the root translation, a rotation per joint, and a translation per joint
  // once any joint is translated (the clip then holds them for every joint and frame).
  const std::size_t nj = c.joint_count();
  const std::size_t per_frame =
      sizeof(Vec3) + nj * sizeof(Quat) + (translated_.empty() ? 0 : nj * sizeof(Vec3));
  const double by_time =
      c.frame_rate > 0 ? std::floor(limits_.max_seconds * c.frame_rate + 1e-6) : 0;
  const double by_bytes = double(limits_.max_bytes / per_frame);
  return std::size_t(std::max(0.0, std::min(by_time, by_bytes)));
}

RecordStatus PoseRecorder::add(const Pose& pose) {
  try {
    return place(pose);
  } catch (const std::bad_alloc&) {
    // A vector could not grow: std::vector's strong guarantee for resize keeps it as it was,
    // but the frames may disagree with frame_count; put the count back in line with them.
    Clip& c = clip_;
    const std::size_t nj = c.joint_count();
    c.frame_count = std::min(c.root_translation.size(), nj ? c.rotations.size() / nj : 0);
    c.root_translation.resize(c.frame_count);
    if (nj) c.rotations.resize(c.frame_count * nj);
    if (!c.translations.empty() && nj) c.translations.resize(c.frame_count * nj);
    limit_reached_ = true;
    return RecordStatus::OutOfMemory;
  }
}

RecordStatus PoseRecorder::place(const Pose& pose) {
  if (!pose.def) return RecordStatus::Ignored;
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
  if (pose.frame < first_frame_) return RecordStatus::Ignored;
  const std::size_t nj = c.joint_count();
  if (nj == 0) return RecordStatus::Ignored;
  const std::uint64_t at64 = pose.frame - first_frame_;
  // Checked before anything grows: a pose far past the end (a timestamp jump) costs nothing.
  bool translates = !c.translations.empty();
  std::size_t cap_frames = 0;  // the most frames the limits allow
  for (const codec::Channel& ch : d.channels)
    if (ch.channel_class == codec::ChannelClass::JointTranslation &&
        std::find(translated_.begin(), translated_.end(), ch.name) == translated_.end())
      translates = true;
  {
    const std::size_t per_frame =
        sizeof(Vec3) + nj * sizeof(Quat) + (translates ? nj * sizeof(Vec3) : 0);
    const double by_time =
        c.frame_rate > 0 ? std::floor(limits_.max_seconds * c.frame_rate + 1e-6) : 0;
    const double cap = std::min(by_time, double(limits_.max_bytes / per_frame));
    if (double(at64) + 1 > cap) {
      limit_reached_ = true;
      return RecordStatus::LimitReached;
    }
    cap_frames = std::size_t(cap);
  }
  const std::size_t at = std::size_t(at64);
  if (at + 1 > c.frame_count) {
    // Grow to frame `at`, holding the last frame over any gap.
    const std::size_t old = c.frame_count;
    // Capacity doubles with its pages mapped at once: a live stream's appends cost the same at
    // minute 30 as at minute 1 (core::reserve_touched).
    core::reserve_touched(c.root_translation, at + 1, cap_frames);
    core::reserve_touched(c.rotations, (at + 1) * nj, cap_frames * nj);
    if (!c.translations.empty())
      core::reserve_touched(c.translations, (at + 1) * nj, cap_frames * nj);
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
    if (k + codec::value_count(ch.type) > pose.values.size()) return RecordStatus::Ignored;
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
  return RecordStatus::Added;
}

}  // namespace hanim::stream
