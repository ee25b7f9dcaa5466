// ROUTE (clause 4.10): eventOut (or exposedField) to eventIn (or exposedField) of the same type.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

constexpr std::string_view kNodes =
    "DEF T Transform {}\n"
    "DEF S TimeSensor {}\n"
    "DEF P PositionInterpolator {}\n"
    "DEF O OrientationInterpolator {}\n"
    "DEF C Shape { appearance Appearance { material DEF M Material {} } }\n";

// The world above (lines 2-6), then `routes` from line 7.
ParseResult parse_routes(std::string_view routes) {
  std::string text = "#VRML V2.0 utf8\n";
  text += kNodes;
  text += routes;
  return parse_string(text, "route.wrl");
}

TEST(Route, ValidRoutesOfTheAnimationChain) {
  auto r = parse_routes(
      "ROUTE S.fraction_changed TO P.set_fraction\n"
      "ROUTE P.value_changed TO T.set_translation\n"
      "ROUTE S.fraction_changed TO O.set_fraction\n"
      "ROUTE O.value_changed TO T.rotation\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const auto& routes = r.scene->routes;
  ASSERT_EQ(routes.size(), 4u);
  auto roots = r.scene->roots();
  const Node* t = roots[0];
  const Node* s = roots[1];
  const Node* p = roots[2];
  EXPECT_EQ(routes[0].from, s);
  EXPECT_EQ(routes[0].to, p);
  EXPECT_EQ(routes[0].from_member, "fraction_changed");
  EXPECT_EQ(routes[0].to_member, "set_fraction");
  EXPECT_EQ(s->type->fields[routes[0].from_field].name, "fraction_changed");
  EXPECT_EQ(p->type->fields[routes[0].to_field].name, "set_fraction");
  EXPECT_EQ(routes[0].line, 7u);
  EXPECT_EQ(routes[0].column, 1u);
  // set_translation is the eventIn of the exposedField translation.
  EXPECT_EQ(routes[1].to, t);
  EXPECT_EQ(routes[1].to_member, "set_translation");
  EXPECT_EQ(t->type->fields[routes[1].to_field].name, "translation");
  // An exposedField named plainly works as the eventIn too.
  EXPECT_EQ(routes[3].to_member, "rotation");
  EXPECT_EQ(t->type->fields[routes[3].to_field].name, "rotation");
  EXPECT_EQ(routes[3].line, 10u);
}

TEST(Route, RoutesAreStatementsInFileOrder) {
  auto r = parse_routes(
      "ROUTE S.fraction_changed TO P.set_fraction\nGroup {}\n"
      "ROUTE P.value_changed TO T.set_translation\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const auto& st = r.scene->statements;
  ASSERT_EQ(st.size(), 8u);
  EXPECT_EQ(st[5].kind, Statement::Kind::Route);
  EXPECT_EQ(st[5].route, 0u);
  EXPECT_EQ(st[6].kind, Statement::Kind::Node);
  EXPECT_EQ(st[7].kind, Statement::Kind::Route);
  EXPECT_EQ(st[7].route, 1u);
}

TEST(Route, ExposedFieldToExposedFieldViaAliases) {
  auto r = parse_routes(
      "ROUTE T.translation_changed TO T.set_center\n"
      "ROUTE T.translation TO T.center\n"
      "ROUTE M.diffuseColor_changed TO M.set_emissiveColor\n");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->routes.size(), 3u);
}

TEST(Route, NodesInsideOtherNodesCanBeRouted) {
  auto r = parse_routes("ROUTE S.fraction_changed TO M.set_transparency\n");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  ASSERT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->routes[0].to->type->name, "Material");
}

TEST(Route, UnknownFromNode) {
  auto r = parse_routes("ROUTE X.fraction_changed TO P.set_fraction\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 7u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "ROUTE names an undefined node: X");
  EXPECT_TRUE(r.scene->routes.empty());
}

TEST(Route, UnknownToNode) {
  auto r = parse_routes("Group {}\n  ROUTE S.fraction_changed TO Nope.set_fraction\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(d.line, 8u);
  EXPECT_EQ(d.column, 3u);
  EXPECT_EQ(d.message, "ROUTE names an undefined node: Nope");
}

TEST(Route, NodeDefinedLaterIsUnknown) {
  auto r = parse_string(
      "#VRML V2.0 utf8\nROUTE A.fraction_changed TO B.set_fraction\nDEF A TimeSensor {}\n"
      "DEF B ScalarInterpolator {}\n",
      "route.wrl");
  EXPECT_EQ(only(r).code, ErrorCode::RouteUnknownNode);
}

TEST(Route, UnknownFromField) {
  auto r = parse_routes("ROUTE S.fraction TO P.set_fraction\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteUnknownField);
  EXPECT_EQ(d.message, "ROUTE names an unknown member: S.fraction");
}

TEST(Route, UnknownToField) {
  auto r = parse_routes("ROUTE S.fraction_changed TO P.fraction\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteUnknownField);
  EXPECT_EQ(d.line, 7u);
  EXPECT_EQ(d.message, "ROUTE names an unknown member: P.fraction");
}

TEST(Route, AliasOfAPlainFieldIsUnknown) {
  // bboxSize is a field: it has no set_/_changed events.
  auto r = parse_routes("ROUTE T.bboxSize_changed TO T.set_center\n");
  EXPECT_EQ(only(r).code, ErrorCode::RouteUnknownField);
}

TEST(Route, ToAFieldIsNotAnEventIn) {
  auto r = parse_routes("ROUTE P.value_changed TO T.bboxCenter\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteNotEventIn);
  EXPECT_EQ(d.line, 7u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "ROUTE destination is not an eventIn: T.bboxCenter");
  EXPECT_TRUE(r.scene->routes.empty());
}

TEST(Route, ToAnEventOutIsNotAnEventIn) {
  auto r = parse_routes("ROUTE S.isActive TO S.isActive\n");
  EXPECT_EQ(only(r).code, ErrorCode::RouteNotEventIn);
}

TEST(Route, ToTheEventOutAliasIsNotAnEventIn) {
  auto r = parse_routes("ROUTE P.value_changed TO T.translation_changed\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteNotEventIn);
  EXPECT_EQ(d.message, "ROUTE destination is not an eventIn: T.translation_changed");
}

TEST(Route, FromAnEventInIsNotAnEventOut) {
  auto r = parse_routes("ROUTE P.set_fraction TO O.set_fraction\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteNotEventOut);
  EXPECT_EQ(d.message, "ROUTE source is not an eventOut: P.set_fraction");
}

TEST(Route, FromTheEventInAliasIsNotAnEventOut) {
  auto r = parse_routes("ROUTE T.set_translation TO T.set_center\n");
  EXPECT_EQ(only(r).code, ErrorCode::RouteNotEventOut);
}

TEST(Route, FromAFieldIsNotAnEventOut) {
  auto r = parse_routes("ROUTE T.bboxCenter TO T.set_center\n");
  EXPECT_EQ(only(r).code, ErrorCode::RouteNotEventOut);
}

TEST(Route, TypeMismatch) {
  auto r = parse_routes("ROUTE S.fraction_changed TO T.set_translation\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteTypeMismatch);
  EXPECT_EQ(d.line, 7u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "ROUTE connects different types: SFFloat to SFVec3f");
  EXPECT_TRUE(r.scene->routes.empty());
}

TEST(Route, SfToMfIsATypeMismatch) {
  auto r = parse_routes("ROUTE P.value_changed TO T.addChildren\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteTypeMismatch);
  EXPECT_EQ(d.message, "ROUTE connects different types: SFVec3f to MFNode");
}

TEST(Route, SyntaxErrors) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"ROUTE S TO P.set_fraction\n", "expected: NodeName.eventOutName after ROUTE"},
      {"ROUTE S.fraction_changed P.set_fraction\n", "expected: TO in ROUTE"},
      {"ROUTE S.fraction_changed TO P\n", "expected: NodeName.eventInName after TO"},
      {"ROUTE\n", "expected: NodeName.eventOutName after ROUTE"},
  };
  for (const Case& c : cases) {
    auto r = parse_routes(c.text);
    ASSERT_GE(r.diagnostics.size(), 1u) << c.text;
    EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExpectedToken) << c.text;
    EXPECT_EQ(r.diagnostics[0].message, c.message) << c.text;
    EXPECT_TRUE(r.scene->routes.empty()) << c.text;
  }
}

TEST(Route, CommentsAndLineBreaksInsideARoute) {
  auto r = parse_routes("ROUTE # from\n S.fraction_changed\n TO # to\n P.set_fraction\n");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  ASSERT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->routes[0].line, 7u);
}

TEST(Route, InsideANodeBody) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "DEF G Group {\n"
      "  children [ DEF S TimeSensor {} DEF I ScalarInterpolator {} ]\n"
      "  ROUTE S.fraction_changed TO I.set_fraction\n"
      "}\n"
      "Group {}\n",
      "route.wrl");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  ASSERT_EQ(r.scene->routes.size(), 1u);
  const Route& route = r.scene->routes[0];
  EXPECT_EQ(route.line, 4u);
  EXPECT_EQ(route.column, 3u);
  EXPECT_EQ(route.from->def_name, "S");
  EXPECT_EQ(route.to->def_name, "I");
  // The ROUTE goes after the statement holding it, before the next one.
  const auto& st = r.scene->statements;
  ASSERT_EQ(st.size(), 3u);
  EXPECT_EQ(st[0].kind, Statement::Kind::Node);
  EXPECT_EQ(st[1].kind, Statement::Kind::Route);
  EXPECT_EQ(st[2].kind, Statement::Kind::Node);
  // The Group still has its children.
  EXPECT_EQ(std::get<std::vector<Node*>>(*st[0].node->get("children")).size(), 2u);
}

TEST(Route, InsideANodeBodyWithErrors) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "Group { ROUTE A.b TO C.d children [ Shape {} ] }\n",
      "route.wrl");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 9u);
  EXPECT_EQ(std::get<std::vector<Node*>>(*r.scene->roots()[0]->get("children")).size(), 1u);
}

TEST(Route, InsideAProtoBodyUsesTheBodyScope) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "DEF Outer TimeSensor {}\n"
      "PROTO P [] {\n"
      "  DEF T Transform {}\n"
      "  DEF I PositionInterpolator {}\n"
      "  ROUTE I.value_changed TO T.set_translation\n"
      "  ROUTE Outer.fraction_changed TO I.set_fraction\n"
      "}\n"
      "ROUTE Outer.fraction_changed TO I.set_fraction\n",
      "route.wrl");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(r.diagnostics[0].line, 7u);
  EXPECT_EQ(r.diagnostics[0].message, "ROUTE names an undefined node: Outer");
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(r.diagnostics[1].line, 9u);
  EXPECT_EQ(r.diagnostics[1].message, "ROUTE names an undefined node: I");
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_EQ(p->routes.size(), 1u);
  EXPECT_EQ(p->routes[0].from, p->body[1].node);
  EXPECT_EQ(p->routes[0].to, p->body[0].node);
  EXPECT_TRUE(r.scene->routes.empty());
}

TEST(Route, InsideANodeInsideAProtoBody) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "PROTO P [] {\n"
      "  Group { children [ DEF S TimeSensor {} DEF I ScalarInterpolator {} ]\n"
      "    ROUTE S.fraction_changed TO I.set_fraction }\n"
      "}\n",
      "route.wrl");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_EQ(p->routes.size(), 1u);
  EXPECT_TRUE(r.scene->routes.empty());
  ASSERT_EQ(p->body.size(), 2u);
  EXPECT_EQ(p->body[1].kind, Statement::Kind::Route);
}

TEST(Route, InsideANodeListIsAWarningAndJoinsTheHoldingStatement) {
  // Outside VRML97's grammar (a node list holds nodes only), taken with a warning at the ROUTE:
  // as if written after the statement holding the list, in the same scope.
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "DEF G Group { children [\n"
      "  DEF S TimeSensor {}\n"
      "  ROUTE S.fraction_changed TO I.set_fraction\n"
      "  DEF I ScalarInterpolator {}\n"
      "  Transform { children [ ROUTE S.fraction_changed TO I.set_fraction ] }\n"
      "] }\n"
      "PROTO P [] { Group { children [ DEF A TimeSensor {} DEF B ScalarInterpolator {}\n"
      "  ROUTE A.fraction_changed TO B.set_fraction ] } }\n",
      "route.wrl");
  ASSERT_EQ(r.diagnostics.size(), 4u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::RouteInNodeList);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::Warning);
  EXPECT_EQ(r.diagnostics[0].line, 4u);
  EXPECT_EQ(r.diagnostics[0].column, 3u);
  EXPECT_EQ(r.diagnostics[0].message,
            "ROUTE inside a node list, where VRML97 allows only nodes; run as if after its "
            "statement: children");
  // The first names I before its DEF: unknown, as at the top level.
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::RouteUnknownNode);
  EXPECT_EQ(r.diagnostics[2].code, ErrorCode::RouteInNodeList);
  EXPECT_EQ(r.diagnostics[2].line, 6u);
  EXPECT_EQ(r.diagnostics[3].code, ErrorCode::RouteInNodeList);
  EXPECT_EQ(r.diagnostics[3].line, 9u);
  ASSERT_EQ(r.scene->routes.size(), 1u);
  EXPECT_EQ(r.scene->routes[0].from->def_name, "S");
  EXPECT_EQ(r.scene->routes[0].to->def_name, "I");
  // The ROUTE after the Group that holds it, before the PROTO.
  const auto& st = r.scene->statements;
  std::vector<Statement::Kind> kinds;
  for (const Statement& x : st) kinds.push_back(x.kind);
  EXPECT_EQ(kinds,
            (std::vector{Statement::Kind::Node, Statement::Kind::Route, Statement::Kind::Proto}));
  // Every node of the lists is kept.
  EXPECT_EQ(std::get<std::vector<Node*>>(*st[0].node->get("children")).size(), 3u);
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_EQ(p->routes.size(), 1u);
  EXPECT_EQ(p->routes[0].from->def_name, "A");
  ASSERT_EQ(p->body.size(), 2u);
  EXPECT_EQ(p->body[1].kind, Statement::Kind::Route);
}

TEST(Route, ProtoInstanceMembers) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "PROTO Mover [ exposedField SFVec3f pos 0 0 0 eventIn SFFloat go eventOut SFTime done "
      "field SFFloat k 1 ] { Group {} }\n"
      "DEF M Mover {}\nDEF S TimeSensor {}\nDEF T Transform {}\n"
      "ROUTE S.fraction_changed TO M.go\n"
      "ROUTE M.pos_changed TO T.set_translation\n"
      "ROUTE M.done TO S.set_startTime\n"
      "ROUTE T.translation_changed TO M.set_pos\n"
      "ROUTE S.fraction_changed TO M.k\n",
      "route.wrl");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteNotEventIn);
  EXPECT_EQ(d.line, 10u);
  EXPECT_EQ(r.scene->routes.size(), 4u);
}

TEST(Route, ScriptInterfaceMembers) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "DEF S TimeSensor {}\nDEF T Transform {}\n"
      "DEF Sc Script { eventIn SFFloat tick eventOut SFVec3f where field SFBool on TRUE }\n"
      "ROUTE S.fraction_changed TO Sc.tick\n"
      "ROUTE Sc.where TO T.set_translation\n"
      "ROUTE Sc.on TO T.set_translation\n",
      "route.wrl");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::RouteNotEventOut);
  EXPECT_EQ(d.line, 7u);
  ASSERT_EQ(r.scene->routes.size(), 2u);
  const Node* sc = r.scene->roots()[2];
  EXPECT_EQ(r.scene->routes[0].to, sc);
  EXPECT_EQ(sc->type->fields[r.scene->routes[0].to_field].name, "tick");
  EXPECT_EQ(sc->type->fields[r.scene->routes[1].from_field].name, "where");
}

}  // namespace
}  // namespace hanim::vrml
