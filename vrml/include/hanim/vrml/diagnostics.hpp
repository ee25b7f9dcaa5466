// Diagnostics of the VRML97 parser: a closed set of codes, each with fixed message text. The
// machinery (Severity, Diagnostic, format, has_errors) is hanim::core's, shared by all libraries.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "hanim/core/diagnostics.hpp"

namespace hanim::vrml {

using core::Severity;

// Every diagnostic the vrml library can report. Append only; the numeric values are stable
// (they appear in JSON output and tests).
enum class ErrorCode : std::uint16_t {
  // Input and header
  FileNotFound = 1,     // the file or URL could not be read
  AccessDenied,         // the resolver refused a path outside the allowed directories
  NetworkDisabled,      // a network URL while network access is off
  BadHeader,            // not "#VRML V2.0 utf8"
  UnsupportedVersion,   // "#VRML V1.0 ascii", "#X3D ..."
  GzipError,            // a gzip stream that does not inflate
  InvalidUtf8,          // bytes that are not UTF-8 in a string (warning; kept as bytes)
  HeaderSpacing,        // "#VRML  V2.0 utf8": the header's words, other spacing (warning; read)
  ByteOrderMark,        // a UTF-8 byte-order mark before the header (warning; skipped)
  NotRegularFile,       // the resolver refused a FIFO, device, socket or directory
  UrlControlCharacter,  // a URL with a control character (0x00-0x1F, 0x7F), raw or %-encoded
  // Lexical
  UnexpectedCharacter = 20,
  UnterminatedString,
  BadNumber,
  UnexpectedEndOfFile,
  // Syntax
  ExpectedToken = 40,  // a specific token was expected ("{", "]", an identifier, ...)
  UnknownNodeType,
  UnknownField,
  BadFieldValue,     // a value that does not match the field's type
  DuplicateField,    // the same field given twice in one node (warning; last wins)
  FieldNotSettable,  // a value given for an eventIn or eventOut
  ReservedKeyword,   // a keyword used as a name
  X3dStatement,      // IMPORT, EXPORT, PROFILE, COMPONENT, META, UNIT: X3D, not VRML97
  // Names and prototypes
  UndefinedUse = 60,        // USE of a name not DEFined in this scope
  DuplicateProto,           // PROTO/EXTERNPROTO of a name already declared (warning)
  DuplicateInterfaceField,  // an error; a Script member repeated identically is a warning
  IsOutsideProto,           // IS in a node that is not inside a PROTO body
  IsUnknownField,           // IS names a field the PROTO does not declare
  IsTypeMismatch,           // IS connects members of different types
  IsAccessMismatch,         // IS connects incompatible access types (clause 4.8.3 table)
  EmptyProtoBody,           // PROTO body without a node
  ExternProtoUnresolved,    // no URL of an EXTERNPROTO could be loaded (warning)
  ExternProtoMismatch,      // a declared member the implementation lacks (name, type, access):
                            // a warning at the member, left unconnected; the rest resolves
  NodeTypeMismatch,         // a node where the field's rules do not allow it (e.g. Box as children)
  // Routes
  RouteUnknownNode = 80,
  RouteUnknownField,
  RouteNotEventOut,  // the source member is not an eventOut or exposedField
  RouteNotEventIn,   // the destination member is not an eventIn or exposedField
  RouteTypeMismatch,
  RouteInNodeList,  // a ROUTE among the nodes of an MFNode value [ ... ] (warning; taken as if
                    // written after the statement holding the list)
  // Inline
  InlineUnresolved = 100,  // no URL of an Inline could be loaded (warning)
  InlineCycle,
  // Limits
  LimitNestingDepth = 120,
  LimitNodeCount,
  LimitStringSize,
  LimitArraySize,
  LimitInlineDepth,
  LimitInputSize,    // total (decompressed) input bytes
  LimitDiagnostics,  // too many diagnostics; the rest are dropped
  LimitMemory,       // the world's memory budget (Limits::max_memory_bytes)
  // Script
  ScriptInterface = 140,  // a Script interface declaration that is not valid
};

// The fixed message text of a code, e.g. "unknown node type".
[[nodiscard]] std::string_view message_text(ErrorCode code);
// The code's stable identifier, e.g. "unknown-node-type".
[[nodiscard]] std::string_view code_name(ErrorCode code);

// severity, code, file (as given to the parser or the resolved URL), line and column (1-based;
// 0 when there is no position, e.g. file not found), message (message_text(code), then ": " and
// the detail when there is one).
using Diagnostic = core::Diagnostic<ErrorCode>;

// format(d): "file:line:col: error: message" (parts of the position left out when not known);
// has_errors(ds): whether any is an error.
using core::format;
// Not a using-declaration: a plain function also takes a braced list (has_errors({d})).
[[nodiscard]] inline bool has_errors(const std::vector<Diagnostic>& diagnostics) {
  return core::has_errors(diagnostics);
}

}  // namespace hanim::vrml
