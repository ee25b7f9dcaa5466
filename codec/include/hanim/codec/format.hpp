// The stream format's vocabulary: packet framing constants, the channel table (what each
// channel is and how it is compressed), its validation, the byte sizes the paper's Table 1
// counts, the node patterns and the named modes (raw, paper30, paper15, ...). docs/FORMAT.md
// describes the same bytes for someone writing a decoder from scratch.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/codec/errors.hpp"

namespace hanim::codec {

// ---- Framing (FORMAT.md "Packet header"). All integers little-endian.
inline constexpr std::array<std::uint8_t, 4> kMagic = {0x89, 'H', 'M', 'S'};
// Format versions (FORMAT.md section 12). All have the same packets and paper codings.
// Versions 1 and 2 differ only in the layout of the keyed segment (0x40, 0x41; section 6.2):
// version 1 range coded (read only: this library no longer writes it), version 2 bit-packed.
// Version 3 keeps version 2's data packets and codes the channel definition compactly
// (section 4.2: names as indices into a frozen table, varints, implied fields). Version 4 keeps
// version 3's definition and codes the keyed segment's fields more compactly (section 6.2.7).
// Every layout change gets a new number, and every version's golden streams keep decoding.
inline constexpr std::uint8_t kFormatVersion1 = 1;
inline constexpr std::uint8_t kFormatVersion2 = 2;
inline constexpr std::uint8_t kFormatVersion3 = 3;
inline constexpr std::uint8_t kFormatVersion4 = 4;
// Version 5 is the container of several characters (humanoids) in one stream (FORMAT.md 4.3,
// 5.1): a definition names its character and the character count, a data packet holds one
// block per character. A block's bytes (channel data, keyed segment) are version 4's. Written by
// scene.hpp's writers only; one-character streams stay version 4 (or 1).
inline constexpr std::uint8_t kFormatVersion5 = 5;
inline constexpr std::uint8_t kSceneFormatVersion = kFormatVersion5;
// The version Encoder writes for a definition with keyed channels (one character).
inline constexpr std::uint8_t kFormatVersion = kFormatVersion4;
// The versions Decoder reads; a packet of any other is skipped as UnsupportedVersion.
inline constexpr std::uint8_t kOldestFormatVersion = kFormatVersion1;
inline constexpr std::uint8_t kNewestFormatVersion = kFormatVersion5;
// Characters of a version 5 stream: ids 0..count-1, count 1..kMaxCharacters.
inline constexpr std::size_t kMaxCharacters = 255;
inline constexpr std::size_t kPacketHeaderBytes = 20;
inline constexpr std::size_t kBlockHeaderBytes = 12;  // timestamp, definition id, frame count
// A payload length over this is never accepted, whatever Limits says (16 MiB).
inline constexpr std::uint32_t kMaxPayloadBytes = 1u << 24;

enum class PacketType : std::uint8_t { ChannelDefinition = 1, Data = 2 };

// ---- Channel table.
inline constexpr std::size_t kMaxChannels = 1024;
inline constexpr std::size_t kMaxFramesPerBlock = 4096;
inline constexpr std::size_t kMaxNameBytes = 255;

// Frames per second as a ratio (30/1, 30000/1001, ...). Both parts non-zero.
struct FrameRate {
  std::uint32_t numerator = 30;
  std::uint32_t denominator = 1;
  double fps() const { return denominator ? double(numerator) / denominator : 0.0; }
  bool operator==(const FrameRate&) const = default;
};

enum class ChannelType : std::uint8_t {
  SFVec3f = 1,     // 3 floats: x, y, z (metres, as the source gives them)
  SFRotation = 2,  // 4 floats: axis x, y, z, angle in radians (VRML order)
};

enum class ChannelClass : std::uint8_t {
  RootPosition = 1,     // HumanoidRoot translation (SFVec3f)
  RootOrientation = 2,  // HumanoidRoot rotation (SFRotation)
  JointRotation = 3,    // any other joint's rotation (SFRotation)
  // A non-root joint's local translation (SFVec3f), for rigs that animate it (Bandai Namco's
  // Hips under joint_Root). Allowed only with the keyed codings (0x41), so definitions of the
  // paper's modes never contain it.
  JointTranslation = 4,
};

// How one channel's samples are coded in a data block (FORMAT.md "Compression identifiers").
// "Nodes" codings carry samples at the definition's node frames only and rebuild the other
// frames by the named interpolation. Values not listed are reserved: 0x20-0x2F error-bounded
// node selection, 0x30-0x3F rate-controlled, 0x40-0x4F quaternion + entropy coded, 0x80-0xFF
// private use. A definition using an unlisted value is UnsupportedCompression.
enum class Compression : std::uint8_t {
  Raw = 0x00,                    // float32 components, every frame
  Float32NodesCubic = 0x01,      // float32 components at node frames, clamped cubic per component
  Float32NodesLinear = 0x02,     // float32 components at node frames, linear per component
  Polar8 = 0x10,                 // 3-byte polar rotation, every frame
  Polar8NodesCubic = 0x11,       // polar at node frames, clamped cubic on axis x,y,z and angle
  Polar8NodesLinear = 0x12,      // polar at node frames, linear on axis x,y,z and angle
  Polar8NodesQuatCubic = 0x13,   // polar at node frames, clamped cubic on quaternions
  Polar8NodesQuatLinear = 0x14,  // polar at node frames, linear on quaternions (normalised)
  // Keyed, bit-packed (FORMAT.md section 6.2): per block and channel the encoder picks its own
  // key frames and quantisation step; all such channels of a block share one bit-packed segment
  // whose size varies per block (data size field kVariableDataSize).
  KeyedQuat = 0x40,  // SFRotation: smallest-three first key, then rotations relative to it
  KeyedVec = 0x41,   // SFVec3f: first key absolute, then predicted deltas
};

// The definition's "data size" of a channel whose bytes vary per block (the keyed codings).
inline constexpr std::uint32_t kVariableDataSize = 0xFFFFFFFF;

// True for the identifiers listed above: the ones this library encodes and decodes.
bool is_known(Compression c);
// True for the codings that carry samples at node frames only (0x01, 0x02, 0x11..0x14).
bool uses_nodes(Compression c);
// True for the 3-byte polar codings (0x10..0x14), which only SFRotation channels may use.
bool is_polar(Compression c);
// True for the keyed codings (0x40, 0x41), whose bytes share the block's variable segment.
bool is_variable(Compression c);
// Stable lower-case name, e.g. "polar8-nodes-cubic"; "reserved" for unknown values.
std::string_view compression_name(Compression c);

// Floats one frame of a channel holds: 3 for SFVec3f, 4 for SFRotation.
std::size_t value_count(ChannelType type);

struct Channel {
  std::uint16_t id = 0;  // unique within the definition; the caller's key for the channel
  std::string name;      // H-Anim joint name or "HumanoidRoot": 1..255 bytes 0x21..0x7E
  ChannelType type = ChannelType::SFRotation;
  ChannelClass channel_class = ChannelClass::JointRotation;
  Compression compression = Compression::Raw;
  bool operator==(const Channel&) const = default;
};

// Everything a decoder needs to read data blocks. Frames are frame-major: frame f holds the
// channels' values in this order, values_per_frame() floats in all.
struct StreamDefinition {
  std::uint16_t id = 1;  // repeated in every data packet; a changed definition gets a new id
  FrameRate rate;
  std::uint16_t frames_per_block = 30;  // F: 1..kMaxFramesPerBlock
  // Node frames of a block (paper's "nodes"): strictly increasing, first 0, last F - 1.
  std::vector<std::uint16_t> nodes;
  std::vector<Channel> channels;  // 1..kMaxChannels
  bool operator==(const StreamDefinition&) const = default;
};

// Resource caps a decoder applies to what a stream asks for (the encoder checks the same ones,
// so what it writes a default decoder accepts).
struct Limits {
  std::uint32_t max_payload_bytes = 1u << 20;  // per packet; capped at kMaxPayloadBytes
  std::uint32_t max_block_values = 1u << 20;   // decoded floats per block (F x values per frame)
};

// Ok, or why `def` cannot be written or read: BadDefinition (ids, names, type/class/coding
// mismatch, node pattern, rate), UnsupportedCompression, or LimitExceeded.
ErrorCode validate_definition(const StreamDefinition& def, const Limits& limits = {});

std::size_t values_per_frame(const StreamDefinition& def);
// Offset of channel `index`'s first float within a frame (values_per_frame for an index past
// the last channel).
std::size_t value_offset(const StreamDefinition& def, std::size_t index);

// Bytes channel `c` occupies in every data block of `def` (the "data size" of the definition
// packet): samples (F, or nodes.size() for node codings) times 12 or 16 (float32) or 3 (polar);
// kVariableDataSize for the keyed codings.
std::size_t channel_data_size(const StreamDefinition& def, const Channel& c);
// True when some channel of `def` uses a keyed coding: its data packets vary in size.
bool has_variable_channels(const StreamDefinition& def);
// The format version Encoder writes `def`'s packets in: kFormatVersion (4) when it has keyed
// channels, else kFormatVersion1, whose bytes mean the same in later versions and which a
// version 1 reader also reads (so the paper's modes stay version 1 streams, the paper's
// definition layout included).
std::uint8_t format_version_for(const StreamDefinition& def);

// Sizes of one packet, with the header bytes kept apart from what Table 1 counts.
struct PacketSizes {
  std::size_t packet_bytes = 0;   // everything written: header_bytes + payload_bytes
  std::size_t header_bytes = 0;   // packet header, plus the block header for a data packet
  std::size_t payload_bytes = 0;  // data: channel data only (Table 1); definition: its body
  PacketSizes& operator+=(const PacketSizes& o);
};
// For a definition with keyed channels: the fixed-size part only (the keyed segment's bytes
// are known per block, from Encoder's results or DecodedBlock).
PacketSizes data_packet_sizes(const StreamDefinition& def);
// The definition packet as `version` lays it out (1 and 2: section 4's layout; 3 and 4: 4.2's;
// 5: 4.3's, a scene's);
// without `version`, as Encoder writes it (format_version_for).
PacketSizes definition_packet_sizes(const StreamDefinition& def);
PacketSizes definition_packet_sizes(const StreamDefinition& def, std::uint8_t version);

// The node pattern used for F frames per block: the paper's for 30 and 15, {0,2,3,5} for 6, and
// for other F the rule in FORMAT.md (nodes 0, 2, about every third frame, F-1). Empty for F = 0.
std::vector<std::uint16_t> default_node_pattern(std::uint16_t frames_per_block);

// ---- Named modes.
enum class Method : std::uint8_t {
  Raw,              // every channel Raw
  Paper,            // the paper: root position float32 nodes, root orientation polar every
                    // frame, joints polar nodes spline on axis/angle
  PaperQuaternion,  // same bytes; the joints' spline runs on quaternions (one hemisphere)
  Keyed,            // every channel keyed and bit-packed (0x40 rotations, 0x41 vectors); the
                    // error bound or byte budget per block is the encoder's (Encoder tolerances)
};
enum class Interpolation : std::uint8_t { Cubic, Linear };

struct Mode {
  Method method = Method::Paper;
  std::uint16_t frames_per_block = 30;
  Interpolation interpolation = Interpolation::Cubic;
  bool operator==(const Mode&) const = default;
};

// "raw" (30 frames per block), "paper30", "paper15", "paper6", "paper30q", "paper15q",
// "paper6q", "keyed" (30 frames per block); nullopt for anything else.
std::optional<Mode> mode_from_name(std::string_view name);

// The compression a mode gives a channel class.
Compression compression_for(const Mode& mode, ChannelClass channel_class);

// A definition for `channels` (id, name, type, class; their compression is overwritten) coded
// by `mode`, with default_node_pattern. Fails with validate_definition's codes.
Result<StreamDefinition> make_definition(const Mode& mode, FrameRate rate,
                                         std::vector<Channel> channels, std::uint16_t id = 1);

// ---- Packet (de)serialisation, used by Encoder and Decoder; public for tests and tools.

// The fixed 20-byte header (FORMAT.md). Offsets: 0 magic, 4 version, 5 type, 6 reserved (u16),
// 8 payload length (u32), 12 header CRC (u32, over bytes 0..11), 16 packet CRC (u32, over bytes
// 0..15 then the payload).
struct PacketHeader {
  std::uint8_t version = kFormatVersion;
  std::uint8_t type = 0;
  std::uint16_t reserved = 0;
  std::uint32_t payload_length = 0;
  std::uint32_t header_crc = 0;
  std::uint32_t packet_crc = 0;
};

// Appends a complete packet (header with both CRCs, then `payload`) to `out`, of format
// `version` (any value: tests write versions no decoder reads). InvalidArgument when the payload
// is over kMaxPayloadBytes (nothing is appended then).
ErrorCode append_packet(PacketType type, std::span<const std::uint8_t> payload,
                        std::vector<std::uint8_t>& out, std::uint8_t version = kFormatVersion);

// Reads the header at the start of `bytes` (needs kPacketHeaderBytes of them; InvalidArgument
// otherwise). Only checks the magic (SkippedBytes) and the header CRC (HeaderCrcMismatch).
Result<PacketHeader> parse_packet_header(std::span<const std::uint8_t> bytes);

// The channel-definition payload of `def` (appended to `out`) in the layout of `version` (1 and
// 2 the same; 3 compact), by default the one Encoder writes (format_version_for). Does not
// validate; the encoder validates first.
void append_definition_payload(const StreamDefinition& def, std::vector<std::uint8_t>& out);
void append_definition_payload(const StreamDefinition& def, std::vector<std::uint8_t>& out,
                               std::uint8_t version);

// Parses and validates a channel-definition payload of format `version` (the packet's version
// byte): BadDefinition (malformed, trailing bytes, data size fields that disagree, a name index
// outside the table), UnsupportedCompression or LimitExceeded. Reads only `payload`; every count
// is checked against the bytes left before anything is allocated. `version` 0 (unknown, for
// callers that kept only the payload): the layout of versions 1 and 2, and when the payload is
// not one, version 3's. A payload valid in both layouts is read as version 1's, so callers
// that have the packet's version byte pass it.
Result<StreamDefinition> parse_definition_payload(std::span<const std::uint8_t> payload,
                                                  const Limits& limits = {},
                                                  std::uint8_t version = 0);

// Version 3's frozen table of joint names (FORMAT.md 4.2): a definition names a channel by its
// index. Static storage; never changes (a new name would be a new format version).
std::span<const std::string_view> definition_name_table();

}  // namespace hanim::codec
