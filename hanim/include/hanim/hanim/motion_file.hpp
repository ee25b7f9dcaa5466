// One entry point for motion files, whatever their kind: a BVH file, or a VRML world whose
// interpolators animate a humanoid (the clip is chosen by TimeSensor name). Both come out the
// same way: a clip in BVH terms on a BVH skeleton, ready to encode, write, or retarget.
#pragma once

#include <string>
#include <vector>

#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/diagnostics.hpp"

namespace hanim {

struct MotionOptions {
  std::string clip;        // VRML: the TimeSensor's DEF name; "" picks the one driving most joints
  double frame_rate = 30;  // VRML: sampling rate in frames per second (BVH keeps its own)
};

struct [[nodiscard]] MotionFile {
  std::string kind;                     // "bvh" or "vrml"
  BvhSkeleton skeleton;                 // the file's own (VRML: made from the humanoid)
  Clip clip;                            // BVH terms: root position, local rotations
  std::vector<std::string> clip_names;  // VRML: every TimeSensor that moves the humanoid
  // BVH: the reader's. VRML: the humanoid's and the animation's; a world that does not load
  // is one NoAnimation error quoting the parser's first error.
  std::vector<Diagnostic> diagnostics;
  bool ok = false;
};

// Reads `path`: ".wrl"/".wrl.gz"/".wrz" (any case) as VRML, anything else as BVH.
MotionFile load_motion(const std::string& path, const MotionOptions& options = {});

}  // namespace hanim
