// Recursive-descent parser for the VRML97 classic encoding (annex A grammar).
// Values are parsed by their declared type straight from the lexer window, so the large MF
// arrays of real worlds never pass through a token object or a temporary string.
#include "hanim/vrml/parser.hpp"

#include <algorithm>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "hanim/vrml/node_table.hpp"
#include "input.hpp"
#include "lexer.hpp"

namespace hanim::vrml {

namespace {

using detail::Lexer;

struct StringHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>{}(s); }
};
template <typename T>
using NameMap = std::unordered_map<std::string, T, StringHash, std::equal_to<>>;

bool is_keyword(std::string_view s) {
  static constexpr std::string_view kWords[] = {
      "DEF", "EXTERNPROTO", "FALSE", "IS",      "NULL",     "PROTO",        "ROUTE",
      "TO",  "TRUE",        "USE",   "eventIn", "eventOut", "exposedField", "field"};
  for (auto w : kWords)
    if (w == s) return true;
  return false;
}

// Statements of X3D's classic encoding (ISO/IEC 19776-2) that VRML97 does not have.
bool is_x3d_statement(std::string_view s) {
  return s == "IMPORT" || s == "EXPORT" || s == "PROFILE" || s == "COMPONENT" || s == "META" ||
         s == "UNIT";
}

// The member of `t` that `decl` names again through an exposedField's implicit events (clause
// 4.7): exposedField zzz is also eventIn set_zzz and eventOut zzz_changed, so an interface with
// zzz and set_zzz (or zzz_changed) gives one name two members. Only members from `first` on are
// looked at: a Script's own url is not, as worlds declare e.g. an eventOut url_changed (to route
// to an ImageTexture) and mean their own member, which is what the name finds. Empty when there
// is none.
std::string implicit_name_clash(const NodeType& t, const FieldDecl& decl, std::size_t first = 0) {
  const auto declared = [&](std::string_view n) {
    const int i = t.find_exact(n);
    return i >= 0 && static_cast<std::size_t>(i) >= first ? i : -1;
  };
  constexpr std::string_view kSet = "set_", kChanged = "_changed";
  const std::string_view name = decl.name;
  if (decl.access == AccessType::ExposedField) {
    for (const std::string& other :
         {std::string(kSet) + decl.name, decl.name + std::string(kChanged)})
      if (declared(other) >= 0)
        return other + " (the implicit event of exposedField " + decl.name + ")";
    return {};
  }
  std::string_view base;
  if (name.starts_with(kSet))
    base = name.substr(kSet.size());
  else if (name.ends_with(kChanged))
    base = name.substr(0, name.size() - kChanged.size());
  else
    return {};
  const int i = declared(base);
  if (i >= 0 && t.fields[static_cast<std::size_t>(i)].access == AccessType::ExposedField)
    return decl.name + " (the implicit event of exposedField " + std::string(base) + ")";
  return {};
}

// A character as a diagnostic shows it: quoted, or as its byte value when it does not print (a
// raw NUL would cut the printed line short, other control bytes garble it).
std::string shown_char(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u > 0x20 && u < 0x7f) return std::string("'") + c + "'";
  constexpr char kHex[] = "0123456789ABCDEF";
  return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 15];
}

// The VRML97 name of a field X3D renamed (Switch's choice and LOD's level are X3D's children),
// for a member name of a built-in node that VRML97 does not have; empty otherwise.
std::string_view x3d_renamed_field(const NodeType& t, std::string_view member) {
  if (t.kind != NodeKind::Builtin || member != "children") return {};
  if (t.name == "Switch") return "choice";
  if (t.name == "LOD") return "level";
  return {};
}

// State shared by every file of one parse: the world, its Inlines and EXTERNPROTO files.
struct Context {
  Context(const ParseOptions& o, Resolver r, std::vector<Diagnostic>& d)
      : options(o), resolver(std::move(r)), diagnostics(d) {}
  const ParseOptions& options;
  Resolver resolver;
  std::vector<Diagnostic>& diagnostics;
  std::uint64_t nodes = 0;
  std::uint64_t bytes = 0;
  std::vector<std::string> file_stack;  // files being parsed, for cycles
  NameMap<Scene*> loaded;               // EXTERNPROTO files already parsed
  bool diagnostics_full = false;
  bool node_limit_hit = false;
  std::uint64_t memory = 0;  // bytes charged (Limits::max_memory_bytes)
  bool memory_limit_hit = false, memory_reported = false;
  // Charges `n` bytes; false (and from then on) once the budget is spent.
  bool charge(std::uint64_t n) {
    memory += n;
    if (memory > options.limits.max_memory_bytes) memory_limit_hit = true;
    return !memory_limit_hit;
  }

  void report(Severity s, ErrorCode code, std::string_view file, std::uint32_t line,
              std::uint32_t column, std::string_view detail) {
    if (diagnostics_full) return;
    if (diagnostics.size() >= options.limits.max_diagnostics) {
      diagnostics_full = true;
      diagnostics.push_back(Diagnostic{Severity::Error, ErrorCode::LimitDiagnostics,
                                       std::string(file), line, column,
                                       std::string(message_text(ErrorCode::LimitDiagnostics))});
      return;
    }
    Diagnostic d{s, code, std::string(file), line, column, std::string(message_text(code))};
    if (!detail.empty()) {
      d.message += ": ";
      d.message += detail;
    }
    diagnostics.push_back(std::move(d));
  }
};

// A naming scope: the file, a PROTO body, or one PROTO interface default value.
struct Scope {
  NameMap<Node*> defs;
  NameMap<ProtoDecl*> protos;
  Scope* outer = nullptr;      // for PROTO names only: bodies see earlier outer PROTOs
  ProtoDecl* proto = nullptr;  // the PROTO whose body this is (for IS)
  // A PROTO interface default may USE names of the enclosing scope (Castle's proto_nodes.wrl
  // relies on it), never names DEFed in another default.
  const Scope* outer_defs = nullptr;
  Node* find_def(std::string_view name) const {
    for (const Scope* s = this; s; s = s->outer_defs) {
      auto it = s->defs.find(name);
      if (it != s->defs.end()) return it->second;
    }
    return nullptr;
  }
  ProtoDecl* find_proto(std::string_view name) const {
    for (const Scope* s = this; s; s = s->outer) {
      auto it = s->protos.find(name);
      if (it != s->protos.end()) return it->second;
    }
    return nullptr;
  }
};

class FileParser {
 public:
  FileParser(Context& ctx, Scene& scene, InputStream* input, std::string file, int file_depth,
             std::size_t chunk = Lexer::kChunk)
      : ctx_(ctx),
        scene_(scene),
        lex_(input, &ctx.bytes, ctx.options.limits.max_input_bytes, chunk),
        file_(std::move(file)),
        file_depth_(file_depth) {}

  // Parses the whole file into scene_. `is_world`: the header is required (else a warning).
  void parse_file(bool is_world) {
    first_diagnostic_ = ctx_.diagnostics.size();
    if (!check_header(is_world)) return;
    Scope top;
    scope_ = &top;
    parse_statements(scene_.statements, scene_.routes, /*in_body=*/false);
    finish_input();
  }

  // For the node table: one value of a non-node type, nothing else.
  bool parse_lone_value(FieldType type, Value& out) {
    Scope top;
    scope_ = &top;
    lex_.skip_space();
    if (!parse_value(type, category::kAny, out, "default")) return false;
    lex_.skip_space();
    return lex_.at_end() && errors_ == 0;
  }

 private:
  // ---- diagnostics ----
  void error(ErrorCode code, std::string_view detail = {}) {
    at(Severity::Error, code, lex_.line(), lex_.column(), detail);
  }
  void warning(ErrorCode code, std::string_view detail = {}) {
    at(Severity::Warning, code, lex_.line(), lex_.column(), detail);
  }
  void at(Severity s, ErrorCode code, std::uint32_t line, std::uint32_t col,
          std::string_view detail) {
    if (s == Severity::Error) ++errors_;
    ctx_.report(s, code, file_, line, col, detail);
  }

  // Reported once per parse: the budget is shared by the world and its Inlines.
  void memory_exceeded(std::uint32_t line, std::uint32_t col) {
    if (ctx_.memory_reported) return;
    ctx_.memory_reported = true;
    at(Severity::Error, ErrorCode::LimitMemory, line, col,
       std::to_string(ctx_.options.limits.max_memory_bytes) + " bytes");
  }

  void finish_input() {
    if (lex_.input_too_large())
      error(ErrorCode::LimitInputSize,
            std::to_string(ctx_.options.limits.max_input_bytes) + " bytes");
    else if (gzip_ && gzip_->failed())
      report_gzip_failure();
    else if (lex_.input_failed())
      error(ErrorCode::FileNotFound, "read failed");
  }

  // A gzip stream fails where inflating stops or, for damage that still inflates, only at the
  // member's CRC check at its end: the text read before may be garbled, and its diagnostics are
  // noise. So the gzip error goes first, once, and the file's other diagnostics are left out.
  void report_gzip_failure() {
    auto& ds = ctx_.diagnostics;
    std::size_t first = std::min(first_diagnostic_, ds.size());
    std::size_t dropped = 0;
    auto keep = std::stable_partition(ds.begin() + static_cast<std::ptrdiff_t>(first), ds.end(),
                                      [&](const Diagnostic& d) { return d.file != file_; });
    dropped = static_cast<std::size_t>(ds.end() - keep);
    ds.erase(keep, ds.end());
    if (dropped) ctx_.diagnostics_full = false;  // the room they took is free again
    std::string detail =
        gzip_->error() + ", at line " + std::to_string(lex_.line()) + " of the inflated text";
    if (dropped)
      detail += "; " + std::to_string(dropped) +
                " diagnostic(s) of that text left out: it cannot be trusted";
    ++errors_;
    ctx_.report(Severity::Error, ErrorCode::GzipError, file_, lex_.line(), lex_.column(), detail);
    // report() appends; the gzip error belongs before everything else of this file.
    std::rotate(ds.begin() + static_cast<std::ptrdiff_t>(first), ds.end() - 1, ds.end());
  }

 public:
  const detail::GzipStream* gzip_ = nullptr;
  std::uint64_t bytes_read() const { return lex_.bytes_read(); }

 private:
  bool check_header(bool is_world) {
    std::string line = lex_.peek_first_line();
    std::string_view l = line;
    // Some editors (Notepad) write one; the header follows it, so the world is read.
    if (l.starts_with("\xEF\xBB\xBF")) {
      l.remove_prefix(3);
      at(Severity::Warning, ErrorCode::ByteOrderMark, 1, 1, {});
    }
    constexpr std::string_view kHeader = "#VRML V2.0 utf8";
    if (l.starts_with(kHeader) &&
        (l.size() == kHeader.size() || l[kHeader.size()] == ' ' || l[kHeader.size()] == '\t')) {
      accept_header(l.substr(kHeader.size()));
      return true;
    }
    // Clause 4.2.1 asks for exactly one space between the words. The same words spaced
    // otherwise leave no doubt about what the file is, so it is read, with a warning (view3dscene
    // refuses such a file: "unrecognized signature").
    if (std::string_view rest; spaced_header(l, rest)) {
      at(Severity::Warning, ErrorCode::HeaderSpacing, 1, 1, std::string(l.substr(0, 40)));
      accept_header(rest);
      return true;
    }
    std::string shown(l.substr(0, 40));
    if (l.starts_with("#X3D")) {
      at(Severity::Error, ErrorCode::UnsupportedVersion, 1, 1,
         shown + " (an X3D file, not VRML97; nothing of it is read)");
      finish_input();
      return false;
    }
    if (l.starts_with("#VRML")) {
      at(Severity::Error, ErrorCode::UnsupportedVersion, 1, 1, shown);
      finish_input();
      return false;
    }
    if (line.empty() && lex_.at_end()) {
      at(is_world ? Severity::Error : Severity::Warning, ErrorCode::BadHeader, 1, 1, "empty file");
      finish_input();
      return false;
    }
    // Inline targets without a header are common in multi-file robot models; read them anyway.
    at(is_world ? Severity::Error : Severity::Warning, ErrorCode::BadHeader, 1, 1, shown);
    if (is_world) {
      finish_input();
      return false;
    }
    return true;
  }

  // Keeps the header's comment and moves past the header line.
  void accept_header(std::string_view rest) {
    while (!rest.empty() && (rest.front() == ' ' || rest.front() == '\t')) rest.remove_prefix(1);
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.remove_suffix(1);
    scene_.header_comment = std::string(rest);
    lex_.skip_line();
  }

  // "#VRML", "V2.0", "utf8" separated by runs of spaces and tabs, then the end or a blank;
  // `rest` gets what follows the third word.
  static bool spaced_header(std::string_view l, std::string_view& rest) {
    auto blanks = [&] {
      std::size_t n = 0;
      while (n < l.size() && (l[n] == ' ' || l[n] == '\t')) ++n;
      l.remove_prefix(n);
      return n;
    };
    for (std::string_view word : {"#VRML", "V2.0", "utf8"}) {
      if (word != "#VRML" && blanks() == 0) return false;
      if (!l.starts_with(word)) return false;
      l.remove_prefix(word.size());
    }
    if (!l.empty() && l.front() != ' ' && l.front() != '\t') return false;
    rest = l;
    return true;
  }

  // ---- statements ----
  // Statements until the end of input (top level) or a '}' (PROTO body, not consumed).
  void parse_statements(std::vector<Statement>& out, std::vector<Route>& routes, bool in_body) {
    auto* saved_out = out_;
    auto* saved_routes = routes_;
    out_ = &out;
    routes_ = &routes;
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) {
        if (in_body) error(ErrorCode::UnexpectedEndOfFile, "'}' to close the PROTO body");
        break;
      }
      char c = lex_.peek();
      if (c == '}') {
        if (in_body) break;
        error(ErrorCode::UnexpectedCharacter, "'}'");
        lex_.advance();
        continue;
      }
      parse_statement(in_body);
      if (ctx_.node_limit_hit) break;
    }
    out_ = saved_out;
    routes_ = saved_routes;
  }

  // At the top level nodes must be children nodes; a PROTO body may hold any node (its first
  // node gives the PROTO its type, e.g. a Material).
  void parse_statement(bool in_body) {
    std::uint32_t line = lex_.line(), col = lex_.column();
    std::string_view word = lex_.identifier();
    if (word.empty()) {
      error(ErrorCode::UnexpectedCharacter, shown_char(lex_.peek()));
      lex_.skip_token();
      return;
    }
    if (word == "PROTO") {
      if (ProtoDecl* p = parse_proto(line, col)) out_->push_back(proto_statement(p));
      return;
    }
    if (word == "EXTERNPROTO") {
      if (ProtoDecl* p = parse_externproto(line, col)) out_->push_back(proto_statement(p));
      return;
    }
    if (word == "ROUTE") {
      parse_route(line, col);
      flush_routes();
      return;
    }
    if (is_x3d_statement(word) && !scope_->find_proto(word)) {
      // One error naming the statement, not one per token of it read as nodes. The statements
      // are one line each in X3D's classic encoding.
      at(Severity::Error, ErrorCode::X3dStatement, line, col, std::string(word));
      lex_.skip_rest_of_line();
      return;
    }
    bool is_use = word == "USE";
    Node* n = parse_node_statement(word, line, col, in_body ? category::kAny : category::kChildren,
                                   "top-level statement");
    if (n) {
      Statement s;
      s.kind = Statement::Kind::Node;
      s.node = n;
      s.is_use = is_use;
      out_->push_back(s);
    }
    flush_routes();
  }

  static Statement proto_statement(ProtoDecl* p) {
    Statement s;
    s.kind = Statement::Kind::Proto;
    s.proto = p;
    return s;
  }

  // ROUTEs met inside node bodies go after the statement that holds them.
  void flush_routes() {
    for (auto& r : pending_routes_) {
      routes_->push_back(std::move(r));
      Statement s;
      s.kind = Statement::Kind::Route;
      s.route = routes_->size() - 1;
      out_->push_back(s);
    }
    pending_routes_.clear();
  }

  // `word` is the first identifier, already read: DEF, USE or a node type name.
  Node* parse_node_statement(std::string_view word, std::uint32_t line, std::uint32_t col,
                             std::uint32_t accepts, std::string_view where) {
    if (word == "USE") {
      lex_.skip_space();
      std::string_view name = lex_.identifier();
      if (name.empty()) {
        error(ErrorCode::ExpectedToken, "a name after USE");
        return nullptr;
      }
      ++scene_.use_count;
      Node* found = scope_->find_def(name);
      if (!found) {
        at(Severity::Error, ErrorCode::UndefinedUse, line, col, std::string(name));
        return nullptr;
      }
      check_accepts(found->type, accepts, where, line, col);
      return found;
    }
    std::string def_name;
    if (word == "DEF") {
      lex_.skip_space();
      std::uint32_t name_line = lex_.line(), name_col = lex_.column();
      std::string_view name = lex_.identifier();
      if (name.empty()) {
        error(ErrorCode::ExpectedToken, "a name after DEF");
        return nullptr;
      }
      if (is_keyword(name))
        at(Severity::Error, ErrorCode::ReservedKeyword, name_line, name_col, std::string(name));
      def_name = std::string(name);
      lex_.skip_space();
      line = lex_.line();
      col = lex_.column();
      word = lex_.identifier();
      if (word.empty()) {
        error(ErrorCode::ExpectedToken, "a node type after DEF " + def_name);
        return nullptr;
      }
    }
    return parse_node(word, std::move(def_name), line, col, accepts, where);
  }

  void check_accepts(const NodeType* t, std::uint32_t accepts, std::string_view where,
                     std::uint32_t line, std::uint32_t col) {
    if (accepts == category::kAny || !t) return;
    std::uint32_t c = t->categories;
    if (c == category::kAny || (c & accepts)) return;
    at(Severity::Warning, ErrorCode::NodeTypeMismatch, line, col,
       t->name + " in " + std::string(where));
  }

  const NodeType* find_type(std::string_view name) {
    if (ProtoDecl* p = scope_->find_proto(name)) return &p->type;
    return builtin_node_type(name);
  }

  Node* parse_node(std::string_view type_name, std::string def_name, std::uint32_t line,
                   std::uint32_t col, std::uint32_t accepts, std::string_view where) {
    if (is_keyword(type_name)) {
      at(Severity::Error, ErrorCode::ReservedKeyword, line, col, std::string(type_name));
      return nullptr;
    }
    const NodeType* type = find_type(type_name);
    std::string type_copy;
    if (!type) type_copy = std::string(type_name);
    lex_.skip_space();
    if (lex_.peek() != '{') {
      error(ErrorCode::ExpectedToken, "'{' after " + (type ? type->name : type_copy));
      return nullptr;
    }
    if (!type) {
      at(Severity::Error, ErrorCode::UnknownNodeType, line, col, type_copy);
      lex_.skip_balanced();
      return nullptr;
    }
    if (++ctx_.nodes > ctx_.options.limits.max_nodes) {
      if (!ctx_.node_limit_hit)
        at(Severity::Error, ErrorCode::LimitNodeCount, line, col,
           std::to_string(ctx_.options.limits.max_nodes));
      ctx_.node_limit_hit = true;
      lex_.skip_balanced();
      return nullptr;
    }
    // A node object with a few explicit fields (the field values are charged as they are read).
    if (!ctx_.charge(sizeof(Node) + 4 * sizeof(FieldEntry))) {
      memory_exceeded(line, col);
      lex_.skip_balanced();
      return nullptr;
    }
    if (depth_ >= ctx_.options.limits.max_nesting_depth) {
      at(Severity::Error, ErrorCode::LimitNestingDepth, line, col,
         std::to_string(ctx_.options.limits.max_nesting_depth) + " levels");
      lex_.skip_balanced();
      return nullptr;
    }
    check_accepts(type, accepts, where, line, col);
    Node* node = scene_.new_node(type);
    node->line = line;
    node->column = col;
    // Looked up here, not in the constructor: the node table's defaults are parsed by a
    // FileParser while the builtin types are being built.
    static const NodeType* const builtin_script = builtin_node_type("Script");
    static const NodeType* const builtin_inline = builtin_node_type("Inline");
    if (type == builtin_script) {
      NodeType* own = scene_.new_type();
      *own = *type;
      own->kind = NodeKind::Script;
      node->type = own;
    }
    if (!def_name.empty()) {
      node->def_name = def_name;
      // A name DEFed again is legal VRML97: later USEs mean the latest node (clause 4.6.2).
      scope_->defs.insert_or_assign(def_name, node);
    }
    lex_.advance();  // '{'
    ++depth_;
    parse_node_body(node);
    --depth_;
    if (type == builtin_inline && ctx_.options.load_inlines) load_inline(node);
    return node;
  }

  void parse_node_body(Node* node) {
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) {
        error(ErrorCode::UnexpectedEndOfFile, "'}' to close " + node->type->name);
        return;
      }
      char c = lex_.peek();
      if (c == '}') {
        lex_.advance();
        return;
      }
      std::uint32_t line = lex_.line(), col = lex_.column();
      std::string_view word = lex_.identifier();
      if (word.empty()) {
        error(ErrorCode::UnexpectedCharacter, shown_char(c) + " in " + node->type->name);
        if (c == '{' || c == '[')
          lex_.skip_balanced();
        else
          lex_.skip_token();
        continue;
      }
      if (word == "ROUTE") {
        parse_route(line, col);
        continue;
      }
      if (word == "PROTO" || word == "EXTERNPROTO") {
        ProtoDecl* p = word == "PROTO" ? parse_proto(line, col) : parse_externproto(line, col);
        if (p) out_->push_back(proto_statement(p));
        continue;
      }
      if (node->type->kind == NodeKind::Script &&
          (word == "field" || word == "eventIn" || word == "eventOut" || word == "exposedField")) {
        parse_script_declaration(node, word, line, col);
        continue;
      }
      std::string name(word);
      FieldRef ref = node->type->find(name);
      if (!ref) {
        // X3D renamed Switch's choice and LOD's level to children: still an error in VRML97,
        // but the nodes are read into the VRML97 field, so what the file means is drawn.
        const std::string_view vrml97 = x3d_renamed_field(*node->type, name);
        at(Severity::Error, ErrorCode::UnknownField, line, col,
           name + " in " + node->type->name +
               (vrml97.empty() ? std::string()
                               : " (X3D's name for " + std::string(vrml97) + "; read as that)"));
        if (vrml97.empty()) {
          skip_unknown_value(node);
          continue;
        }
        ref = node->type->find(vrml97);
      }
      lex_.skip_space();
      if (peek_keyword("IS")) {
        parse_is(node, ref, name, line, col);
        continue;
      }
      const FieldDecl& decl = node->type->fields[ref.index];
      if (decl.access == AccessType::EventIn || decl.access == AccessType::EventOut ||
          ref.role != FieldRef::Role::Value) {
        at(Severity::Error, ErrorCode::FieldNotSettable, line, col,
           name + " of " + node->type->name);
        skip_unknown_value(node);
        continue;
      }
      Value v;
      if (!parse_value(decl.type, decl.accepts, v, decl.name)) {
        skip_unknown_value(node);
        continue;
      }
      if (node->explicit_field(ref.index))
        at(Severity::Warning, ErrorCode::DuplicateField, line, col, name);
      node->set(ref.index, std::move(v));
    }
  }

  bool peek_keyword(std::string_view kw) {
    // Keywords are whole identifiers; look without consuming unless it matches.
    lex_.skip_space();
    std::size_t mark = lex_.mark();
    std::string_view w = lex_.identifier();
    if (w == kw) return true;
    lex_.reset(mark);
    return false;
  }

  // After a bad or unknown field: skip its value, up to the next field name of `node` or '}'.
  void skip_unknown_value(Node* node) {
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) return;
      char c = lex_.peek();
      if (c == '}') return;
      if (c == '[' || c == '{') {
        lex_.skip_balanced();
        continue;
      }
      if (c == ']') {
        lex_.advance();
        continue;
      }
      std::size_t mark = lex_.mark();
      std::string_view w = lex_.identifier();
      if (w.empty()) {
        lex_.skip_token();
        continue;
      }
      if (node->type->find(w) || w == "ROUTE" || w == "PROTO" || w == "EXTERNPROTO" ||
          (node->type->kind == NodeKind::Script &&
           (w == "field" || w == "eventIn" || w == "eventOut"))) {
        lex_.reset(mark);
        return;
      }
      // A node value of the unknown field: skip its body too.
      lex_.skip_space();
      if (lex_.peek() == '{') lex_.skip_balanced();
    }
  }

  // ---- IS ----
  void parse_is(Node* node, FieldRef ref, const std::string& member, std::uint32_t line,
                std::uint32_t col) {
    lex_.skip_space();
    std::string_view target = lex_.identifier();
    if (target.empty()) {
      error(ErrorCode::ExpectedToken, "a PROTO member after IS");
      return;
    }
    ProtoDecl* proto = scope_->proto;
    if (!proto) {
      at(Severity::Error, ErrorCode::IsOutsideProto, line, col, member);
      return;
    }
    int pi = proto->type.find_exact(target);
    if (pi < 0) {
      at(Severity::Error, ErrorCode::IsUnknownField, line, col, std::string(target));
      return;
    }
    const FieldDecl& inner = node->type->fields[ref.index];
    const FieldDecl& outer = proto->type.fields[pi];
    if (inner.type != outer.type) {
      at(Severity::Error, ErrorCode::IsTypeMismatch, line, col,
         member + " (" + std::string(field_type_name(inner.type)) + ") IS " + outer.name + " (" +
             std::string(field_type_name(outer.type)) + ")");
      return;
    }
    // The node member's effective access: an exposedField named as set_x / x_changed is an event.
    AccessType a = inner.access;
    if (ref.role == FieldRef::Role::EventIn) a = AccessType::EventIn;
    if (ref.role == FieldRef::Role::EventOut) a = AccessType::EventOut;
    bool ok = false;
    switch (outer.access) {  // table 4.4: which node members a PROTO member may be IS'd to
      case AccessType::ExposedField:
        ok = a == AccessType::ExposedField;
        break;
      case AccessType::Field:
        ok = a == AccessType::Field || a == AccessType::ExposedField;
        break;
      case AccessType::EventIn:
        ok = a == AccessType::EventIn || a == AccessType::ExposedField;
        break;
      case AccessType::EventOut:
        ok = a == AccessType::EventOut || a == AccessType::ExposedField;
        break;
    }
    if (!ok) {
      at(Severity::Error, ErrorCode::IsAccessMismatch, line, col,
         std::string(access_type_name(a)) + " " + member + " IS " +
             std::string(access_type_name(outer.access)) + " " + outer.name);
      return;
    }
    node->is.push_back(
        IsBinding{static_cast<std::uint16_t>(ref.index), static_cast<std::uint16_t>(pi)});
  }

  // ---- Script interface ----
  void parse_script_declaration(Node* node, std::string_view kind, std::uint32_t line,
                                std::uint32_t col) {
    AccessType access = kind == "field"      ? AccessType::Field
                        : kind == "eventIn"  ? AccessType::EventIn
                        : kind == "eventOut" ? AccessType::EventOut
                                             : AccessType::ExposedField;
    if (access == AccessType::ExposedField)
      at(Severity::Warning, ErrorCode::ScriptInterface, line, col,
         "exposedField is not allowed in a VRML97 Script");
    FieldDecl decl;
    if (!parse_interface_head(decl, access)) {
      skip_unknown_value(node);
      return;
    }
    auto* own = const_cast<NodeType*>(node->type);
    if (int first = own->find_exact(decl.name); first >= 0) {
      duplicate_script_declaration(node, first, decl, line, col);
      return;
    }
    if (std::string clash =
            implicit_name_clash(*own, decl, builtin_node_type("Script")->fields.size());
        !clash.empty()) {
      at(Severity::Error, ErrorCode::DuplicateInterfaceField, line, col, clash);
      skip_unknown_value(node);
      return;
    }
    own->fields.push_back(decl);
    int index = static_cast<int>(own->fields.size() - 1);
    lex_.skip_space();
    if (peek_keyword("IS")) {
      parse_is(node, FieldRef{index, FieldRef::Role::Value}, own->fields[index].name, line, col);
      own->fields[index].default_value = make_value(decl.type);
      return;
    }
    if (access == AccessType::Field || access == AccessType::ExposedField) {
      Value v;
      if (!parse_value(decl.type, category::kAny, v, decl.name)) {
        own->fields[index].default_value = make_value(decl.type);
        skip_unknown_value(node);
        return;
      }
      // The initial value is the Script's own field value; the declaration keeps the type's.
      own->fields[index].default_value = make_value(decl.type);
      node->set(index, std::move(v));
    }
  }

  // A Script member declared again. The same access, type and initial value (real files repeat
  // a declaration, e.g. when scripts are pasted together) changes nothing: a warning, and the
  // repeat is dropped. Anything else is an error, as the spec allows one declaration per name.
  void duplicate_script_declaration(Node* node, int first, const FieldDecl& decl,
                                    std::uint32_t line, std::uint32_t col) {
    const FieldDecl& had = node->type->fields[static_cast<std::size_t>(first)];
    // Script's own fields (url, directOutput, mustEvaluate) are not declared in the file.
    const bool declared_here =
        static_cast<std::size_t>(first) >= builtin_node_type("Script")->fields.size();
    bool same = declared_here && had.access == decl.access && had.type == decl.type;
    lex_.skip_space();
    if (same && peek_keyword("IS")) same = false;  // a second binding is not a repeat
    if (same && (decl.access == AccessType::Field || decl.access == AccessType::ExposedField)) {
      Value v;
      const Value* given = node->get(first);
      same = parse_value(decl.type, category::kAny, v, decl.name) && given && *given == v &&
             !is_node_type(decl.type);
      if (same) {
        at(Severity::Warning, ErrorCode::DuplicateInterfaceField, line, col,
           decl.name + " (declared again identically; the repeat is ignored)");
        return;
      }
      at(Severity::Error, ErrorCode::DuplicateInterfaceField, line, col,
         decl.name + " (declared again with another type or value)");
      return;
    }
    if (same) {
      at(Severity::Warning, ErrorCode::DuplicateInterfaceField, line, col,
         decl.name + " (declared again identically; the repeat is ignored)");
      return;
    }
    at(Severity::Error, ErrorCode::DuplicateInterfaceField, line, col,
       decl.name + " (declared again with another access, type or binding)");
    skip_unknown_value(node);
  }

  // `type name` of an interface declaration (the access keyword already read).
  bool parse_interface_head(FieldDecl& decl, AccessType access) {
    decl.access = access;
    lex_.skip_space();
    std::string_view tname = lex_.identifier();
    auto t = field_type_from_name(tname);
    if (!t) {
      error(ErrorCode::ExpectedToken, "a field type, not '" + std::string(tname) + "'");
      return false;
    }
    decl.type = *t;
    lex_.skip_space();
    std::string_view name = lex_.identifier();
    if (name.empty()) {
      error(ErrorCode::ExpectedToken, "a member name");
      return false;
    }
    if (is_keyword(name)) error(ErrorCode::ReservedKeyword, std::string(name));
    decl.name = std::string(name);
    decl.accepts = category::kAny;
    decl.default_value = make_value(decl.type);
    return true;
  }

  // ---- PROTO / EXTERNPROTO ----
  ProtoDecl* begin_proto(NodeKind kind, std::uint32_t line, std::uint32_t col) {
    lex_.skip_space();
    std::string_view name = lex_.identifier();
    if (name.empty()) {
      error(ErrorCode::ExpectedToken, "a PROTO name");
      return nullptr;
    }
    if (is_keyword(name)) error(ErrorCode::ReservedKeyword, std::string(name));
    ProtoDecl* p = scene_.new_proto();
    p->type.name = std::string(name);
    p->type.kind = kind;
    p->type.categories = category::kAny;
    p->line = line;
    p->column = col;
    auto [it, fresh] = scope_->protos.try_emplace(p->type.name, p);
    if (!fresh) {
      at(Severity::Warning, ErrorCode::DuplicateProto, line, col, p->type.name);
      it->second = p;
    }
    lex_.skip_space();
    if (lex_.peek() != '[') {
      error(ErrorCode::ExpectedToken, "'[' to open the interface of " + p->type.name);
      return nullptr;
    }
    lex_.advance();
    return p;
  }

  // Interface declarations up to ']' (consumed). `where`, when given, gets each member's line and
  // column, in the order of p->type.fields.
  bool parse_interface(ProtoDecl* p, bool with_defaults,
                       std::vector<std::pair<std::uint32_t, std::uint32_t>>* where = nullptr) {
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) {
        error(ErrorCode::UnexpectedEndOfFile, "']' to close the interface of " + p->type.name);
        return false;
      }
      if (lex_.peek() == ']') {
        lex_.advance();
        return true;
      }
      std::uint32_t line = lex_.line(), col = lex_.column();
      std::string_view kw = lex_.identifier();
      AccessType access;
      if (kw == "field")
        access = AccessType::Field;
      else if (kw == "exposedField")
        access = AccessType::ExposedField;
      else if (kw == "eventIn")
        access = AccessType::EventIn;
      else if (kw == "eventOut")
        access = AccessType::EventOut;
      else {
        error(ErrorCode::ExpectedToken,
              "field, exposedField, eventIn or eventOut in the interface of " + p->type.name);
        if (kw.empty()) lex_.skip_token();
        continue;
      }
      FieldDecl decl;
      if (!parse_interface_head(decl, access)) continue;
      if (with_defaults && (access == AccessType::Field || access == AccessType::ExposedField)) {
        // Each default value is its own DEF scope (nodes in it cannot be USEd elsewhere).
        Scope value_scope;
        value_scope.outer = scope_;
        value_scope.outer_defs = scope_;
        Scope* saved = scope_;
        scope_ = &value_scope;
        Value v;
        bool ok = parse_value(decl.type, category::kAny, v, decl.name);
        scope_ = saved;
        if (ok) decl.default_value = std::move(v);
      }
      if (p->type.find_exact(decl.name) >= 0) {
        at(Severity::Error, ErrorCode::DuplicateInterfaceField, line, col, decl.name);
        continue;
      }
      if (std::string clash = implicit_name_clash(p->type, decl); !clash.empty()) {
        at(Severity::Error, ErrorCode::DuplicateInterfaceField, line, col, clash);
        continue;
      }
      p->type.fields.push_back(std::move(decl));
      if (where) where->emplace_back(line, col);
    }
  }

  ProtoDecl* parse_proto(std::uint32_t line, std::uint32_t col) {
    ProtoDecl* p = begin_proto(NodeKind::Proto, line, col);
    if (!p) return nullptr;
    if (!parse_interface(p, true)) return p;
    lex_.skip_space();
    if (lex_.peek() != '{') {
      error(ErrorCode::ExpectedToken, "'{' to open the body of " + p->type.name);
      return p;
    }
    lex_.advance();
    if (depth_ >= ctx_.options.limits.max_nesting_depth) {
      at(Severity::Error, ErrorCode::LimitNestingDepth, line, col,
         std::to_string(ctx_.options.limits.max_nesting_depth) + " levels");
      lex_.skip_balanced_rest();
      return p;
    }
    Scope body;
    body.outer = scope_;
    body.proto = p;
    Scope* saved = scope_;
    scope_ = &body;
    auto saved_pending = std::move(pending_routes_);
    pending_routes_.clear();
    ++depth_;
    parse_statements(p->body, p->routes, /*in_body=*/true);
    --depth_;
    pending_routes_ = std::move(saved_pending);
    scope_ = saved;
    lex_.skip_space();
    if (lex_.peek() == '}') lex_.advance();
    const Node* first = p->first_node();
    if (!first)
      at(Severity::Error, ErrorCode::EmptyProtoBody, line, col, p->type.name);
    else
      p->type.categories = first->type->categories;
    return p;
  }

  ProtoDecl* parse_externproto(std::uint32_t line, std::uint32_t col) {
    ProtoDecl* p = begin_proto(NodeKind::ExternProto, line, col);
    if (!p) return nullptr;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> where;
    if (!parse_interface(p, false, &where)) return p;
    lex_.skip_space();
    Value urls;
    if (!parse_value(FieldType::MFString, category::kAny, urls, "EXTERNPROTO url")) return p;
    p->urls = std::get<std::vector<std::string>>(urls);
    if (ctx_.options.load_externprotos) resolve_externproto(p, where, line, col);
    if (!p->implementation)
      at(Severity::Warning, ErrorCode::ExternProtoUnresolved, line, col, p->type.name);
    return p;
  }

  // `where`: each declared member's line and column, for the warnings about one.
  void resolve_externproto(ProtoDecl* p,
                           const std::vector<std::pair<std::uint32_t, std::uint32_t>>& where,
                           std::uint32_t line, std::uint32_t col) {
    const auto member_at = [&](std::size_t i) {
      return i < where.size() ? where[i] : std::make_pair(line, col);
    };
    for (const auto& url : p->urls) {
      auto [path, fragment] = split_fragment(url);
      if (path.starts_with("urn:")) {
        if (const NodeType* builtin = builtin_of_urn(path)) {
          bind_to_builtin(p, builtin, member_at, line, col);
          return;
        }
        continue;
      }
      Scene* sub = path.empty() ? &scene_ : load_file(path, line, col);
      if (!sub) continue;
      const ProtoDecl* impl = nullptr;
      for (const ProtoDecl* cand : sub->protos()) {
        if (fragment.empty() || cand->type.name == fragment) {
          impl = cand;
          break;
        }
      }
      if (!impl || impl == p) continue;
      // Clause 4.9.2: the declared interface shall be a subset of the implementation's, by
      // name and type; it does not say what a browser does with a member that is not. Here that
      // (no such name, another type or access) is an error of the member alone: it is reported,
      // left unconnected (instance_field maps only members that match) and keeps the type's
      // default; the rest of the instance is made and its matching members are connected.
      // (view3dscene 4.2.0 warns of the member as well, then drops it, so that an instance's value
      // for it ends its parse of the file.)
      for (std::size_t k = 0; k < p->type.fields.size(); ++k) {
        FieldDecl& f = p->type.fields[k];
        const int i = impl->type.find_exact(f.name);
        const FieldDecl* g = i >= 0 ? &impl->type.fields[std::size_t(i)] : nullptr;
        if (!g || g->type != f.type || g->access != f.access) {
          const auto [l, c] = member_at(k);
          at(Severity::Warning, ErrorCode::ExternProtoMismatch, l, c,
             p->type.name + "." + f.name + " (" + impl->type.name +
                 (g ? " has " + std::string(access_type_name(g->access)) + " " +
                          std::string(field_type_name(g->type)) + " " + g->name
                    : " has no such member") +
                 "; left unconnected)");
          continue;
        }
        f.default_value = g->default_value;
        f.accepts = g->accepts;
      }
      p->implementation = impl;
      p->type.categories = impl->type.categories;
      return;
    }
  }

  // The built-in node a url names as "urn:web3d:vrml97:node:Shape" (or the X3D form
  // "urn:web3d:x3d:node:Shape" for a VRML97 node), as browsers resolve them; nullptr otherwise.
  static const NodeType* builtin_of_urn(std::string_view urn) {
    for (std::string_view prefix : {"urn:web3d:vrml97:node:", "urn:web3d:x3d:node:"})
      if (urn.starts_with(prefix)) return builtin_node_type(urn.substr(prefix.size()));
    return nullptr;
  }

  // An EXTERNPROTO naming a built-in node gets a PROTO of its own making as implementation:
  // `PROTO <Name> [ the declared members ] { <Name> { m IS m ... } }`, the defaults the built-in
  // node's. The renderer and the runtime then need nothing of their own: IS does the rest, and
  // the members not declared keep the built-in defaults. A declared member the node lacks, or of
  // another type, or whose access IS may not bind (clause 4.8.3's table: an exposedField takes
  // any, the others only their own), is an ExternProtoMismatch warning at the member and is left
  // unbound.
  template <class MemberAt>
  void bind_to_builtin(ProtoDecl* p, const NodeType* builtin, const MemberAt& member_at,
                       std::uint32_t line, std::uint32_t col) {
    ProtoDecl* impl = scene_.new_proto();
    impl->type.name = builtin->name;
    impl->type.kind = NodeKind::Proto;
    impl->type.categories = builtin->categories;
    impl->line = line;
    impl->column = col;
    Node* body = scene_.new_node(builtin);
    body->line = line;
    body->column = col;
    for (std::size_t i = 0; i < p->type.fields.size(); ++i) {
      FieldDecl& f = p->type.fields[i];
      // By name or event alias: "set_x" and "x_changed" stand for an exposedField x's events.
      const FieldRef ref = builtin->find(f.name);
      const int b = ref.index;
      const FieldDecl* bf = ref ? &builtin->fields[std::size_t(b)] : nullptr;
      const bool access_ok =
          ref.role == FieldRef::Role::EventIn ? f.access == AccessType::EventIn
          : ref.role == FieldRef::Role::EventOut
              ? f.access == AccessType::EventOut
              : bf && (bf->access == AccessType::ExposedField || bf->access == f.access);
      const bool ok = bf && bf->type == f.type && access_ok;
      if (!ok) {
        const auto [l, c] = member_at(i);
        at(Severity::Warning, ErrorCode::ExternProtoMismatch, l, c,
           p->type.name + "." + f.name + " (" + builtin->name +
               (bf ? " has " + std::string(access_type_name(bf->access)) + " " +
                         std::string(field_type_name(bf->type)) + " " + bf->name
                   : " has no such member") +
               "; left unconnected)");
      } else {
        if (f.access == AccessType::Field || f.access == AccessType::ExposedField)
          f.default_value = bf->default_value;
        f.accepts = bf->accepts;
        body->is.push_back({static_cast<std::uint16_t>(b), static_cast<std::uint16_t>(i)});
      }
      impl->type.fields.push_back(f);
    }
    Statement st;
    st.kind = Statement::Kind::Node;
    st.node = body;
    impl->body.push_back(st);
    p->implementation = impl;
    p->type.categories = builtin->categories;
  }

  // ---- files: Inline and EXTERNPROTO ----
  // Resolves and parses another file, once per parse: Inlines and EXTERNPROTOs naming the same
  // file share its Scene. nullptr on failure, with the reason in *why (the caller reports it).
  Scene* load_file(std::string_view url, std::uint32_t line, std::uint32_t col,
                   std::string* why = nullptr) {
    ResolveResult r = ctx_.resolver(url, file_);
    if (!r.stream) {
      if (why) *why = std::string(code_name(r.error)) + " " + r.detail;
      return nullptr;
    }
    if (auto it = ctx_.loaded.find(r.url); it != ctx_.loaded.end()) return it->second;
    for (const auto& f : ctx_.file_stack) {
      if (f == r.url) {
        at(Severity::Warning, ErrorCode::InlineCycle, line, col, r.url);
        if (why) *why = "cycle";
        return nullptr;
      }
    }
    if (file_depth_ + 1 > static_cast<int>(ctx_.options.limits.max_inline_depth)) {
      at(Severity::Error, ErrorCode::LimitInlineDepth, line, col,
         std::to_string(ctx_.options.limits.max_inline_depth) + " files");
      if (why) *why = "too deep";
      return nullptr;
    }
    Scene* sub = scene_.new_subscene();
    sub->url = r.url;
    ctx_.file_stack.push_back(r.url);
    const detail::GzipStream* gz = nullptr;
    auto stream = detail::open_maybe_gzip(std::move(r.stream), &gz);
    FileParser child(ctx_, *sub, stream.get(), r.url, file_depth_ + 1);
    child.gzip_ = gz;
    child.parse_file(/*is_world=*/false);
    ctx_.file_stack.pop_back();
    ctx_.loaded[r.url] = sub;
    return sub;
  }

  void load_inline(Node* node) {
    const Value* v = node->get("url");
    if (!v) return;
    const auto& urls = std::get<std::vector<std::string>>(*v);
    if (urls.empty()) return;
    std::string tried;
    for (const auto& u : urls) {
      std::string why;
      if (Scene* s = load_file(u, node->line, node->column, &why)) {
        node->inline_scene = s;
        return;
      }
      if (!tried.empty()) tried += "; ";
      tried += u + " (" + why + ")";
    }
    at(Severity::Warning, ErrorCode::InlineUnresolved, node->line, node->column, tried);
  }

  // ---- ROUTE ----
  bool parse_member_ref(std::string& node_name, std::string& member) {
    lex_.skip_space();
    std::string_view n = lex_.identifier();
    if (n.empty()) return false;
    node_name = std::string(n);
    if (lex_.peek() != '.') return false;
    lex_.advance();
    std::string_view m = lex_.identifier();
    if (m.empty()) return false;
    member = std::string(m);
    return true;
  }

  void parse_route(std::uint32_t line, std::uint32_t col) {
    Route r;
    r.line = line;
    r.column = col;
    std::string from_node, to_node;
    if (!parse_member_ref(from_node, r.from_member)) {
      error(ErrorCode::ExpectedToken, "NodeName.eventOutName after ROUTE");
      return;
    }
    if (!peek_keyword("TO")) {
      error(ErrorCode::ExpectedToken, "TO in ROUTE");
      return;
    }
    if (!parse_member_ref(to_node, r.to_member)) {
      error(ErrorCode::ExpectedToken, "NodeName.eventInName after TO");
      return;
    }
    auto from_it = scope_->defs.find(from_node);
    auto to_it = scope_->defs.find(to_node);
    if (from_it == scope_->defs.end() || to_it == scope_->defs.end()) {
      at(Severity::Error, ErrorCode::RouteUnknownNode, line, col,
         from_it == scope_->defs.end() ? from_node : to_node);
      return;
    }
    r.from = from_it->second;
    r.to = to_it->second;
    FieldRef out = r.from->type->find(r.from_member);
    FieldRef in = r.to->type->find(r.to_member);
    if (!out || !in) {
      at(Severity::Error, ErrorCode::RouteUnknownField, line, col,
         !out ? from_node + "." + r.from_member : to_node + "." + r.to_member);
      return;
    }
    const FieldDecl& o = r.from->type->fields[out.index];
    const FieldDecl& i = r.to->type->fields[in.index];
    bool out_ok = (o.access == AccessType::EventOut && out.role == FieldRef::Role::Value) ||
                  (o.access == AccessType::ExposedField && out.role != FieldRef::Role::EventIn);
    bool in_ok = (i.access == AccessType::EventIn && in.role == FieldRef::Role::Value) ||
                 (i.access == AccessType::ExposedField && in.role != FieldRef::Role::EventOut);
    if (!out_ok) {
      at(Severity::Error, ErrorCode::RouteNotEventOut, line, col, from_node + "." + r.from_member);
      return;
    }
    if (!in_ok) {
      at(Severity::Error, ErrorCode::RouteNotEventIn, line, col, to_node + "." + r.to_member);
      return;
    }
    if (o.type != i.type) {
      at(Severity::Error, ErrorCode::RouteTypeMismatch, line, col,
         std::string(field_type_name(o.type)) + " to " + std::string(field_type_name(i.type)));
      return;
    }
    r.from_field = static_cast<std::uint16_t>(out.index);
    r.to_field = static_cast<std::uint16_t>(in.index);
    pending_routes_.push_back(std::move(r));
  }

  // ---- values ----
  bool bad_value(std::string_view field, std::string_view expected) {
    error(ErrorCode::BadFieldValue,
          std::string(field) + " (expected " + std::string(expected) + ")");
    return false;
  }

  bool floats(float* out, int n, std::string_view field, std::string_view what) {
    for (int i = 0; i < n; ++i) {
      lex_.skip_space();
      if (!lex_.read_float(out[i])) return bad_value(field, what);
    }
    return true;
  }

  bool single(FieldType t, Value& out, std::string_view field) {
    switch (t) {
      case FieldType::SFBool: {
        lex_.skip_space();
        std::size_t mark = lex_.mark();
        std::string_view w = lex_.identifier();
        if (w == "TRUE")
          out = true;
        else if (w == "FALSE")
          out = false;
        else {
          lex_.reset(mark);
          return bad_value(field, "TRUE or FALSE");
        }
        return true;
      }
      case FieldType::SFColor: {
        Color c;
        if (!floats(&c.r, 3, field, "3 numbers")) return false;
        out = c;
        return true;
      }
      case FieldType::SFFloat: {
        float f;
        if (!floats(&f, 1, field, "a number")) return false;
        out = f;
        return true;
      }
      case FieldType::SFImage:
        return image(out, field);
      case FieldType::SFInt32: {
        lex_.skip_space();
        std::int32_t i;
        if (!lex_.read_int32(i)) return bad_value(field, "an integer");
        out = i;
        return true;
      }
      case FieldType::SFRotation: {
        Rotation r;
        if (!floats(&r.x, 4, field, "4 numbers")) return false;
        out = r;
        return true;
      }
      case FieldType::SFString: {
        std::string s;
        if (!string(s, field)) return false;
        out = std::move(s);
        return true;
      }
      case FieldType::SFTime: {
        lex_.skip_space();
        double d;
        if (!lex_.read_double(d)) return bad_value(field, "a number");
        out = d;
        return true;
      }
      case FieldType::SFVec2f: {
        Vec2f v;
        if (!floats(&v.x, 2, field, "2 numbers")) return false;
        out = v;
        return true;
      }
      case FieldType::SFVec3f: {
        Vec3f v;
        if (!floats(&v.x, 3, field, "3 numbers")) return false;
        out = v;
        return true;
      }
      default:
        return false;
    }
  }

  bool string(std::string& s, std::string_view field) {
    lex_.skip_space();
    if (lex_.peek() != '"') return bad_value(field, "a string");
    std::uint32_t line = lex_.line(), col = lex_.column();
    if (!lex_.read_string(s, ctx_.options.limits.max_string_bytes)) {
      if (lex_.too_long())
        at(Severity::Error, ErrorCode::LimitStringSize, line, col,
           std::to_string(ctx_.options.limits.max_string_bytes) + " bytes");
      else
        at(Severity::Error, ErrorCode::UnterminatedString, line, col, {});
      return false;
    }
    if (!valid_utf8(s)) at(Severity::Warning, ErrorCode::InvalidUtf8, line, col, {});
    if (!ctx_.charge(s.size())) {
      memory_exceeded(line, col);
      return false;
    }
    return true;
  }

  static bool valid_utf8(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
      unsigned char c = static_cast<unsigned char>(s[i]);
      int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
      if (n < 0) return false;
      for (int k = 1; k <= n; ++k) {
        if (i + k >= s.size() || (static_cast<unsigned char>(s[i + k]) >> 6) != 2) return false;
      }
      i += n + 1;
    }
    return true;
  }

  bool image(Value& out, std::string_view field) {
    Image img;
    lex_.skip_space();
    if (!lex_.read_int32(img.width)) return bad_value(field, "width height components pixels");
    lex_.skip_space();
    if (!lex_.read_int32(img.height)) return bad_value(field, "width height components pixels");
    lex_.skip_space();
    if (!lex_.read_int32(img.components)) return bad_value(field, "width height components pixels");
    if (img.width < 0 || img.height < 0 || img.components < 0 || img.components > 4)
      return bad_value(field, "non-negative size and 0-4 components");
    std::uint64_t n =
        static_cast<std::uint64_t>(img.width) * static_cast<std::uint64_t>(img.height);
    if (n > ctx_.options.limits.max_array_elements) {
      error(ErrorCode::LimitArraySize, std::to_string(n) + " pixels");
      return false;
    }
    if (!ctx_.charge(n * sizeof(std::uint32_t))) {
      memory_exceeded(lex_.line(), lex_.column());
      return false;
    }
    // Grown as pixels are read, never sized from the header alone: "65536 65536 1" followed by
    // nothing must not allocate 16 GiB.
    img.pixels.reserve(std::min<std::uint64_t>(n, 1u << 16));
    for (std::uint64_t i = 0; i < n; ++i) {
      lex_.skip_space();
      std::uint32_t p = 0;
      if (!lex_.read_uint32(p)) return bad_value(field, std::to_string(n) + " pixel values");
      img.pixels.push_back(p);
    }
    out = std::move(img);
    return true;
  }

  template <typename T, typename ReadOne>
  bool multi(Value& out, std::string_view field, ReadOne read_one) {
    std::vector<T> values;
    lex_.skip_space();
    if (lex_.peek() != '[') {
      T v;
      if (!read_one(v)) return false;
      values.push_back(std::move(v));
      out = std::move(values);
      return true;
    }
    std::uint32_t line = lex_.line(), col = lex_.column();
    lex_.advance();
    const std::uint64_t limit = ctx_.options.limits.max_array_elements;
    for (;;) {
      lex_.skip_space();
      char c = lex_.peek();
      if (c == ']') {
        lex_.advance();
        break;
      }
      if (lex_.at_end()) {
        at(Severity::Error, ErrorCode::UnexpectedEndOfFile, line, col,
           "']' to close " + std::string(field));
        return false;
      }
      T v;
      if (!read_one(v)) {
        skip_to_bracket();
        return false;
      }
      values.push_back(std::move(v));
      // The limit counts numbers, not tuples: an SFVec3f element is 3.
      constexpr std::uint64_t kPer = std::is_same_v<T, Rotation>                            ? 4
                                     : std::is_same_v<T, Vec3f> || std::is_same_v<T, Color> ? 3
                                     : std::is_same_v<T, Vec2f>                             ? 2
                                                                                            : 1;
      if (values.size() * kPer > limit) {
        at(Severity::Error, ErrorCode::LimitArraySize, line, col,
           std::string(field) + " over " + std::to_string(limit) + " values");
        skip_to_bracket();
        return false;
      }
      // The budget is checked every 4096 elements (and at the end), not per element.
      if ((values.size() & 4095) == 0 &&
          ctx_.memory + values.size() * sizeof(T) > ctx_.options.limits.max_memory_bytes) {
        memory_exceeded(line, col);
        skip_to_bracket();
        return false;
      }
    }
    if (!ctx_.charge(values.size() * sizeof(T))) {
      memory_exceeded(line, col);
      return false;
    }
    out = std::move(values);
    return true;
  }

  // Error recovery inside [ ]: skip to the closing bracket (consumed).
  void skip_to_bracket() {
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) return;
      char c = lex_.peek();
      if (c == ']') {
        lex_.advance();
        return;
      }
      if (c == '}') return;  // the bracket is missing; let the node body end
      if (c == '[' || c == '{')
        lex_.skip_balanced();
      else
        lex_.skip_token();
    }
  }

  bool parse_value(FieldType t, std::uint32_t accepts, Value& out, std::string_view field) {
    switch (t) {
      case FieldType::SFNode:
        return sf_node(out, accepts, field);
      case FieldType::MFNode:
        return mf_node(out, accepts, field);
      case FieldType::MFColor:
        return multi<Color>(out, field,
                            [&](Color& c) { return floats(&c.r, 3, field, "3 numbers"); });
      case FieldType::MFFloat:
        return multi<float>(out, field, [&](float& f) { return floats(&f, 1, field, "numbers"); });
      case FieldType::MFInt32:
        return multi<std::int32_t>(out, field, [&](std::int32_t& i) {
          lex_.skip_space();
          return lex_.read_int32(i) || bad_value(field, "integers");
        });
      case FieldType::MFRotation:
        return multi<Rotation>(out, field,
                               [&](Rotation& r) { return floats(&r.x, 4, field, "4 numbers"); });
      case FieldType::MFString:
        return multi<std::string>(out, field, [&](std::string& s) { return string(s, field); });
      case FieldType::MFTime:
        return multi<double>(out, field, [&](double& d) {
          lex_.skip_space();
          return lex_.read_double(d) || bad_value(field, "numbers");
        });
      case FieldType::MFVec2f:
        return multi<Vec2f>(out, field,
                            [&](Vec2f& v) { return floats(&v.x, 2, field, "2 numbers"); });
      case FieldType::MFVec3f:
        return multi<Vec3f>(out, field,
                            [&](Vec3f& v) { return floats(&v.x, 3, field, "3 numbers"); });
      default:
        return single(t, out, field);
    }
  }

  // NULL, or a node statement. Sets *ok false on a syntax error.
  Node* node_value(std::uint32_t accepts, std::string_view field, bool allow_null, bool* ok) {
    lex_.skip_space();
    std::uint32_t line = lex_.line(), col = lex_.column();
    std::size_t mark = lex_.mark();
    std::string_view w = lex_.identifier();
    *ok = true;
    if (w.empty()) {
      *ok = false;
      bad_value(field, "a node");
      return nullptr;
    }
    if (w == "NULL") {
      // NULL is no element of an MFNode list: report it where it stands, and go on.
      if (!allow_null)
        at(Severity::Error, ErrorCode::BadFieldValue, line, col,
           std::string(field) + " (NULL in a node list)");
      return nullptr;
    }
    if (w == "PROTO" || w == "EXTERNPROTO" || w == "ROUTE" || w == "IS" || w == "TRUE" ||
        w == "FALSE") {
      lex_.reset(mark);
      *ok = false;
      bad_value(field, "a node");
      return nullptr;
    }
    Node* n = parse_node_statement(w, line, col, accepts, field);
    return n;
  }

  bool sf_node(Value& out, std::uint32_t accepts, std::string_view field) {
    bool ok;
    Node* n = node_value(accepts, field, true, &ok);
    if (!ok) return false;
    out = n;
    return true;
  }

  bool mf_node(Value& out, std::uint32_t accepts, std::string_view field) {
    std::vector<Node*> nodes;
    lex_.skip_space();
    if (lex_.peek() != '[') {
      bool ok;
      Node* n = node_value(accepts, field, true, &ok);
      if (!ok) return false;
      if (n) nodes.push_back(n);
      out = std::move(nodes);
      return true;
    }
    std::uint32_t line = lex_.line(), col = lex_.column();
    lex_.advance();
    for (;;) {
      lex_.skip_space();
      if (lex_.at_end()) {
        at(Severity::Error, ErrorCode::UnexpectedEndOfFile, line, col,
           "']' to close " + std::string(field));
        break;
      }
      char c = lex_.peek();
      if (c == ']') {
        lex_.advance();
        break;
      }
      if (c == '}') {
        error(ErrorCode::ExpectedToken, "']' to close " + std::string(field));
        break;
      }
      // A ROUTE among the nodes is outside VRML97's grammar (an MFNode value holds node
      // statements only; view3dscene stops reading the file there), but what it means is plain
      // and worlds written by hand have it: it joins the ROUTEs of the node body holding the list,
      // which go after the statement that holds them, in the same scope (a PROTO body's own).
      std::uint32_t item_line = lex_.line(), item_col = lex_.column();
      if (peek_keyword("ROUTE")) {
        at(Severity::Warning, ErrorCode::RouteInNodeList, item_line, item_col, std::string(field));
        parse_route(item_line, item_col);
        continue;
      }
      bool ok;
      Node* n = node_value(accepts, field, false, &ok);
      if (!ok) {
        // Skip the offending token and go on with the next node of the list.
        lex_.skip_space();
        if (lex_.peek() == '{' || lex_.peek() == '[')
          lex_.skip_balanced();
        else if (lex_.peek() != ']')
          lex_.skip_token();
        continue;
      }
      if (n) nodes.push_back(n);
      if (ctx_.node_limit_hit) break;
    }
    // A list with errors inside still keeps the nodes that parsed: one bad node loses no others.
    out = std::move(nodes);
    return true;
  }

  Context& ctx_;
  Scene& scene_;
  Lexer lex_;
  std::string file_;
  int file_depth_ = 0;
  Scope* scope_ = nullptr;
  std::vector<Statement>* out_ = nullptr;
  std::vector<Route>* routes_ = nullptr;
  std::vector<Route> pending_routes_;
  std::uint32_t depth_ = 0;
  std::uint32_t errors_ = 0;
  std::size_t first_diagnostic_ = 0;  // ctx_.diagnostics.size() when this file began
};

ParseResult run(std::unique_ptr<InputStream> stream, std::string url, const ParseOptions& options,
                Resolver resolver) {
  ParseResult result;
  result.scene = std::make_unique<Scene>();
  result.scene->url = url;
  Context ctx{options, std::move(resolver), result.diagnostics};
  ctx.file_stack.push_back(url);
  const detail::GzipStream* gz = nullptr;
  auto input = detail::open_maybe_gzip(std::move(stream), &gz);
  FileParser parser(ctx, *result.scene, input.get(), url, 0);
  parser.gzip_ = gz;
  parser.parse_file(/*is_world=*/true);
  result.bytes_read = parser.bytes_read();
  return result;
}

}  // namespace

ParseResult parse_file(std::string_view path, const ParseOptions& options) {
  Resolver resolver = options.resolver;
  if (!resolver) resolver = FileResolver{};
  ResolveResult r = resolver(path, {});
  if (!r.stream) {
    ParseResult result;
    result.scene = std::make_unique<Scene>();
    result.scene->url = std::string(path);
    result.diagnostics.push_back(
        Diagnostic{Severity::Error, r.error, std::string(path), 0, 0,
                   std::string(message_text(r.error)) + (r.detail.empty() ? "" : ": " + r.detail)});
    return result;
  }
  std::string url = r.url.empty() ? std::string(path) : r.url;
  return run(std::move(r.stream), url, options, std::move(resolver));
}

ParseResult parse_string(std::string_view text, std::string_view name,
                         const ParseOptions& options) {
  Resolver resolver = options.resolver;
  if (!resolver) {
    // Relative URLs of an in-memory world resolve against its name's directory.
    std::string dir = std::string(name);
    auto slash = dir.rfind('/');
    dir = slash == std::string::npos ? "." : dir.substr(0, slash);
    resolver = FileResolver{{dir}};
  }
  return run(make_memory_stream(text), std::string(name), options, std::move(resolver));
}

bool parse_field_value(FieldType type, std::string_view text, Value& out) {
  if (is_node_type(type)) {
    if (text == "NULL" && type == FieldType::SFNode) {
      out = static_cast<Node*>(nullptr);
      return true;
    }
    if (text == "[]" && type == FieldType::MFNode) {
      out = std::vector<Node*>{};
      return true;
    }
    return false;
  }
  std::vector<Diagnostic> diags;
  ParseOptions options;
  Context ctx{options, Resolver{}, diags};
  Scene scratch;
  auto stream = make_memory_stream(text);
  FileParser parser(ctx, scratch, stream.get(), "<value>", 0, text.size() + 16);
  return parser.parse_lone_value(type, out) && diags.empty();
}

}  // namespace hanim::vrml
