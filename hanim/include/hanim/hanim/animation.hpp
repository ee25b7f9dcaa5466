// The animation already inside a VRML world: TimeSensor -> OrientationInterpolator /
// PositionInterpolator -> ROUTE -> Joint rotation / translation, sampled into clips.
#pragma once

#include <string>
#include <vector>

#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/scene.hpp"

namespace hanim {

struct WorldAnimation {
  std::string name;           // the TimeSensor's DEF name (e.g. "WalkTimer"), or "TimeSensor#k"
  double cycle_interval = 1;  // seconds
  bool loop = false;
  std::size_t driven_joints = 0;  // joints with an interpolator routed to them
  // Frames at t = k / frame_rate for k = 0 .. round(cycle_interval * frame_rate), fraction
  // t / cycle_interval; joints no interpolator drives keep their rest rotation.
  Clip clip;
};

struct [[nodiscard]] AnimationResult {
  std::vector<WorldAnimation> animations;  // one per TimeSensor that moves the skeleton
  std::vector<Diagnostic> diagnostics;
};

// Samples every TimeSensor of `scene` (and of its Inline worlds) whose interpolators are routed
// to joints of `skeleton`. `frame_rate` > 0 frames per second. Interpolation follows VRML97:
// linear between keys, orientations along the shorter arc, values held outside the keys.
AnimationResult extract_animations(const vrml::Scene& scene, const Skeleton& skeleton,
                                   double frame_rate);

// The animation named `name` (a TimeSensor DEF name), or with an empty name the richest one:
// most joints driven, then looping, then longest. nullptr when there is none.
const WorldAnimation* pick_animation(const AnimationResult& result, const std::string& name = {});

}  // namespace hanim
