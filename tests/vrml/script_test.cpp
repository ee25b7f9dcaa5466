// Script (clause 6.40): each node declares its own interface; the script is kept, never run.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hanim/vrml/node_table.hpp"
#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

const FieldDecl* member(const Node* n, std::string_view name) {
  int i = n->type->find_exact(name);
  return i < 0 ? nullptr : &n->type->fields[i];
}

TEST(Script, InterfaceDeclarations) {
  auto r = parse(
      "DEF Sc Script {\n"
      "  url \"javascript: function go(v, t) { out = v; }\"\n"
      "  field SFFloat speed 2.5\n"
      "  field MFString names [ \"a\" \"b\" ]\n"
      "  field SFNode target NULL\n"
      "  eventIn SFBool go\n"
      "  eventOut SFTime out\n"
      "  directOutput TRUE\n"
      "}\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* sc = r.scene->roots()[0];
  EXPECT_EQ(sc->def_name, "Sc");
  EXPECT_EQ(sc->type->name, "Script");
  EXPECT_EQ(sc->type->kind, NodeKind::Script);
  EXPECT_NE(sc->type, builtin_node_type("Script"));
  ASSERT_EQ(sc->type->fields.size(), 3u + 5u);
  // The fixed members first, then the declarations in order.
  EXPECT_EQ(sc->type->fields[0].name, "url");
  EXPECT_EQ(sc->type->fields[3].name, "speed");
  EXPECT_EQ(sc->type->fields[7].name, "out");
  const FieldDecl* speed = member(sc, "speed");
  ASSERT_NE(speed, nullptr);
  EXPECT_EQ(speed->access, AccessType::Field);
  EXPECT_EQ(speed->type, FieldType::SFFloat);
  EXPECT_EQ(speed->accepts, category::kAny);
  EXPECT_EQ(*sc->get("speed"), Value(2.5f));
  EXPECT_EQ(*sc->get("names"), Value(std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(*sc->get("target"), Value(static_cast<Node*>(nullptr)));
  const FieldDecl* go = member(sc, "go");
  ASSERT_NE(go, nullptr);
  EXPECT_EQ(go->access, AccessType::EventIn);
  EXPECT_EQ(go->type, FieldType::SFBool);
  EXPECT_EQ(sc->get("go"), nullptr);
  EXPECT_EQ(member(sc, "out")->access, AccessType::EventOut);
  EXPECT_EQ(member(sc, "out")->type, FieldType::SFTime);
  EXPECT_EQ(*sc->get("directOutput"), Value(true));
  EXPECT_EQ(*sc->get("mustEvaluate"), Value(false));
}

TEST(Script, TheScriptTextIsKeptVerbatim) {
  auto r = parse(
      "Script { url [ \"javascript:\n"
      "  function initialize() { var s = \\\"}\\\"; while (true) {} }\n"
      "\" \"vrmlscript: x\" \"http://example.com/s.class\" ] }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const auto& url = std::get<std::vector<std::string>>(*r.scene->roots()[0]->get("url"));
  ASSERT_EQ(url.size(), 3u);
  EXPECT_EQ(url[0], "javascript:\n  function initialize() { var s = \"}\"; while (true) {} }\n");
  EXPECT_EQ(url[1], "vrmlscript: x");
  EXPECT_EQ(url[2], "http://example.com/s.class");
}

TEST(Script, EachScriptHasItsOwnInterface) {
  auto r = parse("Script { field SFInt32 a 1 }\nScript { field SFString a \"x\" }\nScript {}");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_NE(roots[0]->type, roots[1]->type);
  EXPECT_EQ(member(roots[0], "a")->type, FieldType::SFInt32);
  EXPECT_EQ(member(roots[1], "a")->type, FieldType::SFString);
  EXPECT_EQ(member(roots[2], "a"), nullptr);
  EXPECT_EQ(roots[2]->type->fields.size(), 3u);
  // The shared builtin type is never extended.
  EXPECT_EQ(builtin_node_type("Script")->fields.size(), 3u);
}

TEST(Script, NodeFieldsMayUseDefinedNodes) {
  auto r = parse("DEF T Transform {}\nScript { field SFNode t USE T field MFNode all [ USE T ] }");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* sc = r.scene->roots()[1];
  EXPECT_EQ(std::get<Node*>(*sc->get("t")), r.scene->roots()[0]);
  EXPECT_EQ(std::get<std::vector<Node*>>(*sc->get("all"))[0], r.scene->roots()[0]);
}

TEST(Script, ExposedFieldIsNotVrml97) {
  auto r = parse("Script { exposedField SFFloat x 1 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::ScriptInterface);
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 10u);
  EXPECT_EQ(d.message,
            "bad Script interface declaration: exposedField is not allowed in a VRML97 Script");
  // Read anyway.
  const Node* sc = r.scene->roots()[0];
  ASSERT_NE(member(sc, "x"), nullptr);
  EXPECT_EQ(member(sc, "x")->access, AccessType::ExposedField);
  EXPECT_EQ(*sc->get("x"), Value(1.0f));
}

TEST(Script, DuplicateDeclaration) {
  auto r = parse("Script { field SFFloat x 1\n eventIn SFFloat x\n field SFInt32 y 2 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::DuplicateInterfaceField);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 2u);
  EXPECT_EQ(d.message,
            "interface member declared twice: x (declared again with another access, type or "
            "binding)");
  EXPECT_EQ(d.severity, Severity::Error);
  const Node* sc = r.scene->roots()[0];
  EXPECT_EQ(member(sc, "x")->access, AccessType::Field);
  EXPECT_EQ(*sc->get("y"), Value(std::int32_t{2}));
}

// Real files repeat a declaration word for word (scripts pasted together); that changes nothing,
// so it is a warning and the world loads, where it used to be an error that refused it.
TEST(Script, IdenticalRepeatedDeclarationIsAWarning) {
  auto r = parse(
      "Script {\n"
      "  eventIn SFTime touched\n"
      "  field SFVec3f where 1 2 3\n"
      "  eventIn SFTime touched\n"
      "  field SFVec3f where 1 2 3\n"
      "  eventOut SFBool done\n"
      "}");
  std::vector<std::string> got;
  for (const auto& d : r.diagnostics) got.push_back(format(d));
  const std::vector<std::string> want = {
      "test.wrl:5:3: warning: interface member declared twice: touched (declared again "
      "identically; the repeat is ignored)",
      "test.wrl:6:3: warning: interface member declared twice: where (declared again "
      "identically; the repeat is ignored)",
  };
  EXPECT_EQ(got, want);
  EXPECT_TRUE(r.ok());
  const Node* sc = r.scene->roots()[0];
  EXPECT_EQ(sc->type->fields.size(), builtin_node_type("Script")->fields.size() + 3);
  EXPECT_EQ(*sc->get("where"), Value(Vec3f{1, 2, 3}));
  ASSERT_NE(member(sc, "done"), nullptr);
}

TEST(Script, RepeatWithAnotherValueIsStillAnError) {
  auto r = parse("Script { field SFFloat x 1\n field SFFloat x 2 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.message,
            "interface member declared twice: x (declared again with another type or value)");
  EXPECT_EQ(*r.scene->roots()[0]->get("x"), Value(1.0f));
}

TEST(Script, DeclarationThatRepeatsAFixedMember) {
  auto r = parse("Script { field MFString url [] }");
  EXPECT_EQ(only(r).code, ErrorCode::DuplicateInterfaceField);
}

TEST(Script, BadFieldValueRecovers) {
  auto r = parse("Script { field SFVec3f v 1 2\n field SFBool b TRUE }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::BadFieldValue);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 2u);
  EXPECT_EQ(d.message, "bad value for field: v (expected 3 numbers)");
  const Node* sc = r.scene->roots()[0];
  ASSERT_NE(member(sc, "v"), nullptr);
  EXPECT_EQ(*sc->get("v"), Value(Vec3f{}));
  EXPECT_EQ(*sc->get("b"), Value(true));
}

TEST(Script, UnknownFieldType) {
  auto r = parse("Script { field SFVec4f v 1 2 3 4 field SFBool b TRUE }");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExpectedToken);
  EXPECT_EQ(r.diagnostics[0].message, "expected: a field type, not 'SFVec4f'");
  const Node* sc = r.scene->roots()[0];
  EXPECT_EQ(member(sc, "v"), nullptr);
  EXPECT_EQ(*sc->get("b"), Value(true));
}

TEST(Script, KeywordAsMemberName) {
  auto r = parse("Script { eventIn SFBool TRUE }");
  EXPECT_EQ(only(r).code, ErrorCode::ReservedKeyword);
}

TEST(Script, DeclarationsOnlyInScripts) {
  auto r = parse("Group { field SFFloat x 1 }");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnknownField);
  EXPECT_EQ(r.diagnostics[0].message, "unknown field: field in Group");
}

TEST(Script, UndeclaredMemberIsUnknown) {
  auto r = parse("Script { field SFFloat x 1 y 2 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UnknownField);
  EXPECT_EQ(d.message, "unknown field: y in Script");
}

TEST(Script, IsInsideAProto) {
  auto r = parse(
      "PROTO Blinker [ field SFFloat rate 2 eventIn SFBool enable eventOut SFBool on\n"
      "                exposedField MFString code \"javascript: x\" ] {\n"
      "  Script {\n"
      "    url IS code\n"
      "    field SFFloat period IS rate\n"
      "    eventIn SFBool set_enabled IS enable\n"
      "    eventOut SFBool state IS on\n"
      "  }\n"
      "}\n"
      "Blinker { rate 0.5 }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  const Node* sc = p->first_node();
  ASSERT_NE(sc, nullptr);
  EXPECT_EQ(sc->type->kind, NodeKind::Script);
  EXPECT_EQ(p->type.categories, category::kChildren);
  ASSERT_EQ(sc->is.size(), 4u);
  auto name_of = [&](const IsBinding& b) { return sc->type->fields[b.field].name; };
  auto proto_name_of = [&](const IsBinding& b) { return p->type.fields[b.proto_field].name; };
  EXPECT_EQ(name_of(sc->is[0]), "url");
  EXPECT_EQ(proto_name_of(sc->is[0]), "code");
  EXPECT_EQ(name_of(sc->is[1]), "period");
  EXPECT_EQ(proto_name_of(sc->is[1]), "rate");
  EXPECT_EQ(name_of(sc->is[2]), "set_enabled");
  EXPECT_EQ(proto_name_of(sc->is[2]), "enable");
  EXPECT_EQ(name_of(sc->is[3]), "state");
  EXPECT_EQ(proto_name_of(sc->is[3]), "on");
  // An IS'd Script field has no value of its own.
  EXPECT_EQ(sc->explicit_field(sc->type->find_exact("period")), nullptr);
  EXPECT_EQ(*r.scene->roots()[0]->get("rate"), Value(0.5f));
}

TEST(Script, IsAccessAndTypeRulesApply) {
  auto r = parse(
      "PROTO P [ eventIn SFBool e field SFFloat f 1 ] {\n"
      "  Script { field SFBool x IS e\n"
      "           field SFInt32 y IS f }\n"
      "}\n");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::IsAccessMismatch);
  EXPECT_EQ(r.diagnostics[0].line, 3u);
  EXPECT_EQ(r.diagnostics[0].column, 12u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::IsTypeMismatch);
  EXPECT_EQ(r.diagnostics[1].line, 4u);
}

TEST(Script, IsOutsideAProto) {
  auto r = parse("Script { field SFFloat x IS y }");
  EXPECT_EQ(only(r).code, ErrorCode::IsOutsideProto);
}

}  // namespace
}  // namespace hanim::vrml
