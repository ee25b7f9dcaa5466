#include "hanim/vrml/writer.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include "hanim/core/charconv.hpp"
#include "hanim/vrml/node_table.hpp"

namespace hanim::vrml {

namespace {

std::size_t builtin_script_fields() {
  static const std::size_t n = builtin_node_type("Script")->fields.size();
  return n;
}

template <typename T>
void append_number(std::string& out, T v) {
  char buf[64];
  std::to_chars_result r;
  if constexpr (std::is_floating_point_v<T>)
    r = core::to_chars(buf, buf + sizeof buf, v);  // emscripten's libc++ has no float to_chars
  else
    r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_string(std::string& out, const std::string& s) {
  out += '"';
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  out += '"';
}

class Writer {
 public:
  explicit Writer(const WriteOptions& o) : opt_(o) {}

  std::string run(const Scene& scene) {
    out_ = "#VRML V2.0 utf8";
    if (!scene.header_comment.empty()) out_ += ' ' + scene.header_comment;
    out_ += "\n\n";
    statements(scene.statements, scene.routes, 0);
    return std::move(out_);
  }

 private:
  void pad(int level) {
    if (level > 0 && opt_.indent > 0)
      out_.append(static_cast<std::size_t>(level) * static_cast<std::size_t>(opt_.indent), ' ');
  }

  void statements(const std::vector<Statement>& list, const std::vector<Route>& routes, int level) {
    // Each file and PROTO body is its own DEF scope.
    auto saved = std::move(written_);
    written_.clear();
    for (const auto& s : list) {
      pad(level);
      switch (s.kind) {
        case Statement::Kind::Node:
          node(s.node, level);
          break;
        case Statement::Kind::Proto:
          proto(*s.proto, level);
          break;
        case Statement::Kind::Route:
          route(routes[s.route]);
          break;
      }
      out_ += '\n';
    }
    written_ = std::move(saved);
  }

  void route(const Route& r) {
    out_ += "ROUTE " + r.from->def_name + '.' + r.from_member + " TO " + r.to->def_name + '.' +
            r.to_member;
  }

  void interface_member(const FieldDecl& f, int level, bool with_default) {
    pad(level);
    out_ += access_type_name(f.access);
    out_ += ' ';
    out_ += field_type_name(f.type);
    out_ += ' ' + f.name;
    if (with_default && (f.access == AccessType::Field || f.access == AccessType::ExposedField)) {
      out_ += ' ';
      // A default sees the enclosing scope's names, but its own DEFs stay inside it.
      auto saved = written_;
      value(f.default_value, level + 1);
      written_ = std::move(saved);
    }
    out_ += '\n';
  }

  void proto(const ProtoDecl& p, int level) {
    out_ += p.is_extern() ? "EXTERNPROTO " : "PROTO ";
    out_ += p.type.name + " [\n";
    for (const auto& f : p.type.fields) interface_member(f, level + 1, !p.is_extern());
    pad(level);
    out_ += ']';
    if (p.is_extern()) {
      out_ += " [";
      for (const auto& u : p.urls) {
        out_ += ' ';
        append_string(out_, u);
      }
      out_ += " ]";
      return;
    }
    out_ += " {\n";
    const ProtoDecl* saved = current_proto_;
    current_proto_ = &p;
    statements(p.body, p.routes, level + 1);
    current_proto_ = saved;
    pad(level);
    out_ += '}';
  }

  void node(const Node* n, int level) {
    if (!n) {
      out_ += "NULL";
      return;
    }
    if (!n->def_name.empty()) {
      if (written_.count(n)) {
        out_ += "USE " + n->def_name;
        return;
      }
      out_ += "DEF " + n->def_name + ' ';
    }
    written_.insert(n);
    const NodeType* t = n->type;
    bool script = t->kind == NodeKind::Script;
    out_ += t->name;
    out_ += " {";
    bool any = false;
    auto line = [&] {
      if (!any) out_ += '\n';
      any = true;
      pad(level + 1);
    };
    if (script) {
      for (std::size_t i = builtin_script_fields(); i < t->fields.size(); ++i) {
        const FieldDecl& f = t->fields[i];
        line();
        out_ += access_type_name(f.access);
        out_ += ' ';
        out_ += field_type_name(f.type);
        out_ += ' ' + f.name;
        if (const IsBinding* b = find_is(n, i)) {
          out_ += " IS " + proto_member_name(b);
        } else if (f.access == AccessType::Field || f.access == AccessType::ExposedField) {
          out_ += ' ';
          const FieldEntry* e = n->explicit_field(static_cast<int>(i));
          value(e ? e->value : f.default_value, level + 2);
        }
        out_ += '\n';
      }
    }
    for (const auto& f : n->fields) {
      if (script && f.index >= builtin_script_fields()) continue;
      line();
      out_ += t->fields[f.index].name + ' ';
      value(f.value, level + 2);
      out_ += '\n';
    }
    for (const auto& b : n->is) {
      if (script && b.field >= builtin_script_fields()) continue;
      line();
      out_ += t->fields[b.field].name + " IS " + proto_member_name(&b);
      out_ += '\n';
    }
    if (any) pad(level);
    out_ += '}';
  }

  static const IsBinding* find_is(const Node* n, std::size_t field) {
    for (const auto& b : n->is)
      if (b.field == field) return &b;
    return nullptr;
  }

  std::string proto_member_name(const IsBinding* b) const {
    return current_proto_ ? current_proto_->type.fields[b->proto_field].name
                          : std::to_string(b->proto_field);
  }

  template <typename T, typename F>
  void list(const std::vector<T>& v, int level, F each, int per_line) {
    if (v.size() == 1) {
      each(v[0]);
      return;
    }
    out_ += '[';
    // per_line <= 0: never wrap (and no division by zero below).
    bool wrap = per_line > 0 && v.size() > static_cast<std::size_t>(per_line);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (wrap && i % static_cast<std::size_t>(per_line) == 0) {
        out_ += '\n';
        pad(level);
      } else {
        out_ += ' ';
      }
      each(v[i]);
      if (i + 1 < v.size()) out_ += ',';
    }
    if (wrap) {
      out_ += '\n';
      pad(level - 1);
    } else {
      out_ += ' ';
    }
    out_ += ']';
  }

  void floats(const float* f, int n) {
    for (int i = 0; i < n; ++i) {
      if (i) out_ += ' ';
      append_number(out_, f[i]);
    }
  }

  void value(const Value& v, int level) {
    // 0 never wraps; the bound keeps per * 2 from overflowing.
    const int per = std::clamp(opt_.values_per_line, 0, std::numeric_limits<int>::max() / 2);
    switch (type_of(v)) {
      case FieldType::SFBool:
        out_ += std::get<bool>(v) ? "TRUE" : "FALSE";
        break;
      case FieldType::SFColor:
        floats(&std::get<Color>(v).r, 3);
        break;
      case FieldType::SFFloat:
        append_number(out_, std::get<float>(v));
        break;
      case FieldType::SFImage: {
        const Image& img = std::get<Image>(v);
        append_number(out_, img.width);
        out_ += ' ';
        append_number(out_, img.height);
        out_ += ' ';
        append_number(out_, img.components);
        for (std::uint32_t p : img.pixels) {
          char buf[16];
          std::snprintf(buf, sizeof buf, " 0x%X", p);
          out_ += buf;
        }
        break;
      }
      case FieldType::SFInt32:
        append_number(out_, std::get<std::int32_t>(v));
        break;
      case FieldType::SFNode:
        node(std::get<Node*>(v), level - 1);
        break;
      case FieldType::SFRotation:
        floats(&std::get<Rotation>(v).x, 4);
        break;
      case FieldType::SFString:
        append_string(out_, std::get<std::string>(v));
        break;
      case FieldType::SFTime:
        append_number(out_, std::get<double>(v));
        break;
      case FieldType::SFVec2f:
        floats(&std::get<Vec2f>(v).x, 2);
        break;
      case FieldType::SFVec3f:
        floats(&std::get<Vec3f>(v).x, 3);
        break;
      case FieldType::MFColor:
        list(
            std::get<std::vector<Color>>(v), level, [&](const Color& c) { floats(&c.r, 3); }, per);
        break;
      case FieldType::MFFloat:
        list(
            std::get<std::vector<float>>(v), level, [&](float f) { append_number(out_, f); },
            per * 2);
        break;
      case FieldType::MFInt32:
        list(
            std::get<std::vector<std::int32_t>>(v), level,
            [&](std::int32_t i) { append_number(out_, i); }, per * 2);
        break;
      case FieldType::MFNode: {
        const auto& nodes = std::get<std::vector<Node*>>(v);
        out_ += '[';
        for (const Node* n : nodes) {
          out_ += '\n';
          pad(level);
          node(n, level);
        }
        out_ += nodes.empty() ? "]" : "\n";
        if (!nodes.empty()) {
          pad(level - 1);
          out_ += ']';
        }
        break;
      }
      case FieldType::MFRotation:
        list(
            std::get<std::vector<Rotation>>(v), level, [&](const Rotation& r) { floats(&r.x, 4); },
            per);
        break;
      case FieldType::MFString:
        list(
            std::get<std::vector<std::string>>(v), level,
            [&](const std::string& s) { append_string(out_, s); }, per);
        break;
      case FieldType::MFTime:
        list(
            std::get<std::vector<double>>(v), level, [&](double d) { append_number(out_, d); },
            per);
        break;
      case FieldType::MFVec2f:
        list(
            std::get<std::vector<Vec2f>>(v), level, [&](const Vec2f& p) { floats(&p.x, 2); }, per);
        break;
      case FieldType::MFVec3f:
        list(
            std::get<std::vector<Vec3f>>(v), level, [&](const Vec3f& p) { floats(&p.x, 3); }, per);
        break;
    }
  }

  const ProtoDecl* current_proto_ = nullptr;  // whose body is being written (for IS names)
  const WriteOptions& opt_;
  std::string out_;
  std::unordered_set<const Node*> written_;
};

// ---- comparison ----
class Comparer {
 public:
  std::string scenes(const Scene& a, const Scene& b) {
    statements(a.statements, a.routes, b.statements, b.routes, "world");
    return diff_;
  }

 private:
  bool fail(const std::string& what) {
    if (diff_.empty()) diff_ = what;
    return false;
  }

  bool statements(const std::vector<Statement>& a, const std::vector<Route>& ra,
                  const std::vector<Statement>& b, const std::vector<Route>& rb,
                  const std::string& where) {
    if (a.size() != b.size())
      return fail(where + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
                  " statements");
    for (std::size_t i = 0; i < a.size(); ++i) {
      std::string w = where + " statement " + std::to_string(i + 1);
      if (a[i].kind != b[i].kind) return fail(w + ": different kinds");
      switch (a[i].kind) {
        case Statement::Kind::Node:
          if (!nodes(a[i].node, b[i].node, w)) return false;
          break;
        case Statement::Kind::Proto:
          if (!protos(*a[i].proto, *b[i].proto, w)) return false;
          break;
        case Statement::Kind::Route: {
          const Route& x = ra[a[i].route];
          const Route& y = rb[b[i].route];
          if (x.from_member != y.from_member || x.to_member != y.to_member ||
              !same_node(x.from, y.from) || !same_node(x.to, y.to))
            return fail(w + ": ROUTE " + x.from->def_name + "." + x.from_member + " differs");
          break;
        }
      }
    }
    return true;
  }

  bool same_node(const Node* a, const Node* b) {
    auto it = map_.find(a);
    return it != map_.end() ? it->second == b : a && b && a->def_name == b->def_name;
  }

  bool decls(const NodeType& a, const NodeType& b, const std::string& where, bool defaults) {
    if (a.fields.size() != b.fields.size()) return fail(where + ": interface sizes differ");
    for (std::size_t i = 0; i < a.fields.size(); ++i) {
      const FieldDecl& x = a.fields[i];
      const FieldDecl& y = b.fields[i];
      if (x.name != y.name || x.type != y.type || x.access != y.access)
        return fail(where + ": interface member " + x.name + " differs");
      if (defaults && !values(x.default_value, y.default_value, where + " default " + x.name))
        return false;
    }
    return true;
  }

  bool protos(const ProtoDecl& a, const ProtoDecl& b, const std::string& where) {
    std::string w = where + " PROTO " + a.type.name;
    if (a.type.name != b.type.name || a.type.kind != b.type.kind) return fail(w + ": differs");
    if (!decls(a.type, b.type, w, !a.is_extern())) return false;
    if (a.urls != b.urls) return fail(w + ": urls differ");
    return statements(a.body, a.routes, b.body, b.routes, w);
  }

  bool nodes(const Node* a, const Node* b, const std::string& where) {
    if (!a || !b) return (a == b) || fail(where + ": NULL vs node");
    auto it = map_.find(a);
    if (it != map_.end())
      return it->second == b || fail(where + ": sharing differs at " + a->def_name);
    map_[a] = b;
    std::string w = where + " > " + a->type->name;
    if (a->type->name != b->type->name) return fail(w + ": type " + b->type->name);
    if (a->def_name != b->def_name) return fail(w + ": DEF " + a->def_name + " vs " + b->def_name);
    if (a->type->kind == NodeKind::Script && !decls(*a->type, *b->type, w, false)) return false;
    if (a->fields.size() != b->fields.size())
      return fail(w + ": " + std::to_string(a->fields.size()) + " vs " +
                  std::to_string(b->fields.size()) + " fields");
    for (const auto& f : a->fields) {
      const FieldEntry* g = b->explicit_field(f.index);
      if (!g) return fail(w + ": field " + a->type->fields[f.index].name + " missing");
      if (!values(f.value, g->value, w + "." + a->type->fields[f.index].name)) return false;
    }
    if (a->is.size() != b->is.size()) return fail(w + ": IS bindings differ");
    for (std::size_t i = 0; i < a->is.size(); ++i) {
      bool found = false;
      for (const auto& y : b->is)
        found = found || (y.field == a->is[i].field && y.proto_field == a->is[i].proto_field);
      if (!found) return fail(w + ": IS binding differs");
    }
    return true;
  }

  bool values(const Value& a, const Value& b, const std::string& where) {
    if (a.index() != b.index()) return fail(where + ": types differ");
    if (const auto* n = std::get_if<Node*>(&a)) return nodes(*n, std::get<Node*>(b), where);
    if (const auto* m = std::get_if<std::vector<Node*>>(&a)) {
      const auto& o = std::get<std::vector<Node*>>(b);
      if (m->size() != o.size()) return fail(where + ": node counts differ");
      for (std::size_t i = 0; i < m->size(); ++i)
        if (!nodes((*m)[i], o[i], where + "[" + std::to_string(i) + "]")) return false;
      return true;
    }
    return a == b || fail(where + ": values differ");
  }

  std::unordered_map<const Node*, const Node*> map_;
  std::string diff_;
};

}  // namespace

std::string write_vrml(const Scene& scene, const WriteOptions& options) {
  return Writer(options).run(scene);
}

std::string scene_difference(const Scene& a, const Scene& b) {
  return Comparer().scenes(a, b);
}

}  // namespace hanim::vrml
