// hanim-view's stream URL frames as they arrive, onto the humanoid (stream_clip.hpp).
#include "stream_clip.hpp"

#include <algorithm>
#include <iterator>
#include <utility>

#include "hanim/core/growth.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/stream/clip_stream.hpp"

namespace hanim::view {

stream::RecordStatus StreamReception::add(const stream::Pose& pose) {
  const std::size_t before = recorder_.frames();
  const stream::RecordStatus status = recorder_.add(pose);
  const std::size_t after = recorder_.frames();
  if (after == 0) return status;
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
  return status;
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

namespace {

// Frames [first, ...) of `clip` replaced by `part`'s (the same joints and rate): the frames
// before `first` stay as they are, so appending a block costs the block.
void splice(Clip& clip, std::size_t first, Clip&& part) {
  if (first == 0) {
    clip = std::move(part);
    return;
  }
  const std::size_t nj = clip.joint_count();
  const auto put = [&](auto& to, auto& from, std::size_t per_frame) {
    to.resize(first * per_frame);
    core::reserve_touched(to, to.size() + from.size());  // pages mapped as capacity doubles
    to.insert(to.end(), from.begin(), from.end());
  };
  put(clip.root_translation, part.root_translation, 1);
  put(clip.rotations, part.rotations, nj);
  if (!part.translations.empty()) put(clip.translations, part.translations, nj);
  clip.frame_count = first + part.frame_count;
}

}  // namespace

bool StreamClipBuilder::update(StreamReception& reception, std::mutex& mu, Clip& clip,
                               bool& streaming) {
  ReceivedFrames changed;
  bool ended = false;
  {
    std::lock_guard<std::mutex> lock(mu);
    ended = reception.ended();
    if (reception.frames() == converted_ && ended == converted_ended_) return false;
    if (reception.frames() == 0) return false;
    // Only what changed since the last update (the new frames, as a rule), copied under the
    // lock: the feeding thread waits for as long as that takes, not for the whole stream.
    changed = reception.take_changed();
  }
  const std::size_t frames = changed.first + changed.clip.frame_count;
  if (changed.clip.frame_count > 0) {
    // The stream's joints onto the humanoid, the way a .hms file is played. Both steps work
    // frame by frame (the rig mapping and rest corrections depend on the skeletons only), so
    // converting the changed frames alone gives the frames converting the whole clip gives.
    Clip on;
    bool ok = stream::clip_on_skeleton(changed.clip, source_, on, changed.position_joint,
                                       changed.translated_joints);
    RetargetResult r;
    if (ok) r = retarget(source_, on, target_);
    if (!ok || !r.ok) {
      std::lock_guard<std::mutex> lock(mu);
      reception.untake(changed.first);
      return false;
    }
    // The clip has translations in every frame or in none (the reception retakes every frame
    // when the joints translated change); should a part differ, the next update converts all.
    if (changed.first > 0 && r.clip.translations.empty() != clip.translations.empty()) {
      std::lock_guard<std::mutex> lock(mu);
      reception.untake(0);
      return false;
    }
    splice(clip, changed.first, std::move(r.clip));
  }
  converted_ = frames;
  converted_ended_ = ended;
  last_converted_ = changed.clip.frame_count;
  streaming = !ended;
  return true;
}

}  // namespace hanim::view
