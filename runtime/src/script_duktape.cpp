// The Duktape ScriptEngine (script.hpp): one heap per Script node, with its own allocator (the
// memory limit), the execution-timeout hook (the CPU limit) and the Annex C prelude. Every call
// into Duktape runs inside duk_safe_call, and Duktape is built with C++ exceptions, so a script's
// error unwinds our frames properly and ends as a ScriptFailure.
#include <duktape.h>
#include <time.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "hanim/runtime/script.hpp"
#include "script_common.hpp"

namespace hanim::runtime {
namespace detail {
extern const std::string_view kPrelude;
}

namespace {

using detail::is_builtin_script_field;
using detail::single_of;

// Duktape calls the timeout hook once per this many bytecode steps (DUK_HTHREAD_INTCTR_DEFAULT
// in duktape.c); its countdown runs on across calls, so a call's first check comes after 0 to this
// many of its steps.
constexpr double kStepsPerCheck = 256 * 1024;

// Whether the thread's CPU clock is one: emscripten's CLOCK_THREAD_CPUTIME_ID is performance.now(),
// wall time, as a page has no CPU clock.
#ifdef __EMSCRIPTEN__
constexpr bool kHasCpuClock = false;
#else
constexpr bool kHasCpuClock = true;
#endif

bool counts_steps(ScriptLimits::Meter m) {
  return m == ScriptLimits::Meter::Steps || (m == ScriptLimits::Meter::Auto && !kHasCpuClock);
}

double seconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

class DukScript;

// The heap's user data: what the allocator, the timeout hook and the native functions share.
struct HeapState {
  std::size_t used = 0, limit = 0;
  bool refused = false;  // an allocation was refused for the limit during the current call
  // The CPU limit of the call running. The thread's CPU clock is a system call (a few hundred ns
  // on this VM, 19 % of a short call), so a call starts with the cheap monotonic clock only; the
  // CPU clock is first read at the call's first timeout check (Duktape's interrupt, every 256K
  // instructions), and the wall time until then counts as CPU time (it bounds it).
  double budget = 0;      // seconds; 0 while no call runs
  double wall_start = 0;  // CLOCK_MONOTONIC at the call's start
  double before_cpu = 0;  // wall seconds from the start to the first check
  double cpu_first = -1;  // the thread's CPU clock at the first check; -1: not read yet
  // The Steps meter (ScriptLimits::Meter): the call's timeout checks so far, and how many mean
  // its steps are spent.
  bool steps = false;
  std::uint64_t checks = 0, checks_budget = 0;
  bool timed_out = false;
  DukScript* script = nullptr;
};

// Allocations carry their size in front, so the heap's total is exact.
constexpr std::size_t kHeader = alignof(std::max_align_t);

std::size_t stored_size(void* p) {
  std::size_t n;
  std::memcpy(&n, static_cast<char*>(p) - kHeader, sizeof n);
  return n;
}

void* heap_alloc(void* udata, duk_size_t size) {
  auto* h = static_cast<HeapState*>(udata);
  if (size == 0) return nullptr;
  if (size > h->limit || h->used > h->limit - size) {
    h->refused = true;
    return nullptr;
  }
  char* p = static_cast<char*>(std::malloc(kHeader + size));
  if (!p) return nullptr;
  std::memcpy(p, &size, sizeof size);
  h->used += size;
  return p + kHeader;
}

void heap_free(void* udata, void* ptr) {
  if (!ptr) return;
  auto* h = static_cast<HeapState*>(udata);
  h->used -= stored_size(ptr);
  std::free(static_cast<char*>(ptr) - kHeader);
}

void* heap_realloc(void* udata, void* ptr, duk_size_t size) {
  if (!ptr) return heap_alloc(udata, size);
  if (size == 0) {
    heap_free(udata, ptr);
    return nullptr;
  }
  auto* h = static_cast<HeapState*>(udata);
  const std::size_t old = stored_size(ptr);
  if (size > old && (size - old > h->limit || h->used > h->limit - (size - old))) {
    h->refused = true;
    return nullptr;
  }
  char* p = static_cast<char*>(std::realloc(static_cast<char*>(ptr) - kHeader, kHeader + size));
  if (!p) return nullptr;
  std::memcpy(p, &size, sizeof size);
  h->used = h->used - old + size;
  return p + kHeader;
}

// Duktape's fatal errors (its own invariants broken, an error outside a protected call): thrown
// to our wrapper, which stops using the heap.
struct FatalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
[[noreturn]] void heap_fatal(void*, const char* msg) {
  throw FatalError(msg ? msg : "Duktape fatal error");
}

// The node behind an SFNode object, under a hidden key.
constexpr const char* kNodeKey = DUK_HIDDEN_SYMBOL("node");

void push_new(duk_context* ctx, const char* ctor, std::initializer_list<double> args) {
  duk_get_global_string(ctx, ctor);
  for (double a : args) duk_push_number(ctx, a);
  duk_new(ctx, duk_idx_t(args.size()));
}

// An SFNode: one Proxy per node and heap (kept in the stash, so the same node is the same
// object and == works), whose properties are the node's members (the prelude's __wrapNode).
void push_node(duk_context* ctx, vrml::Node* n) {
  if (!n) return duk_push_null(ctx);
  char key[32];
  std::snprintf(key, sizeof key, "%p", static_cast<void*>(n));
  duk_push_global_stash(ctx);
  if (!duk_get_prop_string(ctx, -1, "nodes")) {
    duk_pop(ctx);
    duk_push_object(ctx);
    duk_dup_top(ctx);
    duk_put_prop_string(ctx, -3, "nodes");
  }
  if (duk_get_prop_string(ctx, -1, key)) {
    duk_remove(ctx, -2);  // nodes
    duk_remove(ctx, -2);  // stash
    return;
  }
  duk_pop(ctx);
  duk_get_prop_string(ctx, -2, "wrapNode");
  duk_push_object(ctx);
  duk_push_pointer(ctx, n);
  duk_put_prop_string(ctx, -2, kNodeKey);
  duk_push_string(ctx, n->type ? n->type->name.c_str() : "");
  duk_put_prop_string(ctx, -2, "typeName");
  duk_call(ctx, 1);
  duk_dup_top(ctx);
  duk_put_prop_string(ctx, -3, key);
  duk_remove(ctx, -2);  // nodes
  duk_remove(ctx, -2);  // stash
}

template <class T>
void push_one(duk_context* ctx, const T& v) {
  if constexpr (std::is_same_v<T, bool>)
    duk_push_boolean(ctx, v);
  else if constexpr (std::is_arithmetic_v<T>)
    duk_push_number(ctx, double(v));
  else if constexpr (std::is_same_v<T, std::string>)
    duk_push_lstring(ctx, v.data(), v.size());
  else if constexpr (std::is_same_v<T, vrml::Vec2f>)
    push_new(ctx, "SFVec2f", {v.x, v.y});
  else if constexpr (std::is_same_v<T, vrml::Vec3f>)
    push_new(ctx, "SFVec3f", {v.x, v.y, v.z});
  else if constexpr (std::is_same_v<T, vrml::Color>)
    push_new(ctx, "SFColor", {v.r, v.g, v.b});
  else if constexpr (std::is_same_v<T, vrml::Rotation>)
    push_new(ctx, "SFRotation", {v.x, v.y, v.z, v.angle});
  else if constexpr (std::is_same_v<T, vrml::Node*>)
    push_node(ctx, v);
  else if constexpr (std::is_same_v<T, vrml::Image>) {
    duk_get_global_string(ctx, "SFImage");
    duk_push_int(ctx, v.width);
    duk_push_int(ctx, v.height);
    duk_push_int(ctx, v.components);
    const duk_idx_t arr = duk_push_array(ctx);
    for (std::size_t i = 0; i < v.pixels.size(); ++i) {
      duk_push_number(ctx, double(std::int32_t(v.pixels[i])));
      duk_put_prop_index(ctx, arr, duk_uarridx_t(i));
    }
    duk_new(ctx, 4);
  }
}

const char* mf_ctor(vrml::FieldType t) {
  using F = vrml::FieldType;
  switch (t) {
    case F::MFColor:
      return "MFColor";
    case F::MFFloat:
      return "MFFloat";
    case F::MFInt32:
      return "MFInt32";
    case F::MFNode:
      return "MFNode";
    case F::MFRotation:
      return "MFRotation";
    case F::MFString:
      return "MFString";
    case F::MFTime:
      return "MFTime";
    case F::MFVec2f:
      return "MFVec2f";
    default:
      return "MFVec3f";
  }
}

// Pushes `value` as the Annex C object of its type.
void push_value(duk_context* ctx, const vrml::Value& value) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (requires {
                        v.size();
                        typename T::value_type;
                      } &&
                      !std::is_same_v<T, std::string>) {
          duk_get_global_string(ctx, mf_ctor(vrml::type_of(value)));
          const duk_idx_t arr = duk_push_array(ctx);
          for (std::size_t i = 0; i < v.size(); ++i) {
            push_one(ctx, typename T::value_type(v[i]));
            duk_put_prop_index(ctx, arr, duk_uarridx_t(i));
          }
          duk_new(ctx, 1);
        } else {
          push_one(ctx, v);
        }
      },
      value);
}

double number_at(duk_context* ctx, duk_idx_t obj, duk_uarridx_t i) {
  duk_get_prop_index(ctx, obj, i);
  const double d = duk_to_number(ctx, -1);
  duk_pop(ctx);
  return d;
}

// Components 0..n-1 of the vector-like object at `obj`: by the names of the Annex C object when
// it has the first one (a plain data property, no getter to run), else by index (an array).
template <std::size_t N>
std::array<float, N> components(duk_context* ctx, duk_idx_t obj,
                                const std::array<const char*, N>& names) {
  std::array<float, N> out{};
  const bool named = duk_get_prop_string(ctx, obj, names[0]);
  duk_pop(ctx);
  for (std::size_t i = 0; i < N; ++i) {
    if (named)
      duk_get_prop_string(ctx, obj, names[i]);
    else
      duk_get_prop_index(ctx, obj, duk_uarridx_t(i));
    const double d = duk_to_number(ctx, -1);
    duk_pop(ctx);
    out[i] = d == d ? float(d) : 0.0f;
  }
  return out;
}

double number_prop(duk_context* ctx, duk_idx_t obj, const char* key) {
  duk_get_prop_string(ctx, obj, key);
  const double d = duk_to_number(ctx, -1);
  duk_pop(ctx);
  return d;
}

// The VRML value of the JS value at `idx`, as type `t` (numbers coerced as ECMAScript does;
// a component that is missing reads as NaN and is stored as 0).
vrml::Value read_one(duk_context* ctx, duk_idx_t idx, vrml::FieldType t) {
  using F = vrml::FieldType;
  idx = duk_normalize_index(ctx, idx);
  const auto f = [](double d) { return d == d ? float(d) : 0.0f; };
  const bool object = duk_is_object(ctx, idx);
  switch (t) {
    case F::SFBool:
      return bool(duk_to_boolean(ctx, idx));
    case F::SFInt32:
      return std::int32_t(duk_to_int32(ctx, idx));
    case F::SFFloat:
      return f(duk_to_number(ctx, idx));
    case F::SFTime:
      return double(duk_to_number(ctx, idx));
    case F::SFString: {
      duk_size_t n = 0;
      const char* s = duk_to_lstring(ctx, idx, &n);
      return std::string(s, n);
    }
    case F::SFVec2f: {
      if (!object) return vrml::Vec2f{};
      const auto c = components<2>(ctx, idx, {"x", "y"});
      return vrml::Vec2f{c[0], c[1]};
    }
    case F::SFVec3f: {
      if (!object) return vrml::Vec3f{};
      const auto c = components<3>(ctx, idx, {"x", "y", "z"});
      return vrml::Vec3f{c[0], c[1], c[2]};
    }
    case F::SFColor: {
      if (!object) return vrml::Color{};
      const auto c = components<3>(ctx, idx, {"r", "g", "b"});
      return vrml::Color{c[0], c[1], c[2]};
    }
    case F::SFRotation: {
      if (!object) return vrml::Rotation{};
      const auto c = components<4>(ctx, idx, {"x", "y", "z", "angle"});
      return vrml::Rotation{c[0], c[1], c[2], c[3]};
    }
    case F::SFImage: {
      vrml::Image im;
      if (!object) return im;
      im.width = std::int32_t(number_prop(ctx, idx, "x"));
      im.height = std::int32_t(number_prop(ctx, idx, "y"));
      im.components = std::int32_t(number_prop(ctx, idx, "comp"));
      duk_get_prop_string(ctx, idx, "array");
      const auto n = duk_is_object(ctx, -1) ? duk_get_length(ctx, -1) : 0;
      for (duk_size_t i = 0; i < n; ++i)
        im.pixels.push_back(std::uint32_t(std::int32_t(number_at(ctx, -1, duk_uarridx_t(i)))));
      duk_pop(ctx);
      return im;
    }
    case F::SFNode: {
      vrml::Node* n = nullptr;
      if (object && duk_get_prop_string(ctx, idx, kNodeKey))
        n = static_cast<vrml::Node*>(duk_get_pointer(ctx, -1));
      duk_pop(ctx);
      return n;
    }
    default:
      break;
  }
  // An MF type: each element as its SF type; a single value stands for a list of one.
  return detail::mf_from_elements(
      t,
      [&](const auto& add) {
        if (object && !duk_is_function(ctx, idx) &&
            (duk_is_array(ctx, idx) || duk_has_prop_string(ctx, idx, "length"))) {
          const duk_size_t n = duk_get_length(ctx, idx);
          for (duk_size_t i = 0; i < n; ++i) {
            duk_get_prop_index(ctx, idx, duk_uarridx_t(i));
            add(duk_idx_t(-1));
            duk_pop(ctx);
          }
        } else if (!duk_is_null_or_undefined(ctx, idx)) {
          add(idx);
        }
      },
      [&](duk_idx_t at) {
        // An element never assigned (a list made longer through length) is the type's default
        // (C.6.8), not "undefined" or NaN.
        if (duk_is_undefined(ctx, at)) return vrml::make_value(single_of(t));
        return read_one(ctx, at, single_of(t));
      });
}

std::string format_ms(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", ms);
  return buf;
}

class DukScript final : public ScriptInstance {
 public:
  DukScript(const vrml::Node& node, std::string name, ScriptHost& host, const ScriptLimits& l)
      : node_(node), name_(std::move(name)), host_(host), limits_(l) {
    state_.limit = l.memory_bytes;
    state_.script = this;
  }
  ~DukScript() override {
    // After a fatal error the heap may be inconsistent: it is left, not walked.
    if (ctx_ && !dead_) duk_destroy_heap(ctx_);
  }

  bool load(std::string_view code, ScriptFailure& failure) {
    ctx_ = duk_create_heap(heap_alloc, heap_realloc, heap_free, &state_, heap_fatal);
    if (!ctx_) {
      failure = {ScriptOutcome::OutOfMemory, "could not make a script heap", 0};
      return false;
    }
    code_ = code;
    return run(failure, [](duk_context* ctx, void* self) -> duk_ret_t {
      static_cast<DukScript*>(self)->setup(ctx);
      return 0;
    });
  }

  bool initialize(ScriptFailure& failure) override { return call_named("initialize", failure); }
  bool events_processed(ScriptFailure& failure) override {
    return call_named("eventsProcessed", failure);
  }
  bool shutdown(ScriptFailure& failure) override { return call_named("shutdown", failure); }
  bool has_events_processed() const override { return has_events_processed_; }

  bool event(int field_index, const vrml::Value& value, double timestamp,
             ScriptFailure& failure) override {
    pending_field_ = field_index;
    pending_value_ = &value;
    pending_time_ = timestamp;
    return run(failure, [](duk_context* ctx, void* self) -> duk_ret_t {
      auto* s = static_cast<DukScript*>(self);
      const vrml::FieldDecl& d = s->node_.type->fields[std::size_t(s->pending_field_)];
      if (!duk_get_global_lstring(ctx, d.name.data(), d.name.size()) || !duk_is_function(ctx, -1))
        return 0;  // a script without the function ignores the event
      push_value(ctx, *s->pending_value_);
      duk_push_number(ctx, s->pending_time_);
      duk_call(ctx, 2);
      return 0;
    });
  }

 private:
  struct Out {
    int field;
    vrml::FieldType type;
    vrml::Value last;
    bool object;  // held as an object (vectors, rotations, colours, images, MF lists)
  };

  // Runs `body` protected, under the limits, then sends the eventOuts the call assigned.
  bool run(ScriptFailure& failure, duk_ret_t (*body)(duk_context*, void*)) {
    if (dead_ || !ctx_) {
      failure = {ScriptOutcome::Exception, "the script is not running", 0};
      return false;
    }
    state_.refused = false;
    state_.timed_out = false;
    state_.budget = limits_.cpu_ms_per_call * 1e-3;
    state_.wall_start = seconds(CLOCK_MONOTONIC);
    state_.cpu_first = -1;
    state_.steps = counts_steps(limits_.cpu_meter);
    state_.checks = 0;
    // One check more than the budget's steps, as the first comes after 0 to kStepsPerCheck.
    state_.checks_budget =
        1 + std::uint64_t(std::ceil(limits_.cpu_ms_per_call * kScriptStepsPerMs / kStepsPerCheck));
    bool ok = false;
    try {
      body_ = body;
      // The body, then the eventOuts it assigned, read under the same limits (a getter of the
      // script's may run), in one protected call.
      ok = duk_safe_call(
               ctx_,
               [](duk_context* ctx, void* self) -> duk_ret_t {
                 auto* s = static_cast<DukScript*>(self);
                 s->body_(ctx, self);
                 s->collect_outputs(ctx);
                 return 0;
               },
               this, 0, 1) == DUK_EXEC_SUCCESS;
      if (!ok) describe_error(failure);
      duk_pop(ctx_);
    } catch (const std::exception& e) {
      dead_ = true;
      failure = {ScriptOutcome::Exception, std::string("fatal: ") + e.what(), 0};
    }
    state_.budget = 0;
    if (ok) {
      for (auto& [field, value] : emitted_) host_.emit(field, std::move(value));
    }
    emitted_.clear();
    return ok;
  }

  void describe_error(ScriptFailure& failure) {
    failure.outcome = state_.timed_out ? ScriptOutcome::Timeout
                      : state_.refused ? ScriptOutcome::OutOfMemory
                                       : ScriptOutcome::Exception;
    failure.line = 0;
    if (duk_is_error(ctx_, -1)) {
      duk_get_prop_string(ctx_, -1, "lineNumber");
      failure.line = duk_is_number(ctx_, -1) ? int(duk_get_int(ctx_, -1)) : 0;
      duk_pop(ctx_);
    }
    failure.message = duk_safe_to_string(ctx_, -1);  // replaces the error with its text
    if (failure.outcome == ScriptOutcome::Timeout)
      failure.message =
          "ran over its " + format_ms(limits_.cpu_ms_per_call) + " ms (" + failure.message + ")";
  }

  bool call_named(const char* fn, ScriptFailure& failure) {
    pending_name_ = fn;
    return run(failure, [](duk_context* ctx, void* self) -> duk_ret_t {
      auto* s = static_cast<DukScript*>(self);
      if (!duk_get_global_string(ctx, s->pending_name_) || !duk_is_function(ctx, -1)) return 0;
      duk_push_number(ctx, s->host_.now());
      duk_call(ctx, 1);
      return 0;
    });
  }

  void setup(duk_context* ctx) {
    duk_push_lstring(ctx, detail::kPrelude.data(), detail::kPrelude.size());
    duk_push_string(ctx, "prelude.js");
    duk_compile(ctx, 0);
    duk_call(ctx, 0);
    duk_pop(ctx);
    install_browser(ctx);
    // The Script's fields and eventOuts as globals; eventOuts through a setter that marks them.
    const auto& fields = node_.type->fields;
    duk_push_global_object(ctx);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const vrml::FieldDecl& d = fields[i];
      if (is_builtin_script_field(d.name)) continue;
      if (d.access == vrml::AccessType::Field || d.access == vrml::AccessType::ExposedField) {
        const vrml::Value* v = host_.own_field(int(i));
        push_value(ctx, v ? *v : d.default_value);
        duk_put_global_lstring(ctx, d.name.data(), d.name.size());
      }
      if (d.access == vrml::AccessType::EventOut) {
        outs_.push_back({int(i), d.type, vrml::make_value(d.type), !detail::is_primitive(d.type)});
        duk_push_global_stash(ctx);
        push_value(ctx, outs_.back().last);
        duk_put_prop_index(ctx, -2, duk_uarridx_t(outs_.size() - 1));
        duk_pop(ctx);
        duk_push_lstring(ctx, d.name.data(), d.name.size());
        duk_push_c_function(ctx, out_get, 0);
        duk_set_magic(ctx, -1, duk_int_t(outs_.size() - 1));
        duk_push_c_function(ctx, out_set, 1);
        duk_set_magic(ctx, -1, duk_int_t(outs_.size() - 1));
        duk_def_prop(
            ctx, -4,
            DUK_DEFPROP_HAVE_GETTER | DUK_DEFPROP_HAVE_SETTER | DUK_DEFPROP_SET_ENUMERABLE);
      }
    }
    duk_pop(ctx);
    assigned_.assign(outs_.size(), false);
    duk_push_lstring(ctx, code_.data(), code_.size());
    duk_push_lstring(ctx, name_.data(), name_.size());
    duk_compile(ctx, 0);
    duk_call(ctx, 0);
    duk_pop(ctx);
    duk_get_global_string(ctx, "eventsProcessed");
    has_events_processed_ = duk_is_function(ctx, -1);
    duk_pop(ctx);
    // The load's own assignments (top-level code) are not events: they set the start values.
    collect_outputs(ctx);
    emitted_.clear();
  }

  static DukScript& self_of(duk_context* ctx) {
    duk_memory_functions m{};
    duk_get_memory_functions(ctx, &m);
    return *static_cast<HeapState*>(m.udata)->script;
  }

  static duk_ret_t out_get(duk_context* ctx) {
    const duk_int_t i = duk_get_current_magic(ctx);
    duk_push_global_stash(ctx);
    duk_get_prop_index(ctx, -1, duk_uarridx_t(i));
    return 1;
  }
  static duk_ret_t out_set(duk_context* ctx) {
    const duk_int_t i = duk_get_current_magic(ctx);
    DukScript& s = self_of(ctx);
    // Stored as its field type's object, so a later v[0] = ... edits a vector, not a number.
    vrml::Value v = read_one(ctx, 0, s.outs_[std::size_t(i)].type);
    duk_push_global_stash(ctx);
    push_value(ctx, v);
    duk_put_prop_index(ctx, -2, duk_uarridx_t(i));
    s.assigned_[std::size_t(i)] = true;
    return 0;
  }

  // Each eventOut assigned in this call, or changed in place (translation_out[0] = 1), is sent.
  void collect_outputs(duk_context* ctx) {
    duk_push_global_stash(ctx);
    for (std::size_t i = 0; i < outs_.size(); ++i) {
      // A number, boolean or string cannot change in place: only an assignment sends it.
      if (!assigned_[i] && !outs_[i].object) continue;
      duk_get_prop_index(ctx, -1, duk_uarridx_t(i));
      vrml::Value v = read_one(ctx, -1, outs_[i].type);
      duk_pop(ctx);
      if (assigned_[i] || !(v == outs_[i].last)) {
        outs_[i].last = v;
        emitted_.emplace_back(outs_[i].field, std::move(v));
      }
      assigned_[i] = false;
    }
    duk_pop(ctx);
  }

  void install_browser(duk_context* ctx) {
    struct Fn {
      const char* name;
      duk_c_function fn;
      duk_idx_t nargs;
    };
    static const Fn fns[] = {
        {"getName",
         [](duk_context* c) -> duk_ret_t {
           duk_push_string(c, "hanim-view");
           return 1;
         },
         0},
        {"getVersion",
         [](duk_context* c) -> duk_ret_t {
           duk_push_string(c, HANIM_VERSION);
           return 1;
         },
         0},
        {"getCurrentTime",
         [](duk_context* c) -> duk_ret_t {
           duk_push_number(c, self_of(c).host_.now());
           return 1;
         },
         0},
        {"getCurrentSpeed",
         [](duk_context* c) -> duk_ret_t {
           duk_push_number(c, self_of(c).host_.speed());
           return 1;
         },
         0},
        {"getCurrentFrameRate",
         [](duk_context* c) -> duk_ret_t {
           duk_push_number(c, self_of(c).host_.frame_rate());
           return 1;
         },
         0},
        {"getWorldURL",
         [](duk_context* c) -> duk_ret_t {
           const std::string url = self_of(c).host_.world_url();
           duk_push_lstring(c, url.data(), url.size());
           return 1;
         },
         0},
        {"setDescription",
         [](duk_context* c) -> duk_ret_t {
           duk_size_t n = 0;
           const char* s = duk_to_lstring(c, 0, &n);
           self_of(c).host_.set_description(std::string_view(s, n));
           return 0;
         },
         1},
        {"print",
         [](duk_context* c) -> duk_ret_t {
           duk_size_t n = 0;
           const char* s = duk_safe_to_lstring(c, 0, &n);
           self_of(c).host_.print(std::string_view(s, n));
           return 0;
         },
         1},
    };
    static const Fn world_fns[] = {
        {"addRoute", [](duk_context* c) -> duk_ret_t { return route(c, true); }, 4},
        {"deleteRoute", [](duk_context* c) -> duk_ret_t { return route(c, false); }, 4},
        {"createVrmlFromString",
         [](duk_context* c) -> duk_ret_t {
           DukScript& s = self_of(c);
           std::vector<vrml::Node*> nodes;
           std::string why;
           if (!s.host_.create_vrml(string_arg(c, 0), nodes, why))
             return duk_error(c, DUK_ERR_SYNTAX_ERROR, "createVrmlFromString: %s", why.c_str());
           push_value(c, vrml::Value(std::move(nodes)));
           return 1;
         },
         1},
        {"loadURL",
         [](duk_context* c) -> duk_ret_t {
           DukScript& s = self_of(c);
           auto urls =
               std::get<std::vector<std::string>>(read_one(c, 0, vrml::FieldType::MFString));
           auto params =
               std::get<std::vector<std::string>>(read_one(c, 1, vrml::FieldType::MFString));
           s.host_.load_url(std::move(urls), std::move(params));
           return 0;
         },
         2},
    };
    duk_push_object(ctx);
    for (const Fn& f : fns) {
      duk_push_c_function(ctx, f.fn, f.nargs);
      duk_put_prop_string(ctx, -2, f.name);
    }
    for (const Fn& f : world_fns) {
      duk_push_c_function(ctx, f.fn, f.nargs);
      duk_put_prop_string(ctx, -2, f.name);
    }
    duk_put_global_string(ctx, "Browser");
    // The prelude's node wrapper, made here with the two natives it closes over.
    duk_push_global_stash(ctx);
    duk_get_global_string(ctx, "__makeNodeWrapper");
    duk_push_c_function(ctx, node_get, 2);
    duk_push_c_function(ctx, node_set, 3);
    duk_call(ctx, 2);
    duk_put_prop_string(ctx, -2, "wrapNode");
    duk_pop(ctx);
    duk_push_global_object(ctx);
    duk_del_prop_string(ctx, -1, "__makeNodeWrapper");
    duk_pop(ctx);
    duk_get_global_string(ctx, "Browser");
    duk_get_prop_string(ctx, -1, "print");
    duk_dup_top(ctx);
    duk_put_global_string(ctx, "print");
    // Browser.println: X3D's ECMAScript binding, which VRML97 worlds written for Xj3D call.
    duk_put_prop_string(ctx, -2, "println");
    duk_pop(ctx);
  }

  static vrml::Node* node_arg(duk_context* ctx, duk_idx_t i) {
    vrml::Value v = read_one(ctx, i, vrml::FieldType::SFNode);
    vrml::Node* n = std::get<vrml::Node*>(v);
    if (!n) (void)duk_type_error(ctx, "argument %d is not an SFNode", int(i) + 1);
    return n;
  }
  static std::string string_arg(duk_context* ctx, duk_idx_t i) {
    duk_size_t n = 0;
    const char* s = duk_to_lstring(ctx, i, &n);
    return std::string(s, n);
  }

  // node.member: its current value (a copy: editing it does not change the node).
  static duk_ret_t node_get(duk_context* ctx) {
    DukScript& s = self_of(ctx);
    vrml::Node* n = node_arg(ctx, 0);
    const std::string member = string_arg(ctx, 1);
    const vrml::Value* v = s.host_.read(n, member);
    if (!v) return 0;  // undefined
    push_value(ctx, *v);
    return 1;
  }
  // node.member = value: an event into its eventIn (the Script needs directOutput TRUE).
  static duk_ret_t node_set(duk_context* ctx) {
    DukScript& s = self_of(ctx);
    vrml::Node* n = node_arg(ctx, 0);
    const std::string member = string_arg(ctx, 1);
    const auto type = s.host_.member_type(n, member, true);
    if (!type)
      return duk_type_error(ctx, "%s has no eventIn '%s'", n->type->name.c_str(), member.c_str());
    std::string why;
    if (!s.host_.write(n, member, read_one(ctx, 2, *type), why))
      return duk_error(ctx, DUK_ERR_ERROR, "%s", why.c_str());
    return 0;
  }
  static duk_ret_t route(duk_context* ctx, bool add) {
    DukScript& s = self_of(ctx);
    vrml::Node* from = node_arg(ctx, 0);
    const std::string out = string_arg(ctx, 1);
    vrml::Node* to = node_arg(ctx, 2);
    const std::string in = string_arg(ctx, 3);
    std::string why;
    const bool ok = add ? s.host_.add_route(from, out, to, in, why)
                        : s.host_.delete_route(from, out, to, in, why);
    if (!ok)
      return duk_error(ctx, DUK_ERR_ERROR, "%s: %s", add ? "addRoute" : "deleteRoute", why.c_str());
    return 0;
  }

  const vrml::Node& node_;
  std::string name_;
  ScriptHost& host_;
  ScriptLimits limits_;
  HeapState state_;
  duk_context* ctx_ = nullptr;
  bool dead_ = false;
  bool has_events_processed_ = false;
  std::string code_;
  std::vector<Out> outs_;
  std::vector<bool> assigned_;
  std::vector<std::pair<int, vrml::Value>> emitted_;
  // The arguments of the call being made (duk_safe_call passes one pointer).
  int pending_field_ = 0;
  const vrml::Value* pending_value_ = nullptr;
  double pending_time_ = 0;
  const char* pending_name_ = nullptr;
  duk_ret_t (*body_)(duk_context*, void*) = nullptr;
};

class DukEngine final : public ScriptEngine {
 public:
  std::unique_ptr<ScriptInstance> load(const vrml::Node& node, std::string_view code,
                                       std::string_view name, ScriptHost& host,
                                       const ScriptLimits& limits,
                                       ScriptFailure& failure) override {
    auto s = std::make_unique<DukScript>(node, std::string(name), host, limits);
    if (!s->load(code, failure)) return nullptr;
    return s;
  }
  std::string_view name() const override {
    static const std::string n = "Duktape " + std::to_string(DUK_VERSION / 10000) + "." +
                                 std::to_string(DUK_VERSION / 100 % 100) + "." +
                                 std::to_string(DUK_VERSION % 100);
    return n;
  }
};

}  // namespace

std::unique_ptr<ScriptEngine> make_duktape_engine() {
  return std::make_unique<DukEngine>();
}

}  // namespace hanim::runtime

// The execution-timeout hook named in our duk_config.h: true once the call's CPU time is spent
// (and from then on until the call has unwound, as Duktape requires).
int hanim_duktape_timed_out(void* udata) {
  using hanim::runtime::seconds;
  auto* h = static_cast<hanim::runtime::HeapState*>(udata);
  if (!h || h->budget == 0) return 0;
  if (h->timed_out) return 1;
  if (h->steps) {
    // Both the steps and the wall time spent: under load the wall time passes first, and the
    // steps, which a descheduled thread does not take, then decide.
    if (++h->checks > h->checks_budget && seconds(CLOCK_MONOTONIC) - h->wall_start > h->budget)
      h->timed_out = true;
    return h->timed_out ? 1 : 0;
  }
  double used;
  if (h->cpu_first < 0) {
    h->cpu_first = seconds(CLOCK_THREAD_CPUTIME_ID);
    h->before_cpu = seconds(CLOCK_MONOTONIC) - h->wall_start;
    used = h->before_cpu;
  } else {
    used = h->before_cpu + (seconds(CLOCK_THREAD_CPUTIME_ID) - h->cpu_first);
  }
  if (used > h->budget) h->timed_out = true;
  return h->timed_out ? 1 : 0;
}
