// BVH motion capture (Biovision Hierarchy): reading, writing, and conversion to and from Clip.
//
// Conventions (the same as ../shared/tools/motion_error.py, so `hanim eval` agrees with it):
// rotation channels compose in the order listed ("Zrotation Xrotation Yrotation" gives
// R = Rz * Rx * Ry, column vectors, degrees in the file); position channels replace the matching
// OFFSET component; joints without position channels use their OFFSET.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/hanim/clip.hpp"
#include "hanim/hanim/diagnostics.hpp"

namespace hanim {

enum class BvhChannel : std::uint8_t {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into BvhSkeleton::joints, -1 for a ROOT
  Vec3 offset;      // file units
  std::vector<BvhChannel> channels;
  bool operator==(const BvhJoint&) const = default;
};

struct BvhEndSite {
  int parent = 0;  // joint index
  Vec3 offset;
  bool operator==(const BvhEndSite&) const = default;
};

struct BvhSkeleton {
  std::vector<BvhJoint> joints;  // file order (depth first); parent < index
  std::vector<BvhEndSite> end_sites;
  std::size_t channel_count() const;
  bool operator==(const BvhSkeleton&) const = default;
};

// A whole BVH file: skeleton plus the channel values exactly as read (degrees / file units).
struct BvhDocument {
  BvhSkeleton skeleton;
  double frame_time = 1.0 / 30;  // seconds
  std::size_t frame_count = 0;
  std::vector<double> values;                           // frame_count * channel_count, frame-major
  bool operator==(const BvhDocument&) const = default;  // exact: read(write(doc)) == doc
};

struct [[nodiscard]] BvhReadResult {
  BvhDocument document;
  std::vector<Diagnostic> diagnostics;  // file:line for every problem
  bool ok = false;                      // false: no usable document (an Error was reported)
};

// Parses BVH text (CRLF, LF or CR line ends, mixed too; UTF-8, or UTF-16 with or without a byte
// order mark, read as its UTF-8 copy with a warning). Never throws. `file` names the input in
// diagnostics. Keywords and channel names are case-insensitive; a joint name is the rest of its
// line (spaces and ':' kept, runs of blanks made one space); a missing name becomes "jointN".
// OFFSET and CHANNELS belong to the innermost open block. Every problem names file:line:col.
//
// Policy: use whatever can still be used, and refuse (Error, ok=false) only where the meaning of
// the data would be a guess.
//   Errors: no ROOT, unbalanced braces, unknown keyword, JOINT or CHANNELS inside an End Site,
//     OFFSET without three numbers, CHANNELS count outside 0..6 or an unknown channel name (the
//     column layout would be unknown), no MOTION, a skeleton without channels, a value that is
//     not a finite number, a data row of the wrong size that is neither the last row nor part of
//     a wrapped layout (below; a long row in the middle could be a merged or a corrupt frame, and
//     every later frame would be shifted by a guess), no frame left.
//     After a data error the document still holds the skeleton and the complete frames before
//     the offending line, for a caller that wants to salvage them.
//   Warnings (the document is used):
//     - Frames: disagrees with the complete frames of data: min(rows, Frames:) frames are used
//       (as motion_error.py does); a missing or malformed Frames: line counts the rows.
//     - the last row has fewer values than channels, or the input ends inside a number (a
//       truncated file): that row is dropped.
//     - rows of other sizes whose values total a multiple of the channel count (writers that wrap
//       long lines): the values are read as one stream, channel count per frame.
//     - Frame Time missing, zero, negative or not finite: 1/30 s is used.
//     - missing HIERARCHY keyword, a joint or End Site without OFFSET ((0, 0, 0) used), a second
//       OFFSET / CHANNELS in one block (the later one is used).
//     - a joint name used before: renamed "name#2", "name#3", ... (joints are matched by name
//       downstream; DuplicateJointName at the renamed joint).
//   Several ROOTs are read as separate trees (parent -1), in file order.
BvhReadResult read_bvh(std::string_view text, std::string file = {});
// Reads a file; a missing file gives ok=false with one diagnostic.
BvhReadResult read_bvh_file(const std::string& path);

// BVH text with the given skeleton and values (values round-trip: shortest exact form).
std::string write_bvh(const BvhDocument& doc);

// The document's motion as a clip: one joint per BVH joint (End Sites are not joints), local
// rotations as quaternions (computed in double, stored as float), the root's translation, and
// per-joint translations (every joint, every frame) when a non-root joint has position channels.
// Only joint 0 is the clip's root: further ROOTs keep parent -1, and their translation goes to
// `translations` (filled when such a ROOT has position channels, like any joint after the first).
// frame_rate = 1 / frame_time; the name is left empty.
Clip bvh_to_clip(const BvhDocument& doc);
// The inverse: channel values for `skeleton` from a clip with the same joints (Euler angles in
// each joint's own channel order, exact also near gimbal lock; the recomposed rotation equals the
// clip's to float precision when the joint has three rotation channels; with one or two it is
// exact when the channels can express the rotation, and an approximation otherwise). Position
// channels take the clip's translations (the root's, or `translations`, or the OFFSET when the clip
// has none). Returns false and a ClipMismatch diagnostic when the joint names, parents or count
// differ, or the clip's arrays are short.
bool clip_to_bvh(const Clip& clip, const BvhSkeleton& skeleton, BvhDocument& out,
                 std::vector<Diagnostic>& diagnostics);

}  // namespace hanim
