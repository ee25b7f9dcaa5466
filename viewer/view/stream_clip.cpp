#include "stream_clip.hpp"

#include <algorithm>
#include <iterator>
#include <utility>

#include "hanim/hanim/retarget.hpp"
#include "hanim/net/clip_stream.hpp"

namespace hanim::view {

void StreamReception::add(const net::Pose& pose) {
  const std::size_t before = recorder_.frames();
  recorder_.add(pose);
  const std::size_t after = recorder_.frames();
  if (after == 0) return;
  if (before == 0) {
    // The recorder places frames by timestamp from its first frame, which this pose made.
    first_frame_ = pose.frame;
    changed_from_ = 0;
  } else if (recorder_.translated_joints().size() != translated_) {
    // A joint's translations arrived for the first time: the recorder zeroes them in every
    // frame before, and clip_on_skeleton takes them from the stream in every frame.
    changed_from_ = 0;
  } else if (pose.frame >= first_frame_) {
    // The frame placed (an earlier one overwritten, or one past the end, the gap before it
    // repeating the last frame).
    changed_from_ =
        std::min(changed_from_, std::min<std::size_t>(pose.frame - first_frame_, before));
  }
  translated_ = recorder_.translated_joints().size();
}

ReceivedFrames StreamReception::take_changed() {
  const Clip& c = recorder_.clip();
  ReceivedFrames r;
  r.first = std::min(changed_from_, c.frame_count);
  r.position_joint = recorder_.position_joint();
  r.translated_joints = recorder_.translated_joints();
  r.clip.name = c.name;
  r.clip.joint_names = c.joint_names;
  r.clip.joint_parents = c.joint_parents;
  r.clip.frame_rate = c.frame_rate;
  r.clip.frame_count = c.frame_count - r.first;
  const std::size_t nj = c.joint_count();
  const auto from = [&](const auto& v, std::size_t per_frame) {
    return std::vector(v.begin() + std::ptrdiff_t(r.first * per_frame), v.end());
  };
  r.clip.root_translation = from(c.root_translation, 1);
  r.clip.rotations = from(c.rotations, nj);
  if (!c.translations.empty()) r.clip.translations = from(c.translations, nj);
  changed_from_ = c.frame_count;
  return r;
}

void StreamReception::untake(std::size_t first) {
  changed_from_ = std::min(changed_from_, first);
}

StreamClipBuilder::StreamClipBuilder(const Skeleton& target)
    : target_(target), source_(bvh_skeleton_of(target)) {}

bool StreamClipBuilder::update(StreamReception& reception, std::mutex& mu, Clip& clip,
                               bool& streaming) {
  Clip received;
  std::string position_joint;
  std::vector<std::string> translated;
  bool ended = false;
  {
    std::lock_guard<std::mutex> lock(mu);
    ended = reception.ended();
    if (reception.frames() == converted_ && ended == converted_ended_) return false;
    received = reception.recorder().clip();
    position_joint = reception.recorder().position_joint();
    translated = reception.recorder().translated_joints();
  }
  // The stream's joints onto the humanoid, the way a .hms file is played (the whole received
  // clip again: retargeting is per frame, and a few seconds of frames convert in microseconds).
  Clip on;
  if (received.frame_count == 0 ||
      !net::clip_on_skeleton(received, source_, on, position_joint, translated))
    return false;
  RetargetResult r = retarget(source_, on, target_);
  if (!r.ok) return false;
  clip = std::move(r.clip);
  converted_ = received.frame_count;
  converted_ended_ = ended;
  last_converted_ = received.frame_count;
  streaming = !ended;
  return true;
}

}  // namespace hanim::view
