// A world parsed from VRML text (the header is added) with its Runtime, for the runtime tests.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim::runtime::test {

struct World {
  vrml::ParseResult parsed;
  std::unique_ptr<ScriptEngine> engine;  // set when Scripts run (before rt: it outlives it)
  std::unique_ptr<Runtime> rt;
  // The node DEFed as `name` (null when none).
  const vrml::Node* def(const std::string& name) const {
    for (const vrml::Node& n : parsed.scene->all_nodes())
      if (n.def_name == name) return &n;
    return nullptr;
  }
  // The runtime's diagnostics with `code`.
  std::vector<RuntimeDiagnostic> with(RuntimeCode code) const {
    std::vector<RuntimeDiagnostic> out;
    for (const RuntimeDiagnostic& d : rt->diagnostics())
      if (d.code == code) out.push_back(d);
    return out;
  }
};

// Parses `body` (the test fails on a parse error) and makes its Runtime with `options`, and with
// the Duktape engine when `scripts`.
inline World load(const std::string& body, RuntimeOptions options = {}, bool scripts = false) {
  World w;
  w.parsed = vrml::parse_string("#VRML V2.0 utf8\n" + body, "test.wrl");
  EXPECT_TRUE(w.parsed.ok()) << (w.parsed.diagnostics.empty()
                                     ? std::string()
                                     : vrml::format(w.parsed.diagnostics[0]));
  if (scripts) {
    w.engine = make_duktape_engine();
    options.scripts = w.engine.get();
  }
  w.rt = std::make_unique<Runtime>(*w.parsed.scene, options);
  return w;
}

// The current value of `field` of `n`, as a T (a default T, failing the test, when not one).
template <class T>
T get(const Runtime& rt, const vrml::Node* n, const char* field) {
  const vrml::Value* v = rt.value(n, field);
  EXPECT_NE(v, nullptr) << field;
  EXPECT_TRUE(v && std::holds_alternative<T>(*v)) << field << ": another type";
  return v && std::holds_alternative<T>(*v) ? std::get<T>(*v) : T{};
}

}  // namespace hanim::runtime::test
