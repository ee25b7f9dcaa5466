// Motion of a BVH skeleton onto an H-Anim skeleton.
//
// Joints are paired through name tables of the common motion-capture rigs (data, in
// retarget.cpp): the CMU / Mixamo "Hips, Spine, LeftUpLeg" family, Bandai Namco
// ("UpperLeg_L"), Perfume ("LeftCollar, LeftShoulder, LeftElbow"), and BVH files that already
// use H-Anim names; other rigs (3ds Max Biped, Unreal, Daz, Rigify, Kinect ...) by the shape of
// the skeleton (map_rig). The rest poses usually differ (a T-pose against H-Anim's arms-down pose),
// so each paired joint carries a fixed rest correction: the rotation that turns the H-Anim bone
// onto the BVH bone in the BVH's rest pose (for the root, the whole up/left frame, so a rig facing
// -Z turns round). Each frame, a paired joint takes its BVH joint's world rotation times that
// correction; an unpaired H-Anim joint rigidly follows its parent. The root's position is its
// paired BVH joint's (the root joint, or by shape the joint the legs hang from), scaled by the
// ratio of leg lengths.
#pragma once

#include <string>
#include <vector>

#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/diagnostics.hpp"
#include "hanim/hanim/skeleton.hpp"

namespace hanim {

struct RigMapping {
  std::string rig;             // "cmu", "bandai", "perfume", "hanim", "same", "shape" ("" if none)
  std::vector<int> source_of;  // per target joint: the BVH joint driving it, or -1
  std::vector<std::string> unused;    // BVH joints no target joint takes (their motion still
                                      // reaches the children through world rotations)
  std::vector<std::string> undriven;  // target joints that follow their parent
  float scale = 1;                    // target units per BVH unit
  bool sides_by_name = false;         // rig "shape": left and right from the names' side words
};

// Pairs the joints. The rig is the name table that matches most BVH joints; a BVH whose joint
// names equal the target's pairs by name ("same"). When no table pairs at least the root and
// four limbs, the skeleton's shape does ("shape": legs, spine, arms, neck and head found as
// mirror pairs of limbs and the chains between them, left and right by the names' side words or
// by where the figure faces in `motion`'s first frame when given, else in the rest pose). Fails
// (rig "") when neither pairs the root and four limbs. `motion`, when given, is bvh_to_clip of
// the same skeleton; it is only read.
RigMapping map_rig(const BvhSkeleton& source, const Skeleton& target, const Clip* motion = nullptr);

struct [[nodiscard]] RetargetResult {
  Clip clip;  // on the target skeleton: its joints, the source's frame rate and frame count
  RigMapping mapping;
  std::vector<Diagnostic> diagnostics;  // unknown rig (error), unpaired joints (warnings)
  bool ok = false;
};

// `clip` is the BVH document's motion (bvh_to_clip). The result's root_translation is the
// target root Joint's translation field (its center already subtracted).
RetargetResult retarget(const BvhSkeleton& source, const Clip& clip, const Skeleton& target);

// A Skeleton with the BVH's own joints (for drawing a BVH on its own figure, and for timing FK):
// centers at the rest positions, rest rotations identity; End Sites become Sites. A BVH clip
// plays on it through retarget() (rig "same"), which subtracts the centers from translations.
Skeleton skeleton_from_bvh(const BvhSkeleton& source, const std::string& name = {});

}  // namespace hanim

namespace hanim {

// The other way, so any BVH tool can read our output: the BVH skeleton of an H-Anim skeleton
// (OFFSETs from joint centers and translations; the root has 6 channels, the others 3 in
// Z X Y order) and a clip on that skeleton restated in BVH terms (the root's position instead of
// its translation field; per-joint translations become positions relative to the parent).
BvhSkeleton bvh_skeleton_of(const Skeleton& skeleton);
Clip clip_in_bvh_terms(const Clip& clip, const Skeleton& skeleton);

}  // namespace hanim
