// The viewers' motion on the humanoid (motion.hpp).
#include "hanim/viewer/motion.hpp"

#include <algorithm>
#include <cmath>

#include "hanim/hanim/characters.hpp"
#include "hanim/hanim/retarget.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/recorder.hpp"

namespace hanim::viewer {

bool humanoid_skeleton(const LoadedWorld& loaded, Skeleton& out, std::string& error) {
  return humanoid_skeleton(loaded, 0, out, error);
}

bool humanoid_skeleton(const LoadedWorld& loaded, std::size_t index, Skeleton& out,
                       std::string& error) {
  if (!loaded.humanoid || index >= loaded.humanoids.size()) {
    error = "no humanoid to move";
    return false;
  }
  SkeletonResult r = build_skeleton(loaded.humanoids[index], loaded.parsed.scene->url);
  if (!r.ok) {
    error = "the humanoid's skeleton could not be built";
    return false;
  }
  out = std::move(r.skeleton);
  return true;
}

MotionOnSkeleton retarget_motion(const BvhSkeleton& source, const Clip& clip,
                                 const Skeleton& target) {
  MotionOnSkeleton m;
  RetargetResult r = retarget(source, clip, target);
  m.diagnostics = std::move(r.diagnostics);
  m.rig = r.mapping.rig;
  if (!r.ok) {
    m.error = "the motion does not fit the humanoid";
    return m;
  }
  m.clip = std::move(r.clip);
  m.ok = true;
  return m;
}

MotionOnSkeleton stream_motion(std::span<const std::uint8_t> bytes, const Skeleton& target,
                               std::uint8_t character) {
  stream::DecodedStream d = stream::decode_stream(bytes, {}, character);
  const BvhSkeleton bs = bvh_skeleton_of(target);
  Clip on;
  if (d.blocks == 0 || !stream::clip_on_skeleton(d.clip, bs, on, d.position_joint)) {
    MotionOnSkeleton m;
    m.stream_errors = std::move(d.errors);
    m.error = "the stream does not fit the humanoid";
    return m;
  }
  MotionOnSkeleton m = retarget_motion(bs, on, target);
  m.stream_errors = std::move(d.errors);
  return m;
}

MotionOnSkeleton recorded_motion(const stream::PoseRecorder& recorded, const Skeleton& target) {
  const BvhSkeleton bs = bvh_skeleton_of(target);
  Clip on;
  if (recorded.frames() == 0 ||
      !stream::clip_on_skeleton(recorded.clip(), bs, on, recorded.position_joint(),
                                recorded.translated_joints())) {
    MotionOnSkeleton m;
    m.error = "the stream does not fit the humanoid";
    return m;
  }
  return retarget_motion(bs, on, target);
}

bool stream_pose(const stream::Pose& pose, const Skeleton& target, Pose& out) {
  stream::PoseRecorder one;
  if (one.add(pose) != stream::RecordStatus::Added) return false;
  const MotionOnSkeleton m = recorded_motion(one, target);
  if (!m.ok || m.clip.frame_count == 0) return false;
  sample_clip_frame(m.clip, 0, out);
  return true;
}

HumanoidMap map_humanoids(const LoadedWorld& loaded, std::size_t characters,
                          const CharacterJoints& joints, std::string_view file) {
  HumanoidMap out;
  CharacterMap map = map_characters(loaded.humanoids, characters, file);
  out.diagnostics = std::move(map.diagnostics);
  for (std::size_t h = 0; h < loaded.humanoids.size(); ++h) {
    const int c = map.character_of[h];
    if (c < 0) continue;
    const std::optional<std::vector<std::string>> names = joints(c);
    if (!names || !check_character_joints(loaded.humanoids[h], *names, c, out.diagnostics, file))
      continue;
    MappedHumanoid m;
    m.humanoid = h;
    m.character = c;
    std::string unused;  // a skeleton that cannot be built: the humanoid stands still
    if (!humanoid_skeleton(loaded, h, m.skeleton, unused)) continue;
    out.humanoids.push_back(std::move(m));
  }
  return out;
}

namespace {
// A definition's joints as stream::PoseRecorder names them: its rotation channels' names.
std::vector<std::string> rotation_joints(const codec::StreamDefinition& d) {
  std::vector<std::string> names;
  for (const codec::Channel& ch : d.channels)
    if (ch.type == codec::ChannelType::SFRotation) names.push_back(ch.name);
  return names;
}
}  // namespace

bool LiveCharacters::note(const stream::Pose& pose) {
  changed_.clear();
  const auto one = [&](int c, const std::shared_ptr<const codec::StreamDefinition>& def) {
    if (!def) return;
    if (std::size_t(c) >= characters_.size()) characters_.resize(std::size_t(c) + 1);
    Character& ch = characters_[std::size_t(c)];
    if (ch.def == def) return;  // the common case: one comparison a frame
    ch.def = def;
    std::vector<std::string> names = rotation_joints(*def);
    if (ch.joints && *ch.joints == names) return;  // re-sent, or redefined with the same joints
    ch.joints = std::move(names);
    changed_.push_back(c);
  };
  if (pose.characters.empty()) {
    one(0, pose.def);
  } else {
    for (const stream::CharacterPose& cp : pose.characters) one(cp.character, cp.def);
  }
  return !changed_.empty();
}

std::optional<std::vector<std::string>> LiveCharacters::joints(int c) const {
  if (c < 0 || std::size_t(c) >= characters_.size()) return std::nullopt;
  return characters_[std::size_t(c)].joints;
}

HumanoidMap LiveCharacters::map(const LoadedWorld& loaded, std::string_view file) const {
  return map_humanoids(
      loaded, count(), [&](int c) { return joints(c); }, file);
}

SceneMotion scene_motion(std::span<const std::uint8_t> bytes, const LoadedWorld& loaded,
                         std::string_view file) {
  return scene_motion(stream::decode_scene(bytes), loaded, file);
}

SceneMotion scene_motion(const stream::DecodedScene& decoded, const LoadedWorld& loaded,
                         std::string_view file) {
  SceneMotion sm;
  sm.characters = decoded.character_count;
  sm.stream_errors = decoded.errors;  // the stream's damage, every character's, once
  if (sm.characters == 0) return sm;
  const stream::DecodedStream none;  // a character whose definition never came
  const auto character = [&](int c) -> const stream::DecodedStream& {
    return std::size_t(c) < decoded.characters.size() ? decoded.characters[std::size_t(c)] : none;
  };
  HumanoidMap map = map_humanoids(
      loaded, sm.characters,
      [&](int c) -> std::optional<std::vector<std::string>> {
        return character(c).clip.joint_names;
      },
      file);
  sm.diagnostics = std::move(map.diagnostics);
  for (MappedHumanoid& m : map.humanoids) {
    const stream::DecodedStream& d = character(m.character);
    const BvhSkeleton bs = bvh_skeleton_of(m.skeleton);
    Clip on;
    if (d.blocks == 0 ||
        !stream::clip_on_skeleton(d.clip, bs, on, d.position_joint, d.translated_joints))
      continue;
    HumanoidMotion hm;
    hm.humanoid = m.humanoid;
    hm.character = m.character;
    hm.motion = retarget_motion(bs, on, m.skeleton);
    hm.skeleton = std::move(m.skeleton);
    for (const Diagnostic& x : hm.motion.diagnostics) sm.diagnostics.push_back(x);
    if (hm.motion.ok) sm.playing.push_back(std::move(hm));
  }
  return sm;
}

std::size_t Motion::frame_at(double seconds) const {
  if (clip.frame_count == 0) return 0;
  const long n = std::lround(seconds * clip.frame_rate);
  const long count = static_cast<long>(clip.frame_count);
  if (streaming || !loop) return static_cast<std::size_t>(std::clamp(n, 0L, count - 1));
  return static_cast<std::size_t>(((n % count) + count) % count);
}

bool Motion::post_pose(double seconds, runtime::JointEvents& events) {
  if (clip.frame_count == 0) return false;
  const std::size_t f = frame_at(seconds);
  if (f == posted_frame) return false;
  sample_clip_frame(clip, f, pose);
  posted_frame = f;
  return events.post(pose) > 0;
}

}  // namespace hanim::viewer
