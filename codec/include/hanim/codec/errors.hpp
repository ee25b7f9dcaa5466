// Error codes of the motion stream codec: a closed set, each with a stable name and fixed message
// text (looked up through hanim::core's table, as every library's), and the Result type every
// fallible call returns. Nothing in hanim::codec throws or aborts on bad input; it returns one of
// these codes.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

#include "hanim/core/diagnostics.hpp"

namespace hanim::codec {

using core::Severity;

// Append only; the numeric values are stable (tests and callers' logs use them).
enum class ErrorCode : std::uint16_t {
  Ok = 0,
  // Framing: the bytes cannot be trusted, so the decoder scans for the next magic tag.
  SkippedBytes = 1,    // bytes that do not start a packet were skipped looking for the magic
  Truncated,           // the stream ended inside a packet
  HeaderCrcMismatch,   // the header check failed: a damaged header (or a false magic)
  PayloadCrcMismatch,  // the packet check failed: a damaged or cut-short payload
  PacketTooLarge,      // a payload length over the decoder's limit
  // Intact packets that cannot be used: skipped whole.
  UnsupportedVersion = 20,  // a format version outside kOldestFormatVersion..kFormatVersion
  BadHeader,                // reserved header bytes that are not zero
  UnknownPacketType,        // a packet type this version does not define (warning)
  BadDefinition,            // a malformed channel definition (counts, names, ids, types, sizes)
  UnsupportedCompression,   // a compression identifier this library does not implement
  LimitExceeded,            // a definition over the limits (channels, frames, block size)
  NoDefinition,             // a data packet before any channel definition
  DefinitionMismatch,       // a data packet for another definition than the one in force
  LengthMismatch,           // a data packet whose length is not what its definition implies
  BadBlock,                 // a malformed data block (frame count, non-finite float)
  OutOfOrder,               // a block older than one already decoded (reordered, duplicated)
  BlocksMissing,            // a gap in the block timestamps (warning; the block is kept)
  // Caller errors of the encoder and helpers.
  InvalidFrame = 40,  // a frame with the wrong number of values or a non-finite value
  InvalidArgument,    // an argument outside what the function accepts (see its comment)
  // Several characters in one stream (format version 5). Each costs only the definition or the
  // block it is about: the other characters keep decoding.
  CharacterOutOfRange = 50,    // a definition whose character id is not below its count
  UnknownCharacter,            // a block for a character id at or over the count in force
  MissingCharacterDefinition,  // a block for a character whose definition has not arrived
  DuplicateCharacter,     // two blocks of one character in a packet, or a changed definition that
                          // kept its definition id
  InconsistentCharacter,  // a definition whose count, rate or block length differ from the
                          // other characters' in force
};

// The fixed message text of a code, e.g. "payload check failed".
[[nodiscard]] std::string_view message_text(ErrorCode code);
// The code's stable identifier, e.g. "payload-crc-mismatch".
[[nodiscard]] std::string_view code_name(ErrorCode code);
// Warning for UnknownPacketType and BlocksMissing, Error otherwise (Ok included).
[[nodiscard]] Severity severity(ErrorCode code);

// A value or an error code. Holds a value exactly when ok(); value() on an error is a caller bug
// (checked by std::optional's own precondition, not reported).
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit so `return value;` works
  // An error result. Ok is not an error; passing it (a caller bug) gives InvalidArgument, so an
  // empty Result never claims success.
  Result(ErrorCode error) : error_(error == ErrorCode::Ok ? ErrorCode::InvalidArgument : error) {}

  [[nodiscard]] bool ok() const { return value_.has_value(); }
  [[nodiscard]] explicit operator bool() const { return ok(); }
  [[nodiscard]] ErrorCode error() const { return error_; }

  [[nodiscard]] const T& value() const& { return *value_; }
  [[nodiscard]] T& value() & { return *value_; }
  [[nodiscard]] T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  T& operator*() & { return *value_; }
  const T* operator->() const { return &*value_; }
  T* operator->() { return &*value_; }

 private:
  std::optional<T> value_;
  ErrorCode error_ = ErrorCode::Ok;
};

}  // namespace hanim::codec
