// The event model (ISO/IEC 14772-1 4.10-4.12) as hanim::runtime runs it: exposedField
// semantics, ROUTE fan-out and fan-in, one timestamp per cascade, loop breaking, events into
// PROTO instances through their interface, posted events, the diagnostics.
#include "hanim/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "hanim/vrml/parser.hpp"

namespace hanim::runtime {
namespace {

struct World {
  vrml::ParseResult parsed;
  std::unique_ptr<Runtime> rt;
  const vrml::Node* def(const std::string& name) const {
    for (const vrml::Node& n : parsed.scene->all_nodes())
      if (n.def_name == name) return &n;
    return nullptr;
  }
};

World load(const std::string& body) {
  World w;
  w.parsed = vrml::parse_string("#VRML V2.0 utf8\n" + body, "test.wrl");
  EXPECT_TRUE(w.parsed.ok()) << (w.parsed.diagnostics.empty()
                                     ? std::string()
                                     : vrml::format(w.parsed.diagnostics[0]));
  w.rt = std::make_unique<Runtime>(*w.parsed.scene);
  return w;
}

vrml::Vec3f vec3(const Runtime& rt, const vrml::Node* n, const char* field) {
  const vrml::Value* v = rt.value(n, field);
  EXPECT_NE(v, nullptr) << field;
  return v ? std::get<vrml::Vec3f>(*v) : vrml::Vec3f{};
}

TEST(Runtime, AnExposedFieldTakesTheEventAndSendsItOn) {
  World w = load(
      "DEF A Transform { translation 1 2 3 }\n"
      "DEF B Transform { }\n"
      "ROUTE A.translation_changed TO B.set_translation\n");
  const vrml::Node *a = w.def("A"), *b = w.def("B");
  EXPECT_EQ(w.rt->node_count(), 2u);
  EXPECT_EQ(w.rt->route_count(), 1u);
  EXPECT_EQ(vec3(*w.rt, a, "translation"), (vrml::Vec3f{1, 2, 3}));  // the file's value
  w.rt->advance(0);
  EXPECT_TRUE(w.rt->changed().empty());  // nothing sent at load
  ASSERT_TRUE(w.rt->post(a, "set_translation", vrml::Vec3f{4, 5, 6}));
  const StepStats st = w.rt->advance(1);
  EXPECT_EQ(vec3(*w.rt, a, "translation"), (vrml::Vec3f{4, 5, 6}));
  EXPECT_EQ(vec3(*w.rt, b, "translation"), (vrml::Vec3f{4, 5, 6}));
  EXPECT_EQ(st.events, 2u);
  ASSERT_EQ(w.rt->changed().size(), 2u);
  EXPECT_EQ(w.rt->changed()[0], a);
  EXPECT_EQ(w.rt->changed()[1], b);
  // "translation" names the same exposedField as set_translation.
  ASSERT_TRUE(w.rt->post(b, "translation", vrml::Vec3f{7, 7, 7}));
  w.rt->advance(2);
  EXPECT_EQ(vec3(*w.rt, b, "translation"), (vrml::Vec3f{7, 7, 7}));
  EXPECT_EQ(vec3(*w.rt, a, "translation"), (vrml::Vec3f{4, 5, 6}));
}

TEST(Runtime, FanOutAndFanIn) {
  World w = load(
      "DEF S Transform { } DEF T Transform { }\n"
      "DEF A Transform { } DEF B Transform { } DEF C Transform { }\n"
      "ROUTE S.translation_changed TO A.set_translation\n"
      "ROUTE S.translation_changed TO B.set_translation\n"
      "ROUTE S.translation_changed TO B.set_translation\n"  // the same route twice: one
      "ROUTE T.scale_changed TO C.set_translation\n"
      "ROUTE S.translation_changed TO C.set_translation\n");
  EXPECT_EQ(w.rt->route_count(), 4u);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "set_translation", vrml::Vec3f{1, 0, 0}));
  ASSERT_TRUE(w.rt->post(w.def("T"), "set_scale", vrml::Vec3f{2, 2, 2}));
  const StepStats st = w.rt->advance(1);
  EXPECT_EQ(vec3(*w.rt, w.def("A"), "translation"), (vrml::Vec3f{1, 0, 0}));
  EXPECT_EQ(vec3(*w.rt, w.def("B"), "translation"), (vrml::Vec3f{1, 0, 0}));
  // Fan-in: both events reach C in one timestamp; they are delivered in the order sent (S's
  // cascade first: it was posted first), so the last one stays.
  EXPECT_EQ(vec3(*w.rt, w.def("C"), "translation"), (vrml::Vec3f{2, 2, 2}));
  EXPECT_EQ(st.events, 2u + 2u + 2u);  // S, T; A, B, C from S; C from T
  // C's translation_changed was sent once in that timestamp (the second event set the value
  // but its eventOut had already sent): loop breaking counts it.
  EXPECT_EQ(st.suppressed, 1u);
}

TEST(Runtime, ALoopSendsEachEventOutOncePerTimestamp) {
  World w = load(
      "DEF A Transform { } DEF B Transform { }\n"
      "ROUTE A.translation_changed TO B.set_translation\n"
      "ROUTE B.translation_changed TO A.set_translation\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("A"), "set_translation", vrml::Vec3f{3, 0, 0}));
  const StepStats st = w.rt->advance(1);
  // A -> B -> A (received: the value set), A's eventOut already sent: the cascade ends.
  EXPECT_EQ(st.events, 3u);
  EXPECT_EQ(st.suppressed, 1u);
  EXPECT_EQ(vec3(*w.rt, w.def("B"), "translation"), (vrml::Vec3f{3, 0, 0}));
  // The next timestamp may send again.
  ASSERT_TRUE(w.rt->post(w.def("B"), "set_translation", vrml::Vec3f{0, 4, 0}));
  EXPECT_EQ(w.rt->advance(2).events, 3u);
  EXPECT_EQ(vec3(*w.rt, w.def("A"), "translation"), (vrml::Vec3f{0, 4, 0}));
}

TEST(Runtime, EventsReachAProtoInstancesInterface) {
  World w = load(
      "PROTO Joint [ exposedField SFRotation rotation 0 0 1 0\n"
      "              exposedField MFNode children [] ] {\n"
      "  Transform { rotation IS rotation children IS children } }\n"
      "DEF hanim_l_knee Joint { }\n"
      "DEF R OrientationInterpolator { key [0 1] keyValue [1 0 0 0, 1 0 0 1.5] }\n"
      "DEF T TimeSensor { loop TRUE }\n"
      "ROUTE T.fraction_changed TO R.set_fraction\n"
      "ROUTE R.value_changed TO hanim_l_knee.set_rotation\n");
  const vrml::Node* knee = w.def("hanim_l_knee");
  w.rt->advance(0);    // load: the looping sensor runs from startTime 0
  w.rt->advance(0.5);  // fraction 0.5
  const auto r = std::get<vrml::Rotation>(*w.rt->value(knee, "rotation"));
  EXPECT_NEAR(r.x, 1, 1e-5);
  EXPECT_NEAR(r.angle, 0.75, 1e-4);
  bool changed = false;
  for (const vrml::Node* n : w.rt->changed()) changed = changed || n == knee;
  EXPECT_TRUE(changed);
}

TEST(Runtime, ScriptsAreNotRunAndSaySoOnce) {
  World w = load(
      "DEF S Script { eventIn SFFloat go url \"javascript: function go(v) {}\" }\n"
      "DEF T TimeSensor { loop TRUE }\n"
      "ROUTE T.fraction_changed TO S.go\n");
  w.rt->advance(0);
  w.rt->advance(0.1);
  w.rt->advance(0.2);
  ASSERT_EQ(w.rt->diagnostics().size(), 1u);
  EXPECT_EQ(w.rt->diagnostics()[0].code, RuntimeCode::ScriptNotRun);
  EXPECT_NE(w.rt->diagnostics()[0].detail.find("S (Script) at 2:7"), std::string::npos)
      << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(code_name(RuntimeCode::ScriptNotRun), "script-not-run");
}

TEST(Runtime, BadPostsAreRefusedWithADiagnostic) {
  World w = load("DEF A Transform { } DEF T TimeSensor { }\n");
  const vrml::Node* a = w.def("A");
  EXPECT_FALSE(w.rt->post(a, "nothing", vrml::Vec3f{}));
  EXPECT_FALSE(w.rt->post(a, "translation_changed", vrml::Vec3f{}));  // an eventOut
  EXPECT_FALSE(w.rt->post(a, "set_translation", vrml::Value(1.0f)));  // wrong type
  EXPECT_FALSE(w.rt->post(w.def("T"), "isActive", vrml::Value(true)));
  vrml::Node stranger;
  EXPECT_FALSE(w.rt->post(&stranger, "set_translation", vrml::Vec3f{}));
  ASSERT_EQ(w.rt->diagnostics().size(), 5u);
  for (const RuntimeDiagnostic& d : w.rt->diagnostics()) EXPECT_EQ(d.code, RuntimeCode::BadPost);
  EXPECT_NE(w.rt->diagnostics()[2].detail.find("wrong type"), std::string::npos);
  EXPECT_EQ(w.rt->value(a, "nothing"), nullptr);
  EXPECT_EQ(w.rt->value(&stranger, "translation"), nullptr);
}

TEST(Runtime, TheCascadeLimitCutsAHugeFanOut) {
  std::string body = "DEF S Transform { }\n";
  for (int i = 0; i < 50; ++i) {
    body += "DEF N" + std::to_string(i) + " Transform { }\n";
    body += "ROUTE S.translation_changed TO N" + std::to_string(i) + ".set_translation\n";
  }
  World w;
  w.parsed = vrml::parse_string("#VRML V2.0 utf8\n" + body, "fan.wrl");
  RuntimeOptions o;
  o.max_events_per_step = 10;
  w.rt = std::make_unique<Runtime>(*w.parsed.scene, o);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "set_translation", vrml::Vec3f{1, 1, 1}));
  EXPECT_EQ(w.rt->advance(1).events, 10u);
  ASSERT_EQ(w.rt->diagnostics().size(), 1u);
  EXPECT_EQ(w.rt->diagnostics()[0].code, RuntimeCode::CascadeLimit);
  // The next timestamp starts with a fresh budget.
  ASSERT_TRUE(w.rt->post(w.def("N49"), "set_translation", vrml::Vec3f{2, 2, 2}));
  EXPECT_EQ(w.rt->advance(2).events, 1u);
}

TEST(Runtime, TimeDoesNotGoBack) {
  World w = load("DEF T TimeSensor { loop TRUE }\n");
  w.rt->advance(5);
  w.rt->advance(3);
  EXPECT_EQ(w.rt->now(), 5);
  EXPECT_EQ(std::get<double>(*w.rt->value(w.def("T"), "time")), 5);
}

}  // namespace
}  // namespace hanim::runtime
