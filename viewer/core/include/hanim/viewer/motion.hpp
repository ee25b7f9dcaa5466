// The humanoid's motion as the viewers play it: a clip on the first humanoid's skeleton (from a
// BVH document, a .hms stream's bytes, or a live stream's poses one at a time), whose frames
// enter the humanoid's Joint nodes as events (runtime::JointEvents), once per clip frame shown.
// A stream of several characters moves several humanoids, each the one the world names for its
// character (scene_motion, hanim/characters.hpp).
// GL-free and print-free: failures come back as a message and the library's diagnostics.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/pose.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/runtime/joint_events.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/pose.hpp"
#include "hanim/stream/recorder.hpp"
#include "hanim/viewer/world.hpp"

namespace hanim::viewer {

// The first humanoid's skeleton (build_skeletons). False with `error` when the world has no
// humanoid or its skeleton cannot be built.
[[nodiscard]] bool humanoid_skeleton(const LoadedWorld& loaded, Skeleton& out, std::string& error);
// Humanoid `index` of loaded.humanoids' skeleton.
[[nodiscard]] bool humanoid_skeleton(const LoadedWorld& loaded, std::size_t index, Skeleton& out,
                                     std::string& error);

// A motion put on a skeleton. `ok` false: `error` says why (and `diagnostics` may say more).
struct MotionOnSkeleton {
  bool ok = false;
  Clip clip;                                      // on the target skeleton
  std::string rig;                                // the retarget's rig mapping
  std::vector<Diagnostic> diagnostics;            // the retarget's (warnings when ok)
  std::vector<codec::StreamError> stream_errors;  // a stream's damage, skipped
  std::string error;
};

// `clip` of `source` (a BVH document's, bvh_to_clip) retargeted onto `target`.
[[nodiscard]] MotionOnSkeleton retarget_motion(const BvhSkeleton& source, const Clip& clip,
                                               const Skeleton& target);

// A whole .hms stream (or all of it that arrived) decoded and put on `target`: a stream names
// its joints, so it plays on a figure with those joint names (the target's own BVH skeleton,
// then retarget). Damaged packets are skipped (the decoder resynchronises on the next one) and
// listed in stream_errors; not ok when no block decodes or the joints do not fit.
[[nodiscard]] MotionOnSkeleton stream_motion(std::span<const std::uint8_t> bytes,
                                             const Skeleton& target, std::uint8_t character = 0);

// A humanoid of a world given a character of a stream, with its skeleton.
struct MappedHumanoid {
  std::size_t humanoid = 0;  // its index in LoadedWorld::humanoids
  int character = 0;
  Skeleton skeleton;
};
struct HumanoidMap {
  std::vector<MappedHumanoid> humanoids;  // file order
  // map_characters' and check_character_joints', naming the world (`file`).
  std::vector<Diagnostic> diagnostics;
};
// The joints (channel names) character c of a stream names, nullopt when the stream has none of
// it to show (a live stream's first frame lacks its block).
using CharacterJoints = std::function<std::optional<std::vector<std::string>>(int character)>;
// The humanoids of `loaded` that hanim/characters.hpp's map gives one of `characters` characters
// and whose joints fit it (check_character_joints), with their skeletons: what a whole stream
// (scene_motion) and a live one (hanim-view's and the web player's) play on alike. A humanoid
// whose character `joints` gives nullopt, or whose skeleton cannot be built, is left out.
[[nodiscard]] HumanoidMap map_humanoids(const LoadedWorld& loaded, std::size_t characters,
                                        const CharacterJoints& joints, std::string_view file = {});

// A live stream's characters as its frames bring them, so that a player maps them onto the
// world's humanoids again when they change (hanim-view's and the web player's live streams): a
// character whose first frame comes after the mapping (its definition sent later, FORMAT.md 4.3:
// definitions are re-sendable mid-stream), or whose joints change (redefined under a new id with
// other channels). A definition sent again unchanged changes nothing, so the mapping (and what
// its diagnostics say) is made once per change, not per frame.
class LiveCharacters {
 public:
  // Notes the characters `pose` has a frame of (a stream of one character: character 0, of
  // pose.def). True when one is new, or names other joints than when last noted (changed()).
  bool note(const stream::Pose& pose);
  // The characters the last note() found new or changed, in the pose's order.
  const std::vector<int>& changed() const { return changed_; }
  // Characters seen: one past the highest id (the stream's count is not in its frames).
  std::size_t count() const { return characters_.size(); }
  // Character c's joints (channel names, as stream::PoseRecorder names them) as last noted;
  // nullopt before a frame of it.
  std::optional<std::vector<std::string>> joints(int c) const;
  // map_humanoids of the characters seen, with those joints (a character not seen yet leaves its
  // humanoid out).
  [[nodiscard]] HumanoidMap map(const LoadedWorld& loaded, std::string_view file = {}) const;

 private:
  struct Character {
    std::shared_ptr<const codec::StreamDefinition> def;  // last noted (held: compared by identity)
    std::optional<std::vector<std::string>> joints;
  };
  std::vector<Character> characters_;
  std::vector<int> changed_;
};

// One humanoid of a world moved by one character of a stream.
struct HumanoidMotion {
  std::size_t humanoid = 0;  // its index in LoadedWorld::humanoids
  int character = 0;
  Skeleton skeleton;
  MotionOnSkeleton motion;  // ok
};

// A stream played on a world's humanoids (a scene, format version 5, or one character): each
// humanoid that hanim/characters.hpp's map gives a character, with that character decoded onto
// it. Humanoids whose character does not fit them are left out, with a diagnostic.
struct SceneMotion {
  std::size_t characters = 0;           // the stream's
  std::vector<HumanoidMotion> playing;  // file order of the humanoids
  // map_characters', check_character_joints', a retarget's, and "the stream does not fit" as
  // character-joints-mismatch: each names the world (`file`) and the humanoid's line.
  std::vector<Diagnostic> diagnostics;
  std::vector<codec::StreamError> stream_errors;  // the stream's damage (each character's once)
};
[[nodiscard]] SceneMotion scene_motion(std::span<const std::uint8_t> bytes,
                                       const LoadedWorld& loaded, std::string_view file = {});
// The same from the stream decoded once, all characters together (stream::decode_scene): what
// the bytes' overload does, so the stream is decoded once whatever the number of characters.
[[nodiscard]] SceneMotion scene_motion(const stream::DecodedScene& decoded,
                                       const LoadedWorld& loaded, std::string_view file = {});

// The poses a live stream played, as a PoseRecorder holds them, put on `target` as stream_motion
// puts a whole stream: what the web player loops once a stream has ended (hanim-view loops what
// it received so). Not ok when the recorder is empty or the joints do not fit.
[[nodiscard]] MotionOnSkeleton recorded_motion(const stream::PoseRecorder& recorded,
                                               const Skeleton& target);

// One pose of a live stream put on `target` as stream_motion puts a whole stream (a one-frame
// clip of the stream's joints). False, `out` untouched, when it does not fit.
[[nodiscard]] bool stream_pose(const stream::Pose& pose, const Skeleton& target, Pose& out);

// The motion playing: the clip on the humanoid's skeleton and the frame posted last.
struct Motion {
  Skeleton skeleton;
  Clip clip;
  Pose pose;
  bool active = false;  // a clip with frames plays
  std::string description;
  // Frames still arriving (a stream URL): time past the last frame holds it (buffering) instead
  // of looping.
  bool streaming = false;
  // False: time past the last frame holds it, as while streaming (the web player's loop="off").
  bool loop = true;
  std::size_t posted_frame = SIZE_MAX;
  // The clip frame shown at `seconds`: the clip loops (a walk cycle keeps walking), unless
  // streaming or not `loop`.
  [[nodiscard]] std::size_t frame_at(double seconds) const;
  // Posts the clip frame shown at `seconds` into the humanoid's Joints (set_rotation,
  // set_translation) for the runtime's next advance, unless it is the frame posted last (a frame
  // is one event per joint, at the timestamp it is first shown). True when it posted.
  bool post_pose(double seconds, runtime::JointEvents& events);
};

}  // namespace hanim::viewer
