// The VRML97 writer (write_vrml) and the scene comparison (scene_difference): the exact text of
// every field type, floats in their shortest round-trip form, string escapes, DEF/USE sharing and
// scopes, PROTO/EXTERNPROTO, ROUTE, Script interfaces, and write -> parse -> compare round trips.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "hanim/vrml/node_table.hpp"
#include "hanim/vrml/parser.hpp"
#include "hanim/vrml/writer.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

constexpr const char* kHeader = "#VRML V2.0 utf8\n\n";

// Parses `body` (after the header), which must have no diagnostics, and writes it back.
std::string rewrite(std::string_view body, const WriteOptions& options = {}) {
  ParseResult r = parse(body);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  return write_vrml(*r.scene, options);
}

// parse -> write -> parse: the two scenes are equal, and writing the copy gives the same text.
// Returns the written text.
std::string round_trip(std::string_view text, std::string_view name = "test.wrl") {
  ParseResult first = parse_string(text, name);
  EXPECT_TRUE(first.ok()) << dump(first.diagnostics);
  const std::string written = write_vrml(*first.scene);
  ParseResult second = parse_string(written, name);
  EXPECT_TRUE(second.ok()) << dump(second.diagnostics) << written;
  EXPECT_EQ(scene_difference(*first.scene, *second.scene), "") << written;
  EXPECT_EQ(scene_difference(*second.scene, *first.scene), "") << written;
  EXPECT_EQ(write_vrml(*second.scene), written);
  return written;
}

// ---- every field type ----

// All 20 field types, as PROTO interface defaults: one value and several values of each.
TEST(Writer, EveryFieldTypeIsPrinted) {
  const std::string out = rewrite(
      "PROTO AllTypes [\n"
      "  field SFBool b TRUE\n"
      "  field SFBool b2 FALSE\n"
      "  field SFColor c 1 0.5 0.25\n"
      "  field SFFloat f -2.5\n"
      "  field SFImage img 2 1 3 0xFF0000 0x00ff00\n"
      "  field SFInt32 i -2147483648\n"
      "  field SFNode n NULL\n"
      "  field SFNode n2 Group {}\n"
      "  field SFRotation r 0 1 0 3.14159\n"
      "  field SFString s \"hello\"\n"
      "  field SFTime t 1e300\n"
      "  field SFVec2f v2 1 2\n"
      "  field SFVec3f v3 1 2 3\n"
      "  field MFColor mc [ 1 0 0, 0 1 0 ]\n"
      "  field MFFloat mf [ 1.5, 2, 3 ]\n"
      "  field MFInt32 mi [ 1, -1, 0x10 ]\n"
      "  field MFNode mn [ Group {} Transform { translation 1 2 3 } ]\n"
      "  field MFNode mn0 [ ]\n"
      "  field MFRotation mr [ 1 0 0 1, 0 0 1 0 ]\n"
      "  field MFString ms [ \"a\", \"b c\" ]\n"
      "  field MFTime mt [ 0, 0.5 ]\n"
      "  field MFVec2f m2 [ 0 0, 1 1 ]\n"
      "  field MFVec3f m3 [ 0 0 0, 1 1 1 ]\n"
      "  field MFFloat one [ 7 ]\n"
      "  field MFFloat none [ ]\n"
      "] { Group {} }\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "PROTO AllTypes [\n"
                     "  field SFBool b TRUE\n"
                     "  field SFBool b2 FALSE\n"
                     "  field SFColor c 1 0.5 0.25\n"
                     "  field SFFloat f -2.5\n"
                     "  field SFImage img 2 1 3 0xFF0000 0xFF00\n"
                     "  field SFInt32 i -2147483648\n"
                     "  field SFNode n NULL\n"
                     "  field SFNode n2 Group {}\n"
                     "  field SFRotation r 0 1 0 3.14159\n"
                     "  field SFString s \"hello\"\n"
                     "  field SFTime t 1e+300\n"
                     "  field SFVec2f v2 1 2\n"
                     "  field SFVec3f v3 1 2 3\n"
                     "  field MFColor mc [ 1 0 0, 0 1 0 ]\n"
                     "  field MFFloat mf [ 1.5, 2, 3 ]\n"
                     "  field MFInt32 mi [ 1, -1, 16 ]\n"
                     "  field MFNode mn [\n"
                     "    Group {}\n"
                     "    Transform {\n"
                     "      translation 1 2 3\n"
                     "    }\n"
                     "  ]\n"
                     "  field MFNode mn0 []\n"
                     "  field MFRotation mr [ 1 0 0 1, 0 0 1 0 ]\n"
                     "  field MFString ms [ \"a\", \"b c\" ]\n"
                     "  field MFTime mt [ 0, 0.5 ]\n"
                     "  field MFVec2f m2 [ 0 0, 1 1 ]\n"
                     "  field MFVec3f m3 [ 0 0 0, 1 1 1 ]\n"
                     "  field MFFloat one 7\n"
                     "  field MFFloat none [ ]\n"
                     "] {\n"
                     "  Group {}\n"
                     "}\n");
}

// Node fields: only the explicit values, in file order; defaults stay implicit.
TEST(Writer, OnlyExplicitFieldsInFileOrder) {
  EXPECT_EQ(rewrite("Transform { scale 2 2 2 translation 0 1 0 }\nShape {}\n"),
            std::string(kHeader) +
                "Transform {\n"
                "  scale 2 2 2\n"
                "  translation 0 1 0\n"
                "}\n"
                "Shape {}\n");
  // A value equal to the default, given explicitly, stays explicit.
  EXPECT_EQ(rewrite("Transform { scale 1 1 1 }\n"),
            std::string(kHeader) + "Transform {\n  scale 1 1 1\n}\n");
}

TEST(Writer, HeaderCommentIsKept) {
  ParseResult r = parse_string("#VRML V2.0 utf8 made by hand\nGroup {}\n", "h.wrl");
  ASSERT_TRUE(r.ok()) << dump(r.diagnostics);
  EXPECT_EQ(write_vrml(*r.scene), "#VRML V2.0 utf8 made by hand\n\nGroup {}\n");
}

TEST(Writer, NestedNodesAreIndented) {
  WriteOptions four;
  four.indent = 4;
  EXPECT_EQ(rewrite("Transform { children Shape { geometry Box { size 1 2 3 } } }\n", four),
            std::string(kHeader) +
                "Transform {\n"
                "    children [\n"
                "        Shape {\n"
                "            geometry Box {\n"
                "                size 1 2 3\n"
                "            }\n"
                "        }\n"
                "    ]\n"
                "}\n");
}

TEST(Writer, LongArraysWrapAtValuesPerLine) {
  WriteOptions o;
  o.values_per_line = 2;
  EXPECT_EQ(rewrite("PositionInterpolator { keyValue [ 0 0 0, 1 1 1, 2 2 2 ] }\n", o),
            std::string(kHeader) +
                "PositionInterpolator {\n"
                "  keyValue [\n"
                "    0 0 0, 1 1 1,\n"
                "    2 2 2\n"
                "  ]\n"
                "}\n");
  // Scalars wrap at twice the count.
  EXPECT_EQ(rewrite("ScalarInterpolator { key [ 0 1 2 3 4 ] }\n", o), std::string(kHeader) +
                                                                          "ScalarInterpolator {\n"
                                                                          "  key [\n"
                                                                          "    0, 1, 2, 3,\n"
                                                                          "    4\n"
                                                                          "  ]\n"
                                                                          "}\n");
  round_trip(
      "#VRML V2.0 utf8\nPositionInterpolator { keyValue [ 0 0 0, 1 1 1, 2 2 2, 3 3 3, 4 4 4, "
      "5 5 5, 6 6 6, 7 7 7, 8 8 8, 9 9 9 ] }\n");
}

// Options out of range still give a valid world: values_per_line <= 0 never wraps (it used to
// divide by zero), indent <= 0 writes no indentation (a negative one used to throw
// std::length_error out of the library).
constexpr const char* kMesh =
    "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 1 1, 2 2 2 ] } "
    "coordIndex [ 0 1 2 -1 0 2 1 -1 ] } }\n";

TEST(Writer, ZeroValuesPerLineNeverWraps) {
  WriteOptions o;
  o.values_per_line = 0;
  EXPECT_EQ(rewrite(kMesh, o), std::string(kHeader) +
                                   "Shape {\n"
                                   "  geometry IndexedFaceSet {\n"
                                   "    coord Coordinate {\n"
                                   "      point [ 0 0 0, 1 1 1, 2 2 2 ]\n"
                                   "    }\n"
                                   "    coordIndex [ 0, 1, 2, -1, 0, 2, 1, -1 ]\n"
                                   "  }\n"
                                   "}\n");
  o.values_per_line = std::numeric_limits<int>::max();
  EXPECT_NE(rewrite(kMesh, o).find("coordIndex [ 0, 1, 2, -1, 0, 2, 1, -1 ]"), std::string::npos);
}

TEST(Writer, NegativeIndentWritesNoIndentation) {
  WriteOptions o;
  o.indent = -3;
  const std::string out = rewrite(kMesh, o);
  EXPECT_EQ(out, std::string(kHeader) +
                     "Shape {\n"
                     "geometry IndexedFaceSet {\n"
                     "coord Coordinate {\n"
                     "point [ 0 0 0, 1 1 1, 2 2 2 ]\n"
                     "}\n"
                     "coordIndex [ 0, 1, 2, -1, 0, 2, 1, -1 ]\n"
                     "}\n"
                     "}\n");
  ParseResult again = parse_string(out, "o.wrl");
  EXPECT_TRUE(again.ok()) << dump(again.diagnostics);
}

// ---- numbers ----

TEST(Writer, FloatsInShortestForm) {
  EXPECT_EQ(rewrite("ScalarInterpolator { key [ 0.1 1.0 100000000 0.000001 -0 3.4028235e38 "
                    "1.17549435e-38 1e-45 16777217 0.33333334 ] }\n"),
            std::string(kHeader) +
                "ScalarInterpolator {\n"
                "  key [ 0.1, 1, 1e+08, 1e-06, -0, 3.4028235e+38, 1.1754944e-38, 1e-45, 16777216, "
                "0.33333334 ]\n"
                "}\n");
  // SFTime is a double: its shortest form has more digits than a float's.
  EXPECT_EQ(rewrite("TimeSensor { cycleInterval 0.1 startTime 1234567890.123456789 }\n"),
            std::string(kHeader) +
                "TimeSensor {\n"
                "  cycleInterval 0.1\n"
                "  startTime 1234567890.1234567\n"
                "}\n");
}

// A scene made in code: one ScalarInterpolator whose key holds `values`.
struct KeyScene {
  Scene scene;
  int key = -1;
  explicit KeyScene(std::vector<float> values) {
    const NodeType* t = builtin_node_type("ScalarInterpolator");
    key = t->find_exact("key");
    Node* n = scene.new_node(t);
    n->set(key, Value(std::move(values)));
    Statement s;
    s.node = n;
    scene.statements.push_back(s);
  }
};

// Every float written reads back to the same bits: the edge values and 200000 random bit
// patterns (all finite floats, denormals included), through the parser's fast and slow paths.
TEST(Writer, FloatsReadBackBitExact) {
  std::vector<float> values = {0.0f,
                               -0.0f,
                               1.0f,
                               0.1f,
                               -0.3f,
                               1.0f / 3.0f,
                               std::numeric_limits<float>::max(),
                               -std::numeric_limits<float>::max(),
                               std::numeric_limits<float>::min(),
                               std::numeric_limits<float>::denorm_min(),
                               std::numeric_limits<float>::epsilon(),
                               16777215.0f,
                               1e10f,
                               1e-10f,
                               9999999.0f,
                               0.9999999f};
  std::mt19937 rng(12);
  while (values.size() < 200000) {
    const float f = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    if (std::isfinite(f)) values.push_back(f);
  }
  // Short decimals (the fast path): k / 10^d for small k and d.
  for (int d = 0; d <= 10; ++d)
    for (int k = -50; k <= 50; ++k) values.push_back(float(k) / std::pow(10.0f, float(d)));
  KeyScene made(values);
  const std::string text = write_vrml(made.scene);
  ParseResult r = parse_string(text, "floats.wrl");
  ASSERT_TRUE(r.ok()) << dump(r.diagnostics);
  const auto& back = std::get<std::vector<float>>(*r.scene->roots().at(0)->get(made.key));
  ASSERT_EQ(back.size(), values.size());
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (std::bit_cast<std::uint32_t>(back[i]) != std::bit_cast<std::uint32_t>(values[i])) {
      if (++wrong < 10)
        ADD_FAILURE() << "float bits " << std::hex << std::bit_cast<std::uint32_t>(values[i])
                      << " read back as " << std::bit_cast<std::uint32_t>(back[i]);
    }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(scene_difference(made.scene, *r.scene), "");
}

TEST(Writer, DoublesReadBackBitExact) {
  const NodeType* t = builtin_node_type("TimeSensor");
  const int start = t->find_exact("startTime");
  std::mt19937_64 rng(5);
  std::vector<double> values = {0.0, 0.1, 1e300, 5e-324, std::numeric_limits<double>::max()};
  while (values.size() < 2000) {
    const double d = std::bit_cast<double>(static_cast<std::uint64_t>(rng()));
    if (std::isfinite(d)) values.push_back(d);
  }
  Scene scene;
  for (double d : values) {
    Node* n = scene.new_node(t);
    n->set(start, Value(d));
    Statement s;
    s.node = n;
    scene.statements.push_back(s);
  }
  ParseResult r = parse_string(write_vrml(scene), "doubles.wrl");
  ASSERT_TRUE(r.ok()) << dump(r.diagnostics);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(std::get<double>(*roots[i]->get(start))),
              std::bit_cast<std::uint64_t>(values[i]))
        << values[i];
}

TEST(Writer, IntegersAndImagesAtTheirLimits) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "IndexedFaceSet { coordIndex [ 2147483647 -2147483648 0 -1 ] }\n"
      "PixelTexture { image 1 2 4 0xFFFFFFFF 0x0 }\n");
  EXPECT_NE(out.find("coordIndex [ 2147483647, -2147483648, 0, -1 ]"), std::string::npos) << out;
  EXPECT_NE(out.find("image 1 2 4 0xFFFFFFFF 0x0"), std::string::npos) << out;
}

// ---- strings ----

TEST(Writer, StringsEscapeQuoteAndBackslashOnly) {
  const std::string out = rewrite(
      "WorldInfo { title \"say \\\"hi\\\" \\\\ bye\\\\\" info [ \"\" \"line one\nline two\" "
      "\"tab\there\" \"caf\xC3\xA9 \xE2\x86\x92\" \"#not a comment\" \"\\\\\" ] }\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "WorldInfo {\n"
                     "  title \"say \\\"hi\\\" \\\\ bye\\\\\"\n"
                     "  info [ \"\", \"line one\nline two\", \"tab\there\", \"caf\xC3\xA9 "
                     "\xE2\x86\x92\", \"#not a comment\", \"\\\\\" ]\n"
                     "}\n");
  // And each reads back as the same bytes.
  ParseResult r = parse_string(out, "s.wrl");
  ASSERT_TRUE(r.ok()) << dump(r.diagnostics);
  const Node* info = r.scene->roots().at(0);
  EXPECT_EQ(std::get<std::string>(*info->get("title")), "say \"hi\" \\ bye\\");
  EXPECT_EQ(std::get<std::vector<std::string>>(*info->get("info")),
            (std::vector<std::string>{"", "line one\nline two", "tab\there",
                                      "caf\xC3\xA9 \xE2\x86\x92", "#not a comment", "\\"}));
}

// ---- DEF / USE ----

TEST(Writer, SharedNodesAreWrittenOnceThenUsed) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "DEF M Material { diffuseColor 1 0 0 }\n"
      "Shape { appearance Appearance { material USE M } }\n"
      "Group { children [ DEF S Shape { appearance Appearance { material USE M } } USE S ] }\n"
      "USE S\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "DEF M Material {\n"
                     "  diffuseColor 1 0 0\n"
                     "}\n"
                     "Shape {\n"
                     "  appearance Appearance {\n"
                     "    material USE M\n"
                     "  }\n"
                     "}\n"
                     "Group {\n"
                     "  children [\n"
                     "    DEF S Shape {\n"
                     "      appearance Appearance {\n"
                     "        material USE M\n"
                     "      }\n"
                     "    }\n"
                     "    USE S\n"
                     "  ]\n"
                     "}\n"
                     "USE S\n");
}

// A name given again names the later node from there on; a USE before and after keeps its node.
TEST(Writer, ARedefinedNameKeepsEachUseOnItsNode) {
  ParseResult r = parse(
      "DEF A Group {}\n"
      "USE A\n"
      "DEF A Transform {}\n"
      "USE A\n");
  ASSERT_TRUE(r.ok()) << dump(r.diagnostics);
  round_trip(write_vrml(*r.scene));
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 4u);
  EXPECT_EQ(roots[1], roots[0]);
  EXPECT_EQ(roots[3], roots[2]);
  EXPECT_EQ(write_vrml(*r.scene),
            std::string(kHeader) + "DEF A Group {}\nUSE A\nDEF A Transform {}\nUSE A\n");
}

// A PROTO body is its own name scope: its DEF A is not the file's A.
TEST(Writer, ProtoBodiesAreTheirOwnDefScope) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "DEF A Group {}\n"
      "PROTO P [] { DEF A Transform { children USE A } }\n"
      "P {}\n"
      "USE A\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "DEF A Group {}\n"
                     "PROTO P [\n"
                     "] {\n"
                     "  DEF A Transform {\n"
                     "    children [\n"
                     "      USE A\n"
                     "    ]\n"
                     "  }\n"
                     "}\n"
                     "P {}\n"
                     "USE A\n");
}

// ---- PROTO / EXTERNPROTO / IS ----

TEST(Writer, ProtoWithInterfaceBodyAndIs) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "PROTO Ball [\n"
      "  field SFFloat radius 2\n"
      "  exposedField SFVec3f where 1 2 3\n"
      "  eventIn SFBool go\n"
      "  eventOut SFTime done\n"
      "] {\n"
      "  Transform { translation IS where\n"
      "    children Shape { geometry Sphere { radius IS radius } } }\n"
      "  PROTO Inner [ field SFColor c 1 1 1 ] { Material { diffuseColor IS c } }\n"
      "  Inner { c 0 0 1 }\n"
      "}\n"
      "Ball { radius 5 }\n"
      "Ball {}\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "PROTO Ball [\n"
                     "  field SFFloat radius 2\n"
                     "  exposedField SFVec3f where 1 2 3\n"
                     "  eventIn SFBool go\n"
                     "  eventOut SFTime done\n"
                     "] {\n"
                     "  Transform {\n"
                     "    children [\n"
                     "      Shape {\n"
                     "        geometry Sphere {\n"
                     "          radius IS radius\n"
                     "        }\n"
                     "      }\n"
                     "    ]\n"
                     "    translation IS where\n"  // IS bindings follow the values
                     "  }\n"
                     "  PROTO Inner [\n"
                     "    field SFColor c 1 1 1\n"
                     "  ] {\n"
                     "    Material {\n"
                     "      diffuseColor IS c\n"
                     "    }\n"
                     "  }\n"
                     "  Inner {\n"
                     "    c 0 0 1\n"
                     "  }\n"
                     "}\n"
                     "Ball {\n"
                     "  radius 5\n"
                     "}\n"
                     "Ball {}\n");
}

TEST(Writer, ExternProtoKeepsItsInterfaceAndUrls) {
  ParseOptions o;
  o.load_externprotos = false;
  const std::string text =
      "#VRML V2.0 utf8\n"
      "EXTERNPROTO Joint [ exposedField SFVec3f center eventIn SFFloat set_x "
      "field MFNode kids ] [ \"joint.wrl#Joint\" \"urn:web3d:h-anim\" ]\n"
      "EXTERNPROTO One [] \"one.wrl\"\n"
      "Joint { center 0 1 0 }\n";
  ParseResult first = parse_string(text, "e.wrl", o);
  // The files are not there: only the (ignored) loading is reported.
  const std::string out = write_vrml(*first.scene);
  EXPECT_EQ(out, std::string(kHeader) +
                     "EXTERNPROTO Joint [\n"
                     "  exposedField SFVec3f center\n"
                     "  eventIn SFFloat set_x\n"
                     "  field MFNode kids\n"
                     "] [ \"joint.wrl#Joint\" \"urn:web3d:h-anim\" ]\n"
                     "EXTERNPROTO One [\n"
                     "] [ \"one.wrl\" ]\n"
                     "Joint {\n"
                     "  center 0 1 0\n"
                     "}\n");
  ParseResult second = parse_string(out, "e.wrl", o);
  EXPECT_EQ(scene_difference(*first.scene, *second.scene), "");
  EXPECT_EQ(write_vrml(*second.scene), out);
}

// ---- ROUTE ----

TEST(Writer, RoutesKeepTheirMemberNamesAsWritten) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "DEF T TimeSensor { loop TRUE }\n"
      "DEF I OrientationInterpolator { key [ 0 1 ] keyValue [ 0 1 0 0, 0 1 0 3 ] }\n"
      "DEF X Transform {}\n"
      "ROUTE T.fraction_changed TO I.set_fraction\n"
      "ROUTE I.value_changed TO X.set_rotation\n"
      "ROUTE I.value_changed TO X.rotation\n"
      "PROTO P [ eventIn SFFloat f ] {\n"
      "  DEF PI PositionInterpolator { set_fraction IS f }\n"
      "  DEF PX Transform {}\n"
      "  ROUTE PI.value_changed TO PX.translation\n"
      "}\n");
  EXPECT_NE(out.find("ROUTE T.fraction_changed TO I.set_fraction\n"
                     "ROUTE I.value_changed TO X.set_rotation\n"
                     "ROUTE I.value_changed TO X.rotation\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("  ROUTE PI.value_changed TO PX.translation\n}\n"), std::string::npos) << out;
}

// ---- Script ----

TEST(Writer, ScriptInterfacesAreDeclaredInTheNode) {
  const std::string out = round_trip(
      "#VRML V2.0 utf8\n"
      "PROTO Driver [ field SFFloat gain 1 eventIn SFTime tick exposedField MFString code "
      "\"javascript: function tick(t) {}\" ] {\n"
      "  DEF Sc Script {\n"
      "    url IS code\n"
      "    field SFFloat speed IS gain\n"
      "    field SFNode me USE Sc\n"
      "    field MFInt32 counts [ 1 2 ]\n"
      "    field SFBool flag FALSE\n"
      "    eventIn SFTime tick IS tick\n"
      "    eventOut SFVec3f where\n"
      "    directOutput TRUE\n"
      "  }\n"
      "}\n"
      "Driver {}\n"
      "DEF S2 Script { field SFString s \"x\" eventIn SFBool b url \"vrmlscript: function b(v) "
      "{}\" "
      "}\n");
  EXPECT_EQ(out, std::string(kHeader) +
                     "PROTO Driver [\n"
                     "  field SFFloat gain 1\n"
                     "  eventIn SFTime tick\n"
                     "  exposedField MFString code \"javascript: function tick(t) {}\"\n"
                     "] {\n"
                     "  DEF Sc Script {\n"
                     "    field SFFloat speed IS gain\n"
                     "    field SFNode me USE Sc\n"
                     "    field MFInt32 counts [ 1, 2 ]\n"
                     "    field SFBool flag FALSE\n"
                     "    eventIn SFTime tick IS tick\n"
                     "    eventOut SFVec3f where\n"
                     "    directOutput TRUE\n"
                     "    url IS code\n"
                     "  }\n"
                     "}\n"
                     "Driver {}\n"
                     "DEF S2 Script {\n"
                     "  field SFString s \"x\"\n"
                     "  eventIn SFBool b\n"
                     "  url \"vrmlscript: function b(v) {}\"\n"
                     "}\n");
}

// ---- whole worlds ----

TEST(Writer, SampleWorldsRoundTrip) {
  for (const char* name : {"figure.wrl", "skinned.wrl"}) {
    SCOPED_TRACE(name);
    const std::filesystem::path path = std::filesystem::path(HANIM_SOURCE_DIR) / "samples" / name;
    ParseResult first = parse_file(path.string());
    ASSERT_TRUE(first.ok()) << dump(first.diagnostics);
    const std::string text = write_vrml(*first.scene);
    ParseResult second = parse_string(text, path.string());
    ASSERT_TRUE(second.ok()) << dump(second.diagnostics);
    EXPECT_EQ(scene_difference(*first.scene, *second.scene), "");
    EXPECT_EQ(write_vrml(*second.scene), text);
    EXPECT_GT(first.scene->reachable_nodes().size(), 10u);
  }
}

// ---- scene_difference finds what differs (so the round trips above can fail) ----

std::string difference(std::string_view a, std::string_view b) {
  ParseResult x = parse(a), y = parse(b);
  EXPECT_TRUE(x.ok()) << dump(x.diagnostics);
  EXPECT_TRUE(y.ok()) << dump(y.diagnostics);
  return scene_difference(*x.scene, *y.scene);
}

TEST(SceneDifference, NamesTheFirstDifference) {
  EXPECT_EQ(difference("Transform { translation 1 2 3 }", "Transform { translation 1 2 3 }"), "");
  EXPECT_EQ(difference("Transform { translation 1 2 3 }", "Transform { translation 1 2 4 }"),
            "world statement 1 > Transform.translation: values differ");
  EXPECT_EQ(difference("Transform {}", "Group {}"), "world statement 1 > Transform: type Group");
  EXPECT_EQ(difference("DEF A Group {}", "DEF B Group {}"),
            "world statement 1 > Group: DEF A vs B");
  EXPECT_EQ(difference("Group {}", "Group {} Group {}"), "world: 1 vs 2 statements");
  // A default written explicitly is a difference: the writer keeps what the file says.
  EXPECT_EQ(difference("Transform {}", "Transform { scale 1 1 1 }"),
            "world statement 1 > Transform: 0 vs 1 fields");
  // Sharing: one node used twice is not two equal nodes.
  EXPECT_EQ(difference("Group { children [ DEF A Group {} USE A ] }",
                       "Group { children [ DEF A Group {} DEF A Group {} ] }"),
            "world statement 1 > Group.children[1]: sharing differs at A");
  EXPECT_EQ(difference("DEF T TimeSensor {} DEF X TimeSensor {} DEF Y TimeSensor {} "
                       "ROUTE T.cycleTime TO X.set_startTime",
                       "DEF T TimeSensor {} DEF X TimeSensor {} DEF Y TimeSensor {} "
                       "ROUTE T.cycleTime TO Y.set_startTime"),
            "world statement 4: ROUTE T.cycleTime differs");
  EXPECT_EQ(difference("PROTO P [ field SFFloat a 1 ] { Group {} }",
                       "PROTO P [ field SFFloat a 2 ] { Group {} }"),
            "world statement 1 PROTO P default a: values differ");
  EXPECT_EQ(difference("PROTO P [ field SFFloat a 1 ] { Group {} }",
                       "PROTO P [ exposedField SFFloat a 1 ] { Group {} }"),
            "world statement 1 PROTO P: interface member a differs");
  EXPECT_EQ(difference("PROTO P [ field SFFloat a 1 ] { Group {} }",
                       "PROTO P [ field SFFloat a 1 ] { Transform {} }"),
            "world statement 1 PROTO P statement 1 > Group: type Transform");
  EXPECT_EQ(difference("Script { field SFFloat a 1 }", "Script { field SFInt32 a 1 }"),
            "world statement 1 > Script: interface member a differs");
}

}  // namespace
}  // namespace hanim::vrml
