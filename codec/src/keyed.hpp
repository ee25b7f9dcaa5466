// Private: the keyed codings (0x40 keyed-quat, 0x41 keyed-vec, FORMAT.md section 6.2) as format
// versions 2 and 3 lay them out and as version 4 does (6.2.7: the same fields, several coded
// more compactly); version 1's range-coded layout is decoded by keyed_v1.cpp. Every
// keyed channel of a block is coded into one bit-packed segment, channel by channel in
// definition order: quantisation step, key frames, first key, predicted key residuals in
// fixed-width fields (widths per channel and block). Fixed widths put every field of a channel
// at a computable bit offset, so the decoder parses no variable-length code (an all-ones field
// is an escape to an exception stored after the fields: rare outliers). Between
// keys the decoder runs a cubic Hermite curve (Catmull-Rom tangents) per component.
#pragma once

#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <vector>

namespace hanim::codec::detail {

// One keyed channel of the definition as the segment coder sees it.
struct KeyedChannel {
  bool rotation = true;          // 0x40 (SFRotation) or 0x41 (SFVec3f)
  std::size_t value_offset = 0;  // first float of the channel within a frame
};

// Per-definition scratch, so decoding a block allocates nothing after the first.
struct KeyedScratch {
  std::vector<std::uint8_t> bytes;    // the segment, then zero bytes: reads need no bounds test
  std::vector<std::uint16_t> keys;    // key frames of one channel
  std::vector<float> values;          // 4 floats per key, and 3 keys' slack
  std::vector<std::int32_t> ints;     // key integers: one run of F + 4 per component
  std::vector<std::uint8_t> dropped;  // rotations: per key, the dropped component
  void reserve(std::size_t frames);
};

// One channel's coded form in a block (the encoder's choice, written by the segment writer).
struct KeyedCoded {
  int step = 0;
  bool order2 = false;
  int index = 3;                      // rotations: the dropped component of key 0
  std::vector<std::uint16_t> keys;    // key frames, first 0; last F-1 unless constant
  std::int64_t first[3] = {0, 0, 0};  // key 0: the smallest three, or the vector's integers
  std::vector<std::int64_t> ints;     // 3 per key; key 0 of a rotation: 0 0 0
  std::vector<std::uint8_t> dropped;  // rotations: per key, the relative key's dropped component
};

// What the encoder remembers of each channel between calls (Encoder::trial_block is called many
// times per block by the searches of hanim::net, usually changing a few channels' bounds): the
// input and bound it last coded and the result, so an unchanged channel is not coded again.
struct KeyedChannelMemo {
  double tolerance = -1;
  std::size_t real_frames = 0;
  std::vector<float> input;  // the channel's floats, frame by frame
  KeyedCoded coded;
};
// Held by the Encoder and shared by its copies; the mutex is taken with try_lock, so concurrent
// calls (Encoder::trial_block is const) never wait and never share a memo: a call that finds it
// busy codes without it (the same bytes: the coding is deterministic).
struct KeyedEncodeCache {
  std::mutex mutex;
  std::uint8_t version = 0;            // the layout the memo's choices were made for
  std::vector<KeyedChannelMemo> memo;  // per keyed channel, in definition order
};

// Encodes frames 0..frames_per_block-1 (frame-major, values_per_frame floats each; frames at or
// after `real_frames` are padding and their error is not bounded) of the keyed channels into
// `out`. tolerance[i]: the bound on channel i's error at every real frame: the geodesic angle in
// radians for rotations (input axis/angle floats), the Euclidean distance in the channel's units
// for vectors. Values are finite (the caller checked); vectors larger than kMaxKeyedVector in
// magnitude make it return false (nothing useful appended). `cache` may be null; the caller
// holds its mutex. `version`: the format version whose layout to write (2 and 3: 6.2.1-6.2.3;
// 4 and later: 6.2.7); the memo in `cache` is only valid for one version.
inline constexpr double kMaxKeyedVector = 1e15;
bool encode_keyed_segment(std::span<const KeyedChannel> channels, std::span<const double> tolerance,
                          const float* frames, std::size_t values_per_frame,
                          std::size_t frames_per_block, std::size_t real_frames,
                          std::vector<std::uint8_t>& out, KeyedEncodeCache* cache,
                          std::uint8_t version);

// Decodes a segment into frames 0..frames_out-1 of `out` (stride values_per_frame; only the
// keyed channels' floats are written). Rotations as axis/angle, or as quaternion x, y, z, w
// when `quaternions`. False (out partly written) when the bytes are not a valid segment: a step
// index, key layout or integer out of range, or fields running past the segment's end. Never
// reads outside `segment`. `version`: the data packet's format version (2 or later; 4 and later
// lay the segment out as 6.2.7).
bool decode_keyed_segment(std::span<const KeyedChannel> channels,
                          std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                          std::size_t frames_out, float* out, std::size_t values_per_frame,
                          bool quaternions, KeyedScratch& scratch, std::uint8_t version);

// decode_keyed_segment() compiled for the baseline instruction set only, whatever the processor
// (decode_keyed_segment() takes a faster build where the processor allows): for the test that
// both give the same floats.
bool decode_keyed_segment_baseline(std::span<const KeyedChannel> channels,
                                   std::span<const std::uint8_t> segment,
                                   std::size_t frames_per_block, std::size_t frames_out, float* out,
                                   std::size_t values_per_frame, bool quaternions,
                                   KeyedScratch& scratch, std::uint8_t version);

// Format version 1's keyed segment (range coded, FORMAT.md 6.2.6), decode only: the decoder of
// the last commit that wrote it (keyed_v1.cpp), with the same contract as decode_keyed_segment.
// Its own scratch (double precision keys), sized on first use: most readers never see version 1.
struct KeyedScratchV1 {
  std::vector<std::uint16_t> keys;    // key frames of one channel
  std::vector<double> values;         // 4 doubles per key
  std::vector<double> slopes;         // 4 doubles per key
  std::vector<std::int64_t> ints;     // 3 per key
  std::vector<std::uint8_t> dropped;  // rotations: per key, the dropped component
  void reserve(std::size_t frames);
};
bool decode_keyed_segment_v1(std::span<const KeyedChannel> channels,
                             std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                             std::size_t frames_out, float* out, std::size_t values_per_frame,
                             bool quaternions, KeyedScratchV1& scratch);

// The quantisation step of index q (0..255): 2^(q/4 - 40).
double keyed_step(int q);

// A double quaternion (x, y, z, w) and the Hamilton product, in the one order of operations both
// keyed layouts decode with (the decoded floats of every version are frozen by its golden; the
// codec does not use GLM, whose product sums in another order).
struct Q4 {
  double x, y, z, w;
};
inline Q4 mul(const Q4& a, const Q4& b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

}  // namespace hanim::codec::detail
