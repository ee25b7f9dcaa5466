// The sensors the viewer drives, as hanim::runtime runs them from PointerInput and ViewerInput
// (ISO/IEC 14772-1 4.6.7, 6.11 CylinderSensor, 6.34 PlaneSensor, 6.44 SphereSensor, 6.49
// TouchSensor, 6.38 ProximitySensor, 6.52 VisibilitySensor): which sensors are over, activation,
// each drag rule with offsets and autoOffset, a press and a release in one frame, entering and
// leaving a proximity box, a box in and out of the frustum.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "hanim/runtime/runtime.hpp"
#include "hanim/vrml/parser.hpp"
#include "runtime_test_util.hpp"

namespace hanim::runtime {
namespace {

using test::get;
using test::World;

// The world after its load timestamp (time 0).
World load(const std::string& body) {
  World w = test::load(body);
  w.rt->advance(0);
  return w;
}

// The pointer looking down -Z from (x, y, 10), on `shape` at (x, y, z) (null: on nothing).
PointerInput at(double t, bool pressed, const vrml::Node* shape, float x, float y, float z = 0) {
  PointerInput p;
  p.time = t;
  p.pressed = pressed;
  p.shape = shape;
  p.ray_origin = {x, y, 10};
  p.ray_direction = {0, 0, -1};
  p.hit_point = {x, y, z};
  p.hit_normal = {0, 0, 1};
  p.hit_texcoord = {0.25f, 0.75f};
  return p;
}

bool near(const vrml::Vec3f& a, const vrml::Vec3f& b) {
  return std::fabs(a.x - b.x) < 1e-4f && std::fabs(a.y - b.y) < 1e-4f &&
         std::fabs(a.z - b.z) < 1e-4f;
}
bool near(const vrml::Rotation& a, const vrml::Rotation& b) {
  // The same rotation: the same axis and angle, or both negated.
  const float s = a.x * b.x + a.y * b.y + a.z * b.z < 0 ? -1.0f : 1.0f;
  return std::fabs(a.x - s * b.x) < 1e-4f && std::fabs(a.y - s * b.y) < 1e-4f &&
         std::fabs(a.z - s * b.z) < 1e-4f && std::fabs(a.angle - s * b.angle) < 1e-4f;
}

const char* const kTouch =
    "DEF G Transform { translation 1 0 0 rotation 0 0 1 1.5707963 children [\n"
    "  DEF TS TouchSensor { }\n"
    "  DEF S Shape { geometry Box { } } ] }\n";

TEST(TouchSensor, OverActiveAndTouchTimeInTheSensorsCoordinates) {
  World w = load(kTouch);
  const vrml::Node *ts = w.def("TS"), *s = w.def("S");
  w.rt->pointer(at(1, false, s, 1, 1, 1));  // world (1, 1, 1): local (1, 0, 1) after the turn
  w.rt->advance(1);
  EXPECT_TRUE(get<bool>(*w.rt, ts, "isOver"));
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ts, "hitPoint_changed"), {1, 0, 1}));
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ts, "hitNormal_changed"), {0, 0, 1}));
  EXPECT_EQ(get<vrml::Vec2f>(*w.rt, ts, "hitTexCoord_changed"), (vrml::Vec2f{0.25f, 0.75f}));
  w.rt->pointer(at(2, true, s, 1, 1, 1));
  w.rt->advance(2);
  EXPECT_TRUE(get<bool>(*w.rt, ts, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, ts, "touchTime"), 0);
  w.rt->pointer(at(3, false, s, 1, 1, 1));
  w.rt->advance(3);
  EXPECT_FALSE(get<bool>(*w.rt, ts, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, ts, "touchTime"), 3);
  w.rt->pointer(at(4, false, nullptr, 5, 5));
  w.rt->advance(4);
  EXPECT_FALSE(get<bool>(*w.rt, ts, "isOver"));
}

TEST(TouchSensor, APressAndAReleaseInOneFrameAreTwoTimestamps) {
  World w = load(std::string(kTouch) +
                 "DEF T TimeSensor { cycleInterval 10 }\nROUTE TS.touchTime TO T.set_startTime\n");
  w.rt->pointer(at(1.00, true, w.def("S"), 1, 1, 1));
  w.rt->pointer(at(1.01, false, w.def("S"), 1, 1, 1));
  w.rt->advance(1.02);
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, w.def("TS"), "touchTime"), 1.01);
  EXPECT_FALSE(get<bool>(*w.rt, w.def("TS"), "isActive"));
  // touchTime -> TimeSensor.startTime: it runs from the release (the dork wave's chain).
  EXPECT_TRUE(get<bool>(*w.rt, w.def("T"), "isActive"));
}

TEST(TouchSensor, AReleaseOffTheGeometrySendsNoTouchTime) {
  World w = load(kTouch);
  w.rt->pointer(at(1, true, w.def("S"), 1, 1, 1));
  w.rt->pointer(at(2, false, nullptr, 9, 9));
  w.rt->advance(2);
  EXPECT_FALSE(get<bool>(*w.rt, w.def("TS"), "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, w.def("TS"), "touchTime"), 0);
}

TEST(TouchSensor, TheLowestGroupWithEnabledSensorsTakesThePointer) {
  World w = load(
      "Group { children [ DEF OUTER TouchSensor { }\n"
      "  Group { children [ DEF INNER TouchSensor { } DEF S Shape { geometry Box { } } ] }\n"
      "  Group { children [ DEF OFF TouchSensor { enabled FALSE } DEF S2 Shape { geometry Box { } "
      "} ] } ] }\n");
  w.rt->pointer(at(1, false, w.def("S"), 0, 0, 1));
  w.rt->advance(1);
  EXPECT_TRUE(get<bool>(*w.rt, w.def("INNER"), "isOver"));
  EXPECT_FALSE(get<bool>(*w.rt, w.def("OUTER"), "isOver"));
  // Under a group whose only sensor is disabled: the next group up.
  w.rt->pointer(at(2, false, w.def("S2"), 0, 0, 1));
  w.rt->advance(2);
  EXPECT_FALSE(get<bool>(*w.rt, w.def("INNER"), "isOver"));
  EXPECT_FALSE(get<bool>(*w.rt, w.def("OFF"), "isOver"));
  EXPECT_TRUE(get<bool>(*w.rt, w.def("OUTER"), "isOver"));
}

TEST(PlaneSensor, DragsInItsXYPlaneWithOffsetsAndLimits) {
  World w = load(
      "Group { children [ DEF PS PlaneSensor { maxPosition 2.5 -1 }\n"
      "  DEF T Transform { children DEF S Shape { geometry Box { } } } ] }\n"
      "ROUTE PS.translation_changed TO T.set_translation\n");
  const vrml::Node *ps = w.def("PS"), *s = w.def("S"), *t = w.def("T");
  w.rt->pointer(at(1, true, s, 0, 0, 1));
  w.rt->pointer(at(1.1, true, s, 2, 1, 1));
  w.rt->advance(1.2);
  EXPECT_TRUE(get<bool>(*w.rt, ps, "isActive"));
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, t, "translation"), {2, 1, 0}));
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ps, "trackPoint_changed"), {2, 1, 1}));
  w.rt->pointer(at(2, false, s, 2, 1, 1));
  w.rt->advance(2);
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ps, "offset"), {2, 1, 0}));  // autoOffset
  // A second drag adds to the offset; x is clamped to maxPosition.x, y (min > max) is not.
  w.rt->pointer(at(3, true, s, 0, 0, 1));
  w.rt->pointer(at(3.1, true, s, 1, 2, 1));
  w.rt->advance(3.2);
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, t, "translation"), {2.5f, 3, 0}));
}

TEST(SphereSensor, TurnsFromThePressPointToTheDragPointOnItsSphere) {
  World w = load(
      "Group { children [ DEF SS SphereSensor { autoOffset TRUE }\n"
      "  DEF S Shape { geometry Sphere { } } ] }\n");
  const vrml::Node *ss = w.def("SS"), *s = w.def("S");
  w.rt->pointer(at(1, true, s, 0, 0, 1));  // the sphere of radius 1 at the origin
  PointerInput side = at(1.1, true, s, 0, 0, 0);
  side.ray_origin = {10, 0, 0};  // a ray along -X hits it at (1, 0, 0)
  side.ray_direction = {-1, 0, 0};
  w.rt->pointer(side);
  w.rt->advance(1.2);
  const float half_pi = 1.5707963f;
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, ss, "rotation_changed"), {0, 1, 0, half_pi}));
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ss, "trackPoint_changed"), {1, 0, 0}));
  side.time = 2;
  side.pressed = false;
  w.rt->pointer(side);
  w.rt->advance(2);
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, ss, "offset"), {0, 1, 0, half_pi}));
  // The next drag turns on from the offset: another quarter turn about Y makes half a turn.
  w.rt->pointer(at(3, true, s, 0, 0, 1));
  side.time = 3.1;
  side.pressed = true;
  w.rt->pointer(side);
  w.rt->advance(3.2);
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, ss, "rotation_changed"), {0, 1, 0, 2 * half_pi}));
}

// A world whose Inlines read `files` (url -> text) instead of the disk, with its Runtime, after
// its load timestamp.
World load_with_files(const std::string& body, std::map<std::string, std::string> files) {
  World w;
  vrml::ParseOptions options;
  options.resolver = [files](std::string_view url, std::string_view) {
    vrml::ResolveResult r;
    const auto it = files.find(std::string(url));
    if (it == files.end()) {
      r.error = vrml::ErrorCode::FileNotFound;
      return r;
    }
    r.stream = vrml::make_owned_stream(it->second);
    r.url = "mem:" + it->first;
    return r;
  };
  w.parsed = vrml::parse_string("#VRML V2.0 utf8\n" + body, "test.wrl", options);
  EXPECT_TRUE(w.parsed.ok());
  w.rt = std::make_unique<Runtime>(*w.parsed.scene, RuntimeOptions{});
  w.rt->advance(0);
  return w;
}

// The first root of the world the Inline DEFed as `name` loaded.
const vrml::Node* inlined_root(const World& w, const std::string& name) {
  const vrml::Node* in = w.def(name);
  if (!in || !in->inline_scene || in->inline_scene->roots().empty()) return nullptr;
  return in->inline_scene->roots()[0];
}

// surprise.wrl's shape (issue 15): a Joint's SphereSensor beside its Segment, whose geometry is an
// Inline. The Shape picked is the Inline world's; the sensor beside the Inline takes the pointer,
// and its rotation reaches the Transform by the ROUTE.
TEST(SphereSensor, TurnsWhenItsSiblingGeometryIsInlined) {
  World w = load_with_files(
      "DEF J Transform { children [ DEF SS SphereSensor { }\n"
      "  DEF IN Inline { url \"part.wrl\" } ] }\n"
      "ROUTE SS.rotation_changed TO J.set_rotation\n",
      {{"part.wrl", "#VRML V2.0 utf8\nShape { geometry Sphere { } }\n"}});
  const vrml::Node *ss = w.def("SS"), *j = w.def("J"), *s = inlined_root(w, "IN");
  ASSERT_NE(s, nullptr);
  EXPECT_TRUE(w.rt->sensed(s));
  w.rt->pointer(at(1, true, s, 0, 0, 1));
  PointerInput side = at(1.1, true, s, 0, 0, 0);
  side.ray_origin = {10, 0, 0};
  side.ray_direction = {-1, 0, 0};
  w.rt->pointer(side);
  w.rt->advance(1.2);
  EXPECT_TRUE(get<bool>(*w.rt, ss, "isActive"));
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, ss, "rotation_changed"), {0, 1, 0, 1.5707963f}));
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, j, "rotation"), {0, 1, 0, 1.5707963f}));
}

// An Inline inside the world of another Inline: the sensor beside the outer one takes the pointer.
// A Shape no world of the runtime has is over nothing.
TEST(TouchSensor, OverAShapeOfANestedInlinesWorld) {
  World w = load_with_files(
      "Group { children [ DEF TS TouchSensor { } DEF OUT Inline { url \"outer.wrl\" } ] }\n",
      {{"outer.wrl", "#VRML V2.0 utf8\nTransform { children Inline { url \"inner.wrl\" } }\n"},
       {"inner.wrl", "#VRML V2.0 utf8\nShape { geometry Box { } }\n"}});
  const vrml::Node* outer = inlined_root(w, "OUT");
  ASSERT_NE(outer, nullptr);
  const auto& kids = std::get<std::vector<vrml::Node*>>(*outer->get("children"));
  ASSERT_EQ(kids.size(), 1u);
  ASSERT_NE(kids[0]->inline_scene, nullptr);
  const vrml::Node* box = kids[0]->inline_scene->roots()[0];
  w.rt->pointer(at(1, false, box, 0, 0, 1));
  w.rt->advance(1);
  EXPECT_TRUE(get<bool>(*w.rt, w.def("TS"), "isOver"));
  vrml::Node stranger;
  EXPECT_FALSE(w.rt->sensed(&stranger));
}

TEST(CylinderSensor, TurnsAboutItsYAxisFromTheSideWithinItsAngles) {
  World w = load(
      "Group { children [ DEF CS CylinderSensor { maxAngle 1 }\n"
      "  DEF S Shape { geometry Cylinder { } } ] }\n");
  const vrml::Node *cs = w.def("CS"), *s = w.def("S");
  w.rt->pointer(at(1, true, s, 0, 0, 1));  // from the side: the cylinder behaviour, radius 1
  w.rt->pointer(at(1.1, true, s, 0.5f, 0, 0));
  w.rt->advance(1.2);
  // The ray x = 0.5 meets the cylinder at z = sqrt(0.75): asin(0.5) about Y.
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, cs, "rotation_changed"), {0, 1, 0, std::asin(0.5f)}));
  w.rt->pointer(at(1.3, true, s, 1, 0, 0));
  w.rt->advance(1.4);
  // A quarter turn, clamped to maxAngle 1.
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, cs, "rotation_changed"), {0, 1, 0, 1}));
  w.rt->pointer(at(2, false, s, 1, 0, 0));
  w.rt->advance(2);
  EXPECT_FLOAT_EQ(get<float>(*w.rt, cs, "offset"), 1.0f);
}

TEST(CylinderSensor, FromAboveItTurnsLikeADisk) {
  World w = load(
      "Group { children [ DEF CS CylinderSensor { }\n"
      "  DEF S Shape { geometry Cylinder { } } ] }\n");
  const vrml::Node *cs = w.def("CS"), *s = w.def("S");
  PointerInput p = at(1, true, s, 0, 1, 0);
  p.ray_origin = {0, 10, 0.5f};  // looking straight down at the top cap, at (0, 1, 0.5)
  p.ray_direction = {0, -1, 0};
  p.hit_point = {0, 1, 0.5f};
  w.rt->pointer(p);
  p.time = 1.1;
  p.ray_origin = {0.5f, 10, 0};  // a quarter turn about Y: from +Z to +X
  w.rt->pointer(p);
  w.rt->advance(1.2);
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, cs, "rotation_changed"), {0, 1, 0, 1.5707963f}));
}

TEST(PointerSensors, APressOverNothingActivatesNothing) {
  World w = load(kTouch);
  w.rt->pointer(at(1, true, nullptr, 0, 0));
  w.rt->pointer(at(1.1, true, w.def("S"), 1, 1, 1));  // dragged onto it while held
  w.rt->advance(1.2);
  EXPECT_TRUE(get<bool>(*w.rt, w.def("TS"), "isOver"));
  EXPECT_FALSE(get<bool>(*w.rt, w.def("TS"), "isActive"));
}

TEST(Anchor, AClickOnItsChildrenIsAUrlRequestAndItsDescriptionIsShown) {
  World w = load(
      "DEF A Anchor { url [ \"next.wrl#Start\" ] parameter [ \"target=_self\" ]\n"
      "  description \"the next room\" children DEF S Shape { geometry Box { } } }\n"
      "DEF S2 Shape { geometry Box { } }\n");
  w.rt->pointer(at(1, false, w.def("S"), 0, 0, 1));
  w.rt->advance(1);
  EXPECT_EQ(w.rt->pointer_description(), "the next room");
  w.rt->pointer(at(2, true, w.def("S"), 0, 0, 1));
  w.rt->pointer(at(2.1, false, w.def("S"), 0, 0, 1));
  w.rt->advance(2.2);
  auto r = w.rt->take_url_requests();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].urls, std::vector<std::string>{"next.wrl#Start"});
  EXPECT_EQ(r[0].parameters, std::vector<std::string>{"target=_self"});
  EXPECT_EQ(r[0].script, w.def("A"));
  // Pressed on it, released elsewhere: no click.
  w.rt->pointer(at(3, true, w.def("S"), 0, 0, 1));
  w.rt->pointer(at(3.1, false, w.def("S2"), 5, 0, 1));
  w.rt->advance(3.2);
  EXPECT_TRUE(w.rt->take_url_requests().empty());
  EXPECT_EQ(w.rt->pointer_description(), "");
}

TEST(Anchor, ASensorUnderItTakesThePointerFirst) {
  World w = load(
      "Anchor { url \"next.wrl\" children Group { children [ DEF TS TouchSensor { }\n"
      "  DEF S Shape { geometry Box { } } ] } }\n");
  w.rt->pointer(at(1, true, w.def("S"), 0, 0, 1));
  w.rt->pointer(at(1.1, false, w.def("S"), 0, 0, 1));
  w.rt->advance(1.2);
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, w.def("TS"), "touchTime"), 1.1);
  EXPECT_TRUE(w.rt->take_url_requests().empty());
}

ViewerInput viewer_at(float x, float y, float z, vrml::Rotation r = {0, 0, 1, 0}) {
  ViewerInput v;
  v.position = {x, y, z};
  v.orientation = r;
  return v;
}

TEST(ProximitySensor, EnterPositionOrientationAndExitInItsCoordinates) {
  World w = load(
      "Transform { translation 10 0 0 rotation 0 1 0 1.5707963 children\n"
      "  DEF PS ProximitySensor { size 2 2 2 } }\n");
  const vrml::Node* ps = w.def("PS");
  w.rt->set_viewer(viewer_at(0, 0, 10));
  w.rt->advance(1);
  EXPECT_FALSE(get<bool>(*w.rt, ps, "isActive"));
  w.rt->set_viewer(viewer_at(10, 0, 0.5f));  // local (-0.5, 0, 0) after the quarter turn
  w.rt->advance(2);
  EXPECT_TRUE(get<bool>(*w.rt, ps, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, ps, "enterTime"), 2);
  EXPECT_TRUE(near(get<vrml::Vec3f>(*w.rt, ps, "position_changed"), {-0.5f, 0, 0}));
  // The viewer looks down world -Z: in the sensor's coordinates that is turned back by the
  // quarter turn about Y.
  EXPECT_TRUE(near(get<vrml::Rotation>(*w.rt, ps, "orientation_changed"), {0, 1, 0, -1.5707963f}));
  w.rt->set_viewer(viewer_at(10, 0, 5));
  w.rt->advance(3);
  EXPECT_FALSE(get<bool>(*w.rt, ps, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, ps, "exitTime"), 3);
}

TEST(VisibilitySensor, ActiveWhileItsBoxIsInTheFrustum) {
  World w = load(
      "DEF VS VisibilitySensor { size 1 1 1 }\n"
      "DEF NONE VisibilitySensor { }\n");  // size 0 0 0: never
  const vrml::Node* vs = w.def("VS");
  w.rt->set_viewer(viewer_at(0, 0, 10));
  w.rt->advance(1);
  EXPECT_TRUE(get<bool>(*w.rt, vs, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, vs, "enterTime"), 1);
  EXPECT_FALSE(get<bool>(*w.rt, w.def("NONE"), "isActive"));
  w.rt->set_viewer(viewer_at(0, 0, 10, {0, 1, 0, 3.14159265f}));  // looking away
  w.rt->advance(2);
  EXPECT_FALSE(get<bool>(*w.rt, vs, "isActive"));
  EXPECT_DOUBLE_EQ(get<double>(*w.rt, vs, "exitTime"), 2);
  w.rt->set_viewer(viewer_at(5, 0, 10, {0, 1, 0, 0.3f}));  // off to the side, turned toward it
  w.rt->advance(3);
  EXPECT_TRUE(get<bool>(*w.rt, vs, "isActive"));
  w.rt->set_viewer(viewer_at(0, 0, 2000));  // beyond the far distance
  w.rt->advance(4);
  EXPECT_FALSE(get<bool>(*w.rt, vs, "isActive"));
}

}  // namespace
}  // namespace hanim::runtime

namespace hanim::runtime::test {
namespace {

// A Shape that a Script made (createVrmlFromString) and added to a group is below that group:
// the TouchSensor beside it senses it.
TEST(TouchSensor, SensesAShapeAScriptAddedBesideIt) {
  World w = load(
      "DEF G Group { children [ DEF TS TouchSensor { } ] }\n"
      "DEF S Script { directOutput TRUE field SFNode g USE G eventOut MFNode made\n"
      "  url \"javascript: function initialize() {\n"
      "  made = Browser.createVrmlFromString('Shape { geometry Box { } }');\n"
      "  g.addChildren = made; }\" }\n",
      {}, true);
  w.rt->advance(0);
  ASSERT_TRUE(w.rt->diagnostics().empty()) << w.rt->diagnostics()[0].detail;
  const auto made = get<std::vector<vrml::Node*>>(*w.rt, w.def("S"), "made");
  ASSERT_EQ(made.size(), 1u);
  EXPECT_EQ(get<std::vector<vrml::Node*>>(*w.rt, w.def("G"), "children").size(), 2u);
  EXPECT_TRUE(w.rt->sensed(made[0]));
}

}  // namespace
}  // namespace hanim::runtime::test
