#include "hanim/codec/errors.hpp"

namespace hanim::codec {

namespace {
// One row per code: the stable identifier and the fixed message text.
constexpr core::CodeText<ErrorCode> kRows[] = {
    {ErrorCode::Ok, "ok", "no error"},
    {ErrorCode::SkippedBytes, "skipped-bytes", "bytes skipped looking for a packet"},
    {ErrorCode::Truncated, "truncated", "stream ended inside a packet"},
    {ErrorCode::HeaderCrcMismatch, "header-crc-mismatch", "packet header check failed"},
    {ErrorCode::PayloadCrcMismatch, "payload-crc-mismatch", "payload check failed"},
    {ErrorCode::PacketTooLarge, "packet-too-large", "packet length over the limit"},
    {ErrorCode::UnsupportedVersion, "unsupported-version", "unsupported stream format version"},
    {ErrorCode::BadHeader, "bad-header", "reserved header bytes are not zero"},
    {ErrorCode::UnknownPacketType, "unknown-packet-type", "unknown packet type skipped"},
    {ErrorCode::BadDefinition, "bad-definition", "malformed channel definition"},
    {ErrorCode::UnsupportedCompression, "unsupported-compression",
     "unsupported compression identifier"},
    {ErrorCode::LimitExceeded, "limit-exceeded", "channel definition over the limits"},
    {ErrorCode::NoDefinition, "no-definition", "data packet before any channel definition"},
    {ErrorCode::DefinitionMismatch, "definition-mismatch",
     "data packet for another channel definition"},
    {ErrorCode::LengthMismatch, "length-mismatch",
     "data packet length does not match the channel definition"},
    {ErrorCode::BadBlock, "bad-block", "malformed data block"},
    {ErrorCode::OutOfOrder, "out-of-order", "block older than one already decoded"},
    {ErrorCode::BlocksMissing, "blocks-missing", "frames missing before this block"},
    {ErrorCode::InvalidFrame, "invalid-frame", "frame has the wrong size or a non-finite value"},
    {ErrorCode::InvalidArgument, "invalid-argument", "invalid argument"},
    {ErrorCode::CharacterOutOfRange, "character-out-of-range",
     "character id not below the definition's character count"},
    {ErrorCode::UnknownCharacter, "unknown-character", "block for a character the stream lacks"},
    {ErrorCode::MissingCharacterDefinition, "missing-character-definition",
     "block for a character without a definition"},
    {ErrorCode::DuplicateCharacter, "duplicate-character",
     "character defined or sent twice under one id"},
    {ErrorCode::InconsistentCharacter, "inconsistent-character",
     "character definition disagrees with the other characters"},
};

constexpr core::CodeTable kCodes(kRows);
static_assert(kCodes.distinct(), "a code, name or text twice in the codec table");
}  // namespace

std::string_view message_text(ErrorCode code) {
  return kCodes.text(code);
}

std::string_view code_name(ErrorCode code) {
  return kCodes.name(code);
}

Severity severity(ErrorCode code) {
  return code == ErrorCode::UnknownPacketType || code == ErrorCode::BlocksMissing
             ? Severity::Warning
             : Severity::Error;
}

}  // namespace hanim::codec
