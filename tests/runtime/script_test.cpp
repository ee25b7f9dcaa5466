// Scripts in ECMAScript (ISO/IEC 14772-1 6.40, Annex C) as hanim::runtime runs them with the
// Duktape engine: initialize / eventIn functions / eventsProcessed / shutdown, eventOuts into the
// cascade, fields kept between calls, the Annex C field objects, the Browser object, code from
// url schemes and .js files, and the sandbox (CPU time, memory, exceptions).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hanim/runtime/runtime.hpp"
#include "hanim/runtime/script.hpp"
#include "hanim/vrml/parser.hpp"
#include "runtime_test_util.hpp"

namespace hanim::runtime {
namespace {

using test::get;
using test::World;

World load(const std::string& body, RuntimeOptions options = {}) {
  return test::load(body, std::move(options), true);
}

TEST(Script, InitializeSendsItsEventOutsIntoTheCascade) {
  World w = load(
      "DEF T Transform { }\n"
      "DEF S Script { eventOut SFVec3f out\n"
      "  url \"javascript: function initialize() { out = new SFVec3f(1, 2, 3); }\" }\n"
      "ROUTE S.out TO T.set_translation\n");
  w.rt->advance(0);
  EXPECT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("T"), "translation"), (vrml::Vec3f{1, 2, 3}));
  EXPECT_EQ(w.rt->scripts_running(), 1u);
}

TEST(Script, AnEventInCallsItsFunctionWithTheValueAndTheTimestamp) {
  World w = load(
      "DEF S Script { eventIn SFFloat set_x eventOut SFFloat twice eventOut SFTime when\n"
      "  url \"vrmlscript: function set_x(v, t) { twice = 2 * v; when = t; }\" }\n"
      "DEF R Script { eventIn SFFloat a eventIn SFTime b field SFFloat got 0 field SFTime at 0\n"
      "  eventOut SFFloat got_out eventOut SFTime at_out\n"
      "  url \"javascript: function a(v) { got_out = v; } function b(v) { at_out = v; }\" }\n"
      "ROUTE S.twice TO R.a\n"
      "ROUTE S.when TO R.b\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "set_x", 1.5f));
  w.rt->advance(7.25);
  EXPECT_FLOAT_EQ(get<float>(*w.rt, w.def("R"), "got_out"), 3.0f);
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, w.def("R"), "at_out"), 7.25);
  EXPECT_TRUE(w.rt->diagnostics().empty());
}

TEST(Script, FieldsKeepTheirValuesBetweenCallsAndAComponentEditSends) {
  World w = load(
      "DEF T Transform { }\n"
      "DEF S Script { eventIn SFTime tick field SFInt32 count 10 eventOut SFVec3f out\n"
      "  url \"javascript: function tick() { count++; out[0] = count; }\" }\n"
      "ROUTE S.out TO T.set_translation\n");
  w.rt->advance(0);
  for (int i = 1; i <= 3; ++i) {
    ASSERT_TRUE(w.rt->post(w.def("S"), "tick", double(i)));
    w.rt->advance(double(i));
  }
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("T"), "translation"), (vrml::Vec3f{13, 0, 0}));
}

TEST(Script, AnEventOutAssignedTheSameValueAgainIsSentAgain) {
  World w = load(
      "DEF C Script { eventIn SFBool hit field SFInt32 n 0 eventOut SFInt32 count\n"
      "  url \"javascript: function hit() { n++; count = n; }\" }\n"
      "DEF S Script { eventIn SFTime go eventOut SFBool fire\n"
      "  url \"javascript: function go() { fire = TRUE; }\" }\n"
      "ROUTE S.fire TO C.hit\n");
  w.rt->advance(0);
  for (int i = 1; i <= 2; ++i) {
    ASSERT_TRUE(w.rt->post(w.def("S"), "go", double(i)));
    w.rt->advance(double(i));
  }
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("C"), "count"), 2);
}

TEST(Script, EventsProcessedRunsOnceAfterTheEventsOfATimestamp) {
  World w = load(
      "DEF S Script { eventIn SFFloat a eventIn SFFloat b field SFInt32 calls 0\n"
      "  field SFFloat sum 0 eventOut SFFloat total eventOut SFInt32 processed\n"
      "  url \"javascript: function a(v) { sum += v; } function b(v) { sum += v; }\n"
      "  function eventsProcessed() { calls++; total = sum; processed = calls; }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "a", 1.0f));
  ASSERT_TRUE(w.rt->post(w.def("S"), "b", 2.0f));
  w.rt->advance(1);
  EXPECT_FLOAT_EQ(get<float>(*w.rt, w.def("S"), "total"), 3.0f);
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("S"), "processed"), 1);
  w.rt->advance(2);  // no events: not called
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("S"), "processed"), 1);
}

// One expression per field type, evaluated in initialize and sent out: the Annex C objects.
struct TypeCase {
  const char* type;
  const char* expr;
  vrml::Value expected;
};

class ScriptTypes : public ::testing::TestWithParam<TypeCase> {};

TEST_P(ScriptTypes, ComputeAndConvertAsAnnexCSays) {
  const TypeCase& c = GetParam();
  World w = load(std::string("DEF S Script { eventOut ") + c.type +
                 " out url \"javascript: function initialize() { out = " + c.expr + "; }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  const vrml::Value* v = w.rt->value(w.def("S"), "out");
  ASSERT_NE(v, nullptr);
  ASSERT_EQ(v->index(), c.expected.index());
  // Compare with a tolerance: the rotations go through floats.
  const auto near = [](float a, float b) { return std::fabs(a - b) < 1e-5f; };
  if (const auto* r = std::get_if<vrml::Rotation>(v)) {
    const auto& e = std::get<vrml::Rotation>(c.expected);
    EXPECT_TRUE(near(r->x, e.x) && near(r->y, e.y) && near(r->z, e.z) && near(r->angle, e.angle))
        << r->x << " " << r->y << " " << r->z << " " << r->angle;
  } else if (const auto* p = std::get_if<vrml::Vec3f>(v)) {
    const auto& e = std::get<vrml::Vec3f>(c.expected);
    EXPECT_TRUE(near(p->x, e.x) && near(p->y, e.y) && near(p->z, e.z))
        << p->x << " " << p->y << " " << p->z;
  } else if (const auto* col = std::get_if<vrml::Color>(v)) {
    const auto& e = std::get<vrml::Color>(c.expected);
    EXPECT_TRUE(near(col->r, e.r) && near(col->g, e.g) && near(col->b, e.b))
        << col->r << " " << col->g << " " << col->b;
  } else {
    EXPECT_TRUE(*v == c.expected) << c.expr;
  }
}

constexpr float kPi = 3.14159265f;

INSTANTIATE_TEST_SUITE_P(
    AnnexC, ScriptTypes,
    ::testing::Values(
        TypeCase{"SFBool", "TRUE && !FALSE", true}, TypeCase{"SFInt32", "7 / 2", std::int32_t(3)},
        TypeCase{"SFFloat", "Math.sqrt(2.25)", 1.5f}, TypeCase{"SFTime", "1e9 + 0.5", 1e9 + 0.5},
        TypeCase{"SFString", "'a' + 1", std::string("a1")},
        TypeCase{"SFVec2f", "new SFVec2f(3, 4).normalize().multiply(10)", vrml::Vec2f{6, 8}},
        TypeCase{"SFVec3f", "new SFVec3f(1, 0, 0).cross(new SFVec3f(0, 1, 0))",
                 vrml::Vec3f{0, 0, 1}},
        TypeCase{"SFVec3f",
                 "new SFVec3f(1, 2, 3).add(new SFVec3f(1, 1, 1)).subtract(new SFVec3f(0, 0, 4))"
                 ".divide(2).negate()",
                 vrml::Vec3f{-1, -1.5f, 0}},
        TypeCase{"SFFloat",
                 "new SFVec3f(1, 2, 2).length() + new SFVec3f(1, 2, 3).dot("
                 "new SFVec3f(1, 1, 1))",
                 9.0f},
        TypeCase{"SFVec3f", "new SFRotation(0, 0, 1, Math.PI / 2).multVec(new SFVec3f(1, 0, 0))",
                 vrml::Vec3f{0, 1, 0}},
        TypeCase{"SFRotation",
                 "new SFRotation(0, 0, 1, Math.PI / 4).multiply(new SFRotation(0, 0, 1, Math.PI "
                 "/ 4))",
                 vrml::Rotation{0, 0, 1, kPi / 2}},
        TypeCase{"SFRotation",
                 "new SFRotation(0, 1, 0, 0).slerp(new SFRotation(0, 1, 0, Math.PI / 2), 0.5)",
                 vrml::Rotation{0, 1, 0, kPi / 4}},
        TypeCase{"SFRotation", "new SFRotation(new SFVec3f(1, 0, 0), new SFVec3f(0, 1, 0))",
                 vrml::Rotation{0, 0, 1, kPi / 2}},
        TypeCase{"SFRotation", "new SFRotation(new SFVec3f(0, 0, 2), 1).inverse()",
                 vrml::Rotation{0, 0, 2, -1}},
        TypeCase{"SFVec3f", "new SFRotation(1, 2, 3, 4).getAxis()", vrml::Vec3f{1, 2, 3}},
        TypeCase{"SFColor",
                 "(function () { var c = new SFColor(); c.setHSV(120, 1, 0.5); "
                 "return c; })()",
                 vrml::Color{0, 0.5f, 0}},
        TypeCase{"SFFloat", "new SFColor(0, 0, 1).getHSV()[0]", 240.0f},
        TypeCase{"SFImage", "new SFImage(2, 1, 1, new MFInt32(255, 128))",
                 vrml::Image{2, 1, 1, {255, 128}}},
        TypeCase{"MFFloat", "(function () { var m = new MFFloat(1, 2); m[2] = 3; return m; })()",
                 std::vector<float>{1, 2, 3}},
        TypeCase{"MFInt32", "new MFInt32(1, 2, 3).length", std::vector<std::int32_t>{3}},
        TypeCase{"MFString", "new MFString('a', 'b')", std::vector<std::string>{"a", "b"}},
        TypeCase{"MFVec3f", "new MFVec3f(new SFVec3f(1, 2, 3), new SFVec3f(4, 5, 6))",
                 std::vector<vrml::Vec3f>{{1, 2, 3}, {4, 5, 6}}},
        TypeCase{"MFRotation", "[new SFRotation(0, 1, 0, 1)]",
                 std::vector<vrml::Rotation>{{0, 1, 0, 1}}},
        TypeCase{"MFColor", "new MFColor(new SFColor(1, 0, 0))",
                 std::vector<vrml::Color>{{1, 0, 0}}},
        TypeCase{"MFVec2f", "new MFVec2f(new SFVec2f(1, 2))", std::vector<vrml::Vec2f>{{1, 2}}},
        TypeCase{"MFTime", "new MFTime(1.5)", std::vector<double>{1.5}},
        TypeCase{"SFString", "new SFVec3f(1, 2.5, 3).toString()", std::string("1 2.5 3")}));

// The methods the cases above leave out, each once (Annex C.6: SFVec2f, SFVec3f, SFRotation,
// SFColor, the MF arrays' length).
INSTANTIATE_TEST_SUITE_P(
    AnnexCMethods, ScriptTypes,
    ::testing::Values(
        TypeCase{"SFVec2f",
                 "new SFVec2f(1, 2).add(new SFVec2f(3, 5)).subtract(new SFVec2f(2, 1)).divide(2)"
                 ".negate()",
                 vrml::Vec2f{-1, -3}},
        TypeCase{"SFFloat", "new SFVec2f(3, 4).length() + new SFVec2f(1, 2).dot(new SFVec2f(3, 4))",
                 16.0f},
        TypeCase{"SFVec3f", "new SFVec3f(0, 3, 4).normalize().multiply(5)", vrml::Vec3f{0, 3, 4}},
        TypeCase{"SFRotation",
                 "(function () { var r = new SFRotation(1, 0, 0, 2); r.setAxis(new SFVec3f(0, "
                 "1, 0)); return r; })()",
                 vrml::Rotation{0, 1, 0, 2}},
        TypeCase{"SFRotation", "new SFRotation(new SFVec3f(0, 1, 0), Math.PI).inverse()",
                 vrml::Rotation{0, 1, 0, -kPi}},
        TypeCase{"SFVec3f", "new SFVec3f(new SFRotation(0, 1, 0, 2).x, 7, 8)",
                 vrml::Vec3f{0, 7, 8}},
        TypeCase{"SFColor",
                 "(function () { var c = new SFColor(0.5, 0.25, 1); c[0] = c.b; c.g = 0; "
                 "return c; })()",
                 vrml::Color{1, 0, 1}},
        TypeCase{"SFVec3f",
                 "(function () { var v = new SFVec3f(1, 2, 3); v[2] = v[0] + v.y; return v; "
                 "})()",
                 vrml::Vec3f{1, 2, 3}},
        TypeCase{"MFFloat",
                 "(function () { var m = new MFFloat(1, 2, 3); m.length = 1; "
                 "return m; })()",
                 std::vector<float>{1}},
        TypeCase{"MFInt32", "(function () { var m = new MFInt32(7); m.length = 3; return m; })()",
                 std::vector<std::int32_t>{7, 0, 0}},
        TypeCase{"MFString",
                 "(function () { var m = new MFString('a'); m.length = 2; "
                 "return m; })()",
                 std::vector<std::string>{"a", ""}},
        TypeCase{"MFTime", "(function () { var m = new MFTime(); m.length = 1; return m; })()",
                 std::vector<double>{0}},
        TypeCase{"MFVec3f", "(function () { var m = new MFVec3f(); m.length = 1; return m; })()",
                 std::vector<vrml::Vec3f>{{0, 0, 0}}},
        TypeCase{"SFString",
                 "new SFRotation(0, 1, 0, 1.5).toString() + '|' + "
                 "new SFColor(1, 0.5, 0).toString() + '|' + "
                 "new SFVec2f(1, 2).toString() + '|' + new MFInt32(1, 2).toString()",
                 std::string("0 1 0 1.5|1 0.5 0|1 2|[1, 2]")}));

TEST(Script, FieldValuesOfEveryKindArriveAsTheirObjects) {
  World w = load(
      "DEF S Script {\n"
      "  field SFVec3f v 1 2 3 field SFRotation r 0 1 0 2 field MFString s [ \"x\", \"yz\" ]\n"
      "  field SFColor c 0.5 0.25 1 field SFImage im 2 1 1 0xFF 0x80\n"
      "  eventOut SFString out\n"
      "  url \"javascript: function initialize() { out = v.y + ',' + r.angle + ',' + s.length +\n"
      "  s[1] + ',' + c.g + ',' + im.x + im.array[1] + ',' + (v instanceof SFVec3f); }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<std::string>(*w.rt, w.def("S"), "out"), "2,2,2yz,0.25,2128,true");
}

TEST(Script, TheBrowserObjectAnswers) {
  RuntimeOptions o;
  o.frame_rate = 25;
  World w = load(
      "DEF S Script { eventIn SFTime go eventOut SFString out\n"
      "  url \"javascript: function go(v, t) {\n"
      "  out = Browser.getName() + '|' + Browser.getVersion().length + '|' +\n"
      "  (Browser.getCurrentTime() === t) + '|' + Browser.getCurrentFrameRate() + '|' +\n"
      "  Browser.getCurrentSpeed() + '|' + Browser.getWorldURL();\n"
      "  Browser.setDescription('hello'); print('printed'); Browser.print('again');\n"
      "  Browser.println('and again'); }\" }\n",
      o);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "go", 3.0));
  w.rt->advance(3);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<std::string>(*w.rt, w.def("S"), "out"), "hanim-view|5|true|25|0|test.wrl");
  EXPECT_EQ(w.rt->description(), "hello");
  ASSERT_EQ(w.rt->script_log().size(), 3u);
  EXPECT_EQ(w.rt->script_log()[0], "printed");
  EXPECT_EQ(w.rt->script_log()[2], "and again");  // Browser.println, X3D's name
}

TEST(Script, CodeComesFromAJsFileThroughTheResolver) {
  RuntimeOptions o;
  std::string asked;
  o.resolver = [&](std::string_view url, std::string_view base) {
    asked = std::string(url) + "@" + std::string(base);
    vrml::ResolveResult r;
    if (url == "wave.js") {
      r.stream = vrml::make_owned_stream("function initialize() { out = 42; }");
      r.url = "wave.js";
    } else {
      r.detail = "not here";
    }
    return r;
  };
  World w = load("DEF S Script { eventOut SFInt32 out url [ \"missing.js\", \"wave.js\" ] }\n", o);
  w.rt->advance(0);
  EXPECT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(asked, "wave.js@test.wrl");
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("S"), "out"), 42);
}

TEST(Script, JavaAndMissingCodeAreReportedOnceAndTheWorldRuns) {
  World w = load(
      "DEF J Script { eventIn SFTime go url \"Wave.class\" }\n"
      "DEF N Script { eventIn SFTime go url \"nothing.js\" }\n"
      "DEF A Transform { } DEF B Transform { }\n"
      "ROUTE A.translation_changed TO B.set_translation\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("J"), "go", 1.0));
  ASSERT_TRUE(w.rt->post(w.def("N"), "go", 1.0));
  ASSERT_TRUE(w.rt->post(w.def("A"), "set_translation", vrml::Vec3f{1, 0, 0}));
  w.rt->advance(1);
  ASSERT_EQ(w.with(RuntimeCode::ScriptJava).size(), 1u);
  EXPECT_NE(w.with(RuntimeCode::ScriptJava)[0].detail.find("J (Script)"), std::string::npos);
  ASSERT_EQ(w.with(RuntimeCode::ScriptNoCode).size(), 1u);
  EXPECT_NE(w.with(RuntimeCode::ScriptNoCode)[0].detail.find("nothing.js"), std::string::npos);
  EXPECT_EQ(w.rt->diagnostics().size(), 2u);  // no script-not-run on top
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("B"), "translation"), (vrml::Vec3f{1, 0, 0}));
}

TEST(ScriptNodes, AnSFNodeFieldReadsTheNodesMembersAndWritesWithDirectOutput) {
  World w = load(
      "DEF T Transform { translation 1 2 3 }\n"
      "DEF S Script { directOutput TRUE field SFNode t USE T eventIn SFTime go\n"
      "  eventOut SFString seen\n"
      "  url \"javascript: function go() {\n"
      "  seen = t.translation.y + ',' + t.translation_changed.z + ',' + t.typeName + ',' +\n"
      "  (t.nothing === undefined) + ',' + (t === t);\n"
      "  t.set_translation = new SFVec3f(4, 5, 6); }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
  w.rt->advance(1);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<std::string>(*w.rt, w.def("S"), "seen"), "2,3,Transform,true,true");
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("T"), "translation"), (vrml::Vec3f{4, 5, 6}));
}

TEST(ScriptNodes, WithoutDirectOutputAWriteIsAnErrorAndTheNodeKeepsItsValue) {
  World w = load(
      "DEF T Transform { translation 1 2 3 }\n"
      "DEF S Script { field SFNode t USE T eventIn SFTime go\n"
      "  url \"javascript: function go() { t.translation = new SFVec3f(4, 5, 6); }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
  w.rt->advance(1);
  const auto d = w.with(RuntimeCode::ScriptException);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].detail.find("directOutput"), std::string::npos) << d[0].detail;
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("T"), "translation"), (vrml::Vec3f{1, 2, 3}));
}

TEST(ScriptNodes, AScriptInAProtoBodyWritesTheNodesOfItsOwnInstance) {
  // Each instance's Script moves its own body Transform (and addChildren reaches its own Group):
  // an SFNode field in a body names the body node of that expansion, not a top-level node.
  World w = load(
      "PROTO Mover [ field SFVec3f to 0 0 0 eventIn SFTime go ] {\n"
      "  DEF Body Transform { children DEF Holder Group { } }\n"
      "  DEF S Script { directOutput TRUE field SFNode t USE Body field SFNode h USE Holder\n"
      "    field SFVec3f to IS to eventIn SFTime go IS go\n"
      "    url \"javascript: function go() { t.set_translation = to;\n"
      "      h.addChildren = Browser.createVrmlFromString('Group { }'); }\" } }\n"
      "DEF A Mover { to 1 0 0 } DEF B Mover { to 0 2 0 }\n");
  const vrml::Node *a = w.def("A"), *b = w.def("B"), *body = w.def("Body");
  const vrml::Node* holder = w.def("Holder");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(a, "go", 1.0));
  ASSERT_TRUE(w.rt->post(b, "go", 1.0));
  w.rt->advance(1);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  const vrml::InstanceFrame *fa = w.rt->frame(a), *fb = w.rt->frame(b);
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, fa, "translation")), (vrml::Vec3f{1, 0, 0}));
  EXPECT_EQ(std::get<vrml::Vec3f>(*w.rt->value(body, fb, "translation")), (vrml::Vec3f{0, 2, 0}));
  EXPECT_EQ(std::get<std::vector<vrml::Node*>>(*w.rt->value(holder, fa, "children")).size(), 1u);
  EXPECT_EQ(std::get<std::vector<vrml::Node*>>(*w.rt->value(holder, fb, "children")).size(), 1u);
  EXPECT_EQ(w.rt->changed_in_bodies().size(), 4u);  // Body and Holder of each instance
}

TEST(ScriptNodes, AddRouteAndDeleteRouteChangeTheCascade) {
  World w = load(
      "DEF A Transform { } DEF B Transform { }\n"
      "DEF S Script { field SFNode a USE A field SFNode b USE B eventIn SFBool link\n"
      "  url \"javascript: function link(on) {\n"
      "  if (on) Browser.addRoute(a, 'translation_changed', b, 'set_translation');\n"
      "  else Browser.deleteRoute(a, 'translation_changed', b, 'set_translation'); }\" }\n");
  const vrml::Node *a = w.def("A"), *b = w.def("B"), *sc = w.def("S");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(sc, "link", true));
  w.rt->advance(1);
  EXPECT_EQ(w.rt->route_count(), 1u);
  ASSERT_TRUE(w.rt->post(a, "set_translation", vrml::Vec3f{1, 0, 0}));
  w.rt->advance(2);
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, b, "translation"), (vrml::Vec3f{1, 0, 0}));
  ASSERT_TRUE(w.rt->post(sc, "link", false));
  w.rt->advance(3);
  EXPECT_EQ(w.rt->route_count(), 0u);
  ASSERT_TRUE(w.rt->post(a, "set_translation", vrml::Vec3f{2, 0, 0}));
  w.rt->advance(4);
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, b, "translation"), (vrml::Vec3f{1, 0, 0}));
  EXPECT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
}

TEST(ScriptNodes, AddRouteBetweenMismatchedMembersThrows) {
  World w = load(
      "DEF A Transform { } DEF M Material { }\n"
      "DEF S Script { field SFNode a USE A field SFNode m USE M\n"
      "  url \"javascript: function initialize() {\n"
      "  Browser.addRoute(a, 'translation_changed', m, 'set_diffuseColor'); }\" }\n");
  w.rt->advance(0);
  const auto d = w.with(RuntimeCode::ScriptException);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].detail.find("different types"), std::string::npos) << d[0].detail;
  EXPECT_EQ(w.rt->route_count(), 0u);
}

TEST(ScriptNodes, CreateVrmlFromStringMakesNodesTheRuntimeHolds) {
  World w = load(
      "DEF S Script { directOutput TRUE field MFNode made [] eventIn SFTime go eventOut MFNode "
      "out\n"
      "  eventOut MFNode out eventOut SFString seen\n"
      "  url \"javascript: function initialize() {\n"
      "  made = Browser.createVrmlFromString('Transform { translation 1 2 3 } Group { }');\n"
      "  out = made; var n = new SFNode('Material { shininess 0.5 }');\n"
      "  seen = made.length + made[0].typeName + made[0].translation.z + n.shininess; }\n"
      "  function go() { made[0].set_translation = new SFVec3f(7, 8, 9); }\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<std::string>(*w.rt, w.def("S"), "seen"), "2Transform30.5");
  const auto made = get<std::vector<vrml::Node*>>(*w.rt, w.def("S"), "out");
  ASSERT_EQ(made.size(), 2u);
  ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
  w.rt->advance(1);
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, made[0], "translation"), (vrml::Vec3f{7, 8, 9}));
}

TEST(ScriptNodes, CreateVrmlFromStringOfBadTextThrowsASyntaxError) {
  World w = load(
      "DEF S Script { url \"javascript: function initialize() {\n"
      "  Browser.createVrmlFromString('Transform { translation 1 2 }'); }\" }\n");
  w.rt->advance(0);
  const auto d = w.with(RuntimeCode::ScriptException);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].detail.find("SyntaxError"), std::string::npos) << d[0].detail;
}

TEST(ScriptNodes, LoadUrlIsARequestForTheViewer) {
  RuntimeOptions o;
  o.resolver = [](std::string_view url, std::string_view) {
    vrml::ResolveResult r;
    if (url == "next.wrl") r.stream = vrml::make_memory_stream("#VRML V2.0 utf8\n");
    r.url = "/worlds/" + std::string(url);
    return r;
  };
  World w = load(
      "DEF S Script { url \"javascript: function initialize() {\n"
      "  Browser.loadURL(new MFString('next.wrl'), new MFString('target=_self')); }\" }\n",
      o);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  auto r = w.rt->take_url_requests();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].urls, std::vector<std::string>{"next.wrl"});
  EXPECT_EQ(r[0].parameters, std::vector<std::string>{"target=_self"});
  EXPECT_EQ(r[0].script, w.def("S"));
  EXPECT_EQ(r[0].world, "/worlds/next.wrl");  // as the resolver found it
  EXPECT_TRUE(w.rt->take_url_requests().empty());
}

// A script that counts its events, beside the one under test, shows the world keeps running.
const char* const kCounter =
    "DEF K Script { eventIn SFTime go field SFInt32 n 0 eventOut SFInt32 count\n"
    "  url \"javascript: function go() { n++; count = n; }\" }\n";

void tick(World& w, const char* bad, double t) {
  ASSERT_TRUE(w.rt->post(w.def(bad), "go", t));
  ASSERT_TRUE(w.rt->post(w.def("K"), "go", t));
  w.rt->advance(t);
}

// Exactly one diagnostic with `code`, its detail holding each of `parts`.
void expect_one(const World& w, RuntimeCode code, std::initializer_list<const char*> parts) {
  const auto d = w.with(code);
  ASSERT_EQ(d.size(), 1u) << code_name(code);
  for (const char* part : parts)
    EXPECT_NE(d[0].detail.find(part), std::string::npos) << part << " in " << d[0].detail;
}

TEST(ScriptSandbox, AnEndlessLoopIsStoppedAtTheTimeLimitAndDisablesTheScript) {
  RuntimeOptions o;
  // Well above what the world's other, well-behaved Script takes per call even under ASan on a
  // loaded machine (20 ms was not: K timed out too, once in CI), yet short for a test.
  o.script_limits.cpu_ms_per_call = 250;
  World w = load(std::string(kCounter) +
                     "DEF L Script { eventIn SFTime go\n"
                     "  url \"javascript:\nfunction go() {\n  for (;;) {}\n}\" }\n",
                 o);
  w.rt->advance(0);
  tick(w, "L", 1);
  tick(w, "L", 2);
  const auto d = w.with(RuntimeCode::ScriptTimeout);
  ASSERT_EQ(d.size(), 1u);  // disabled after the first: the second event is not run
  EXPECT_NE(d[0].detail.find("L (Script)"), std::string::npos) << d[0].detail;
  EXPECT_NE(d[0].detail.find("script line 3"), std::string::npos) << "[" << d[0].detail << "]";
  EXPECT_NE(d[0].detail.find("250"), std::string::npos) << d[0].detail;
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 2);
  EXPECT_EQ(w.rt->scripts_running(), 1u);
}

TEST(ScriptSandbox, AnEndlessLoopAtLoadIsStoppedToo) {
  RuntimeOptions o;
  // Well above what the world's other, well-behaved Script takes per call even under ASan on a
  // loaded machine (20 ms was not: K timed out too, once in CI), yet short for a test.
  o.script_limits.cpu_ms_per_call = 250;
  World w = load(std::string(kCounter) +
                     "DEF L Script { eventIn SFTime go url \"javascript: while (true) {}\" }\n",
                 o);
  w.rt->advance(0);
  tick(w, "L", 1);
  EXPECT_EQ(w.with(RuntimeCode::ScriptTimeout).size(), 1u);
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 1);
}

TEST(ScriptSandbox, AnExceptionDropsThatEventOnly) {
  World w = load(std::string(kCounter) +
                 "DEF E Script { eventIn SFTime go field SFInt32 n 0 eventOut SFInt32 out\n"
                 "  url \"javascript:\nfunction go() {\n  n++; out = n;\n"
                 "  if (n == 1) throw new Error('first');\n}\" }\n");
  w.rt->advance(0);
  tick(w, "E", 1);
  tick(w, "E", 2);
  expect_one(w, RuntimeCode::ScriptException, {"E (Script)", "script line 4", "first"});
  // The failed call's assignment was not sent; the next call's was.
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("E"), "out"), 2);
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 2);
  EXPECT_EQ(w.rt->scripts_running(), 2u);
}

TEST(ScriptSandbox, ASyntaxErrorIsReportedAtLoad) {
  World w = load(std::string(kCounter) +
                 "DEF X Script { eventIn SFTime go url \"javascript:\nfunction go( {\" }\n");
  w.rt->advance(0);
  tick(w, "X", 1);
  const auto d = w.with(RuntimeCode::ScriptException);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].detail.find("SyntaxError"), std::string::npos) << d[0].detail;
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 1);
}

TEST(ScriptSandbox, AHugeAllocationHitsTheMemoryLimitAndDisablesTheScript) {
  RuntimeOptions o;
  o.script_limits.memory_bytes = 8u << 20;
  World w = load(std::string(kCounter) +
                     "DEF M Script { eventIn SFTime go\n"
                     "  url \"javascript: function go() { var b = new ArrayBuffer(1 << 30); }\" }\n"
                     "DEF G Script { eventIn SFTime go\n"
                     "  url \"javascript: function go() { var a = [], s = 'x';\n"
                     "  for (;;) { s = s + s; a.push(s + a.length); } }\" }\n",
                 o);
  w.rt->advance(0);
  tick(w, "M", 1);
  ASSERT_TRUE(w.rt->post(w.def("G"), "go", 2.0));
  w.rt->advance(2);
  const auto d = w.with(RuntimeCode::ScriptOutOfMemory);
  ASSERT_EQ(d.size(), 2u) << (w.rt->diagnostics().empty() ? "" : w.rt->diagnostics()[0].detail);
  EXPECT_NE(d[0].detail.find("M (Script)"), std::string::npos) << d[0].detail;
  EXPECT_NE(d[1].detail.find("G (Script)"), std::string::npos) << d[1].detail;
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 1);
  EXPECT_EQ(w.rt->scripts_running(), 1u);
}

TEST(ScriptSandbox, AScriptHasNoFileOrNetworkOfItsOwn) {
  World w = load(
      "DEF S Script { eventOut SFString out\n"
      "  url \"javascript: function initialize() { out = typeof require + typeof XMLHttpRequest"
      " + typeof load + typeof readFile; }\" }\n");
  w.rt->advance(0);
  EXPECT_EQ(get<std::string>(*w.rt, w.def("S"), "out"), "undefinedundefinedundefinedundefined");
}

TEST(ScriptSandbox, TheDefaultLimitsStopAnEndlessLoopAndAGigabyte) {
  // The defaults: 50 ms of CPU per call, 64 MiB of heap per script. Each diagnostic names the
  // Script and the line that failed, and the rest of the world runs on.
  EXPECT_EQ(ScriptLimits{}.cpu_ms_per_call, 50);
  EXPECT_EQ(ScriptLimits{}.memory_bytes, std::size_t{64} << 20);
  World w = load(std::string(kCounter) +
                 "DEF L Script { eventIn SFTime go url \"javascript:\n"
                 "function go() {\n  while (true) {}\n}\" }\n"
                 "DEF M Script { eventIn SFTime go url \"javascript:\n"
                 "function go() {\n  var b = new ArrayBuffer(1024 * 1024 * 1024);\n}\" }\n");
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->post(w.def("M"), "go", 1.0));
  tick(w, "L", 1);
  tick(w, "L", 2);
  expect_one(w, RuntimeCode::ScriptTimeout, {"L (Script)", "script line 3", "50 ms"});
  expect_one(w, RuntimeCode::ScriptOutOfMemory, {"M (Script)", "script line 3"});
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 2);
  EXPECT_EQ(w.rt->scripts_running(), 1u);
}

TEST(ScriptSandbox, AnEndlessLoopAtLoadAndASyntaxErrorNameTheirScriptAndLine) {
  RuntimeOptions o;
  o.script_limits.cpu_ms_per_call = 250;  // see AnEndlessLoopIsStoppedAtTheTimeLimit...
  World w = load(std::string(kCounter) +
                     "DEF L Script { eventIn SFTime go url \"javascript:\nvar i = 0;\n"
                     "for (;;) { i++; }\" }\n"
                     "DEF X Script { eventIn SFTime go url \"javascript:\n\nfunction go( {\" }\n",
                 o);
  w.rt->advance(0);
  tick(w, "L", 1);
  expect_one(w, RuntimeCode::ScriptTimeout, {"L (Script)", "script line 3"});
  expect_one(w, RuntimeCode::ScriptException, {"X (Script)", "script line 3", "SyntaxError"});
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 1);
}

// A host whose print() keeps the script's thread off the CPU for `ms` of wall time (it
// sleeps), as a thread descheduled on a loaded machine is; everything else is the runtime's.
class SleepyHost final : public ScriptHost {
 public:
  SleepyHost(ScriptHost& inner, int ms) : inner_(inner), ms_(ms) {}
  double now() const override { return inner_.now(); }
  void emit(int field, vrml::Value value) override { inner_.emit(field, std::move(value)); }
  std::string world_url() const override { return inner_.world_url(); }
  double frame_rate() const override { return inner_.frame_rate(); }
  double speed() const override { return inner_.speed(); }
  void set_description(std::string_view text) override { inner_.set_description(text); }
  void print(std::string_view text) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
    inner_.print(text);
  }
  const vrml::Value* own_field(int index) const override { return inner_.own_field(index); }
  std::optional<vrml::FieldType> member_type(const vrml::Node* node, std::string_view member,
                                             bool write) const override {
    return inner_.member_type(node, member, write);
  }
  const vrml::Value* read(const vrml::Node* node, std::string_view member) const override {
    return inner_.read(node, member);
  }
  bool write(const vrml::Node* node, std::string_view member, vrml::Value value,
             std::string& why) override {
    return inner_.write(node, member, std::move(value), why);
  }
  bool add_route(const vrml::Node* from, std::string_view out, const vrml::Node* to,
                 std::string_view in, std::string& why) override {
    return inner_.add_route(from, out, to, in, why);
  }
  bool delete_route(const vrml::Node* from, std::string_view out, const vrml::Node* to,
                    std::string_view in, std::string& why) override {
    return inner_.delete_route(from, out, to, in, why);
  }
  bool create_vrml(std::string_view text, std::vector<vrml::Node*>& out,
                   std::string& why) override {
    return inner_.create_vrml(text, out, why);
  }
  void load_url(std::vector<std::string> urls, std::vector<std::string> parameters) override {
    inner_.load_url(std::move(urls), std::move(parameters));
  }

 private:
  ScriptHost& inner_;
  int ms_;
};

// Duktape with each script's host a SleepyHost.
class SleepyEngine final : public ScriptEngine {
 public:
  explicit SleepyEngine(int ms) : ms_(ms) {}
  std::unique_ptr<ScriptInstance> load(const vrml::Node& node, std::string_view code,
                                       std::string_view name, ScriptHost& host,
                                       const ScriptLimits& limits,
                                       ScriptFailure& failure) override {
    hosts_.push_back(std::make_unique<SleepyHost>(host, ms_));
    return duktape_->load(node, code, name, *hosts_.back(), limits, failure);
  }
  std::string_view name() const override { return duktape_->name(); }

 private:
  int ms_;
  std::vector<std::unique_ptr<SleepyHost>> hosts_;
  std::unique_ptr<ScriptEngine> duktape_ = make_duktape_engine();
};

// A call that spends 150 ms of wall time off the CPU, three times its limit, and then some
// million bytecode steps (a few of the timeout checks, each 256K steps), is no timeout with
// either meter: the CPU clock does not count the sleep, and the Steps meter (WebAssembly's, where
// every clock is wall time) waits for the steps too. A meter of wall time alone fails here.
TEST(ScriptSandbox, ACallOffTheCpuPastItsLimitIsNoTimeoutWithEitherMeter) {
  for (const ScriptLimits::Meter meter : {ScriptLimits::Meter::Clock, ScriptLimits::Meter::Steps}) {
    SleepyEngine engine(150);
    RuntimeOptions o;
    o.scripts = &engine;
    o.script_limits.cpu_meter = meter;
    World w = test::load(
        "DEF S Script { eventIn SFTime go eventOut SFInt32 out\n"
        "  url \"javascript: function go() { print('descheduled');\n"
        "  var n = 0; for (var i = 0; i < 300000; i++) { n += i % 7; } out = n; }\" }\n",
        o);
    w.rt->advance(0);
    ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
    w.rt->advance(1);
    EXPECT_TRUE(w.rt->diagnostics().empty()) << int(meter) << ": " << w.rt->diagnostics()[0].detail;
    EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("S"), "out"), 899997) << int(meter);
  }
}

// The Steps meter still ends an endless loop, at the default limit, with the same diagnostic as
// the CPU clock (TheDefaultLimitsStopAnEndlessLoopAndAGigabyte).
TEST(ScriptSandbox, WithTheStepsMeterAnEndlessLoopStillEnds) {
  RuntimeOptions o;
  o.script_limits.cpu_meter = ScriptLimits::Meter::Steps;
  World w = load(std::string(kCounter) +
                     "DEF L Script { eventIn SFTime go url \"javascript:\n"
                     "function go() {\n  while (true) {}\n}\" }\n",
                 o);
  w.rt->advance(0);
  tick(w, "L", 1);
  tick(w, "L", 2);
  expect_one(w, RuntimeCode::ScriptTimeout, {"L (Script)", "script line 3", "50 ms"});
  EXPECT_EQ(get<std::int32_t>(*w.rt, w.def("K"), "count"), 2);
  EXPECT_EQ(w.rt->scripts_running(), 1u);
}

// The Duktape engine behind a wrapper that keeps what shutdown() reported, since the runtime
// calls it as it goes away (clause 4.12.3: the world is unloaded).
struct ShutdownLog {
  int calls = 0;
  std::string message;
};
class RecordingInstance : public ScriptInstance {
 public:
  RecordingInstance(std::unique_ptr<ScriptInstance> inner, ShutdownLog& log)
      : inner_(std::move(inner)), log_(log) {}
  bool initialize(ScriptFailure& f) override { return inner_->initialize(f); }
  bool event(int i, const vrml::Value& v, double t, ScriptFailure& f) override {
    return inner_->event(i, v, t, f);
  }
  bool events_processed(ScriptFailure& f) override { return inner_->events_processed(f); }
  bool shutdown(ScriptFailure& f) override {
    ++log_.calls;
    const bool ok = inner_->shutdown(f);
    log_.message = ok ? "ok" : f.message;
    return ok;
  }
  bool has_events_processed() const override { return inner_->has_events_processed(); }

 private:
  std::unique_ptr<ScriptInstance> inner_;
  ShutdownLog& log_;
};
class RecordingEngine : public ScriptEngine {
 public:
  explicit RecordingEngine(ShutdownLog& log) : log_(log) {}
  std::unique_ptr<ScriptInstance> load(const vrml::Node& node, std::string_view code,
                                       std::string_view name, ScriptHost& host,
                                       const ScriptLimits& limits,
                                       ScriptFailure& failure) override {
    auto inner = duktape_->load(node, code, name, host, limits, failure);
    return inner ? std::make_unique<RecordingInstance>(std::move(inner), log_) : nullptr;
  }
  std::string_view name() const override { return duktape_->name(); }

 private:
  std::unique_ptr<ScriptEngine> duktape_ = make_duktape_engine();
  ShutdownLog& log_;
};

TEST(Script, ShutdownRunsWhenTheWorldGoesAwayWithTheScriptsLastState) {
  ShutdownLog log, disabled_log;
  {
    RecordingEngine engine(log);
    RuntimeOptions o;
    o.scripts = &engine;
    // shutdown() throws so that what it saw comes back in the failure's message.
    World w = test::load(
        "DEF S Script { eventIn SFTime go field SFInt32 n 0\n"
        "  url \"javascript: function go() { n++; }\n"
        "  function shutdown() { throw new Error('bye ' + n); }\" }\n",
        o);
    w.rt->advance(0);
    for (int i = 1; i <= 3; ++i) {
      ASSERT_TRUE(w.rt->post(w.def("S"), "go", double(i)));
      w.rt->advance(i);
    }
    EXPECT_EQ(log.calls, 0);
    w.rt.reset();
  }
  EXPECT_EQ(log.calls, 1);
  EXPECT_NE(log.message.find("bye 3"), std::string::npos) << log.message;
  // A Script the sandbox disabled is not called again, not even to shut down.
  {
    RecordingEngine engine(disabled_log);
    RuntimeOptions o;
    o.scripts = &engine;
    o.script_limits.cpu_ms_per_call = 100;
    World w = test::load(
        "DEF S Script { eventIn SFTime go url \"javascript: function go() { for (;;) {} }\n"
        "  function shutdown() { }\" }\n",
        o);
    w.rt->advance(0);
    ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
    w.rt->advance(1);
    EXPECT_EQ(w.with(RuntimeCode::ScriptTimeout).size(), 1u);
    w.rt.reset();
  }
  EXPECT_EQ(disabled_log.calls, 0);
}

// 6.40: mustEvaluate TRUE asks that events be sent at once; FALSE allows a browser to hold them
// until an output is needed, which this runtime never does (ARCHITECTURE.md). A Script with no
// ROUTE out, seen only through directOutput, still runs at its event's timestamp either way.
TEST(Script, MustEvaluateTrueOrFalseRunsEachEventAtItsTimestamp) {
  for (const char* must : {"TRUE", "FALSE"}) {
    World w = load(std::string("DEF T Transform { }\n"
                               "DEF S Script { mustEvaluate ") +
                   must +
                   " directOutput TRUE field SFNode t USE T eventIn SFFloat go\n"
                   "  url \"javascript: function go(v, ts) { t.set_translation = new SFVec3f(v, "
                   "ts, 0); }\" }\n");
    w.rt->advance(0);
    ASSERT_TRUE(w.rt->post(w.def("S"), "go", 2.5f));
    w.rt->advance(1.5);
    ASSERT_TRUE(w.rt->diagnostics().empty()) << must << ": " << w.rt->diagnostics()[0].detail;
    EXPECT_EQ(get<vrml::Vec3f>(*w.rt, w.def("T"), "translation"), (vrml::Vec3f{2.5f, 1.5f, 0}))
        << must;
  }
}

TEST(Script, WithoutAnEngineScriptsDoNotRunAndSaySoOnce) {
  vrml::ParseResult parsed = vrml::parse_string(
      "#VRML V2.0 utf8\nDEF S Script { eventIn SFTime go url \"javascript: function go(){}\" }\n",
      "test.wrl");
  Runtime rt(*parsed.scene);
  rt.advance(0);
  const vrml::Node* s = &parsed.scene->all_nodes().front();
  ASSERT_TRUE(rt.post(s, "go", 1.0));
  ASSERT_TRUE(rt.post(s, "go", 1.0));
  rt.advance(1);
  ASSERT_EQ(rt.diagnostics().size(), 1u);
  EXPECT_EQ(rt.diagnostics()[0].code, RuntimeCode::ScriptNotRun);
}

}  // namespace
}  // namespace hanim::runtime

namespace hanim::runtime::test {
namespace {

TEST(ScriptNodes, ScriptsMadeByCreateVrmlFromStringAreLoadedAndRun) {
  // The made Script initializes after the call that made it (its ROUTE there already), and its
  // events come from a made TimeSensor; one made inside initialize() at load starts too.
  World w = load(
      "DEF Out Transform { }\n"
      "DEF S Script { directOutput TRUE field MFNode made [] eventIn SFTime go eventOut MFNode "
      "out\n"
      "  url \"javascript: function initialize() {\n"
      "  Browser.createVrmlFromString('DEF A Script { eventOut SFVec3f t url \\\"javascript: "
      "function initialize() { t = new SFVec3f(1, 0, 0); }\\\" }'); }\n"
      "  function go() { made = Browser.createVrmlFromString("
      "'DEF T TimeSensor { loop TRUE } DEF B Script { eventIn SFTime tick eventOut SFVec3f t "
      "url \\\"javascript: function tick(v) { t = new SFVec3f(2, v, 0); }\\\" } "
      "ROUTE T.time TO B.tick'); out = made; }\" }\n",
      {}, true);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(w.rt->scripts_running(), 2u);
  ASSERT_TRUE(w.rt->post(w.def("S"), "go", 1.0));
  w.rt->advance(1);
  const auto made = get<std::vector<vrml::Node*>>(*w.rt, w.def("S"), "out");
  ASSERT_EQ(made.size(), 2u);
  EXPECT_EQ(made[0]->type->name, "TimeSensor");
  EXPECT_EQ(w.rt->scripts_running(), 3u);
  w.rt->advance(2);  // the made TimeSensor's time into the made Script
  EXPECT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, made[1], "t"), (vrml::Vec3f{2, 2, 0}));
}

TEST(Grouping, AddChildrenAndRemoveChildrenChangeChildren) {
  // Clause 4.6.5: a node already there is not added twice; one not there is not removed.
  World w = load(
      "DEF G Group { children [ DEF A Transform { } ] }\n"
      "DEF B Transform { } DEF C Transform { }\n");
  w.rt->advance(0);
  std::vector<const vrml::Node*> top;
  std::vector<Runtime::BodyNode> bodies;
  w.rt->changed_since_load(top, bodies);
  EXPECT_TRUE(top.empty());
  auto* a = const_cast<vrml::Node*>(w.def("A"));
  auto* b = const_cast<vrml::Node*>(w.def("B"));
  auto* c = const_cast<vrml::Node*>(w.def("C"));
  ASSERT_TRUE(w.rt->post(w.def("G"), "addChildren", std::vector<vrml::Node*>{b, a, b}));
  w.rt->advance(1);
  EXPECT_EQ(get<std::vector<vrml::Node*>>(*w.rt, w.def("G"), "children"),
            (std::vector<vrml::Node*>{a, b}));
  ASSERT_EQ(w.rt->changed().size(), 1u);
  ASSERT_TRUE(w.rt->post(w.def("G"), "removeChildren", std::vector<vrml::Node*>{a, c}));
  w.rt->advance(2);
  EXPECT_EQ(get<std::vector<vrml::Node*>>(*w.rt, w.def("G"), "children"),
            (std::vector<vrml::Node*>{b}));
  ASSERT_TRUE(w.rt->post(w.def("G"), "removeChildren", std::vector<vrml::Node*>{c}));
  w.rt->advance(3);
  EXPECT_TRUE(w.rt->changed().empty());  // nothing removed: no children_changed
  w.rt->advance(4);
  w.rt->changed_since_load(top, bodies);
  EXPECT_EQ(top, (std::vector<const vrml::Node*>{w.def("G")}));
  EXPECT_TRUE(bodies.empty());
}

}  // namespace
}  // namespace hanim::runtime::test

namespace hanim::runtime::test {
namespace {

TEST(InlineWorlds, AnInlinesRoutesAndScriptsRunAndItsBindablesWaitForSetBind) {
  // The inlined world: a TimeSensor into a Script (its .js file relative to that world's url)
  // into a Transform, and a Background. The outer world's Background is bound at load.
  vrml::ParseOptions po;
  std::vector<std::string> asked;
  po.resolver = [](std::string_view url, std::string_view) {
    vrml::ResolveResult r;
    if (url == "inner/world.wrl")
      r.stream = vrml::make_memory_stream(
          "#VRML V2.0 utf8\n"
          "DEF Back Background { skyColor 1 0 0 }\n"
          "DEF Moved Transform { }\n"
          "DEF Clock TimeSensor { loop TRUE }\n"
          "DEF Mover Script { eventIn SFTime tick eventOut SFVec3f to url \"move.js\" }\n"
          "ROUTE Clock.time TO Mover.tick\nROUTE Mover.to TO Moved.set_translation\n");
    r.url = "/w/" + std::string(url);
    return r;
  };
  World w;
  w.parsed = vrml::parse_string(
      "#VRML V2.0 utf8\nDEF Outer Background { }\nInline { url \"inner/world.wrl\" }\n",
      "/w/test.wrl", po);
  ASSERT_TRUE(w.parsed.ok());
  RuntimeOptions o;
  o.resolver = [&asked](std::string_view url, std::string_view base) {
    asked.push_back(std::string(base) + " " + std::string(url));
    vrml::ResolveResult r;
    if (url == "move.js" && base == "/w/inner/world.wrl")
      r.stream = vrml::make_memory_stream("function tick(t) { to = new SFVec3f(t, 0, 0); }");
    return r;
  };
  w.engine = make_duktape_engine();
  o.scripts = w.engine.get();
  w.rt = std::make_unique<Runtime>(*w.parsed.scene, o);
  w.rt->advance(0);
  w.rt->advance(2);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  ASSERT_EQ(asked.size(), 1u);
  const vrml::Node* inl = nullptr;
  for (const vrml::Node* n : w.parsed.scene->roots())
    if (n->inline_scene) inl = n;
  ASSERT_NE(inl, nullptr);
  const vrml::Node* moved = nullptr;
  const vrml::Node* back = nullptr;
  for (const vrml::Node& n : inl->inline_scene->all_nodes()) {
    if (n.def_name == "Moved") moved = &n;
    if (n.def_name == "Back") back = &n;
  }
  ASSERT_TRUE(moved && back);
  EXPECT_EQ(get<vrml::Vec3f>(*w.rt, moved, "translation"), (vrml::Vec3f{2, 0, 0}));
  EXPECT_EQ(w.rt->bound("Background").node, w.def("Outer"));
  EXPECT_FALSE(get<bool>(*w.rt, back, "isBound"));
  ASSERT_TRUE(w.rt->post(back, "set_bind", true));
  w.rt->advance(3);
  EXPECT_EQ(w.rt->bound("Background").node, back);
}

}  // namespace
}  // namespace hanim::runtime::test
