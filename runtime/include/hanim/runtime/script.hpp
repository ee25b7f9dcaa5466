// Scripts (ISO/IEC 14772-1 clause 6.40 and Annex C) behind an interface: the runtime hands a
// Script node's code to a ScriptEngine and talks to the loaded script through ScriptInstance; the
// script talks back through the ScriptHost the runtime implements. hanim-view uses the embedded
// Duktape engine (make_duktape_engine); the web player can also put the page's own JavaScript
// engine behind the same interface (make_page_engine).
//
// Sandbox: an engine runs each call under ScriptLimits (CPU time per call, memory per script),
// gives the script no file or network access of its own (code and loadURL go through the host,
// which goes through the world's resolver), and reports a failure as a ScriptFailure instead of
// throwing, aborting or printing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/vrml/scene.hpp"
#include "hanim/vrml/types.hpp"

namespace hanim::runtime {

struct ScriptLimits {
  double cpu_ms_per_call = 50;           // initialize, one event, eventsProcessed, shutdown
  std::size_t memory_bytes = 64u << 20;  // the script's whole heap
  // How Duktape measures cpu_ms_per_call. Clock: the thread's CPU clock, so time the thread
  // spends descheduled does not count. Steps, for a platform without a CPU clock (WebAssembly,
  // whose clocks are all wall time): the call times out once it has run both cpu_ms_per_call of
  // wall time and the bytecode steps a fast core runs in cpu_ms_per_call
  // (kScriptStepsPerMs), so a loaded machine never cuts a normal call short and an endless loop
  // still ends. Auto: Clock where the platform has one, else Steps.
  enum class Meter : std::uint8_t { Auto, Clock, Steps };
  Meter cpu_meter = Meter::Auto;
};

// The Steps meter's rate, Duktape bytecode steps per millisecond: above the fastest rate measured
// natively on the project's machine (855,000 a ms: `while (true) {}`, one jump a step; a loop
// over a global variable ran 50,000), and WebAssembly runs them slower still, so no call that
// fits in its CPU time is cut short by the steps; an endless loop of slow steps runs longer
// than its limit before it ends (docs/PERFORMANCE.md, "Script CPU limit without a CPU clock").
inline constexpr double kScriptStepsPerMs = 1e6;

// How a call into a script ended.
enum class ScriptOutcome : std::uint8_t {
  Ok,
  Exception,    // the script threw (or had a syntax error at load); the event is dropped
  Timeout,      // the call ran past cpu_ms_per_call; the runtime disables the script
  OutOfMemory,  // the heap passed memory_bytes; the runtime disables the script
};

struct ScriptFailure {
  ScriptOutcome outcome = ScriptOutcome::Ok;
  std::string message;  // the engine's message, e.g. "ReferenceError: identifier 'x' undefined"
  int line = 0;         // in the script's code (1-based), 0 when unknown
};

// What a script may ask of the world. Implemented by the Runtime for each Script node; valid
// while the script is loaded. Field indices are the Script node type's (node->type->fields).
class ScriptHost {
 public:
  virtual ~ScriptHost() = default;
  // The timestamp of the event being processed (the cascade's), or of the load.
  [[nodiscard]] virtual double now() const = 0;
  // An eventOut (or exposedField) assigned by the script: sent with the current timestamp.
  virtual void emit(int field_index, vrml::Value value) = 0;
  // Browser.* (Annex C.6) that need the browser.
  [[nodiscard]] virtual std::string world_url() const = 0;
  [[nodiscard]] virtual double frame_rate() const = 0;
  [[nodiscard]] virtual double speed() const = 0;
  virtual void set_description(std::string_view text) = 0;
  // print / Browser.print: a line for the viewer's log (the engine never prints).
  virtual void print(std::string_view text) = 0;
  // The Script node's own field `index` as the runtime holds it (IS followed, for a Script in a
  // PROTO body); null for an index it does not have.
  [[nodiscard]] virtual const vrml::Value* own_field(int index) const = 0;

  // SFNode objects (C.6.5). The type of `member` of `node` (a field, exposedField or eventOut
  // to read; an eventIn or exposedField to write), nullopt when it has none of that name.
  [[nodiscard]] virtual std::optional<vrml::FieldType> member_type(const vrml::Node* node,
                                                                   std::string_view member,
                                                                   bool write) const = 0;
  // The member's current value (null when none).
  [[nodiscard]] virtual const vrml::Value* read(const vrml::Node* node,
                                                std::string_view member) const = 0;
  // An event into the node's eventIn, in the current cascade (directOutput). False, with
  // `why`, when the Script's directOutput is FALSE or there is no such eventIn.
  [[nodiscard]] virtual bool write(const vrml::Node* node, std::string_view member,
                                   vrml::Value value, std::string& why) = 0;
  // Browser.addRoute / deleteRoute (C.6.6); false with `why` for unknown nodes or members.
  [[nodiscard]] virtual bool add_route(const vrml::Node* from, std::string_view out,
                                       const vrml::Node* to, std::string_view in,
                                       std::string& why) = 0;
  [[nodiscard]] virtual bool delete_route(const vrml::Node* from, std::string_view out,
                                          const vrml::Node* to, std::string_view in,
                                          std::string& why) = 0;
  // Browser.createVrmlFromString: the root nodes of `text` (a VRML97 body without the header),
  // which the runtime then holds; false with `why` when it does not parse.
  [[nodiscard]] virtual bool create_vrml(std::string_view text, std::vector<vrml::Node*>& out,
                                         std::string& why) = 0;
  // Browser.loadURL(url, parameter): a request the viewer acts on after the frame.
  virtual void load_url(std::vector<std::string> urls, std::vector<std::string> parameters) = 0;
};

// One loaded script. Calls return false with `failure` set when the script failed.
class ScriptInstance {
 public:
  virtual ~ScriptInstance() = default;
  // initialize() if the script defines it.
  [[nodiscard]] virtual bool initialize(ScriptFailure& failure) = 0;
  // The function named as eventIn `field_index` (value, timestamp); a script without it ignores
  // the event. For an exposedField the field's global is set first.
  [[nodiscard]] virtual bool event(int field_index, const vrml::Value& value, double timestamp,
                                   ScriptFailure& failure) = 0;
  // eventsProcessed() if defined: once after the events of a timestamp were delivered.
  [[nodiscard]] virtual bool events_processed(ScriptFailure& failure) = 0;
  // shutdown() if defined.
  [[nodiscard]] virtual bool shutdown(ScriptFailure& failure) = 0;
  [[nodiscard]] virtual bool has_events_processed() const = 0;
};

class ScriptEngine {
 public:
  virtual ~ScriptEngine() = default;
  // Compiles `code` (the body of a javascript:/ecmascript:/vrmlscript: url, or a .js file's
  // text) for `node` (a Script: its fields and eventOuts become the script's globals, with the
  // node's current field values). `name` is for messages (the DEF name or "Script at L:C").
  // Null with `failure` set when the code does not compile or the engine cannot make a heap.
  // `host` must outlive the instance.
  [[nodiscard]] virtual std::unique_ptr<ScriptInstance> load(
      const vrml::Node& node, std::string_view code, std::string_view name, ScriptHost& host,
      const ScriptLimits& limits, ScriptFailure& failure) = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;  // e.g. "Duktape 2.7.0"
};

// The embedded ECMAScript engine (Duktape, built from Debian's source with its execution-timeout
// hook on). Never null.
[[nodiscard]] std::unique_ptr<ScriptEngine> make_duktape_engine();

#ifdef __EMSCRIPTEN__
// The web build's other engine: each Script's code runs in the page's own JavaScript engine (the
// browser's JIT), in a scope of its own, with the same prelude (script_page.cpp and
// script_page.js say how). Never null. The page's engine cannot be pre-empted: ScriptLimits do
// not hold (no CPU limit, so an endless loop hangs the page; no memory limit but the browser's),
// and a script has the page's powers (window, document, fetch). A script's error is the same
// ScriptFailure (Exception; its line is 0 for a syntax error, which the page's engine reports
// without one); Timeout and OutOfMemory never occur.
[[nodiscard]] std::unique_ptr<ScriptEngine> make_page_engine();
#endif

}  // namespace hanim::runtime
