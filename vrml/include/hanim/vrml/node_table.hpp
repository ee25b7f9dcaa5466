// The 54 standard VRML97 node types, written once as data (ISO/IEC 14772-1:1997, clause 6).
// Defaults are the spec's VRML text, parsed by the library's own field parser when the runtime
// NodeTypes are built, so the table reads like the spec and cannot drift from the parser.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "hanim/vrml/scene.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::vrml {

struct FieldSpec {
  AccessType access;
  FieldType type;
  std::string_view name;
  std::string_view default_text;           // VRML text of the default; empty for eventIn/eventOut
  std::uint32_t accepts = category::kAny;  // SFNode/MFNode: the categories allowed
};

struct NodeSpec {
  std::string_view name;
  std::uint32_t categories;  // what the node can stand for (category::k...)
  std::span<const FieldSpec> fields;
};

// The table itself, in the spec's alphabetical order.
[[nodiscard]] std::span<const NodeSpec> vrml97_node_specs();

// The runtime node types built from the table (once, thread-safe); nullptr for an unknown name.
[[nodiscard]] const NodeType* builtin_node_type(std::string_view name);
[[nodiscard]] std::span<const NodeType* const> builtin_node_types();

}  // namespace hanim::vrml
