// The error of a decoded motion against its reference: the metric every figure of the project
// is quoted in, and the same as ../shared/tools/motion_error.py (and so ../shared/anchors/).
//
// Rotation: the geodesic angle between reference and decoded local joint rotations, degrees,
// over every joint with a rotation channel and every frame. Position: both skeletons scaled by
// one factor so the reference rest pose (identity rotations, OFFSETs) is `height_m` tall along
// the up axis, forward kinematics, distance in mm over every joint and End Site; end effectors
// are the End Sites (leaf joints when there are none); root: the root joints' positions. When
// frame counts or times differ the reference is resampled at the decoded frame times (slerp /
// lerp); spans more than one frame apart are refused. All arithmetic in double precision.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hanim/hanim/bvh.hpp"

namespace hanim {

struct ErrorStats {
  double max = 0;
  double central = 0;  // RMS for rotations, mean for positions
  double p99 = 0;      // 99th percentile, linear interpolation between order statistics
  std::size_t count = 0;
  std::string worst_name;  // where the maximum is
  std::size_t worst_frame = 0;
};

struct MotionError {
  ErrorStats rotation_deg, position_mm, end_effector_mm, root_mm;
  std::string end_effector_kind;  // "End Sites" or "leaf joints (no End Site in file)"
  double metres_per_unit = 0, rest_height = 0, first_frame_height = 0;
  std::size_t joints = 0, rotation_joints = 0, end_sites = 0, frames = 0;
  bool resampled = false;
  std::vector<std::string> warnings;
};

struct EvalOptions {
  double height_m = 1.75;
  int up_axis = 1;   // 0 x, 1 y, 2 z
  double scale = 0;  // metres per file unit; 0: from height_m
};

// False with `error` set when the skeletons differ in topology, the reference has no height, or
// the clips' spans differ by more than one frame.
bool compare_motion(const BvhDocument& reference, const BvhDocument& decoded,
                    const EvalOptions& options, MotionError& out, std::string& error);

}  // namespace hanim
