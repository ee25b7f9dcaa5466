// The event cascade, exposedField semantics and the node table of the runtime (runtime.hpp).
#include "hanim/runtime/runtime.hpp"

#include <algorithm>
#include <cctype>
#include <utility>

#include "hanim/core/diagnostics.hpp"
#include "hanim/vrml/instance.hpp"
#include "hanim/vrml/parser.hpp"
#include "interpolate.hpp"

namespace hanim::runtime {

namespace {

constexpr core::CodeText<RuntimeCode> kRows[] = {
    {RuntimeCode::ScriptNotRun, "script-not-run",
     "the runtime has no script engine; the Script's events are dropped"},
    {RuntimeCode::CascadeLimit, "cascade-limit",
     "an event cascade passed the limit of events per timestamp; the rest was dropped"},
    {RuntimeCode::BadPost, "bad-post", "an event that no node of the world can receive"},
    {RuntimeCode::ScriptException, "script-exception",
     "a Script threw an exception or did not compile; that event was dropped"},
    {RuntimeCode::ScriptTimeout, "script-timeout",
     "a Script ran past its CPU time for one call; the script is disabled"},
    {RuntimeCode::ScriptOutOfMemory, "script-out-of-memory",
     "a Script passed its memory limit; the script is disabled"},
    {RuntimeCode::ScriptNoCode, "script-no-code",
     "no url of a Script is ECMAScript that could be read; the script does not run"},
    {RuntimeCode::ScriptJava, "script-java",
     "a Script in Java is not supported; the script does not run"},
    {RuntimeCode::LinkNotLocal, "link-not-local",
     "a link names network URLs only; worlds are loaded from local files only"},
    {RuntimeCode::LinkRefused, "link-refused",
     "no url of a link could be read; the world stays as it is"},
    {RuntimeCode::InterpolatorKeys, "interpolator-keys",
     "an interpolator's keyValue does not have a value per key; it is interpolated with what it "
     "has"},
};
constexpr core::CodeTable kCodes(kRows);
static_assert(kCodes.distinct(), "a code, name or text twice in the runtime table");

using Kind = Runtime::NodeState::Kind;

Kind kind_of(const vrml::Node* n) {
  if (n->type->kind == vrml::NodeKind::Script) return Kind::Script;
  if (n->type->kind != vrml::NodeKind::Builtin) return Kind::Generic;
  static const std::pair<std::string_view, Kind> kinds[] = {
      {"TimeSensor", Kind::TimeSensor},
      {"ColorInterpolator", Kind::ColorInterpolator},
      {"CoordinateInterpolator", Kind::CoordinateInterpolator},
      {"NormalInterpolator", Kind::NormalInterpolator},
      {"OrientationInterpolator", Kind::OrientationInterpolator},
      {"PositionInterpolator", Kind::PositionInterpolator},
      {"ScalarInterpolator", Kind::ScalarInterpolator},
      {"TouchSensor", Kind::TouchSensor},
      {"PlaneSensor", Kind::PlaneSensor},
      {"SphereSensor", Kind::SphereSensor},
      {"CylinderSensor", Kind::CylinderSensor},
      {"ProximitySensor", Kind::ProximitySensor},
      {"VisibilitySensor", Kind::VisibilitySensor},
      {"Anchor", Kind::Anchor},
      {"Viewpoint", Kind::Bindable},
      {"NavigationInfo", Kind::Bindable},
      {"Background", Kind::Bindable},
      {"Fog", Kind::Bindable},
  };
  for (const auto& [name, kind] : kinds)
    if (n->type->name == name) return kind;
  return Kind::Generic;
}

std::string describe(const vrml::Node* n) {
  std::string s = n->def_name.empty() ? n->type->name : n->def_name + " (" + n->type->name + ")";
  return s + " at " + std::to_string(n->line) + ":" + std::to_string(n->column);
}

// A builtin node's member index by name (the table's, so never -1 for the names used here).
std::uint16_t field(const vrml::Node* n, std::string_view name) {
  return static_cast<std::uint16_t>(std::max(0, n->type->find_exact(name)));
}

}  // namespace

// A running Script: the host side of its ScriptInstance.
class Runtime::Slot final : public ScriptHost {
 public:
  Slot(Runtime& rt, std::uint32_t node) : rt_(rt), node_(node) {}
  double now() const override { return rt_.now_; }
  void emit(int field, vrml::Value value) override {
    const vrml::Node* n = rt_.nodes_[node_].node;
    if (field < 0 || std::size_t(field) >= n->type->fields.size()) return;
    if (vrml::type_of(value) != n->type->fields[std::size_t(field)].type) return;
    rt_.send(node_, static_cast<std::uint16_t>(field), value);
  }
  std::string world_url() const override { return rt_.scene_.url; }
  double frame_rate() const override { return rt_.options_.frame_rate; }
  double speed() const override { return 0; }  // the viewer does not move the Runtime
  void set_description(std::string_view text) override { rt_.description_ = text; }
  void print(std::string_view text) override {
    if (rt_.log_.size() < kMaxLogLines) rt_.log_.emplace_back(text);
  }
  // The expansion the Script is in (null: the top level), where its node references point.
  const vrml::InstanceFrame* frame() const { return rt_.nodes_[node_].frame; }
  const vrml::Value* own_field(int index) const override {
    const auto& fields = rt_.nodes_[node_].fields;
    return index >= 0 && std::size_t(index) < fields.size() ? &fields[std::size_t(index)] : nullptr;
  }
  std::optional<vrml::FieldType> member_type(const vrml::Node* node, std::string_view member,
                                             bool write) const override {
    std::uint32_t id;
    std::uint16_t f;
    if (!rt_.find_member(node, member, write, id, f, frame())) return std::nullopt;
    return node->type->fields[f].type;
  }
  const vrml::Value* read(const vrml::Node* node, std::string_view member) const override {
    std::uint32_t id;
    std::uint16_t f;
    if (!rt_.find_member(node, member, false, id, f, frame())) return nullptr;
    return &rt_.nodes_[id].fields[f];
  }
  bool write(const vrml::Node* node, std::string_view member, vrml::Value value,
             std::string& why) override {
    const vrml::Node* self = rt_.nodes_[node_].node;
    const int d = self->type->find_exact("directOutput");
    const vrml::Value* direct = d >= 0 ? &rt_.nodes_[node_].fields[std::size_t(d)] : nullptr;
    if (!direct || !std::get<bool>(*direct)) {
      why = "directOutput is FALSE: a Script sends only through its eventOuts (clause 6.40)";
      return false;
    }
    std::uint32_t id;
    std::uint16_t f;
    if (!rt_.find_member(node, member, true, id, f, frame()) ||
        vrml::type_of(value) != node->type->fields[f].type) {
      why = "no eventIn '" + std::string(member) + "' of that type";
      return false;
    }
    rt_.queue_.push_back({id, f, std::move(value)});
    return true;
  }
  bool add_route(const vrml::Node* from, std::string_view out, const vrml::Node* to,
                 std::string_view in, std::string& why) override {
    std::uint32_t a, b;
    std::uint16_t fa, fb;
    if (!route_ends(from, out, to, in, a, fa, b, fb, why)) return false;
    rt_.add_route(a, fa, b, fb);
    return true;
  }
  bool delete_route(const vrml::Node* from, std::string_view out, const vrml::Node* to,
                    std::string_view in, std::string& why) override {
    std::uint32_t a, b;
    std::uint16_t fa, fb;
    if (!route_ends(from, out, to, in, a, fa, b, fb, why)) return false;
    auto& targets = rt_.routes_[a][fa];
    const auto it = std::find_if(targets.begin(), targets.end(),
                                 [&](const Target& t) { return t.node == b && t.field == fb; });
    if (it != targets.end()) {
      targets.erase(it);
      --rt_.route_count_;
    }
    return true;
  }
  bool create_vrml(std::string_view text, std::vector<vrml::Node*>& out,
                   std::string& why) override {
    vrml::ParseOptions o;
    o.load_inlines = false;  // nothing is read: the resolver is the runtime's, not the parser's
    o.load_externprotos = false;
    o.resolver = [](std::string_view, std::string_view) {
      vrml::ResolveResult r;
      r.detail = "createVrmlFromString reads no files";
      return r;
    };
    vrml::ParseResult parsed =
        vrml::parse_string("#VRML V2.0 utf8\n" + std::string(text), rt_.scene_.url, o);
    if (!parsed.ok()) {
      why = parsed.diagnostics.empty() ? "does not parse" : vrml::format(parsed.diagnostics[0]);
      return false;
    }
    out = parsed.scene->roots();
    const auto first = static_cast<std::uint32_t>(rt_.nodes_.size());
    const std::size_t first_body = rt_.expanded_.size();
    for (const vrml::Node* n : out) rt_.collect(n, nullptr, 0);
    rt_.grow();
    for (const vrml::Route& r : parsed.scene->routes) rt_.add_route(r, nullptr);
    for (std::size_t i = first_body; i < rt_.expanded_.size(); ++i)
      for (const vrml::Route& r : rt_.expanded_[i]->decl->routes)
        rt_.add_route(r, rt_.expanded_[i]);
    rt_.connect_is(first);
    rt_.created_.push_back(std::move(parsed.scene));
    return true;
  }
  void load_url(std::vector<std::string> urls, std::vector<std::string> parameters) override {
    rt_.request_url(std::move(urls), std::move(parameters), rt_.nodes_[node_].node);
  }

  bool route_ends(const vrml::Node* from, std::string_view out, const vrml::Node* to,
                  std::string_view in, std::uint32_t& a, std::uint16_t& fa, std::uint32_t& b,
                  std::uint16_t& fb, std::string& why) const {
    if (!rt_.find_member(from, out, false, a, fa, frame())) {
      why = "no eventOut '" + std::string(out) + "' on the first node";
      return false;
    }
    if (!rt_.find_member(to, in, true, b, fb, frame())) {
      why = "no eventIn '" + std::string(in) + "' on the second node";
      return false;
    }
    if (from->type->fields[fa].type != to->type->fields[fb].type) {
      why = "the eventOut and the eventIn have different types";
      return false;
    }
    return true;
  }

  Runtime& rt_;
  std::uint32_t node_;
  std::unique_ptr<ScriptInstance> instance;
  bool disabled = false;
  bool touched = false;  // got events this step (for eventsProcessed)
};

namespace {

bool starts_with_nocase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[i])) != prefix[i]) return false;
  return true;
}

bool ends_with_nocase(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         starts_with_nocase(s.substr(s.size() - suffix.size()), suffix);
}

}  // namespace

void Runtime::load_scripts() {
  // From the first node not looked at yet: createVrmlFromString adds nodes (and Scripts) while
  // the world runs, and may do so inside a Script's initialize() here.
  for (std::uint32_t id = scripts_loaded_to_; id < nodes_.size(); scripts_loaded_to_ = ++id) {
    if (nodes_[id].kind != Kind::Script) continue;
    const vrml::Node* n = nodes_[id].node;
    const int url_field = n->type->find_exact("url");
    const auto* urls =
        url_field >= 0
            ? std::get_if<std::vector<std::string>>(&nodes_[id].fields[std::size_t(url_field)])
            : nullptr;
    std::string code, why;
    bool found = false, java = false;
    for (const std::string& u : urls ? *urls : std::vector<std::string>{}) {
      for (std::string_view scheme : {"javascript:", "ecmascript:", "vrmlscript:"})
        if (starts_with_nocase(u, scheme)) {
          code = u.substr(scheme.size());
          found = true;
          break;
        }
      if (found) break;
      if (ends_with_nocase(u, ".class") || starts_with_nocase(u, "java:")) {
        java = true;
        continue;
      }
      if (!options_.resolver) {
        why += (why.empty() ? "" : "; ") + ("'" + u + "': no resolver for files");
        continue;
      }
      // Relative to the file the Script is in (an Inline's world has its own url).
      vrml::ResolveResult r =
          options_.resolver(u, nodes_[id].world ? nodes_[id].world->url : scene_.url);
      if (!r.stream) {
        why += (why.empty() ? "" : "; ") + ("'" + u + "': " + r.detail);
        continue;
      }
      // Read under the script's memory limit: code bigger than its heap cannot run anyway.
      std::string text;
      char buf[16384];
      bool too_big = false;
      while (std::size_t got = r.stream->read(buf, sizeof buf)) {
        text.append(buf, got);
        if (text.size() > options_.script_limits.memory_bytes) {
          too_big = true;
          break;
        }
      }
      if (too_big || r.stream->failed()) {
        why += (why.empty() ? "" : "; ") +
               ("'" + u + "': " + (too_big ? "larger than the memory limit" : "read failed"));
        continue;
      }
      code = std::move(text);
      found = true;
      break;
    }
    if (!found) {
      if (java)
        diagnose(RuntimeCode::ScriptJava, n, describe(n));
      else
        diagnose(RuntimeCode::ScriptNoCode, n, describe(n) + (why.empty() ? "" : ": " + why));
      nodes_[id].warned = true;  // no script-not-run on top
      continue;
    }
    auto slot = std::make_unique<Slot>(*this, id);
    ScriptFailure failure;
    slot->instance =
        options_.scripts->load(*n, code, describe(n), *slot, options_.script_limits, failure);
    nodes_[id].script = int(scripts_.size());
    scripts_.push_back(std::move(slot));
    Slot& s = *scripts_.back();
    if (!s.instance) {
      s.disabled = true;
      script_failed(s, failure);
      continue;
    }
    if (!s.instance->initialize(failure)) script_failed(s, failure);
  }
}

void Runtime::script_failed(Slot& slot, const ScriptFailure& failure) {
  const vrml::Node* n = nodes_[slot.node_].node;
  std::string detail = describe(n);
  if (failure.line > 0) detail += ", script line " + std::to_string(failure.line);
  detail += ": " + failure.message;
  RuntimeCode code = RuntimeCode::ScriptException;
  if (failure.outcome == ScriptOutcome::Timeout) code = RuntimeCode::ScriptTimeout;
  if (failure.outcome == ScriptOutcome::OutOfMemory) code = RuntimeCode::ScriptOutOfMemory;
  if (code != RuntimeCode::ScriptException) {
    slot.disabled = true;
    slot.instance.reset();  // its heap freed now, not at the end of the world
  }
  diagnose(code, n, std::move(detail));
}

void Runtime::script_events_processed() {
  for (std::uint32_t i : script_touched_) {
    Slot& s = *scripts_[i];
    s.touched = false;
    if (s.disabled || !s.instance || !s.instance->has_events_processed()) continue;
    ScriptFailure failure;
    if (!s.instance->events_processed(failure)) script_failed(s, failure);
  }
  script_touched_.clear();
}

std::size_t Runtime::scripts_running() const {
  return std::size_t(std::count_if(scripts_.begin(), scripts_.end(),
                                   [](const auto& s) { return s->instance && !s->disabled; }));
}

std::string_view code_name(RuntimeCode code) {
  return kCodes.name(code);
}
std::string_view message_text(RuntimeCode code) {
  return kCodes.text(code);
}

Runtime::Runtime(const vrml::Scene& scene, RuntimeOptions options)
    : scene_(scene), options_(options) {
  for (const vrml::Node* root : scene_.roots()) collect(root, nullptr, 0);
  grow();
  for (const vrml::Route& r : scene_.routes) add_route(r, nullptr);
  for (const vrml::Scene* w : inline_worlds_)
    for (const vrml::Route& r : w->routes) add_route(r, nullptr);
  // Each PROTO body expanded: its ROUTEs between its own nodes, and its IS connections.
  for (const vrml::InstanceFrame* f : expanded_)
    for (const vrml::Route& r : f->decl->routes) add_route(r, f);
  connect_is();
  held_at_load_ = static_cast<std::uint32_t>(nodes_.size());
}

void Runtime::grow() {
  const std::size_t old = routes_.size();
  routes_.resize(nodes_.size());
  is_in_.resize(nodes_.size());
  is_out_.resize(nodes_.size());
  slot_base_.resize(nodes_.size());
  auto slots = static_cast<std::uint32_t>(sent_stamp_.size());
  for (std::size_t i = old; i < nodes_.size(); ++i) {
    const std::size_t count = nodes_[i].node->type->fields.size();
    routes_[i].resize(count);
    is_in_[i].resize(count);
    is_out_[i].resize(count);
    slot_base_[i] = slots;
    slots += static_cast<std::uint32_t>(nodes_[i].fields.size());
  }
  sent_stamp_.resize(slots, 0);
  changed_stamp_.resize(nodes_.size(), 0);
}

bool Runtime::add_route(std::uint32_t from, std::uint16_t out, std::uint32_t to, std::uint16_t in) {
  auto& targets = routes_[from][out];
  const Target t{to, in};
  // A ROUTE written twice is one route (clause 4.10.2).
  if (std::any_of(targets.begin(), targets.end(),
                  [&](const Target& x) { return x.node == t.node && x.field == t.field; }))
    return false;
  targets.push_back(t);
  ++route_count_;
  return true;
}

bool Runtime::find_member(const vrml::Node* n, std::string_view member, bool write,
                          std::uint32_t& id, std::uint16_t& field,
                          const vrml::InstanceFrame* from) const {
  std::uint32_t state = find_state(n, from);
  for (const vrml::InstanceFrame* f = from; state == kNone && f; f = f->parent)
    state = find_state(n, f->parent);
  if (state == kNone) return false;
  const vrml::FieldRef ref = n->type->find(member);
  if (!ref) return false;
  const vrml::AccessType a = n->type->fields[std::size_t(ref.index)].access;
  using A = vrml::AccessType;
  const bool ok = write ? (a == A::EventIn ||
                           (a == A::ExposedField && ref.role != vrml::FieldRef::Role::EventOut))
                        : (a != A::EventIn && ref.role != vrml::FieldRef::Role::EventIn);
  if (!ok) return false;
  id = state;
  field = static_cast<std::uint16_t>(ref.index);
  return true;
}

Runtime::~Runtime() {
  for (auto& s : scripts_) {
    ScriptFailure ignored;  // nothing is left to report to
    if (s->instance && !s->disabled) (void)s->instance->shutdown(ignored);
  }
}

std::uint32_t Runtime::find_state(const vrml::Node* n, const vrml::InstanceFrame* frame) const {
  if (!frame) {
    const auto it = index_.find(n);
    return it == index_.end() ? kNone : it->second;
  }
  if (const auto it = body_index_.find({n, frame}); it != body_index_.end()) return it->second;
  const vrml::InstanceFrame* own = own_frame(frame);
  if (!own || own == frame) return kNone;
  const auto it = body_index_.find({n, own});
  return it == body_index_.end() ? kNone : it->second;
}

const vrml::InstanceFrame* Runtime::own_frame(const vrml::InstanceFrame* frame) const {
  if (!frame) return nullptr;
  const vrml::InstanceFrame* outer = own_frame(frame->parent);
  if (frame->parent && !outer) return nullptr;
  return frames_.find(frame->instance, frame->decl, outer);
}

void Runtime::add_route(const vrml::Route& r, const vrml::InstanceFrame* frame) {
  const std::uint32_t from = find_state(r.from, frame), to = find_state(r.to, frame);
  if (from == kNone || to == kNone) return;
  if (r.from_field >= routes_[from].size()) return;
  add_route(from, r.from_field, to, r.to_field);
}

void Runtime::connect_is(std::uint32_t first) {
  for (std::uint32_t id = first; id < nodes_.size(); ++id) {
    const vrml::InstanceFrame* f = nodes_[id].frame;
    if (!f) continue;
    const std::uint32_t inst = find_state(f->instance, f->parent);
    if (inst == kNone) continue;
    for (const vrml::IsBinding& b : nodes_[id].node->is) {
      const int member = vrml::instance_field(*f, b.proto_field);
      if (member < 0 || b.field >= is_out_[id].size()) continue;
      // The interface member's access says which way events pass (clause 4.8.3): an eventIn
      // or exposedField of the instance into the body node, the body node out through an
      // eventOut or exposedField. A field IS field gave the initial value only.
      const vrml::AccessType access = f->decl->type.fields[b.proto_field].access;
      const auto m = static_cast<std::uint16_t>(member);
      if (access == vrml::AccessType::EventIn || access == vrml::AccessType::ExposedField)
        is_in_[inst][m].push_back({id, b.field});
      if (access == vrml::AccessType::EventOut || access == vrml::AccessType::ExposedField)
        is_out_[id][b.field].push_back({inst, m});
    }
  }
}

void Runtime::collect(const vrml::Node* n, const vrml::InstanceFrame* frame, int depth,
                      std::int32_t parent) {
  if (!n || !n->type || depth > 10'000 || find_state(n, frame) != kNone) return;
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  if (frame)
    body_index_.emplace(std::make_pair(n, frame), id);
  else
    index_.emplace(n, id);
  NodeState s;
  s.node = n;
  s.frame = frame;
  s.kind = kind_of(n);
  s.parent = parent;
  const std::size_t count = n->type->fields.size();
  s.fields.reserve(count);
  // The values as the instance chain gives them (IS followed), and the frame their nodes live in.
  std::vector<vrml::FieldView> views;
  views.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const vrml::FieldView v = vrml::field_view(n, static_cast<int>(i), frame);
    views.push_back(v);
    s.fields.push_back(v.value ? *v.value : vrml::make_value(n->type->fields[i].type));
  }
  s.world = collecting_world_;
  if (s.kind == Kind::TimeSensor) time_sensors_.push_back(id);
  if (s.kind == Kind::ProximitySensor || s.kind == Kind::VisibilitySensor)
    environment_sensors_.push_back(id);
  nodes_.push_back(std::move(s));
  // Children through the values (the views point into the Scene: nodes_ may move meanwhile).
  for (const vrml::FieldView& v : views) {
    if (!v.value) continue;
    if (const auto* one = std::get_if<vrml::Node*>(v.value))
      collect(*one, v.frame, depth + 1, std::int32_t(id));
    if (const auto* many = std::get_if<std::vector<vrml::Node*>>(v.value))
      for (const vrml::Node* k : *many) collect(k, v.frame, depth + 1, std::int32_t(id));
  }
  // The world an Inline loaded runs as part of this one (6.25): its nodes below the Inline, its
  // ROUTEs added by the caller (inline_worlds_). Its own DEF names are its own: the nodes differ.
  if (n->inline_scene && kind_of(n) == Kind::Generic && n->type->name == "Inline") {
    const vrml::Scene* outer = collecting_world_;
    collecting_world_ = n->inline_scene;
    inline_worlds_.push_back(n->inline_scene);
    for (const vrml::Node* root : n->inline_scene->roots())
      collect(root, nullptr, depth + 1, std::int32_t(id));
    collecting_world_ = outer;
  }
  // A PROTO instance runs its body once per instance: every node statement of it (the first
  // node, and the sensors and interpolators after it), each in the instance's frame.
  const vrml::ProtoDecl* impl = vrml::instance_implementation(n);
  if (!impl) return;
  int nesting = 0;
  for (const vrml::InstanceFrame* p = frame; p; p = p->parent) ++nesting;
  if (nesting >= kMaxProtoNesting) return;  // a PROTO that instantiates itself
  const vrml::InstanceFrame* inner = frames_.get(n, impl, frame);
  expanded_.push_back(inner);
  for (const vrml::Statement& st : impl->body)
    if (st.kind == vrml::Statement::Kind::Node) collect(st.node, inner, depth + 1, parent);
}

void Runtime::diagnose(RuntimeCode code, const vrml::Node* node, std::string detail) {
  diagnostics_.push_back({code, std::move(detail), node});
}

void Runtime::request_url(std::vector<std::string> urls, std::vector<std::string> parameters,
                          const vrml::Node* from) {
  UrlRequest r{std::move(urls), std::move(parameters), from, {}, {}};
  std::string why;
  bool local = false;
  for (const std::string& u : r.urls) {
    const auto [path, fragment] = vrml::split_fragment(u);
    if (path.empty() && !fragment.empty()) {  // "#Name": a Viewpoint of this world, bound (6.2)
      r.viewpoint = std::string(fragment);
      for (std::uint32_t id = 0; id < nodes_.size(); ++id)
        if (nodes_[id].kind == Kind::Bindable && !nodes_[id].frame && !nodes_[id].world &&
            nodes_[id].node->def_name == r.viewpoint &&
            nodes_[id].node->type->name == "Viewpoint") {
          bind(id, true);
          break;
        }
      break;
    }
    if (vrml::is_network_url(u)) {
      why += (why.empty() ? "'" : "; '") + u + "': a network URL";
      continue;
    }
    local = true;
    if (!options_.resolver) {
      why += (why.empty() ? "'" : "; '") + u + "': no resolver for files";
      continue;
    }
    // Opened to check it can be read (the sandbox's roots, a regular file), then closed: the
    // viewer parses it through the same roots.
    vrml::ResolveResult res = options_.resolver(path, scene_.url);
    if (!res.stream) {
      why += (why.empty() ? "'" : "; '") + u + "': " + std::string(vrml::message_text(res.error)) +
             (res.detail.empty() ? "" : " (" + res.detail + ")");
      continue;
    }
    r.world = res.url;
    r.viewpoint = std::string(fragment);
    break;
  }
  if (r.world.empty() && r.viewpoint.empty())
    diagnose(local ? RuntimeCode::LinkRefused : RuntimeCode::LinkNotLocal, from,
             describe(from) + (why.empty() ? ": no url" : ": " + why));
  url_requests_.push_back(std::move(r));
}

bool Runtime::post(const vrml::Node* node, std::string_view member, vrml::Value value) {
  return post(node, nullptr, member, std::move(value));
}

bool Runtime::post(const vrml::Node* node, const vrml::InstanceFrame* frame,
                   std::string_view member, vrml::Value value) {
  const std::uint32_t id = find_state(node, frame);
  if (id == kNone) {
    diagnose(RuntimeCode::BadPost, node, "a node the runtime does not hold");
    return false;
  }
  const vrml::FieldRef ref = node->type->find(member);
  const vrml::FieldDecl* decl = ref ? &node->type->fields[std::size_t(ref.index)] : nullptr;
  const bool in = decl &&
                  (decl->access == vrml::AccessType::EventIn ||
                   decl->access == vrml::AccessType::ExposedField) &&
                  ref.role != vrml::FieldRef::Role::EventOut;
  if (!in || vrml::type_of(value) != decl->type) {
    diagnose(RuntimeCode::BadPost, node,
             describe(node) + " '" + std::string(member) + "': " +
                 (!decl ? "no such member"
                  : !in ? "not an eventIn"
                        : "a value of the wrong type"));
    return false;
  }
  posted_.push_back({id, static_cast<std::uint16_t>(ref.index), std::move(value)});
  return true;
}

Runtime::EventIn Runtime::event_in(const vrml::Node* node, std::string_view member,
                                   const vrml::InstanceFrame* frame) const {
  EventIn in;
  const std::uint32_t id = node ? find_state(node, frame) : kNone;
  if (id == kNone) return in;
  const vrml::FieldRef ref = node->type->find(member);
  if (!ref) return in;
  const vrml::FieldDecl& decl = node->type->fields[std::size_t(ref.index)];
  if (!(decl.access == vrml::AccessType::EventIn ||
        decl.access == vrml::AccessType::ExposedField) ||
      ref.role == vrml::FieldRef::Role::EventOut)
    return in;
  in.node = id;
  in.field = static_cast<std::uint16_t>(ref.index);
  in.type = decl.type;
  return in;
}

bool Runtime::post(const EventIn& in, vrml::Value value, PostOrder order) {
  if (!in.valid() || in.node >= nodes_.size() || vrml::type_of(value) != in.type) {
    diagnose(RuntimeCode::BadPost,
             in.valid() && in.node < nodes_.size() ? nodes_[in.node].node : nullptr,
             in.valid() ? "a value of the wrong type" : "an eventIn that was not resolved");
    return false;
  }
  (order == PostOrder::AfterSensors ? posted_after_ : posted_)
      .push_back({in.node, in.field, std::move(value)});
  return true;
}

const vrml::Value* Runtime::value(const vrml::Node* node, std::string_view member) const {
  return value(node, nullptr, member);
}

const vrml::Value* Runtime::value(const vrml::Node* node, const vrml::InstanceFrame* frame,
                                  std::string_view member) const {
  if (!node || !node->type) return nullptr;
  const vrml::FieldRef ref = node->type->find(member);
  return ref ? value(node, frame, ref.index) : nullptr;
}

const vrml::Value* Runtime::value(const vrml::Node* node, int field_index) const {
  return value(node, nullptr, field_index);
}

const vrml::Value* Runtime::value(const vrml::Node* node, const vrml::InstanceFrame* frame,
                                  int field_index) const {
  const std::uint32_t id = find_state(node, frame);
  if (id == kNone) return nullptr;
  const NodeState& s = nodes_[id];
  if (field_index < 0 || std::size_t(field_index) >= s.fields.size()) return nullptr;
  return &s.fields[std::size_t(field_index)];
}

void Runtime::changed_since_load(std::vector<const vrml::Node*>& top,
                                 std::vector<BodyNode>& bodies) const {
  top.clear();
  bodies.clear();
  for (std::uint32_t id = 0; id < nodes_.size(); ++id) {
    if (changed_stamp_[id] == 0) continue;
    if (nodes_[id].frame)
      bodies.push_back({nodes_[id].node, nodes_[id].frame});
    else
      top.push_back(nodes_[id].node);
  }
}

const vrml::InstanceFrame* Runtime::frame(const vrml::Node* instance,
                                          const vrml::InstanceFrame* outer) const {
  return frames_.find(instance, vrml::instance_implementation(instance), outer);
}

void Runtime::set_field(std::uint32_t node, std::uint16_t f, const vrml::Value& v) {
  nodes_[node].fields[f] = v;
  // Nodes createVrmlFromString made, put into a group's children, are below that group from now
  // on: the sensors beside them sense them, in the group's coordinates.
  if (const auto* kids = std::get_if<std::vector<vrml::Node*>>(&v); kids && node < held_at_load_)
    for (const vrml::Node* k : *kids)
      if (const std::uint32_t id = find_state(k, nullptr);
          id != kNone && id >= held_at_load_ && nodes_[id].parent < 0)
        nodes_[id].parent = std::int32_t(node);
  if (changed_stamp_[node] != epoch_) {
    changed_stamp_[node] = epoch_;
    if (nodes_[node].frame)
      changed_in_bodies_.push_back({nodes_[node].node, nodes_[node].frame});
    else
      changed_.push_back(nodes_[node].node);
  }
}

void Runtime::send(std::uint32_t node, std::uint16_t f, const vrml::Value& v) {
  // Loop breaking (clause 4.10.3): an eventOut sends at most one event per timestamp.
  std::uint64_t& stamp = sent_stamp_[slot_base_[node] + f];
  if (stamp == step_) {
    ++stats_.suppressed;
    return;
  }
  stamp = step_;
  NodeState& s = nodes_[node];
  if (s.node->type->fields[f].access == vrml::AccessType::EventOut) s.fields[f] = v;
  for (const Target& t : routes_[node][f]) queue_.push_back({t.node, t.field, v});
  // Out of a PROTO body through IS, in the same timestamp (IS is not a ROUTE): the instance's
  // eventOut sends, and an exposedField of the interface takes the value first.
  for (const Target& t : is_out_[node][f]) {
    if (nodes_[t.node].node->type->fields[t.field].access == vrml::AccessType::ExposedField)
      set_field(t.node, t.field, v);
    send(t.node, t.field, v);
  }
}

void Runtime::receive(std::uint32_t node, std::uint16_t f, const vrml::Value& v) {
  ++stats_.events;
  NodeState& s = nodes_[node];
  const vrml::FieldDecl& decl = s.node->type->fields[f];
  if (!is_in_[node][f].empty()) {
    // Into a PROTO body through IS: the instance keeps an exposedField's value (what readers of
    // the instance see), and its body nodes take the event; what they send comes back out
    // through is_out_, so the instance does not send x_changed itself.
    if (decl.access == vrml::AccessType::ExposedField) set_field(node, f, v);
    for (const Target& t : is_in_[node][f]) receive(t.node, t.field, v);
    return;
  }
  switch (s.kind) {
    case Kind::Script: {
      if (s.script < 0) {
        if (!s.warned) {
          s.warned = true;
          diagnose(RuntimeCode::ScriptNotRun, s.node, describe(s.node));
        }
        return;
      }
      if (decl.access == vrml::AccessType::ExposedField) set_field(node, f, v);
      Slot& slot = *scripts_[std::size_t(s.script)];
      if (slot.disabled || !slot.instance) return;
      if (!slot.touched) {
        slot.touched = true;
        script_touched_.push_back(std::uint32_t(s.script));
      }
      ScriptFailure failure;
      if (!slot.instance->event(f, v, now_, failure)) script_failed(slot, failure);
      return;
    }
    case Kind::TimeSensor: {
      const vrml::Node* n = s.node;
      const double start = std::get<double>(s.fields[field(n, "startTime")]);
      const double ci = std::get<double>(s.fields[field(n, "cycleInterval")]);
      if (s.active) {
        // Ignored while running (clause 4.6.9): a new start or cycle, and a stop before start.
        // But a node whose stopTime is reached in this timestamp (a set_stopTime of now, before
        // this event) takes them: that is the clause's restart, which the tick carries out.
        const double stop = std::get<double>(s.fields[field(n, "stopTime")]);
        const bool stopping = stop > start && stop <= now_;
        if ((f == field(n, "startTime") || f == field(n, "cycleInterval")) && !stopping) return;
        if (f == field(n, "startTime")) s.restart = true;
        if (f == field(n, "stopTime") && std::get<double>(v) <= start) return;
      }
      set_field(node, f, v);
      send(node, f, v);
      if (f == field(n, "enabled") && !std::get<bool>(v) && s.active) {
        // Disabled while running: the outputs of now, then isActive FALSE.
        send(node, field(n, "fraction_changed"),
             vrml::Value(float(cycle_fraction(now_, start, ci))));
        send(node, field(n, "time"), vrml::Value(now_));
        nodes_[node].active = false;
        nodes_[node].restart = false;
        send(node, field(n, "isActive"), vrml::Value(false));
      }
      return;
    }
    case Kind::Generic:
    case Kind::TouchSensor:  // their eventOuts come from the pointer (sensors.cpp)
    case Kind::PlaneSensor:
    case Kind::SphereSensor:
    case Kind::CylinderSensor:
    case Kind::ProximitySensor:  // and these from the viewer (sensors.cpp)
    case Kind::VisibilitySensor:
    case Kind::Anchor:  // a grouping node; its click is the pointer's (sensors.cpp)
      break;
    case Kind::Bindable:
      if (f == field(s.node, "set_bind")) return bind(node, std::get<bool>(v));
      break;
    default:                                           // the interpolators
      if (decl.access == vrml::AccessType::EventIn) {  // set_fraction
        // Clause 6 (each interpolator): one keyValue per key; said once, then interpolated with
        // the values there are (a missing one repeats the last).
        if (std::size_t keys = 0, values = 0; !s.warned && key_values_misfit(s, keys, values)) {
          s.warned = true;
          diagnose(RuntimeCode::InterpolatorKeys, s.node,
                   describe(s.node) + ": " + std::to_string(keys) + " key(s), " +
                       std::to_string(values) + " keyValue(s)");
        }
        vrml::Value out;
        if (interpolate(s, std::get<float>(v), out))
          send(node, field(s.node, "value_changed"), out);
        return;
      }
      break;
  }
  if (decl.access == vrml::AccessType::ExposedField) {
    set_field(node, f, v);
    send(node, f, v);  // x_changed
    return;
  }
  // A grouping node's addChildren and removeChildren (clause 4.6.5): children gains the nodes it
  // does not hold yet, or loses those it holds; children_changed says the result.
  const bool add = decl.name == "addChildren";
  if (decl.access != vrml::AccessType::EventIn || (!add && decl.name != "removeChildren")) return;
  const int kids = s.node->type->find_exact("children");
  const auto* given = std::get_if<std::vector<vrml::Node*>>(&v);
  if (kids < 0 || !given) return;
  const auto k = static_cast<std::uint16_t>(kids);
  auto* held = std::get_if<std::vector<vrml::Node*>>(&nodes_[node].fields[k]);
  if (!held) return;
  std::vector<vrml::Node*> now = *held;
  for (vrml::Node* c : *given) {
    const auto at = std::find(now.begin(), now.end(), c);
    if (add && c && at == now.end()) now.push_back(c);
    if (!add && at != now.end()) now.erase(at);
  }
  if (now == *held) return;
  const vrml::Value out(std::move(now));
  set_field(node, k, out);
  send(node, k, out);
}

void Runtime::begin_step(double now) {
  if (started_ && now < now_) now = now_;
  now_ = now;
  started_ = true;
  ++step_;
  queue_.clear();
  if (step_ == 1) bind_at_load();
}

int Runtime::bindable_type(const vrml::Node* n) {
  static const std::string_view types[] = {"Viewpoint", "NavigationInfo", "Background", "Fog"};
  for (int i = 0; i < 4; ++i)
    if (n->type->name == types[i]) return i;
  return -1;
}

Runtime::BoundNode Runtime::bound(std::string_view type) const {
  for (int i = 0; i < 4; ++i) {
    const std::vector<std::uint32_t>& st = bind_stacks_[i];
    if (st.empty()) continue;
    const NodeState& top = nodes_[st.back()];
    if (top.node->type->name == type) return {top.node, top.frame};
  }
  return {};
}

void Runtime::bind_at_load() {
  // The first of each type in the file is bound at load (4.6.10): the states are collected in
  // file order, the top level first. Those of Inline worlds are not bound at load (6.25).
  for (std::uint32_t id = 0; id < nodes_.size(); ++id)
    if (nodes_[id].kind == Kind::Bindable && !nodes_[id].world &&
        nodes_[id].node->type->kind == vrml::NodeKind::Builtin)
      if (const int t = bindable_type(nodes_[id].node); t >= 0 && bind_stacks_[t].empty())
        bind(id, true);
}

void Runtime::bind(std::uint32_t id, bool on) {
  const int t = bindable_type(nodes_[id].node);
  if (t < 0) return;
  std::vector<std::uint32_t>& st = bind_stacks_[t];
  const auto is_bound = [&](std::uint32_t who, bool b) {
    send(who, field(nodes_[who].node, "isBound"), vrml::Value(b));
    if (b) send(who, field(nodes_[who].node, "bindTime"), vrml::Value(now_));
  };
  const auto at = std::find(st.begin(), st.end(), id);
  if (on) {
    if (!st.empty() && st.back() == id) return;  // already on top: nothing happens
    if (!st.empty()) is_bound(st.back(), false);
    if (at != st.end()) st.erase(at);  // moved to the top
    st.push_back(id);
    is_bound(id, true);
    ++binds_;
    return;
  }
  if (at == st.end()) return;  // not on the stack: ignored
  const bool top = st.back() == id;
  st.erase(at);
  if (!top) return;  // removed from below the top: nothing is sent
  is_bound(id, false);
  if (!st.empty()) is_bound(st.back(), true);
  ++binds_;
}

void Runtime::drain() {
  for (std::size_t i = 0; i < queue_.size(); ++i) {
    if (budget_ == 0) {
      cut_ = true;
      break;
    }
    --budget_;
    const Event e = std::move(queue_[i]);  // receive() may grow the queue
    receive(e.node, e.field, e.value);
    // Scripts that a Script made (createVrmlFromString) start once that call is over, before
    // any event reaches them (clause 4.12.3), in the same timestamp.
    if (scripts_loaded_to_ < nodes_.size() && options_.scripts && step_ >= 1 && loaded_)
      load_scripts();
  }
  queue_.clear();
}

StepStats Runtime::advance(double now) {
  ++epoch_;
  changed_.clear();
  changed_in_bodies_.clear();
  stats_ = {};
  budget_ = options_.max_events_per_step;
  cut_ = false;
  const bool load = !started_;
  // Each pointer input in its own timestamp, each with its cascade and eventsProcessed.
  std::vector<PointerInput> inputs;
  inputs.swap(pointer_queue_);
  for (const PointerInput& in : inputs) {
    if (in.time > now) continue;  // a caller's mistake: a pointer from the future is dropped
    begin_step(in.time);
    if (load && step_ == 1 && options_.scripts) load_scripts();
    loaded_ = true;
    process_pointer(in);
    drain();
    if (!script_touched_.empty()) {
      script_events_processed();
      drain();
    }
  }
  begin_step(now);
  // The load: Scripts are read and initialized before any event reaches them (clause 4.12.3);
  // what initialize() sends goes first. Then events from outside (a set_startTime of now starts
  // a TimeSensor at this tick), then the TimeSensors, each with its cascade, in one timestamp.
  if (step_ == 1 && options_.scripts) load_scripts();
  loaded_ = true;
  queue_.insert(queue_.end(), std::make_move_iterator(posted_.begin()),
                std::make_move_iterator(posted_.end()));
  posted_.clear();
  drain();
  for (std::uint32_t ts : time_sensors_) time_sensor_tick(ts, load);
  drain();
  if (has_viewer_) {
    process_viewer();
    drain();
  }
  if (!posted_after_.empty()) {
    queue_.insert(queue_.end(), std::make_move_iterator(posted_after_.begin()),
                  std::make_move_iterator(posted_after_.end()));
    posted_after_.clear();
    drain();
  }
  // eventsProcessed once per Script that got events, then what it sent (clause 4.12.4).
  if (!script_touched_.empty()) {
    script_events_processed();
    drain();
  }
  if (cut_)
    diagnose(RuntimeCode::CascadeLimit, nullptr,
             "at time " + std::to_string(now) + ": over " +
                 std::to_string(options_.max_events_per_step) + " events");
  return stats_;
}

}  // namespace hanim::runtime
