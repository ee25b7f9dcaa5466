// Encoder: frames of float values in, packets out, one block at a time, so a live source can
// feed it as frames arrive. It appends bytes to a caller's vector; it never writes elsewhere.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/errors.hpp"
#include "hanim/codec/format.hpp"

namespace hanim::codec {

namespace detail {
struct KeyedEncodeCache;  // the keyed encoder's per-channel results (private)
}  // namespace detail

// A block coded on trial (Encoder::trial_block): what it would cost and what a decoder would
// rebuild from it, without writing anything.
struct BlockTrial {
  PacketSizes sizes;     // the data packet it would write
  DecodedBlock decoded;  // exactly what Decoder returns for that packet (its real frames)
};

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
  // InvalidFrame (nothing is kept) on a wrong size or a non-finite value, or for a keyed vector
  // channel a component over 1e15 in magnitude (then found when the block is written);
  // LimitExceeded when a keyed block would be larger than the payload limit.
  Result<PacketSizes> add_frame(std::span<const float> frame, std::vector<std::uint8_t>& out);

  // Writes the pending partial block, if any: it is padded to F frames with its last frame and
  // costs a full block (its frame count field says how many frames are real). Zero sizes when
  // nothing is pending.
  Result<PacketSizes> flush(std::vector<std::uint8_t>& out);

  // Encodes 1..F frames (frame-major, frames.size() a multiple of values_per_frame()) as one
  // block, padded like flush(). InvalidArgument while add_frame() frames are pending or for a
  // bad frame count; InvalidFrame for a non-finite value.
  Result<PacketSizes> encode_block(std::span<const float> frames, std::vector<std::uint8_t>& out);

  // Error bounds of the keyed channels (0x40, 0x41) for the blocks written from now on, one per
  // channel of the definition (entries of other channels are ignored): the largest geodesic
  // angle in radians a rotation may be off at any real frame, or the largest distance (in the
  // channel's units) of a vector. The encoder picks keys and steps per block and channel to stay
  // within them, as cheaply as it can. Default: 1e-4 for every channel. InvalidArgument (nothing
  // changed) for a wrong count or a value that is not finite and > 0.
  ErrorCode set_tolerances(std::span<const double> tolerances);
  std::span<const double> tolerances() const { return tolerances_; }

  // Codes 1..F frames like encode_block with the current tolerances, but appends nothing and
  // keeps the timestamp: the sizes and the decoded frames (rotations as `output` asks) a reader
  // would get. For the caller's searches (error-bounded, rate-controlled); deterministic, so
  // encode_block afterwards writes exactly this block. Fails like encode_block.
  Result<BlockTrial> trial_block(std::span<const float> frames,
                                 RotationOutput output = RotationOutput::AxisAngle) const;

  // The format version of the packets written from now on (kFormatVersion2 .. kFormatVersion),
  // for a definition with keyed channels: a stream for older readers, or a test of an older
  // version's bytes. Default: format_version_for(definition). A definition without keyed channels
  // is always written as version 1 (its bytes mean the same in every version). InvalidArgument
  // (nothing changed) for another value. Kept across redefine().
  ErrorCode set_format_version(std::uint8_t version);
  std::uint8_t format_version() const;
  // Switches to a new definition mid-stream: flushes pending frames, gives `definition` the id
  // after the current one, appends its definition packet; timestamps continue. Returns the sizes
  // of everything appended. Fails (encoder unchanged, nothing appended) like create().
  Result<PacketSizes> redefine(StreamDefinition definition, std::vector<std::uint8_t>& out);

 private:
  Encoder() = default;
  void prepare();
  Result<PacketSizes> write_and_advance(const float* frames, std::size_t count,
                                        std::vector<std::uint8_t>& out);
  Result<PacketSizes> write_block(const float* frames, std::size_t count,
                                  std::vector<std::uint8_t>& out, std::uint64_t first_frame,
                                  std::vector<std::uint8_t>& payload) const;

  StreamDefinition def_;
  Limits limits_;
  std::size_t values_per_frame_ = 0;
  std::vector<std::size_t> offsets_;  // per channel: first float within a frame
  std::vector<float> block_;          // F frames being filled by add_frame
  std::size_t pending_ = 0;
  std::uint64_t next_frame_ = 0;
  mutable std::vector<std::uint8_t> payload_;  // reused per packet
  std::vector<double> tolerances_;             // per channel, for the keyed codings
  std::uint8_t version_ = 0;                   // set_format_version's, or 0: the default
  // Keyed channels coded last time, reused while their input and bound stay the same (the
  // searches of hanim::net re-code a block many times, changing few channels). Shared by
  // copies of the encoder: an entry is only used for identical input, and a call that finds
  // the cache in use by another thread codes without it (keyed.hpp).
  mutable std::shared_ptr<detail::KeyedEncodeCache> keyed_cache_;
};

}  // namespace hanim::codec
