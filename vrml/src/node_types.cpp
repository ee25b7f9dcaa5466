// Runtime NodeTypes built once from the declarative table (node_table.cpp).
#include <mutex>
#include <unordered_map>

#include "hanim/vrml/node_table.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::vrml {

namespace {
struct Builtins {
  std::deque<NodeType> types;
  std::vector<const NodeType*> list;
  std::unordered_map<std::string_view, const NodeType*> by_name;
};

const Builtins& builtins() {
  static const Builtins* b = [] {
    auto* out = new Builtins;  // lives for the program: node types are referenced from scenes
    for (const NodeSpec& spec : vrml97_node_specs()) {
      NodeType& t = out->types.emplace_back();
      t.name = std::string(spec.name);
      t.kind = NodeKind::Builtin;
      t.categories = spec.categories;
      for (const FieldSpec& f : spec.fields) {
        FieldDecl d;
        d.name = std::string(f.name);
        d.type = f.type;
        d.access = f.access;
        d.accepts = f.accepts;
        d.default_value = make_value(f.type);
        // A default that does not parse is a table defect; the node-table test reports it. The
        // type's neutral value stands in for it meanwhile.
        if (!f.default_text.empty() && !parse_field_value(f.type, f.default_text, d.default_value))
          d.default_value = make_value(f.type);
        t.fields.push_back(std::move(d));
      }
      out->list.push_back(&t);
      out->by_name.emplace(t.name, &t);
    }
    return out;
  }();
  return *b;
}
}  // namespace

const NodeType* builtin_node_type(std::string_view name) {
  const auto& b = builtins();
  auto it = b.by_name.find(name);
  return it == b.by_name.end() ? nullptr : it->second;
}

std::span<const NodeType* const> builtin_node_types() {
  return builtins().list;
}

}  // namespace hanim::vrml
