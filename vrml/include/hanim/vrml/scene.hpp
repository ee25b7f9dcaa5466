// The parsed form of a VRML97 world: node types, nodes, prototypes, routes.
//
// Ownership: a Scene owns every Node, NodeType and ProtoDecl made while parsing its file, and the
// Scenes of the files it loaded (Inline worlds, EXTERNPROTO implementations). All pointers between
// them are non-owning and stay valid for the Scene's lifetime; a Scene is not copyable.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/vrml/types.hpp"

namespace hanim::vrml {

class Scene;
struct ProtoDecl;

// What a node can stand for, for the node-type rules of SFNode/MFNode fields (clause 4.6.5,
// 6.x "children" etc.). A field accepts a node whose categories intersect its `accepts`.
namespace category {
inline constexpr std::uint32_t kChildren = 1u << 0;  // grouping, sensors, lights, ... (4.6.5)
inline constexpr std::uint32_t kGeometry = 1u << 1;
inline constexpr std::uint32_t kAppearance = 1u << 2;
inline constexpr std::uint32_t kMaterial = 1u << 3;
inline constexpr std::uint32_t kTexture = 1u << 4;
inline constexpr std::uint32_t kTextureTransform = 1u << 5;
inline constexpr std::uint32_t kCoordinate = 1u << 6;
inline constexpr std::uint32_t kColor = 1u << 7;
inline constexpr std::uint32_t kNormal = 1u << 8;
inline constexpr std::uint32_t kTextureCoordinate = 1u << 9;
inline constexpr std::uint32_t kFontStyle = 1u << 10;
inline constexpr std::uint32_t kSoundSource = 1u << 11;  // AudioClip, MovieTexture
inline constexpr std::uint32_t kAny = 0xffffffffu;       // PROTO/Script fields: any node
}  // namespace category

enum class NodeKind : std::uint8_t { Builtin, Proto, ExternProto, Script };

// One member of a node interface.
struct FieldDecl {
  std::string name;
  FieldType type = FieldType::SFBool;
  AccessType access = AccessType::Field;
  Value default_value;                     // meaningful for Field and ExposedField
  std::uint32_t accepts = category::kAny;  // SFNode/MFNode only: categories allowed
};

// The result of looking up a member name, with the event aliases of an exposedField
// ("set_x" is its eventIn, "x_changed" its eventOut).
struct FieldRef {
  int index = -1;  // -1: not found
  enum class Role : std::uint8_t { Value, EventIn, EventOut } role = Role::Value;
  explicit operator bool() const { return index >= 0; }
};

class NodeType {
 public:
  std::string name;
  NodeKind kind = NodeKind::Builtin;
  std::uint32_t categories = 0;  // for a PROTO: those of the first node of its body
  std::vector<FieldDecl> fields;
  const ProtoDecl* proto = nullptr;  // Proto and ExternProto kinds

  [[nodiscard]] FieldRef find(std::string_view member) const;
  [[nodiscard]] int find_exact(std::string_view member) const;  // by declared name only; -1 if none
};

// A field value given explicitly in the file.
struct FieldEntry {
  std::uint16_t index = 0;  // into type->fields
  Value value;
};

// `member IS protoMember` inside a PROTO body.
struct IsBinding {
  std::uint16_t field = 0;        // into the node's type->fields
  std::uint16_t proto_field = 0;  // into the enclosing ProtoDecl's type.fields
};

class Node {
 public:
  const NodeType* type = nullptr;  // Script nodes point to their own extended interface
  std::string def_name;            // empty if not DEFed
  std::uint32_t line = 0, column = 0;
  std::vector<FieldEntry> fields;  // explicit values, in file order
  std::vector<IsBinding> is;       // only inside PROTO bodies
  Scene* inline_scene = nullptr;   // Inline nodes: the world loaded from url, if any

  // The explicit value of a field, or its default; nullptr for an unknown name or an event.
  [[nodiscard]] const Value* get(std::string_view field_name) const;
  [[nodiscard]] const Value* get(int field_index) const;
  // The explicit value only, or nullptr.
  [[nodiscard]] const FieldEntry* explicit_field(int field_index) const;
  // Sets (or replaces) an explicit value.
  void set(int field_index, Value value);
};

struct Route {
  Node* from = nullptr;
  Node* to = nullptr;
  std::uint16_t from_field = 0, to_field = 0;  // into the nodes' type->fields
  std::string from_member, to_member;          // as written (e.g. "set_rotation")
  std::uint32_t line = 0, column = 0;
};

// A top-level or body statement, in file order, so the writer can reproduce it.
struct Statement {
  enum class Kind : std::uint8_t { Node, Proto, Route } kind = Kind::Node;
  Node* node = nullptr;        // Kind::Node (a node or USE at top level)
  bool is_use = false;         // Kind::Node: written as USE node->def_name
  ProtoDecl* proto = nullptr;  // Kind::Proto
  std::size_t route = 0;       // Kind::Route: index into the owning routes vector
};

struct ProtoDecl {
  NodeType type;                  // the interface; type.proto == this
  std::vector<Statement> body;    // PROTO: body statements (nodes, nested protos, routes)
  std::vector<Route> routes;      // routes of the body
  std::vector<std::string> urls;  // EXTERNPROTO: the url list
  const ProtoDecl* implementation = nullptr;  // EXTERNPROTO: the loaded PROTO, if any
  std::uint32_t line = 0, column = 0;

  bool is_extern() const { return type.kind == NodeKind::ExternProto; }
  // The first node of the body (defines the type); nullptr for an unresolved EXTERNPROTO.
  [[nodiscard]] const Node* first_node() const;
};

class Scene {
 public:
  Scene() = default;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  std::string url;                    // the file this scene was read from
  std::string header_comment;         // text after "#VRML V2.0 utf8" on the first line
  std::vector<Statement> statements;  // top level, in file order
  std::vector<Route> routes;          // top-level routes (Statement::route indexes these)

  // Root nodes (top-level node statements, USE included), in order.
  [[nodiscard]] std::vector<Node*> roots() const;
  // Top-level PROTO and EXTERNPROTO declarations, in order.
  [[nodiscard]] std::vector<const ProtoDecl*> protos() const;
  // Every node reachable from the roots through SFNode/MFNode values, each once (shared nodes
  // are not counted twice), in depth-first order. Excludes PROTO bodies and Inline worlds.
  [[nodiscard]] std::vector<const Node*> reachable_nodes() const;

  // Makers used by the parser; the Scene keeps ownership.
  [[nodiscard]] Node* new_node(const NodeType* type);
  [[nodiscard]] ProtoDecl* new_proto();
  [[nodiscard]] NodeType* new_type();
  [[nodiscard]] Scene* new_subscene();

  std::size_t nodes_made() const { return nodes_.size(); }
  // Every node made while parsing this file (PROTO bodies and defaults included), in file order.
  const std::deque<Node>& all_nodes() const { return nodes_; }
  std::size_t use_count = 0;  // USE statements in this file
  const std::vector<std::unique_ptr<Scene>>& subscenes() const { return subscenes_; }

 private:
  std::deque<Node> nodes_;
  std::deque<ProtoDecl> protos_;
  std::deque<NodeType> types_;
  std::vector<std::unique_ptr<Scene>> subscenes_;
};

}  // namespace hanim::vrml
