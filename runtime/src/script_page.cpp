// The page-JS ScriptEngine (script.hpp, make_page_engine): the web build's second engine, which
// runs each Script's code in the page's own JavaScript engine (the browser's JIT) instead of
// Duktape in the module. This is the C++ half: the Script's declaration and values out as JSON,
// replies parsed back, SFNode handles mapped to vrml::Node*, and the host's answers to the
// script's requests (hanim_page_host). The JavaScript half is script_page.js (linked with
// --pre-js), which says how a Script's scope is made.
//
// Limits: the page's engine cannot be pre-empted or metered from here, so ScriptLimits do not
// hold (no CPU limit: an endless loop hangs the page's tab; no memory limit of our own: the
// page's heap limit is the browser's), and a script has the page's powers (window, document,
// fetch). Compiled only under emscripten.
#include <emscripten/emscripten.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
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
using nlohmann::json;

// The JavaScript half (script_page.js on Module.hanimPage); each returns a reply malloc'd there.
// clang-format off
EM_JS(char*, hanim_page_js_load, (int id, const char* prelude, const char* code, const char* name,
                                  const char* decl), {
  return Module.hanimPage.load(id, UTF8ToString(prelude), UTF8ToString(code), UTF8ToString(name),
                               UTF8ToString(decl));
});
EM_JS(char*, hanim_page_js_call, (int id, const char* fn, const char* type, const char* value,
                                  double t), {
  return Module.hanimPage.call(id, UTF8ToString(fn), UTF8ToString(type), UTF8ToString(value), t);
});
EM_JS(void, hanim_page_js_drop, (int id), { Module.hanimPage.drop(id); });
// clang-format on

// A reply taken from JS (it was malloc'd there) and parsed; a reply that is not JSON reads as a
// failure.
json take_reply(char* p) {
  json r;
  if (p) {
    r = json::parse(p, nullptr, false);
    std::free(p);
  }
  if (!r.is_object()) r = {{"ok", false}, {"message", "no reply from the page's script"}};
  return r;
}

class PageScript;
std::map<int, PageScript*>& live_scripts() {
  static std::map<int, PageScript*> m;
  return m;
}

float number(const json& j) {
  return j.is_number() ? j.get<float>() : 0.0f;
}

class PageScript final : public ScriptInstance {
 public:
  PageScript(const vrml::Node& node, std::string name, ScriptHost& host)
      : node_(node), name_(std::move(name)), host_(host) {
    static int next = 0;
    id_ = ++next;
    live_scripts()[id_] = this;
  }
  ~PageScript() override {
    hanim_page_js_drop(id_);
    live_scripts().erase(id_);
  }

  bool load(std::string_view code, ScriptFailure& failure) {
    json fields = json::array(), outs = json::array(), ins = json::array();
    const auto& decls = node_.type->fields;
    for (std::size_t i = 0; i < decls.size(); ++i) {
      const vrml::FieldDecl& d = decls[i];
      if (is_builtin_script_field(d.name)) continue;
      const std::string type(vrml::field_type_name(d.type));
      if (d.access == vrml::AccessType::Field || d.access == vrml::AccessType::ExposedField) {
        const vrml::Value* v = host_.own_field(int(i));
        fields.push_back({d.name, type, to_json(v ? *v : d.default_value)});
      }
      if (d.access == vrml::AccessType::EventIn || d.access == vrml::AccessType::ExposedField)
        ins.push_back(d.name);
      if (d.access == vrml::AccessType::EventOut) {
        outs.push_back({int(i), d.name, type, !detail::is_primitive(d.type),
                        to_json(vrml::make_value(d.type))});
      }
    }
    const json decl = {{"fields", fields}, {"outs", outs}, {"ins", ins}};
    const std::string prelude(detail::kPrelude), text(code);
    json r = take_reply(
        hanim_page_js_load(id_, prelude.c_str(), text.c_str(), name_.c_str(), decl.dump().c_str()));
    if (!finish(r, failure)) return false;
    has_events_processed_ = r.value("ep", false);
    return true;
  }

  bool initialize(ScriptFailure& failure) override { return call("initialize", failure); }
  bool events_processed(ScriptFailure& failure) override {
    return call("eventsProcessed", failure);
  }
  bool shutdown(ScriptFailure& failure) override { return call("shutdown", failure); }
  bool has_events_processed() const override { return has_events_processed_; }

  bool event(int field_index, const vrml::Value& value, double timestamp,
             ScriptFailure& failure) override {
    const vrml::FieldDecl& d = node_.type->fields[std::size_t(field_index)];
    const std::string type(vrml::field_type_name(d.type));
    return finish_call(
        hanim_page_js_call(id_, d.name.c_str(), type.c_str(), text_of(value).c_str(), timestamp),
        failure);
  }

  // A request of the script's (script_page.js, host()); the reply stays valid until the next.
  const char* serve(const char* request) {
    json r;
    try {
      r = answer(json::parse(request));
    } catch (const std::exception& e) {
      r = {{"error", std::string("the host could not answer: ") + e.what()}};
    }
    reply_ = r.dump();
    return reply_.c_str();
  }

 private:
  bool call(const char* fn, ScriptFailure& failure) {
    return finish_call(hanim_page_js_call(id_, fn, "", "", host_.now()), failure);
  }

  // The JSON of `value`; numbers without nlohmann-json (the common event, an SFTime or SFFloat).
  std::string text_of(const vrml::Value& value) {
    char b[32];
    if (const auto* d = std::get_if<double>(&value)) {
      std::snprintf(b, sizeof b, "%.17g", *d);
      return std::isfinite(*d) ? b : "0";
    }
    if (const auto* f = std::get_if<float>(&value)) {
      std::snprintf(b, sizeof b, "%.9g", double(*f));
      return std::isfinite(*f) ? b : "0";
    }
    if (const auto* i = std::get_if<std::int32_t>(&value)) return std::to_string(*i);
    if (const auto* v = std::get_if<bool>(&value)) return *v ? "true" : "false";
    return to_json(value).dump();
  }

  // A call's reply (script_page.js, callReply): null, "O" lines "FIELD\tVALUE", or "E" JSON.
  bool finish_call(char* p, ScriptFailure& failure) {
    if (!p) return true;
    const std::string r(p);
    std::free(p);
    if (r.empty() || r[0] != 'O') {
      json f = json::parse(r.empty() ? std::string() : r.substr(1), nullptr, false);
      if (!f.is_object()) f = json::object();
      failure = {ScriptOutcome::Exception, f.value("message", std::string("failed")),
                 f.value("line", 0)};
      return false;
    }
    try {
      std::size_t at = 1;
      while (at < r.size()) {
        const std::size_t tab = r.find('\t', at), end = r.find('\n', at);
        if (tab == std::string::npos || end == std::string::npos || tab > end) break;
        const int field = std::atoi(r.c_str() + at);
        if (field >= 0 && std::size_t(field) < node_.type->fields.size()) {
          const vrml::FieldType t = node_.type->fields[std::size_t(field)].type;
          const std::string_view text(r.data() + tab + 1, end - tab - 1);
          vrml::Value v;
          if (!fast_value(text, t, v)) v = from_json(json::parse(text), t);
          host_.emit(field, std::move(v));
        }
        at = end + 1;
      }
    } catch (const std::exception& e) {
      failure = {ScriptOutcome::Exception, std::string("a reply of the page's script: ") + e.what(),
                 0};
      return false;
    }
    return true;
  }

  // The numeric types from their JSON (a number, or a flat array of numbers, as encode() gives
  // them) without nlohmann-json; false for the other types.
  static bool fast_value(std::string_view text, vrml::FieldType t, vrml::Value& out) {
    using F = vrml::FieldType;
    if (t == F::SFBool) {
      out = text == "true";
      return true;
    }
    std::size_t want = 0;
    switch (t) {
      case F::SFInt32:
      case F::SFFloat:
      case F::SFTime:
        want = 1;
        break;
      case F::SFVec2f:
        want = 2;
        break;
      case F::SFVec3f:
      case F::SFColor:
        want = 3;
        break;
      case F::SFRotation:
        want = 4;
        break;
      default:
        return false;
    }
    const std::string s(text);
    std::array<double, 4> c{};
    const char* q = s.c_str();
    std::size_t n = 0;
    while (*q && n < want) {
      if (*q == '[' || *q == ',' || *q == ' ' || *q == ']') {
        ++q;
        continue;
      }
      char* next = nullptr;
      c[n++] = std::strtod(q, &next);
      if (next == q) return false;
      q = next;
    }
    if (n != want) return false;
    const auto f = [](double d) { return float(d); };
    switch (t) {
      case F::SFInt32:
        out = std::int32_t(c[0]);
        break;
      case F::SFFloat:
        out = f(c[0]);
        break;
      case F::SFTime:
        out = c[0];
        break;
      case F::SFVec2f:
        out = vrml::Vec2f{f(c[0]), f(c[1])};
        break;
      case F::SFVec3f:
        out = vrml::Vec3f{f(c[0]), f(c[1]), f(c[2])};
        break;
      case F::SFColor:
        out = vrml::Color{f(c[0]), f(c[1]), f(c[2])};
        break;
      default:
        out = vrml::Rotation{f(c[0]), f(c[1]), f(c[2]), f(c[3])};
        break;
    }
    return true;
  }

  // The eventOuts a call set are sent once it succeeded; a failure is the call's only result.
  bool finish(const json& r, ScriptFailure& failure) {
    try {
      return finish_reply(r, failure);
    } catch (const std::exception& e) {
      failure = {ScriptOutcome::Exception, std::string("a reply of the page's script: ") + e.what(),
                 0};
      return false;
    }
  }
  bool finish_reply(const json& r, ScriptFailure& failure) {
    if (!r.value("ok", false)) {
      failure = {ScriptOutcome::Exception, r.value("message", std::string("failed")),
                 r.value("line", 0)};
      return false;
    }
    if (const auto it = r.find("emit"); it != r.end() && it->is_array()) {
      for (const json& e : *it) {
        const int field = e.at(0).get<int>();
        if (field < 0 || std::size_t(field) >= node_.type->fields.size()) continue;
        host_.emit(field, from_json(e.at(1), node_.type->fields[std::size_t(field)].type));
      }
    }
    return true;
  }

  int handle_of(vrml::Node* n) {
    const auto [it, added] = ids_.try_emplace(n, int(nodes_.size()) + 1);
    if (added) nodes_.push_back(n);
    return it->second;
  }
  vrml::Node* node_of(const json& j) const {
    if (!j.is_number_integer()) return nullptr;
    const auto h = j.get<std::int64_t>();
    return h >= 1 && std::size_t(h) <= nodes_.size() ? nodes_[std::size_t(h - 1)] : nullptr;
  }

  json one(vrml::Node* n) {
    if (!n) return nullptr;
    return json::array({handle_of(n), n->type ? n->type->name : std::string()});
  }
  json one(bool v) { return v; }
  json one(float v) { return v; }
  json one(double v) { return v; }
  json one(std::int32_t v) { return v; }
  json one(const std::string& v) { return v; }
  json one(const vrml::Vec2f& v) { return {v.x, v.y}; }
  json one(const vrml::Vec3f& v) { return {v.x, v.y, v.z}; }
  json one(const vrml::Color& v) { return {v.r, v.g, v.b}; }
  json one(const vrml::Rotation& v) { return {v.x, v.y, v.z, v.angle}; }
  json one(const vrml::Image& v) {
    json px = json::array();
    for (std::uint32_t p : v.pixels) px.push_back(std::int32_t(p));
    return {v.width, v.height, v.components, px};
  }

  json to_json(const vrml::Value& value) {
    return std::visit(
        [&](const auto& v) -> json {
          using T = std::decay_t<decltype(v)>;
          if constexpr (requires { typename T::value_type; } && !std::is_same_v<T, std::string>) {
            json a = json::array();
            for (const auto& e : v) a.push_back(one(typename T::value_type(e)));
            return a;
          } else {
            return one(v);
          }
        },
        value);
  }

  template <std::size_t N>
  static std::array<float, N> comps(const json& j) {
    std::array<float, N> c{};
    for (std::size_t i = 0; i < N && j.is_array() && i < j.size(); ++i) c[i] = number(j[i]);
    return c;
  }

  // The value of type `t` in the JSON form script_page.js's encode() gives.
  vrml::Value from_json(const json& j, vrml::FieldType t) const {
    using F = vrml::FieldType;
    switch (t) {
      case F::SFBool:
        return j.is_boolean() && j.get<bool>();
      case F::SFInt32:
        return j.is_number() ? j.get<std::int32_t>() : 0;
      case F::SFFloat:
        return number(j);
      case F::SFTime:
        return j.is_number() ? j.get<double>() : 0.0;
      case F::SFString:
        return j.is_string() ? j.get<std::string>() : std::string();
      case F::SFNode:
        return node_of(j);
      case F::SFVec2f: {
        const auto c = comps<2>(j);
        return vrml::Vec2f{c[0], c[1]};
      }
      case F::SFVec3f: {
        const auto c = comps<3>(j);
        return vrml::Vec3f{c[0], c[1], c[2]};
      }
      case F::SFColor: {
        const auto c = comps<3>(j);
        return vrml::Color{c[0], c[1], c[2]};
      }
      case F::SFRotation: {
        const auto c = comps<4>(j);
        return vrml::Rotation{c[0], c[1], c[2], c[3]};
      }
      case F::SFImage: {
        vrml::Image im;
        if (!j.is_array() || j.size() < 4) return im;
        im.width = j[0].is_number() ? j[0].get<std::int32_t>() : 0;
        im.height = j[1].is_number() ? j[1].get<std::int32_t>() : 0;
        im.components = j[2].is_number() ? j[2].get<std::int32_t>() : 0;
        for (const json& p : j[3])
          im.pixels.push_back(std::uint32_t(p.is_number() ? p.get<std::int32_t>() : 0));
        return im;
      }
      default:
        break;
    }
    return detail::mf_from_elements(
        t,
        [&](const auto& add) {
          if (!j.is_array()) return;
          for (const json& e : j) add(e);
        },
        [&](const json& e) { return from_json(e, single_of(t)); });
  }

  static std::vector<std::string> strings(const json& j) {
    std::vector<std::string> out;
    if (j.is_array())
      for (const json& s : j)
        if (s.is_string()) out.push_back(s.get<std::string>());
    return out;
  }

  vrml::Node* node_arg(const json& req, const char* key) const {
    const auto it = req.find(key);
    return it == req.end() ? nullptr : node_of(*it);
  }

  // One request: {"op": ..., ...}; errors as {"error": text}, which the JS half throws.
  json answer(const json& req) {
    const std::string op = req.at("op").get<std::string>();
    if (op == "now") return {{"v", host_.now()}};
    if (op == "speed") return {{"v", host_.speed()}};
    if (op == "frameRate") return {{"v", host_.frame_rate()}};
    if (op == "worldURL") return {{"v", host_.world_url()}};
    if (op == "version") return {{"v", HANIM_VERSION}};
    if (op == "setDescription") {
      host_.set_description(req.at("s").get<std::string>());
      return json::object();
    }
    if (op == "print") {
      host_.print(req.at("s").get<std::string>());
      return json::object();
    }
    if (op == "read" || op == "type" || op == "write") {
      vrml::Node* n = node_arg(req, "node");
      if (!n) return {{"error", "not an SFNode"}};
      const std::string member = req.at("member").get<std::string>();
      if (op == "read") {
        const vrml::Value* v = host_.read(n, member);
        if (!v) return json::object();  // undefined
        return {{"t", vrml::field_type_name(vrml::type_of(*v))}, {"v", to_json(*v)}};
      }
      const auto type = host_.member_type(n, member, true);
      if (!type) return {{"error", n->type->name + " has no eventIn '" + member + "'"}};
      if (op == "type") return {{"t", vrml::field_type_name(*type)}};
      std::string why;
      if (!host_.write(n, member, from_json(req.at("v"), *type), why)) return {{"error", why}};
      return json::object();
    }
    if (op == "addRoute" || op == "deleteRoute") {
      vrml::Node* from = node_arg(req, "from");
      vrml::Node* to = node_arg(req, "to");
      if (!from) return {{"error", "argument 1 is not an SFNode"}};
      if (!to) return {{"error", "argument 3 is not an SFNode"}};
      std::string why;
      const bool add = op == "addRoute";
      const std::string out = req.at("out").get<std::string>(),
                        in = req.at("in").get<std::string>();
      const bool ok = add ? host_.add_route(from, out, to, in, why)
                          : host_.delete_route(from, out, to, in, why);
      if (!ok) return {{"error", op + ": " + why}};
      return json::object();
    }
    if (op == "create") {
      std::vector<vrml::Node*> nodes;
      std::string why;
      if (!host_.create_vrml(req.at("s").get<std::string>(), nodes, why))
        return {{"error", "createVrmlFromString: " + why}};
      return {{"v", to_json(vrml::Value(std::move(nodes)))}};
    }
    if (op == "loadURL") {
      host_.load_url(strings(req.at("urls")), strings(req.at("params")));
      return json::object();
    }
    return {{"error", "unknown request '" + op + "'"}};
  }

  const vrml::Node& node_;
  std::string name_;
  ScriptHost& host_;
  int id_ = 0;
  bool has_events_processed_ = false;
  std::string reply_;
  std::vector<vrml::Node*> nodes_;  // handle h is nodes_[h - 1]
  std::unordered_map<const vrml::Node*, int> ids_;
};

class PageEngine final : public ScriptEngine {
 public:
  std::unique_ptr<ScriptInstance> load(const vrml::Node& node, std::string_view code,
                                       std::string_view name, ScriptHost& host, const ScriptLimits&,
                                       ScriptFailure& failure) override {
    try {
      auto s = std::make_unique<PageScript>(node, std::string(name), host);
      if (!s->load(code, failure)) return nullptr;
      return s;
    } catch (const std::exception& e) {
      failure = {ScriptOutcome::Exception, std::string("the page's script: ") + e.what(), 0};
      return nullptr;
    }
  }
  std::string_view name() const override { return "the page's JavaScript engine"; }
};

}  // namespace

std::unique_ptr<ScriptEngine> make_page_engine() {
  return std::make_unique<PageEngine>();
}

}  // namespace hanim::runtime

// The JavaScript half's way back in: a request of script `id`'s (JSON), the reply JSON (valid
// until that script's next request); "{}" for a script that is gone.
extern "C" EMSCRIPTEN_KEEPALIVE const char* hanim_page_host(int id, const char* request) {
  auto& live = hanim::runtime::live_scripts();
  const auto it = live.find(id);
  if (it == live.end()) return "{\"error\":\"the script is not running\"}";
  return it->second->serve(request);
}
