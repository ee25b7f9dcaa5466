// Poses played by a StreamClient collected into a clip, for writing what was received as BVH
// (through clip_on_skeleton). Representations may differ per block: channels are matched by
// name, so a switch between modes keeps every joint. Not thread-safe; owns its clip.
#pragma once

#include <string>
#include <vector>

#include "hanim/hanim/clip.hpp"
#include "hanim/stream/pose.hpp"

namespace hanim::stream {

class PoseRecorder {
 public:
  // Adds one played frame. Frames are placed by timestamp relative to the first one added; a
  // gap repeats the frame before it. Poses without a definition are ignored.
  void add(const Pose& pose);
  // Joints named after the first definition's rotation channels, frame rate the stream's.
  const Clip& clip() const { return clip_; }
  const std::string& position_joint() const { return position_joint_; }
  const std::vector<std::string>& translated_joints() const { return translated_; }
  std::size_t frames() const { return clip_.frame_count; }

 private:
  Clip clip_;
  bool have_first_ = false;
  std::uint64_t first_frame_ = 0;
  std::string position_joint_;
  std::vector<std::string> translated_;
};

}  // namespace hanim::stream
