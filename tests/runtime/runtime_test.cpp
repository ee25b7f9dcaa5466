// The event model (ISO/IEC 14772-1 4.10-4.12) as hanim::runtime runs it: exposedField
// semantics, ROUTE fan-out and fan-in, one timestamp per cascade, loop breaking, events into
// PROTO instances through their interface, posted events, the diagnostics.
#include "hanim/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "hanim/vrml/parser.hpp"
#include "runtime_test_util.hpp"

namespace hanim::runtime {
namespace {

using test::load;
using test::World;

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

// ---- PROTO bodies and IS (clause 4.8.3) ----

// A PROTO whose body holds a Transform bound to the interface both ways, an eventIn into a
// TimeSensor, and an eventOut from it.
const char* kMover = R"(
PROTO Mover [ exposedField SFVec3f where 0 0 0
              eventIn SFTime go
              eventOut SFBool running
              field SFTime period 2 ] {
  DEF Body Transform { translation IS where }
  DEF Clock TimeSensor { cycleInterval IS period startTime IS go isActive IS running }
}
)";

TEST(RuntimeProto, AnEventIntoAnInstancesEventInReachesTheBodyNode) {
  World w = load(std::string(kMover) + "DEF M Mover { period 3 }\n");
  const vrml::Node* m = w.def("M");
  const vrml::InstanceFrame* f = w.rt->frame(m);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->instance, m);
  const vrml::Node* clock = w.def("Clock");
  // The body node, for this instance: `field IS` gave it the instance's value.
  ASSERT_NE(w.rt->value(clock, f, "cycleInterval"), nullptr);
  EXPECT_EQ(std::get<double>(*w.rt->value(clock, f, "cycleInterval")), 3.0);
  EXPECT_EQ(w.rt->value(clock, "cycleInterval"), nullptr);  // not a top-level node
  EXPECT_EQ(w.rt->node_count(), 3u);                        // M, its Body and its Clock
  w.rt->advance(10);  // loaded at 10: the clock's one cycle from startTime 0 is over
  EXPECT_FALSE(std::get<bool>(*w.rt->value(m, "running")));
  // An event into M.go is the body TimeSensor's set_startTime: it starts at 11.
  ASSERT_TRUE(w.rt->post(m, "go", vrml::Value(11.0)));
  w.rt->advance(11);
  EXPECT_EQ(std::get<double>(*w.rt->value(clock, f, "startTime")), 11.0);
  EXPECT_TRUE(std::get<bool>(*w.rt->value(clock, f, "isActive")));
  // ... and its isActive left through M.running.
  EXPECT_TRUE(std::get<bool>(*w.rt->value(m, "running")));
  w.rt->advance(14.5);  // past one cycle of 3 s: the sensor stops
  EXPECT_FALSE(std::get<bool>(*w.rt->value(m, "running")));
}

TEST(RuntimeProto, AnExposedFieldPassesBothWays) {
  World w = load(std::string(kMover) +
                 "DEF A Mover { where 1 0 0 }\n"
                 "DEF Out Transform { }\n"
                 "ROUTE A.where_changed TO Out.set_translation\n");
  const vrml::Node *a = w.def("A"), *body = w.def("Body");
  const vrml::InstanceFrame* f = w.rt->frame(a);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(vec3(*w.rt, a, "where"), (vrml::Vec3f{1, 0, 0}));
  ASSERT_NE(w.rt->value(body, f, "translation"), nullptr);
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, f, "translation")), (vrml::Vec3f{1, 0, 0}));
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(a, "set_where", vrml::Vec3f{2, 3, 4}));
  const StepStats st = w.rt->advance(1);
  // In: the body Transform took it. Out: its translation_changed is A.where_changed, routed on.
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, f, "translation")), (vrml::Vec3f{2, 3, 4}));
  EXPECT_EQ(vec3(*w.rt, a, "where"), (vrml::Vec3f{2, 3, 4}));
  EXPECT_EQ(vec3(*w.rt, w.def("Out"), "translation"), (vrml::Vec3f{2, 3, 4}));
  EXPECT_EQ(st.events, 3u);  // A.set_where, Body.set_translation, Out.set_translation
  ASSERT_EQ(w.rt->changed_in_bodies().size(), 1u);
  EXPECT_EQ(w.rt->changed_in_bodies()[0].node, body);
  EXPECT_EQ(w.rt->changed_in_bodies()[0].frame, f);
  // The body node alone (a post into it) also comes out through IS.
  ASSERT_TRUE(w.rt->post(body, f, "set_translation", vrml::Vec3f{5, 5, 5}));
  w.rt->advance(2);
  EXPECT_EQ(vec3(*w.rt, a, "where"), (vrml::Vec3f{5, 5, 5}));
  EXPECT_EQ(vec3(*w.rt, w.def("Out"), "translation"), (vrml::Vec3f{5, 5, 5}));
}

TEST(RuntimeProto, EachInstanceHasItsOwnBody) {
  World w = load(std::string(kMover) + "DEF A Mover { } DEF B Mover { where 0 1 0 }\n");
  const vrml::Node *a = w.def("A"), *b = w.def("B"), *body = w.def("Body");
  const vrml::InstanceFrame *fa = w.rt->frame(a), *fb = w.rt->frame(b);
  ASSERT_NE(fa, nullptr);
  ASSERT_NE(fb, nullptr);
  EXPECT_NE(fa, fb);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(a, "where", vrml::Vec3f{9, 9, 9}));
  w.rt->advance(1);
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, fa, "translation")), (vrml::Vec3f{9, 9, 9}));
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, fb, "translation")), (vrml::Vec3f{0, 1, 0}));
  EXPECT_EQ(vec3(*w.rt, b, "where"), (vrml::Vec3f{0, 1, 0}));
}

TEST(RuntimeProto, AUsedInstanceIsOneExpansion) {
  World w = load(std::string(kMover) + "DEF A Mover { } Group { children [ USE A USE A ] }\n");
  EXPECT_EQ(w.rt->node_count(), 4u);  // A, its Body and Clock once, the Group
}

TEST(RuntimeProto, AJointsRotationComesBackOutOnce) {
  World w = load(
      "PROTO Joint [ exposedField SFRotation rotation 0 0 1 0 ] {\n"
      "  DEF JT Transform { rotation IS rotation } }\n"
      "DEF K Joint { }\n"
      "DEF Out Transform { }\n"
      "ROUTE K.rotation_changed TO Out.set_rotation\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("K"), "set_rotation", vrml::Rotation{1, 0, 0, 0.5f}));
  const StepStats st = w.rt->advance(1);
  EXPECT_EQ(st.events, 3u);  // K, its body Transform, Out
  EXPECT_EQ(st.suppressed, 0u);
  EXPECT_EQ(std::get<vrml::Rotation>(*w.rt->value(w.def("Out"), "rotation")),
            (vrml::Rotation{1, 0, 0, 0.5f}));
  EXPECT_EQ(
      std::get<vrml::Rotation>(*w.rt->value(w.def("JT"), w.rt->frame(w.def("K")), "rotation")),
      (vrml::Rotation{1, 0, 0, 0.5f}));
}

TEST(RuntimeProto, RoutesInsideABodyRunPerInstance) {
  World w = load(
      "PROTO Spinner [ eventIn SFFloat set_fraction eventOut SFRotation spin ] {\n"
      "  DEF Turn Transform { }\n"
      "  DEF Rot OrientationInterpolator { key [0 1] keyValue [0 1 0 0, 0 1 0 2]\n"
      "                                    set_fraction IS set_fraction }\n"
      "  ROUTE Rot.value_changed TO Turn.set_rotation\n"
      "  ROUTE Turn.rotation_changed TO Turn.set_rotation\n"  // a loop inside the body
      "}\n"
      "DEF S Spinner { }\n"
      "DEF Other Spinner { }\n"
      "DEF T TimeSensor { loop TRUE }\n"
      "ROUTE T.fraction_changed TO S.set_fraction\n");
  const vrml::Node *s = w.def("S"), *turn = w.def("Turn");
  EXPECT_EQ(w.rt->route_count(), 5u);  // 2 per body, the top-level one
  w.rt->advance(0);
  w.rt->advance(0.5);
  const auto r = std::get<vrml::Rotation>(*w.rt->value(turn, w.rt->frame(s), "rotation"));
  EXPECT_NEAR(r.y, 1, 1e-5);
  EXPECT_NEAR(r.angle, 1.0, 1e-4);
  // The other instance's body was not driven.
  EXPECT_EQ(std::get<vrml::Rotation>(*w.rt->value(turn, w.rt->frame(w.def("Other")), "rotation")),
            (vrml::Rotation{}));
}

TEST(RuntimeProto, AnEventOutOfTheBodyLeavesThroughTheInstance) {
  World w = load(
      "PROTO Spinner [ eventIn SFFloat set_fraction eventOut SFRotation spin ] {\n"
      "  DEF Rot OrientationInterpolator { key [0 1] keyValue [0 1 0 0, 0 1 0 2]\n"
      "                                    set_fraction IS set_fraction value_changed IS spin }\n"
      "}\n"
      "DEF S Spinner { }\n"
      "DEF Out Transform { }\n"
      "ROUTE S.spin TO Out.set_rotation\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "set_fraction", vrml::Value(0.25f)));
  w.rt->advance(1);
  const auto r = std::get<vrml::Rotation>(*w.rt->value(w.def("Out"), "rotation"));
  EXPECT_NEAR(r.angle, 0.5, 1e-4);
  // An eventOut keeps its last value.
  EXPECT_NEAR(std::get<vrml::Rotation>(*w.rt->value(w.def("S"), "spin")).angle, 0.5, 1e-4);
}

TEST(RuntimeProto, OneInterfaceMemberMayBeBoundToSeveralBodyMembers) {
  // Clause 4.8.3: an interface eventIn IS'd by two body nodes reaches both (one an eventIn, one
  // an exposedField's set_); two body eventOuts IS'd to one interface eventOut both leave by it.
  World w = load(
      "PROTO Pair [ eventIn SFVec3f set_both eventOut SFVec3f moved ] {\n"
      "  DEF First Transform { set_translation IS set_both translation_changed IS moved }\n"
      "  DEF Second Transform { translation IS set_both scale_changed IS moved }\n"
      "}\n"
      "DEF P Pair { }\n"
      "DEF Out Transform { }\n"
      "ROUTE P.moved TO Out.set_translation\n");
  const vrml::Node* p = w.def("P");
  const vrml::InstanceFrame* f = w.rt->frame(p);
  ASSERT_NE(f, nullptr);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(p, "set_both", vrml::Vec3f{1, 2, 3}));
  w.rt->advance(1);
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(w.def("First"), f, "translation")),
            (vrml::Vec3f{1, 2, 3}));
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(w.def("Second"), f, "translation")),
            (vrml::Vec3f{1, 2, 3}));
  EXPECT_EQ(vec3(*w.rt, w.def("Out"), "translation"), (vrml::Vec3f{1, 2, 3}));
  // The other body eventOut: Second's scale, through the same interface eventOut.
  ASSERT_TRUE(w.rt->post(w.def("Second"), f, "set_scale", vrml::Vec3f{4, 4, 4}));
  w.rt->advance(2);
  EXPECT_EQ(vec3(*w.rt, p, "moved"), (vrml::Vec3f{4, 4, 4}));
  EXPECT_EQ(vec3(*w.rt, w.def("Out"), "translation"), (vrml::Vec3f{4, 4, 4}));
}

TEST(RuntimeProto, NestedProtosPassEventsThroughEveryLevel) {
  World w = load(
      "PROTO Inner [ exposedField SFVec3f at 0 0 0 eventOut SFVec3f moved ] {\n"
      "  DEF Leaf Transform { translation IS at translation_changed IS moved }\n"
      "}\n"
      "PROTO Outer [ exposedField SFVec3f pos 1 1 1 eventOut SFVec3f done ] {\n"
      "  DEF Mid Inner { at IS pos moved IS done }\n"
      "}\n"
      "DEF O Outer { pos 7 0 0 }\n"
      "DEF Out Transform { }\n"
      "ROUTE O.done TO Out.set_translation\n");
  const vrml::Node *o = w.def("O"), *mid = w.def("Mid"), *leaf = w.def("Leaf");
  const vrml::InstanceFrame* fo = w.rt->frame(o);
  ASSERT_NE(fo, nullptr);
  const vrml::InstanceFrame* fm = w.rt->frame(mid, fo);
  ASSERT_NE(fm, nullptr);
  EXPECT_EQ(fm->parent, fo);
  // The initial value followed IS through both levels to O's.
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(leaf, fm, "translation")), (vrml::Vec3f{7, 0, 0}));
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(o, "set_pos", vrml::Vec3f{0, 2, 0}));
  w.rt->advance(1);
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(leaf, fm, "translation")), (vrml::Vec3f{0, 2, 0}));
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(mid, fo, "at")), (vrml::Vec3f{0, 2, 0}));
  EXPECT_EQ(vec3(*w.rt, o, "pos"), (vrml::Vec3f{0, 2, 0}));
  // Out of the leaf, through Mid.moved, through O.done, to the top-level ROUTE.
  EXPECT_EQ(vec3(*w.rt, w.def("Out"), "translation"), (vrml::Vec3f{0, 2, 0}));
}

TEST(RuntimeProto, AnExternProtoOfABuiltInNodeRunsAsThatNode) {
  World w = load(
      "EXTERNPROTO Clock [ exposedField SFBool loop exposedField SFTime cycleInterval\n"
      "                    eventOut SFFloat fraction_changed ] "
      "\"urn:web3d:vrml97:node:TimeSensor\"\n"
      "DEF C Clock { loop TRUE cycleInterval 4 }\n"
      "DEF P PositionInterpolator { key [0 1] keyValue [0 0 0, 4 0 0] }\n"
      "DEF Out Transform { }\n"
      "ROUTE C.fraction_changed TO P.set_fraction\n"
      "ROUTE P.value_changed TO Out.set_translation\n");
  w.rt->advance(0);
  w.rt->advance(1);
  const vrml::Vec3f t = vec3(*w.rt, w.def("Out"), "translation");
  EXPECT_NEAR(t.x, 1, 1e-5);
}

// ROUTEs written among the nodes of a grouping node's children [ ... ] (browsers take them there,
// as the corpus's worlds write them) run like ROUTEs at the level of the statement holding them.
constexpr const char* kClockChain =
    "DEF Clock TimeSensor { loop TRUE cycleInterval 4 }\n"
    "DEF Path PositionInterpolator { key [0 1] keyValue [0 0 0, 4 0 0] }\n"
    "DEF Moved Transform { }\n";

// Moved's translation x in the body of `instance`.
float moved_x(const World& w, const char* instance) {
  const vrml::Value* v = w.rt->value(w.def("Moved"), w.rt->frame(w.def(instance)), "translation");
  EXPECT_NE(v, nullptr) << instance;
  return v ? std::get<vrml::Vec3f>(*v).x : NAN;
}

TEST(RoutesInChildren, InAProtoBodysChildrenTheyRunPerInstance) {
  World w = load(std::string("PROTO Mover [ ] {\n  Transform { children [\n") + kClockChain +
                 "    ROUTE Clock.fraction_changed TO Path.set_fraction\n"
                 "    ROUTE Path.value_changed TO Moved.set_translation\n"
                 "  ] }\n}\n"
                 "DEF A Mover { }\n");
  ASSERT_EQ(w.parsed.diagnostics.size(), 2u);  // route-in-node-list, a warning, for each
  EXPECT_EQ(w.parsed.diagnostics[0].code, vrml::ErrorCode::RouteInNodeList);
  EXPECT_EQ(w.rt->route_count(), 2u);
  w.rt->advance(0);
  w.rt->advance(1);
  EXPECT_NEAR(moved_x(w, "A"), 1, 1e-5);
}

TEST(RoutesInChildren, BetweenTheFieldsOfANodeInABodyTheyRunPerInstance) {
  // The form VRML97's grammar has (a ROUTE is a nodeBodyElement), two levels down in a body.
  World w = load(std::string("PROTO Mover [ ] {\n  Group { children [ Transform { children [\n") +
                 kClockChain +
                 "  ] ROUTE Clock.fraction_changed TO Path.set_fraction }\n"
                 "  ] ROUTE Path.value_changed TO Moved.set_translation }\n"
                 "}\n"
                 "DEF A Mover { }\n");
  EXPECT_TRUE(w.parsed.diagnostics.empty());
  EXPECT_EQ(w.rt->route_count(), 2u);
  w.rt->advance(0);
  w.rt->advance(3);
  EXPECT_NEAR(moved_x(w, "A"), 3, 1e-5);
}

TEST(RoutesInChildren, AtTheTopLevelTheyRun) {
  World w = load(std::string("Group { children [ Transform { children [\n") + kClockChain +
                 "  ROUTE Clock.fraction_changed TO Path.set_fraction\n"
                 "] }\n"
                 "ROUTE Path.value_changed TO Moved.set_translation\n"
                 "] }\n");
  EXPECT_EQ(w.rt->route_count(), 2u);
  EXPECT_EQ(w.parsed.scene->routes.size(), 2u);
  w.rt->advance(0);
  w.rt->advance(1);
  EXPECT_NEAR(vec3(*w.rt, w.def("Moved"), "translation").x, 1, 1e-5);
}

TEST(RoutesInChildren, InAnInlinedWorldTheyRun) {
  // The stream reads the text in place: it outlives the parse.
  const std::string inner = std::string("#VRML V2.0 utf8\nGroup { children [\n") + kClockChain +
                            "ROUTE Clock.fraction_changed TO Path.set_fraction\n"
                            "ROUTE Path.value_changed TO Moved.set_translation\n"
                            "] }\n";
  vrml::ParseOptions po;
  po.resolver = [&inner](std::string_view url, std::string_view) {
    vrml::ResolveResult r;
    if (url == "inner.wrl") r.stream = vrml::make_memory_stream(inner);
    r.url = "/w/" + std::string(url);
    return r;
  };
  World w;
  w.parsed = vrml::parse_string("#VRML V2.0 utf8\nInline { url \"inner.wrl\" }\n", "/w/t.wrl", po);
  ASSERT_TRUE(w.parsed.ok()) << vrml::format(w.parsed.diagnostics[0]);
  w.rt = std::make_unique<Runtime>(*w.parsed.scene, RuntimeOptions{});
  EXPECT_EQ(w.rt->route_count(), 2u);
  w.rt->advance(0);
  w.rt->advance(1);
  const vrml::Node* moved = nullptr;
  for (const auto& sub : w.parsed.scene->subscenes())
    for (const vrml::Node& n : sub->all_nodes())
      if (n.def_name == "Moved") moved = &n;
  ASSERT_NE(moved, nullptr);
  EXPECT_NEAR(vec3(*w.rt, moved, "translation").x, 1, 1e-5);
}

TEST(RoutesInChildren, ABodysRouteNamesNodesDefinedInNestedChildren) {
  World w = load(std::string("PROTO Mover [ ] {\n  Group { children [ Transform { children [\n") +
                 kClockChain +
                 "  ] } ] }\n"
                 "  ROUTE Clock.fraction_changed TO Path.set_fraction\n"
                 "  ROUTE Path.value_changed TO Moved.set_translation\n"
                 "}\n"
                 "DEF A Mover { } DEF B Mover { }\n");
  EXPECT_EQ(w.rt->route_count(), 4u);
  w.rt->advance(0);
  w.rt->advance(2);
  for (const char* name : {"A", "B"}) EXPECT_NEAR(moved_x(w, name), 2, 1e-5) << name;
}

}  // namespace
}  // namespace hanim::runtime
