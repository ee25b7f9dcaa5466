// What a served (or packed) stream offers: its representations and how to fetch them, as the
// JSON manifest both `hanim serve` and `hanim pack` write and the client reads. Also the packet
// index of an encoded stream, which the server paces by. Pure data and text; no I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hanim::stream {

// One representation: the same motion coded one way.
struct Representation {
  std::string id;            // URL path segment: [a-z0-9-]{1,32}, unique within the manifest
  std::string mode;          // codec mode name ("raw", "paper30", "keyed", ...)
  std::string target;        // keyed only: "tolerance_mm=10" or "rate=600", else empty
  double bytes_per_s = 0;    // measured: every packet of the stream over its duration
  double max_error_mm = -1;  // measured against the source (hanim eval's position max); -1
                             // when unknown (a .hms input has no source)
  std::uint32_t frames_per_block = 0;
  double block_seconds = 0;    // frames_per_block / frame_rate
  double frame_rate = 0;       // frames per second
  std::uint32_t channels = 0;  // channel count of its definition (all characters' together)
  std::string compression;  // summary of the channel table, e.g. "polar8-nodes-cubic x15"
  std::uint64_t bytes = 0;  // the whole stream
  std::uint32_t blocks = 0;
  std::string url;  // relative to the manifest's URL (a path segment or file name)
  // Block addressing (docs/FORMAT.md "Streaming over HTTP"), empty when the server offers only
  // the long response at `url`: the channel definition's URL, and a template for block SEQ's
  // (SEQ counted from the stream's first block; "{seq}" stands for it), both relative.
  std::string definition_url = {},
              block_url = {};  // (initialised: older aggregate lists stay whole)
  // Live streams: the newest block produced when the manifest was made, and the oldest the
  // server still holds (-1: none yet / not live).
  std::int64_t live_edge = -1, oldest_block = -1;
  // Characters (humanoids) the stream moves: 1, or a scene's count (format version 5); written
  // only when more than 1. (Last: older aggregate lists stay whole.)
  std::uint32_t characters = 1;
};

struct Manifest {
  std::string name;
  bool live = false;              // live: no end, starts near the newest block
  double duration_s = 0;          // stored streams: blocks x block seconds; 0 for live
  std::uint32_t lead_blocks = 2;  // how far ahead of real time the server sends
  std::string skeleton_url;       // relative; empty when the server has no skeleton
  std::vector<Representation> representations;
};

// The manifest as JSON: one object, keys as in the structs above, then a newline. Numbers are
// written the same whatever the C locale (shortest text that reads back as the same double;
// a non-finite number as 0).
[[nodiscard]] std::string manifest_to_json(const Manifest& m);

// Why a manifest was refused (a closed set; the message says where).
enum class ManifestErrorCode : std::uint8_t {
  TooLarge = 1,  // over kMaxManifestBytes
  Syntax,        // not JSON: the message has the line, column and what was expected there
  TooDeep,       // nested deeper than kMaxManifestDepth
  NotAnObject,   // the document is not a JSON object
  MissingKey,    // no "representations", or a representation without a (non-empty) "url"
  WrongType,     // a known key holds the wrong JSON type (the message names the key)
  OutOfRange,    // a number no double holds (1e400)
};
struct ManifestError {
  ManifestErrorCode code = ManifestErrorCode::Syntax;
  std::string message;  // one line, e.g. "representations[0].channels: expected a number, got
                        // a string"
};
// The code's stable identifier ("syntax", used in tests and docs/ERRORS.md) and its fixed text
// ("not JSON"); "unknown" / "unknown diagnostic" for a value outside the enum.
[[nodiscard]] std::string_view code_name(ManifestErrorCode code);
[[nodiscard]] std::string_view message_text(ManifestErrorCode code);
inline constexpr std::size_t kMaxManifestBytes = std::size_t{1} << 20;
inline constexpr int kMaxManifestDepth = 32;

// Parses what manifest_to_json writes. Other keys are ignored; a known key that is missing or
// null keeps the struct's default; counts are clamped to their fields' ranges. nullopt with
// `error` set on anything else (see ManifestErrorCode). Reads numbers the same whatever the C
// locale. Never throws.
[[nodiscard]] std::optional<Manifest> parse_manifest(std::string_view json, ManifestError& error);
// The same without the reason.
[[nodiscard]] std::optional<Manifest> parse_manifest(std::string_view json);

// A packet of an encoded stream, as the server slices it. In a stream of several characters
// (format version 5), the definitions in a row are one slice: every character's.
struct PacketRef {
  std::size_t offset = 0, size = 0;
  bool definition = false;
  std::uint64_t first_frame = 0;  // data packets: the block timestamp
  std::uint32_t frame_count = 0;  // data packets
};

// The packets of a well-formed stream in order (their headers must parse; CRCs are not checked
// again). Stops at the first malformed header: `complete` tells whether all bytes were covered.
struct PacketIndex {
  std::vector<PacketRef> packets;
  bool complete = false;
};
[[nodiscard]] PacketIndex index_packets(std::span<const std::uint8_t> bytes);

// True for a name fit for a URL path segment: 1..64 bytes of [A-Za-z0-9_.-], not "." or "..".
[[nodiscard]] bool safe_name(std::string_view name);
// A file stem as a stream name: unsafe bytes become '_' (empty when nothing is left).
[[nodiscard]] std::string stream_name_from_path(std::string_view path);

}  // namespace hanim::stream
