// Private: the keyed codings (0x40 keyed-quat, 0x41 keyed-vec, FORMAT.md section 6.2). Every
// keyed channel of a block is coded into one range-coded segment, channel by channel in
// definition order: quantisation step, key frames, first key, predicted key residuals. Between
// keys the decoder runs a cubic Hermite curve (Catmull-Rom tangents) per component.
#pragma once

#include <cstddef>
#include <cstdint>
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
  std::vector<std::uint16_t> keys;    // key frames of one channel
  std::vector<double> values;         // 4 doubles per key
  std::vector<double> slopes;         // 4 doubles per key
  std::vector<std::int64_t> ints;     // 3 per key
  std::vector<std::uint8_t> dropped;  // rotations: per key, the dropped component
  void reserve(std::size_t frames);
};

// Encodes frames 0..frames_per_block-1 (frame-major, values_per_frame floats each; frames at or
// after `real_frames` are padding and their error is not bounded) of the keyed channels into
// `out`. tolerance[i]: the bound on channel i's error at every real frame: the geodesic angle in
// radians for rotations (input axis/angle floats), the Euclidean distance in the channel's units
// for vectors. Values are finite (the caller checked); vectors larger than kMaxKeyedVector in
// magnitude make it return false (nothing useful appended).
inline constexpr double kMaxKeyedVector = 1e15;
bool encode_keyed_segment(std::span<const KeyedChannel> channels, std::span<const double> tolerance,
                          const float* frames, std::size_t values_per_frame,
                          std::size_t frames_per_block, std::size_t real_frames,
                          std::vector<std::uint8_t>& out);

// Decodes a segment into frames 0..frames_out-1 of `out` (stride values_per_frame; only the
// keyed channels' floats are written). Rotations as axis/angle, or as quaternion x, y, z, w
// when `quaternions`. False (out partly written) when the bytes are not a valid segment: a step
// index, key layout or integer out of range. Never reads outside `segment`.
bool decode_keyed_segment(std::span<const KeyedChannel> channels,
                          std::span<const std::uint8_t> segment, std::size_t frames_per_block,
                          std::size_t frames_out, float* out, std::size_t values_per_frame,
                          bool quaternions, KeyedScratch& scratch);

// The quantisation step of index q (0..255): 2^(q/4 - 40).
double keyed_step(int q);

}  // namespace hanim::codec::detail
