// The event cascade, exposedField semantics and the node table of the runtime (runtime.hpp).
#include "hanim/runtime/runtime.hpp"

#include <algorithm>
#include <utility>

#include "hanim/core/diagnostics.hpp"
#include "hanim/vrml/instance.hpp"
#include "interpolate.hpp"

namespace hanim::runtime {

namespace {

constexpr core::CodeText<RuntimeCode> kRows[] = {
    {RuntimeCode::ScriptNotRun, "script-not-run", "Scripts do not run yet; its events are dropped"},
    {RuntimeCode::CascadeLimit, "cascade-limit",
     "an event cascade passed the limit of events per timestamp; the rest was dropped"},
    {RuntimeCode::BadPost, "bad-post", "an event that no node of the world can receive"},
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

std::string_view code_name(RuntimeCode code) {
  return kCodes.name(code);
}
std::string_view message_text(RuntimeCode code) {
  return kCodes.text(code);
}

Runtime::Runtime(const vrml::Scene& scene, RuntimeOptions options)
    : scene_(scene), options_(options) {
  for (const vrml::Node* root : scene_.roots()) collect(root, nullptr, 0);
  routes_.resize(nodes_.size());
  is_in_.resize(nodes_.size());
  is_out_.resize(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const std::size_t count = nodes_[i].node->type->fields.size();
    routes_[i].resize(count);
    is_in_[i].resize(count);
    is_out_[i].resize(count);
  }
  for (const vrml::Route& r : scene_.routes) add_route(r, nullptr);
  // Each PROTO body expanded: its ROUTEs between its own nodes, and its IS connections.
  for (const vrml::InstanceFrame* f : expanded_)
    for (const vrml::Route& r : f->decl->routes) add_route(r, f);
  connect_is();
  slot_base_.resize(nodes_.size());
  std::uint32_t slots = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    slot_base_[i] = slots;
    slots += static_cast<std::uint32_t>(nodes_[i].fields.size());
  }
  sent_stamp_.assign(slots, 0);
  changed_stamp_.assign(nodes_.size(), 0);
}

Runtime::~Runtime() = default;

std::uint32_t Runtime::find_state(const vrml::Node* n, const vrml::InstanceFrame* frame) const {
  if (!frame) {
    const auto it = index_.find(n);
    return it == index_.end() ? kNone : it->second;
  }
  const auto it = body_index_.find({n, frame});
  return it == body_index_.end() ? kNone : it->second;
}

void Runtime::add_route(const vrml::Route& r, const vrml::InstanceFrame* frame) {
  const std::uint32_t from = find_state(r.from, frame), to = find_state(r.to, frame);
  if (from == kNone || to == kNone) return;
  if (r.from_field >= routes_[from].size()) return;
  auto& targets = routes_[from][r.from_field];
  const Target t{to, r.to_field};
  // A ROUTE written twice is one route (clause 4.10.2).
  if (std::none_of(targets.begin(), targets.end(),
                   [&](const Target& x) { return x.node == t.node && x.field == t.field; })) {
    targets.push_back(t);
    ++route_count_;
  }
}

void Runtime::connect_is() {
  for (std::uint32_t id = 0; id < nodes_.size(); ++id) {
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

void Runtime::collect(const vrml::Node* n, const vrml::InstanceFrame* frame, int depth) {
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
  if (s.kind == Kind::TimeSensor) time_sensors_.push_back(id);
  nodes_.push_back(std::move(s));
  // Children through the values (the views point into the Scene: nodes_ may move meanwhile).
  for (const vrml::FieldView& v : views) {
    if (!v.value) continue;
    if (const auto* one = std::get_if<vrml::Node*>(v.value)) collect(*one, v.frame, depth + 1);
    if (const auto* many = std::get_if<std::vector<vrml::Node*>>(v.value))
      for (const vrml::Node* k : *many) collect(k, v.frame, depth + 1);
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
    if (st.kind == vrml::Statement::Kind::Node) collect(st.node, inner, depth + 1);
}

void Runtime::diagnose(RuntimeCode code, const vrml::Node* node, std::string detail) {
  diagnostics_.push_back({code, std::move(detail), node});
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

const vrml::InstanceFrame* Runtime::frame(const vrml::Node* instance,
                                          const vrml::InstanceFrame* outer) const {
  return frames_.find(instance, vrml::instance_implementation(instance), outer);
}

void Runtime::set_field(std::uint32_t node, std::uint16_t f, const vrml::Value& v) {
  nodes_[node].fields[f] = v;
  if (changed_stamp_[node] != step_) {
    changed_stamp_[node] = step_;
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
    case Kind::Script:
      if (!s.warned) {
        s.warned = true;
        diagnose(RuntimeCode::ScriptNotRun, s.node, describe(s.node));
      }
      return;
    case Kind::TimeSensor: {
      const vrml::Node* n = s.node;
      if (s.active) {
        // Ignored while running (clause 4.6.9): a new start or cycle, and a stop before start.
        if (f == field(n, "startTime") || f == field(n, "cycleInterval")) return;
        if (f == field(n, "stopTime") &&
            std::get<double>(v) <= std::get<double>(s.fields[field(n, "startTime")]))
          return;
      }
      set_field(node, f, v);
      send(node, f, v);
      if (f == field(n, "enabled") && !std::get<bool>(v) && s.active) {
        // Disabled while running: the outputs of now, then isActive FALSE.
        const double start = std::get<double>(s.fields[field(n, "startTime")]);
        const double ci = std::get<double>(s.fields[field(n, "cycleInterval")]);
        send(node, field(n, "fraction_changed"),
             vrml::Value(float(cycle_fraction(now_, start, ci))));
        send(node, field(n, "time"), vrml::Value(now_));
        nodes_[node].active = false;
        send(node, field(n, "isActive"), vrml::Value(false));
      }
      return;
    }
    case Kind::Generic:
      break;
    default:                                           // the interpolators
      if (decl.access == vrml::AccessType::EventIn) {  // set_fraction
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
  }
  // Other eventIns (Group's addChildren, a Viewpoint's set_bind, ...): not run yet.
}

StepStats Runtime::advance(double now) {
  if (started_ && now < now_) now = now_;
  now_ = now;
  started_ = true;
  ++step_;
  changed_.clear();
  changed_in_bodies_.clear();
  stats_ = {};
  queue_.clear();
  std::size_t budget = options_.max_events_per_step;
  bool cut = false;
  const auto drain = [&] {
    for (std::size_t i = 0; i < queue_.size(); ++i) {
      if (budget == 0) {
        cut = true;
        break;
      }
      --budget;
      const Event e = std::move(queue_[i]);  // receive() may grow the queue
      receive(e.node, e.field, e.value);
    }
    queue_.clear();
  };
  // Events from outside first (a set_startTime of now starts a TimeSensor at this tick), then
  // the TimeSensors, each with its cascade, all in one timestamp.
  std::swap(queue_, posted_);
  drain();
  for (std::uint32_t ts : time_sensors_) time_sensor_tick(ts);
  drain();
  if (cut)
    diagnose(RuntimeCode::CascadeLimit, nullptr,
             "at time " + std::to_string(now) + ": over " +
                 std::to_string(options_.max_events_per_step) + " events");
  return stats_;
}

}  // namespace hanim::runtime
