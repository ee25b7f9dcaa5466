// Diagnostics of the hanim library (humanoid building, skin, motion sources): a closed set of
// codes with fixed message text. The machinery (Severity, Diagnostic, format, has_errors) is
// hanim::core's, as for the parser (hanim/vrml/diagnostics.hpp).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "hanim/core/diagnostics.hpp"

namespace hanim {

using core::Severity;

// Append only; the numeric values are stable (they appear in JSON output and tests).
enum class ErrorCode : std::uint16_t {
  // Humanoid structure
  NoHumanoid = 1,       // the scene has no Humanoid / HAnimHumanoid
  MissingHumanoidRoot,  // no joint named HumanoidRoot (the first root joint is used)
  DuplicateJointName,   // two joints share a name (the later one is renamed name#2)
  JointCycle,           // a joint that contains itself through USE (the repeat is cut)
  MultipleRootJoints,   // more than one root joint (warning; all are kept under one skeleton)
  BadRotation,          // NaN, infinite or zero-length rotation axis (identity is used)
  BadJointValue,        // NaN or infinite center/translation/scale (a neutral value is used)
  SharedJoint,          // one Joint node used in two places of the hierarchy (the repeat is cut)
  // Skin
  SkinIndexOutOfRange = 20,  // a skinCoordIndex beyond skinCoord's points (dropped)
  SkinWeightCountMismatch,   // skinCoordWeight count differs from skinCoordIndex count
  SkinWeightSum,             // a vertex's weights do not sum to one (normalised)
  SkinBadWeight,             // a negative, NaN or infinite weight (dropped)
  SkinUnweightedVertex,      // a skin vertex no joint moves (bound to the root)
  SkinTooManyInfluences,     // more influences than the GPU format keeps (smallest dropped)
  SkinNoCoordinates,         // joints have skin weights but the humanoid has no skinCoord
  // BVH
  BvhSyntax = 40,         // the hierarchy is not valid BVH
  BvhUnknownChannel,      // a channel name that is not X/Y/Z position/rotation
  BvhFrameCountMismatch,  // Frames: disagrees with the data rows
  BvhValueCountMismatch,  // a data row with the wrong number of values
  BvhBadNumber,           // a value that is not a number
  BvhNoFrames,            // MOTION with no usable frame
  BvhBadFrameTime,        // Frame Time missing, zero, negative or not finite
  // Motion sources and mapping
  MappingUnknownRig = 60,  // no name table nor the limbs' layout matches the BVH skeleton
  MappingUnmappedJoint,    // a joint with no counterpart (warning; it follows its parent)
  InterpolatorBadKeys,     // key/keyValue counts disagree or keys are not ascending
  NoAnimation,             // the world has no TimeSensor -> interpolator -> Joint routes
  ClipMismatch,            // a clip whose joint list does not match the skeleton
  MappingByShape,          // no name table fits: joints paired by the skeleton's shape (warning)
  // Input
  FileNotFound = 80,  // the file could not be read
  // Scenes: which humanoid each character of a stream drives (characters.hpp)
  BadCharacterEntry = 90,    // an info entry hanim-stream-character= that is not 0..254 (ignored)
  HumanoidTwoCharacters,     // a humanoid naming two characters (the first is kept)
  CharacterOutOfRange,       // a humanoid naming a character the stream lacks (it stands still)
  CharacterWithoutHumanoid,  // a character no humanoid plays (warning; it is not seen)
  CharacterJointsMismatch,   // a character's channels that do not fit its humanoid's joints
};

[[nodiscard]] std::string_view message_text(ErrorCode code);
[[nodiscard]] std::string_view code_name(ErrorCode code);  // e.g. "duplicate-joint-name"

// severity, code, file (the file read, or "" when the input came from memory unnamed), line and
// column (1-based; 0 when not known), message (message_text(code), then ": " and the detail,
// which names the joint).
using Diagnostic = core::Diagnostic<ErrorCode>;

// format(d): "file:line:col: warning: message" (position parts left out when 0 / empty);
// has_errors(ds): whether any is an error.
using core::format;
// Not a using-declaration: a plain function also takes a braced list (has_errors({d})).
[[nodiscard]] inline bool has_errors(const std::vector<Diagnostic>& diagnostics) {
  return core::has_errors(diagnostics);
}

}  // namespace hanim
