// The VRML97 parser (classic encoding, ISO/IEC 14772-1:1997).
//
// It never throws across this API, never aborts and never prints: it returns a Scene (possibly
// partial) and the diagnostics. Input is read through a Resolver, gzip-compressed input is
// detected by its magic bytes and inflated as it is read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "hanim/vrml/diagnostics.hpp"
#include "hanim/vrml/resolver.hpp"
#include "hanim/vrml/scene.hpp"

namespace hanim::vrml {

// Bounds a hostile file cannot exceed; each breach is an error diagnostic naming the limit.
struct Limits {
  std::uint32_t max_nesting_depth = 512;          // nested nodes, values and PROTO bodies
  std::uint64_t max_nodes = 20'000'000;           // nodes made in one world, Inlines included
  std::uint64_t max_string_bytes = 16u << 20;     // one SFString
  std::uint64_t max_array_elements = 256u << 20;  // one MF value (floats, ints, ... counted singly)
  std::uint32_t max_inline_depth = 16;            // Inline / EXTERNPROTO files within files
  std::uint64_t max_input_bytes = 2ull << 30;     // all (decompressed) bytes read, all files
  std::uint32_t max_diagnostics = 1000;           // more are dropped, with one LimitDiagnostics
  // The world's memory as the parser charges it: every node (its object and field list), every
  // array element and string byte, Inlines included. An estimate (allocator overhead is not
  // seen) that bounds what any input can make the parser hold, whatever its shape.
  std::uint64_t max_memory_bytes = 4ull << 30;
};

struct ParseOptions {
  Resolver resolver;  // empty: a FileResolver rooted at the world's directory
  Limits limits;
  bool load_inlines = true;       // parse the worlds Inline nodes name
  bool load_externprotos = true;  // parse EXTERNPROTO implementations
};

struct [[nodiscard]] ParseResult {
  std::unique_ptr<Scene> scene;  // never null; partial when there were errors
  std::vector<Diagnostic> diagnostics;
  std::uint64_t bytes_read = 0;  // decompressed bytes of the world itself (not Inlines)
  [[nodiscard]] bool ok() const { return !has_errors(diagnostics); }
};

// Reads the world at `path` through options.resolver.
[[nodiscard]] ParseResult parse_file(std::string_view path, const ParseOptions& options = {});
// Parses `text` as the world named `name` (used in diagnostics and to resolve relative URLs).
[[nodiscard]] ParseResult parse_string(std::string_view text, std::string_view name,
                         const ParseOptions& options = {});
// Parses the field value `text` (e.g. "0 0 1 1.57") of the given type, as used for the node
// table's defaults. Node values are not allowed here. Returns false if `text` is not one value.
[[nodiscard]] bool parse_field_value(FieldType type, std::string_view text, Value& out);

}  // namespace hanim::vrml
