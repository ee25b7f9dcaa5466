#include "hanim/vrml/diagnostics.hpp"

namespace hanim::vrml {

namespace {
// One row per code: the stable identifier and the fixed message text.
constexpr core::CodeText<ErrorCode> kRows[] = {
    {ErrorCode::FileNotFound, "file-not-found", "cannot read file"},
    {ErrorCode::AccessDenied, "access-denied", "path is outside the allowed directories"},
    {ErrorCode::NetworkDisabled, "network-disabled", "network URLs are not followed"},
    {ErrorCode::BadHeader, "bad-header", "missing or malformed '#VRML V2.0 utf8' header"},
    {ErrorCode::UnsupportedVersion, "unsupported-version", "unsupported VRML/X3D version"},
    {ErrorCode::GzipError, "gzip-error", "corrupt gzip data"},
    {ErrorCode::InvalidUtf8, "invalid-utf8", "string is not valid UTF-8"},
    {ErrorCode::HeaderSpacing, "header-spacing",
     "header words not separated by exactly one space as in '#VRML V2.0 utf8'; read anyway"},
    {ErrorCode::ByteOrderMark, "byte-order-mark",
     "UTF-8 byte-order mark before the header; skipped"},
    {ErrorCode::NotRegularFile, "not-regular-file", "not a regular file"},
    {ErrorCode::UrlControlCharacter, "url-control-character", "URL contains a control character"},
    {ErrorCode::UnexpectedCharacter, "unexpected-character", "unexpected character"},
    {ErrorCode::UnterminatedString, "unterminated-string", "unterminated string"},
    {ErrorCode::BadNumber, "bad-number", "malformed number"},
    {ErrorCode::UnexpectedEndOfFile, "unexpected-eof", "unexpected end of file"},
    {ErrorCode::ExpectedToken, "expected-token", "expected"},
    {ErrorCode::UnknownNodeType, "unknown-node-type", "unknown node type"},
    {ErrorCode::UnknownField, "unknown-field", "unknown field"},
    {ErrorCode::BadFieldValue, "bad-field-value", "bad value for field"},
    {ErrorCode::DuplicateField, "duplicate-field", "field given more than once"},
    {ErrorCode::FieldNotSettable, "field-not-settable", "an event cannot be given a value"},
    {ErrorCode::ReservedKeyword, "reserved-keyword", "keyword used as a name"},
    {ErrorCode::X3dStatement, "x3d-statement", "X3D statement, not VRML97; its line is skipped"},
    {ErrorCode::UndefinedUse, "undefined-use", "USE of a name not defined in this scope"},
    {ErrorCode::DuplicateProto, "duplicate-proto", "prototype declared again"},
    {ErrorCode::DuplicateInterfaceField, "duplicate-interface-field",
     "interface member declared twice"},
    {ErrorCode::IsOutsideProto, "is-outside-proto", "IS outside a PROTO body"},
    {ErrorCode::IsUnknownField, "is-unknown-field", "IS names a member the PROTO does not declare"},
    {ErrorCode::IsTypeMismatch, "is-type-mismatch", "IS connects members of different types"},
    {ErrorCode::IsAccessMismatch, "is-access-mismatch",
     "IS connects members of incompatible access types"},
    {ErrorCode::EmptyProtoBody, "empty-proto-body", "PROTO body has no node"},
    {ErrorCode::ExternProtoUnresolved, "externproto-unresolved",
     "EXTERNPROTO implementation not loaded; using its declared interface"},
    {ErrorCode::ExternProtoMismatch, "externproto-mismatch",
     "EXTERNPROTO interface does not match its implementation"},
    {ErrorCode::NodeTypeMismatch, "node-type-mismatch", "node not allowed in this field"},
    {ErrorCode::RouteUnknownNode, "route-unknown-node", "ROUTE names an undefined node"},
    {ErrorCode::RouteUnknownField, "route-unknown-field", "ROUTE names an unknown member"},
    {ErrorCode::RouteNotEventOut, "route-not-eventout", "ROUTE source is not an eventOut"},
    {ErrorCode::RouteNotEventIn, "route-not-eventin", "ROUTE destination is not an eventIn"},
    {ErrorCode::RouteTypeMismatch, "route-type-mismatch", "ROUTE connects different types"},
    {ErrorCode::RouteInNodeList, "route-in-node-list",
     "ROUTE inside a node list, where VRML97 allows only nodes; run as if after its statement"},
    {ErrorCode::InlineUnresolved, "inline-unresolved", "Inline world not loaded"},
    {ErrorCode::InlineCycle, "inline-cycle", "file includes itself"},
    {ErrorCode::LimitNestingDepth, "limit-nesting-depth", "nesting too deep"},
    {ErrorCode::LimitNodeCount, "limit-node-count", "too many nodes"},
    {ErrorCode::LimitStringSize, "limit-string-size", "string too long"},
    {ErrorCode::LimitArraySize, "limit-array-size", "array too long"},
    {ErrorCode::LimitInlineDepth, "limit-inline-depth", "files nested too deep"},
    {ErrorCode::LimitInputSize, "limit-input-size", "input too large"},
    {ErrorCode::LimitDiagnostics, "limit-diagnostics",
     "too many diagnostics; the rest are dropped"},
    {ErrorCode::LimitMemory, "limit-memory", "world over its memory budget"},
    {ErrorCode::ScriptInterface, "script-interface", "bad Script interface declaration"},
};

constexpr core::CodeTable kCodes(kRows);
static_assert(kCodes.distinct(), "a code, name or text twice in the vrml table");
}  // namespace

std::string_view message_text(ErrorCode code) {
  return kCodes.text(code);
}

std::string_view code_name(ErrorCode code) {
  return kCodes.name(code);
}

}  // namespace hanim::vrml
