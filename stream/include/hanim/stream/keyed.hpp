// The keyed encoder with its search (codec policy, no I/O): per block it chooses the channel
// bounds towards a position tolerance or a byte rate, measuring each candidate by decoding it and
// running forward kinematics on every joint and End Site.
#pragma once

#include <cstddef>
#include <functional>

#include "hanim/codec/format.hpp"
#include "hanim/hanim/bvh.hpp"
#include "hanim/hanim/clip.hpp"
#include "hanim/stream/clip_stream.hpp"

namespace hanim::stream {

// What the keyed encoder aims for. Position figures are millimetres on the figure scaled so its
// rest pose (OFFSETs, End Sites) is height_m tall, measured after forward kinematics on all
// joints and End Sites, exactly as `hanim eval` measures them.
struct KeyedTargets {
  // Error-bounded: the largest position error any joint or End Site may have in any frame
  // (0: none). Per block, the encoder searches one scale that sets every channel's bound (a
  // joint's rotation bound is inversely proportional to the reach of its subtree) for the
  // cheapest block whose measured error is within it.
  double tolerance_mm = 0;
  // The largest rotation error of any joint, degrees (0: none; 0.01 when nothing is given).
  double tolerance_deg = 0;
  // Rate-controlled: data bytes per second on the wire, packet and block headers included
  // (0: none). Each block gets rate x its duration in bytes (a padded last block: the duration
  // of its real frames, but at least 1 s or a whole block if blocks are shorter) and the lowest
  // error that fits, by the 99th percentile of its position errors.
  double rate_bytes_per_s = 0;
  double height_m = 1.75;
  // Stream non-root joint translations that differ from their OFFSET (class 4 channels).
  bool joint_translations = true;
  // Leave out the rotation channel of a joint that never turns (identity in every frame): a
  // reader keeps a joint the stream does not name at its rest pose, the same motion.
  bool drop_still_joints = true;
  // Error-bounded, with drop_still_joints: also leave out the joints whose largest turn in the
  // clip moves their subtree least, as long as all of them together move a point by at most
  // this share of tolerance_mm (and none turns more than tolerance_deg, when given). A reader
  // shows them at rest; the search measures the error that way, so the tolerance holds.
  double leave_out_share = 0.2;
};

// How far an encoding is: blocks written of all, and the seconds of motion they hold.
struct EncodeProgress {
  std::size_t blocks_done = 0;
  std::size_t blocks_total = 0;
  double motion_seconds_done = 0;
  double motion_seconds_total = 0;
};

// How the keyed encoder runs (not what it writes: the bytes are the same whatever these say).
struct KeyedRun {
  // Threads that encode blocks (blocks are independent given the definition); 0: one per core
  // (std::thread::hardware_concurrency). 1 encodes on the calling thread.
  unsigned threads = 0;
  // Called on the calling thread, never concurrently: after each block with one thread, about
  // every 100 ms and once at the end with several. May be empty. Must not throw.
  std::function<void(const EncodeProgress&)> progress;
};

// Encodes `clip` (joints in the order of `skeleton`, as bvh_to_clip or load_motion give them) in
// a Keyed mode (mode.method must be Keyed; frames per block from mode) towards `targets`.
// InvalidArgument when the clip does not match the skeleton, the skeleton has no height, or
// the targets are negative or not finite; otherwise the codec's errors (a failing block's; with
// one thread the first's). Byte for byte the same stream for any `run.threads`.
codec::Result<EncodedStream> encode_clip_keyed(const Clip& clip, const BvhSkeleton& skeleton,
                                               const codec::Mode& mode, const KeyedTargets& targets,
                                               const KeyedRun& run = {});

}  // namespace hanim::stream
