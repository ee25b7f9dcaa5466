// Encoder: frames of float values in, packets out, one block at a time, so a live source can
// feed it as frames arrive. It appends bytes to a caller's vector; it never writes elsewhere.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hanim/codec/errors.hpp"
#include "hanim/codec/format.hpp"

namespace hanim::codec {

class Encoder {
 public:
  // An encoder for `definition`, whose first frame has timestamp `first_frame` (frames since the
  // stream's reference time, at definition.rate). Fails with validate_definition's codes.
  static Result<Encoder> create(StreamDefinition definition, std::uint64_t first_frame = 0,
                                const Limits& limits = {});

  const StreamDefinition& definition() const { return def_; }
  // Floats per frame (3 per SFVec3f channel, 4 per SFRotation channel, in channel order).
  std::size_t values_per_frame() const { return values_per_frame_; }
  // Timestamp the next block will carry, and frames waiting for their block to complete.
  std::uint64_t next_frame() const { return next_frame_; }
  std::size_t pending_frames() const { return pending_; }

  // Appends the channel-definition packet. Write it before the first block and again whenever a
  // reader may join (a reader ignores data until it has one). Cannot fail.
  PacketSizes write_definition(std::vector<std::uint8_t>& out) const;

  // Adds one frame (values_per_frame() finite floats). When it completes a block, appends that
  // block's data packet to `out` and returns its sizes; otherwise returns all-zero sizes.
  // InvalidFrame (nothing is kept) on a wrong size or a non-finite value.
  Result<PacketSizes> add_frame(std::span<const float> frame, std::vector<std::uint8_t>& out);

  // Writes the pending partial block, if any: it is padded to F frames with its last frame and
  // costs a full block (its frame count field says how many frames are real). Zero sizes when
  // nothing is pending.
  Result<PacketSizes> flush(std::vector<std::uint8_t>& out);

  // Encodes 1..F frames (frame-major, frames.size() a multiple of values_per_frame()) as one
  // block, padded like flush(). InvalidArgument while add_frame() frames are pending or for a
  // bad frame count; InvalidFrame for a non-finite value.
  Result<PacketSizes> encode_block(std::span<const float> frames, std::vector<std::uint8_t>& out);

  // Switches to a new definition mid-stream: flushes pending frames, gives `definition` the id
  // after the current one, appends its definition packet; timestamps continue. Returns the sizes
  // of everything appended. Fails (encoder unchanged, nothing appended) like create().
  Result<PacketSizes> redefine(StreamDefinition definition, std::vector<std::uint8_t>& out);

 private:
  Encoder() = default;
  void prepare();
  PacketSizes write_block(const float* frames, std::size_t count, std::vector<std::uint8_t>& out);

  StreamDefinition def_;
  Limits limits_;
  std::size_t values_per_frame_ = 0;
  std::vector<std::size_t> offsets_;  // per channel: first float within a frame
  std::vector<float> block_;          // F frames being filled by add_frame
  std::size_t pending_ = 0;
  std::uint64_t next_frame_ = 0;
  std::vector<std::uint8_t> payload_;  // reused per packet
};

}  // namespace hanim::codec
