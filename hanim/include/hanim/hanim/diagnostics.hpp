// Diagnostics of the hanim library (humanoid building, skin, motion sources): a closed set of
// codes with fixed message text, in the same form as the parser's (hanim/vrml/diagnostics.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hanim {

enum class Severity : std::uint8_t { Warning, Error };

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
  MappingUnknownRig = 60,  // no name table matches the BVH skeleton
  MappingUnmappedJoint,    // a joint with no counterpart (warning; it follows its parent)
  InterpolatorBadKeys,     // key/keyValue counts disagree or keys are not ascending
  NoAnimation,             // the world has no TimeSensor -> interpolator -> Joint routes
  ClipMismatch,            // a clip whose joint list does not match the skeleton
  // Input
  FileNotFound = 80,  // the file could not be read
};

std::string_view message_text(ErrorCode code);
std::string_view code_name(ErrorCode code);  // e.g. "duplicate-joint-name"

struct Diagnostic {
  Severity severity = Severity::Error;
  ErrorCode code = ErrorCode::BvhSyntax;
  std::string file;          // the file read, or "" when the input came from memory unnamed
  std::uint32_t line = 0;    // 1-based; 0 when there is no position
  std::uint32_t column = 0;  // 1-based, in bytes; 0 when not known
  std::string message;       // message_text(code), then ": " and the detail (names the joint)
};

// "file:line:col: warning: message" (position parts left out when 0 / empty).
std::string format(const Diagnostic& d);
bool has_errors(const std::vector<Diagnostic>& diagnostics);

}  // namespace hanim
