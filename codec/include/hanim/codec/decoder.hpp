// Decoder: an incremental reader of the stream. Push bytes as they arrive (any split), then
// pull events: a new channel definition, a decoded block, or an error. A damaged packet costs
// only itself: the decoder reports it and scans for the next magic tag. It knows nothing of
// skeletons; a caller maps channels to joints by the definition's ids and names.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "hanim/codec/errors.hpp"
#include "hanim/codec/format.hpp"

namespace hanim::codec {

namespace detail {
struct DefinitionPlan;  // per-definition offsets and interpolation weights (private)
struct ChannelPlanRef;  // one channel of it
}  // namespace detail

// How the decoder writes SFRotation values: VRML axis/angle (the format's own, and the default),
// or the unit quaternion x, y, z, w with w >= 0 for the paper's codings and the keyed decoder's
// own sign for 0x40 (what forward kinematics consumes; saves the conversion).
enum class RotationOutput : std::uint8_t { AxisAngle, Quaternion };

// One decoded block. values holds frame_count frames of values_per_frame floats each, frame-
// major, channels in definition order (SFVec3f x,y,z; SFRotation axis x,y,z, angle in radians
// with a unit axis). Padding frames of a final partial block are not included.
struct DecodedBlock {
  std::uint16_t definition_id = 0;
  std::uint64_t first_frame = 0;  // timestamp: frames since the reference time, at the rate
  std::size_t frame_count = 0;    // 1..frames_per_block
  std::size_t values_per_frame = 0;
  std::vector<float> values;
  std::size_t packet_bytes = 0;   // the whole packet as received
  std::size_t payload_bytes = 0;  // its channel data (what Table 1 counts)
  // The format version of its packet (kOldestFormatVersion..kNewestFormatVersion): how its
  // keyed segment was laid out.
  std::uint8_t format_version = 0;
  // The character (humanoid) it moves: 0 in a stream of one (versions 1 to 4); in a version 5
  // stream the block's character id (FORMAT.md 5.1).
  std::uint8_t character = 0;
  // False when more blocks of the same data packet (other characters, same first frame) follow
  // this one; a player shows a frame of every character once the last one came.
  bool last_in_packet = true;

  std::span<const float> frame(std::size_t f) const {
    return {values.data() + f * values_per_frame, values_per_frame};
  }
};

// A reported problem. offset and length say which stream bytes were dropped for it (offset
// counts every byte ever pushed); length is 0 for a warning about a block that was kept.
struct StreamError {
  ErrorCode code = ErrorCode::Ok;
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  // BlocksMissing: frames missing; OutOfOrder: the oldest timestamp still accepted. Else 0.
  std::uint64_t detail = 0;
};

enum class DecodeEvent : std::uint8_t {
  NeedInput,   // nothing more can be decoded from the bytes pushed so far
  Definition,  // a channel definition took effect: see definition()
  Block,       // a block was decoded: see block()
  Error,       // see error(); decoding continues with the next call
};

// Callback form of the same events, for drain().
class DecoderSink {
 public:
  virtual ~DecoderSink() = default;
  virtual void on_definition(const StreamDefinition& /*definition*/) {}
  // A definition of `character` (0 in a one-character stream); by default on_definition.
  virtual void on_character_definition(std::uint8_t /*character*/,
                                       const StreamDefinition& definition) {
    on_definition(definition);
  }
  virtual void on_block(const StreamDefinition& definition, const DecodedBlock& block) = 0;
  virtual void on_error(const StreamError& /*error*/) {}
};

class Decoder {
 public:
  explicit Decoder(const Limits& limits = {});
  ~Decoder();
  Decoder(Decoder&&) noexcept;
  Decoder& operator=(Decoder&&) noexcept;

  // Copies `bytes` to the end of the input (kept until next() consumes them, so call next() or
  // drain() after pushing). Pushing after finish() continues the stream.
  void push(std::span<const std::uint8_t> bytes);
  // No more bytes are coming (for now): an incomplete packet at the end is reported as
  // Truncated instead of waited for.
  void finish();

  // Decodes up to the next event. Never reads outside the pushed bytes, never allocates more
  // than the Limits allow for one packet.
  DecodeEvent next();
  // Calls next() until NeedInput, passing each event to `sink`. Returns the number of blocks.
  std::size_t drain(DecoderSink& sink);

  // The definition in force of character(), or null before the first valid one (data is
  // skipped until then). Owned by the decoder; valid until next() returns Definition again or
  // reset().
  const StreamDefinition* definition() const { return def_; }
  // Several characters (format version 5): the character of the last Definition or Block event
  // (0 in a one-character stream), the character count in force (0 before any definition, 1 for
  // versions 1 to 4), and the definition in force of character `c` (null when none).
  std::uint8_t character() const { return character_; }
  std::size_t character_count() const { return characters_.size(); }
  const StreamDefinition* definition(std::size_t c) const;
  // The last decoded block, valid after next() returned Block (until the next call).
  const DecodedBlock& block() const { return block_; }
  // The last error, valid after next() returned Error.
  const StreamError& error() const { return error_; }

  std::uint64_t bytes_pushed() const { return base_ + buffer_.size(); }
  // Forgets everything: input, definition, timestamps (keeps the limits and rotation output).
  void reset();

  // Rotation values of the blocks decoded from now on (default AxisAngle).
  void set_rotation_output(RotationOutput output) { rotation_output_ = output; }
  RotationOutput rotation_output() const { return rotation_output_; }

 private:
  DecodeEvent fail(ErrorCode code, std::uint64_t offset, std::uint64_t length,
                   std::uint64_t detail = 0);
  void start_dropping(ErrorCode code);
  DecodeEvent end_dropping();
  void scan();
  std::optional<DecodeEvent> on_definition(std::span<const std::uint8_t> payload,
                                           std::uint8_t version, std::uint64_t offset,
                                           std::size_t size);
  DecodeEvent on_data(std::span<const std::uint8_t> payload, std::uint8_t version,
                      std::uint64_t offset, std::size_t size);
  // Version 5 (scene.cpp): a data packet's blocks, decoded at once into queue_.
  DecodeEvent on_scene_data(std::span<const std::uint8_t> payload, std::uint64_t offset,
                            std::size_t size);
  DecodeEvent pop_queued();
  void select(std::uint8_t character);
  bool decode_channels(const std::uint8_t* data, std::size_t frames,
                       std::span<const std::uint8_t> segment, std::uint8_t version);
  bool decode_fixed(const detail::ChannelPlanRef& ch, const std::uint8_t* data, std::size_t frames);

  Limits limits_;
  RotationOutput rotation_output_ = RotationOutput::AxisAngle;
  std::vector<std::uint8_t> buffer_;
  std::size_t pos_ = 0;     // next unread byte in buffer_
  std::uint64_t base_ = 0;  // stream offset of buffer_[0]
  bool finished_ = false;

  // While dropping, bytes up to the next valid packet belong to one reported error.
  bool dropping_ = false;
  ErrorCode drop_code_ = ErrorCode::Ok;
  std::uint64_t drop_start_ = 0;

  // One slot per character of the count in force (one for versions 1 to 4); def_ and plan_
  // point into the slot of character_, whose blocks are being decoded or returned.
  struct Character {
    std::optional<StreamDefinition> def;
    std::unique_ptr<detail::DefinitionPlan> plan;
  };
  std::vector<std::unique_ptr<Character>> characters_;
  std::uint8_t character_ = 0;
  const StreamDefinition* def_ = nullptr;
  detail::DefinitionPlan* plan_ = nullptr;
  // A version 5 data packet's events (its blocks and the errors of those it lost), in order.
  struct Queued {
    DecodeEvent event = DecodeEvent::Error;
    StreamError error;
    DecodedBlock block;
  };
  std::vector<Queued> queue_;
  std::size_t queued_ = 0;  // the next one to return
  bool have_last_ = false;
  std::uint64_t next_frame_ = 0;  // first timestamp not yet covered
  bool pending_block_ = false;    // a BlocksMissing warning was returned; the block comes next

  DecodedBlock block_;
  StreamError error_;
};

}  // namespace hanim::codec
