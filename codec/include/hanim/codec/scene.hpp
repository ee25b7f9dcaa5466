// Several characters (humanoids) in one stream: format version 5 (docs/FORMAT.md 4.3, 5.1). Each
// character has its own channel definition, naming its character id and the character count; a
// data packet holds one block per character for the same first frame, each block's bytes laid
// out as version 4's. Decoder reads them (one Block event per character, DecodedBlock::character);
// these are the writers.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hanim/codec/errors.hpp"
#include "hanim/codec/format.hpp"

namespace hanim::codec {

// Bytes of a version 5 data packet's own header (first frame u64, block count u8) and the
// largest block header (character u8, then definition id, frame count and length as LEB128).
inline constexpr std::size_t kSceneDataHeaderBytes = 9;
inline constexpr std::size_t kMaxSceneBlockHeaderBytes = 1 + 3 + 2 + 5;

// One character's block of a scene data packet.
struct SceneBlock {
  std::uint8_t character = 0;
  std::uint16_t definition_id = 1;
  std::uint16_t frame_count = 0;  // 1..the definition's frames per block
  // The block's channel data then its keyed segment: what follows the 12-byte block header in a
  // version 4 data packet of the same definition.
  std::span<const std::uint8_t> body;
};

// Appends the version 5 channel definition packet of `def` as character `character` of `count`
// (1..kMaxCharacters). InvalidArgument for a character not below count or a count out of range;
// validate_definition's codes for a bad definition (nothing appended on failure).
ErrorCode append_character_definition(const StreamDefinition& def, std::uint8_t character,
                                      std::size_t count, std::vector<std::uint8_t>& out,
                                      const Limits& limits = {});

// Appends a version 5 data packet of `blocks` (1..kMaxCharacters, any character order) starting
// at `first_frame`. InvalidArgument for no blocks, too many, a frame count of 0 or over
// kMaxFramesPerBlock; LimitExceeded when the payload is over limits.max_payload_bytes.
ErrorCode append_scene_data(std::uint64_t first_frame, std::span<const SceneBlock> blocks,
                            std::vector<std::uint8_t>& out, const Limits& limits = {});

// A version 5 data packet's payload: its first frame, and the largest frame count of its blocks
// (the frames it covers). False when its table of blocks does not parse (5.1).
bool scene_data_extent(std::span<const std::uint8_t> payload, std::uint64_t& first_frame,
                       std::uint32_t& frame_count);

struct SceneStream {
  std::vector<std::uint8_t> bytes;
  std::vector<StreamDefinition> definitions;  // per character
  std::size_t definition_bytes = 0;           // the definition packets, all characters
  std::size_t data_packets = 0, data_bytes = 0;
};

// Joins one-character streams into one version 5 stream, stream i as character i: the
// definitions first (character order), then per first frame, in increasing order, one data
// packet with the block of every stream that has one there. Each input is intact packets of
// versions 1 to 4: one definition (identical copies again allowed) before its data packets.
// InvalidArgument for no streams or more than kMaxCharacters, a damaged or empty stream, a
// changed definition, keyed blocks not laid out as version 4's (versions 1 to 3 with keyed
// channels), two blocks of one stream at one first frame, or streams whose frame rates or frames
// per block differ; LimitExceeded when a joined packet is over the payload limit.
Result<SceneStream> join_streams(std::span<const std::vector<std::uint8_t>> streams,
                                 const Limits& limits = {});

}  // namespace hanim::codec
