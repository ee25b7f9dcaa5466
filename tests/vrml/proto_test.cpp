// PROTO and EXTERNPROTO (clause 4.8 and 4.9): interfaces, IS, scopes, the first node's type.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "hanim/vrml/instance.hpp"
#include "hanim/vrml/node_table.hpp"
#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

using namespace category;

// A resolver over in-memory files; records what it was asked for.
struct MapResolver {
  std::map<std::string, std::string> files;
  std::vector<std::string>* asked = nullptr;
  ResolveResult operator()(std::string_view url, std::string_view) const {
    if (asked) asked->push_back(std::string(url));
    ResolveResult r;
    auto it = files.find(std::string(split_fragment(url).first));
    if (it == files.end()) {
      r.error = ErrorCode::FileNotFound;
      r.detail = std::string(url);
      return r;
    }
    r.stream = make_owned_stream(it->second);
    r.url = "mem:" + it->first;
    return r;
  }
};

// ---- declaration and instances ----

TEST(Proto, DeclarationInterfaceAndInstance) {
  auto r = parse(
      "PROTO Ball [\n"
      "  field SFFloat radius 2\n"
      "  exposedField SFVec3f where 1 2 3\n"
      "  eventIn SFBool go\n"
      "  eventOut SFTime done\n"
      "] {\n"
      "  Transform { translation IS where children Shape { geometry Sphere { radius IS radius } } "
      "}\n"
      "}\n"
      "Ball { radius 5 }\n"
      "Ball {}\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  auto protos = r.scene->protos();
  ASSERT_EQ(protos.size(), 1u);
  const ProtoDecl* p = protos[0];
  EXPECT_FALSE(p->is_extern());
  EXPECT_EQ(p->type.name, "Ball");
  EXPECT_EQ(p->type.kind, NodeKind::Proto);
  EXPECT_EQ(p->type.proto, p);
  EXPECT_EQ(p->line, 2u);
  EXPECT_EQ(p->column, 1u);
  ASSERT_EQ(p->type.fields.size(), 4u);
  EXPECT_EQ(p->type.fields[0].name, "radius");
  EXPECT_EQ(p->type.fields[0].access, AccessType::Field);
  EXPECT_EQ(p->type.fields[0].type, FieldType::SFFloat);
  EXPECT_EQ(p->type.fields[0].default_value, Value(2.0f));
  EXPECT_EQ(p->type.fields[1].access, AccessType::ExposedField);
  EXPECT_EQ(p->type.fields[1].default_value, Value(Vec3f{1, 2, 3}));
  EXPECT_EQ(p->type.fields[2].access, AccessType::EventIn);
  EXPECT_EQ(p->type.fields[2].type, FieldType::SFBool);
  EXPECT_EQ(p->type.fields[3].access, AccessType::EventOut);
  EXPECT_EQ(p->type.fields[3].type, FieldType::SFTime);
  EXPECT_EQ(p->type.categories, kChildren);  // a Transform
  const Node* first = p->first_node();
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->type->name, "Transform");
  ASSERT_EQ(first->is.size(), 1u);
  EXPECT_EQ(first->type->fields[first->is[0].field].name, "translation");
  EXPECT_EQ(first->is[0].proto_field, 1u);

  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[0]->type, &p->type);
  EXPECT_EQ(*roots[0]->get("radius"), Value(5.0f));
  EXPECT_EQ(*roots[0]->get("where"), Value(Vec3f{1, 2, 3}));
  EXPECT_EQ(*roots[1]->get("radius"), Value(2.0f));
  EXPECT_EQ(roots[1]->get("go"), nullptr);
  // Body nodes are not reachable from the scene's roots.
  EXPECT_EQ(r.scene->reachable_nodes().size(), 2u);
}

TEST(Proto, StatementsKeepFileOrder) {
  auto r = parse("Group {}\nPROTO P [] { Group {} }\nP {}\nROUTE T.a TO T.b\n");
  ASSERT_EQ(r.scene->statements.size(), 3u);  // the bad ROUTE makes none
  EXPECT_EQ(r.scene->statements[0].kind, Statement::Kind::Node);
  EXPECT_EQ(r.scene->statements[1].kind, Statement::Kind::Proto);
  EXPECT_EQ(r.scene->statements[2].kind, Statement::Kind::Node);
  EXPECT_EQ(r.scene->statements[2].node->type, &r.scene->statements[1].proto->type);
}

TEST(Proto, UnknownFieldOfAnInstance) {
  auto r = parse("PROTO P [ field SFFloat a 1 ] { Group {} }\nP { a 2 b 3 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UnknownField);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 9u);
  EXPECT_EQ(d.message, "unknown field: b in P");
  EXPECT_EQ(*r.scene->roots()[0]->get("a"), Value(2.0f));
}

TEST(Proto, EventsOfAnInstanceCannotBeSet) {
  auto r = parse("PROTO P [ eventIn SFFloat in ] { Group {} }\nP { in 2 }");
  EXPECT_EQ(only(r).code, ErrorCode::FieldNotSettable);
}

TEST(Proto, BadValueForAnInstanceField) {
  auto r = parse(
      "PROTO P [ field SFVec3f v 0 0 0 field SFBool b FALSE ] { Group {} }\nP { v 1 2 b TRUE }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::BadFieldValue);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 11u);  // at "b", where the third number was expected
  EXPECT_EQ(*r.scene->roots()[0]->get("b"), Value(true));
}

TEST(Proto, NodeFieldsOfProtosAcceptAnyNode) {
  auto r = parse(
      "PROTO P [ field SFNode n NULL field MFNode m [] ] { Group {} }\n"
      "P { n Material {} m [ Box {} Coordinate {} Group {} ] }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* p = r.scene->roots()[0];
  EXPECT_EQ(std::get<Node*>(*p->get("n"))->type->name, "Material");
  EXPECT_EQ(std::get<std::vector<Node*>>(*p->get("m")).size(), 3u);
}

TEST(Proto, InterfaceDefaultsOfEveryType) {
  auto r = parse(
      "PROTO All [\n"
      " field SFBool b TRUE field SFColor c 1 0 0 field SFFloat f 1.5 field SFImage i 1 1 1 0xFF\n"
      " field SFInt32 n -3 field SFNode node Group {} field SFRotation r 0 1 0 1\n"
      " field SFString s \"x\" field SFTime t 2 field SFVec2f v2 1 2 field SFVec3f v3 1 2 3\n"
      " field MFColor mc [1 0 0] field MFFloat mf [1 2] field MFInt32 mi [1 2 3]\n"
      " field MFNode mn [Group {} Group {}] field MFRotation mr [] field MFString ms [\"a\" "
      "\"b\"]\n"
      " field MFTime mt 1 field MFVec2f mv2 [] field MFVec3f mv3 [0 0 0]\n"
      "] { Group {} }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const NodeType& t = r.scene->protos()[0]->type;
  ASSERT_EQ(t.fields.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(t.fields[i].type, static_cast<FieldType>(i)) << i;
  EXPECT_EQ(t.fields[3].default_value, Value(Image{1, 1, 1, {0xFF}}));
  EXPECT_EQ(t.fields[4].default_value, Value(std::int32_t{-3}));
  const Node* g = std::get<Node*>(t.fields[5].default_value);
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->type->name, "Group");
  EXPECT_EQ(std::get<std::vector<Node*>>(t.fields[14].default_value).size(), 2u);
  EXPECT_EQ(t.fields[16].default_value, Value(std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(t.fields[17].default_value, Value(std::vector<double>{1}));
}

TEST(Proto, EventsHaveNoDefaultValueInTheInterface) {
  // "eventIn SFFloat x" then the next declaration: no value is read for an event.
  auto r = parse("PROTO P [ eventIn SFFloat x eventOut SFFloat y field SFFloat z 3 ] { Group {} }");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const NodeType& t = r.scene->protos()[0]->type;
  ASSERT_EQ(t.fields.size(), 3u);
  EXPECT_EQ(t.fields[2].default_value, Value(3.0f));
}

TEST(Proto, BadInterfaceDeclarations) {
  auto r = parse("PROTO P [ field SFVec4f v 1 2 3 4 ] { Group {} }");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExpectedToken);
  EXPECT_EQ(r.diagnostics[0].message, "expected: a field type, not 'SFVec4f'");
  auto r2 = parse("PROTO P [ blah SFFloat v 1 ] { Group {} }");
  ASSERT_GE(r2.diagnostics.size(), 1u);
  EXPECT_EQ(r2.diagnostics[0].code, ErrorCode::ExpectedToken);
  EXPECT_EQ(r2.diagnostics[0].message,
            "expected: field, exposedField, eventIn or eventOut in the interface of P");
}

TEST(Proto, DuplicateInterfaceField) {
  auto r = parse("PROTO P [ field SFFloat a 1\n field SFInt32 a 2 ] { Group {} }\nP { a 5.5 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::DuplicateInterfaceField);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 2u);
  EXPECT_EQ(d.message, "interface member declared twice: a");
  // The first declaration is kept.
  const NodeType& t = r.scene->protos()[0]->type;
  ASSERT_EQ(t.fields.size(), 1u);
  EXPECT_EQ(t.fields[0].type, FieldType::SFFloat);
}

// exposedField zzz is also set_zzz and zzz_changed (clause 4.7): declaring either beside it, in
// either order, names one event twice.
TEST(Proto, ExposedFieldImplicitEventDeclaredAgain) {
  auto r = parse("PROTO P [ eventIn SFBool set_a\n exposedField MFNode a [] ] { Group {} }\nP {}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::DuplicateInterfaceField);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 2u);
  EXPECT_EQ(d.message,
            "interface member declared twice: set_a (the implicit event of exposedField a)");
  ASSERT_EQ(r.scene->protos()[0]->type.fields.size(), 1u);  // the first one is kept

  auto r2 =
      parse("PROTO P [ exposedField SFVec3f b 0 0 0\n eventOut SFColor b_changed ] { Group {} }");
  const Diagnostic& d2 = only(r2);
  EXPECT_EQ(d2.code, ErrorCode::DuplicateInterfaceField);
  EXPECT_EQ(d2.message,
            "interface member declared twice: b_changed (the implicit event of exposedField b)");

  auto r3 = parse("EXTERNPROTO E [ exposedField SFFloat c\n eventIn SFFloat set_c ] \"e.wrl\"");
  bool clash = false;
  for (const Diagnostic& x : r3.diagnostics) clash |= x.code == ErrorCode::DuplicateInterfaceField;
  EXPECT_TRUE(clash);

  // In a Script, between declared members (exposedField is a warning in VRML97, still named);
  // a Script's own url is not looked at: an eventOut url_changed is the Script's own member.
  auto r4 = parse("Script { exposedField SFFloat e 0 eventIn SFFloat set_e }");
  bool script_clash = false;
  for (const Diagnostic& x : r4.diagnostics)
    script_clash |= x.code == ErrorCode::DuplicateInterfaceField && x.severity == Severity::Error;
  EXPECT_TRUE(script_clash);
  EXPECT_TRUE(parse("Script { eventOut MFString url_changed eventIn MFString set_url }")
                  .diagnostics.empty());

  // Names that only look alike are separate members.
  auto ok = parse(
      "PROTO Q [ exposedField SFFloat d 1 eventIn SFFloat set_e "
      "eventOut SFFloat d_changed_x field SFFloat set_d2 0 ] { Group {} }\nQ {}");
  EXPECT_TRUE(ok.diagnostics.empty());
}

TEST(Proto, DuplicateProtoWarnsAndTheLaterOneWins) {
  auto r = parse("PROTO A [] { Group {} }\nPROTO A [] { Transform {} }\nA {}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::DuplicateProto);
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 1u);
  auto protos = r.scene->protos();
  ASSERT_EQ(protos.size(), 2u);
  EXPECT_EQ(r.scene->roots()[0]->type, &protos[1]->type);
}

TEST(Proto, ProtoNameCanShadowABuiltin) {
  auto r = parse("PROTO Box [ field SFFloat w 1 ] { Transform {} }\nBox { w 2 }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* n = r.scene->roots()[0];
  EXPECT_EQ(n->type->kind, NodeKind::Proto);
  EXPECT_EQ(*n->get("w"), Value(2.0f));
}

TEST(Proto, EmptyBodyIsAnError) {
  auto r = parse("PROTO P [] { }\nP {}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::EmptyProtoBody);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "PROTO body has no node: P");
  EXPECT_EQ(r.scene->protos()[0]->first_node(), nullptr);
}

TEST(Proto, BodyWithOnlyAProtoIsEmpty) {
  auto r = parse("PROTO P [] { PROTO Q [] { Group {} } }");
  EXPECT_EQ(only(r).code, ErrorCode::EmptyProtoBody);
}

TEST(Proto, UnclosedBody) {
  auto r = parse("PROTO P [] { Group {}");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnexpectedEndOfFile);
  EXPECT_EQ(r.diagnostics[0].message, "unexpected end of file: '}' to close the PROTO body");
}

TEST(Proto, UnclosedInterface) {
  auto r = parse("PROTO P [ field SFFloat a 1 ");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnexpectedEndOfFile);
  EXPECT_EQ(r.diagnostics[0].message, "unexpected end of file: ']' to close the interface of P");
}

// ---- the first node defines the type (4.8.1) ----

TEST(ProtoType, MaterialProtoIsAcceptedAsAMaterial) {
  auto r = parse(
      "PROTO Shiny [ exposedField SFColor c 1 1 0 ] {\n"
      "  Material { diffuseColor IS c shininess 0.9 }\n"
      "  Group {}\n"
      "}\n"
      "Shape { appearance Appearance { material Shiny { c 0 1 0 } } geometry Box {} }\n");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  EXPECT_EQ(p->type.categories, kMaterial);
  EXPECT_EQ(p->first_node()->type->name, "Material");
  ASSERT_EQ(p->body.size(), 2u);
}

TEST(ProtoType, MaterialProtoIsNotAChild) {
  auto r = parse("PROTO M [] { Material {} }\nGroup { children M {} }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::NodeTypeMismatch);
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 18u);
  EXPECT_EQ(d.message, "node not allowed in this field: M in children");
}

TEST(ProtoType, GeometryProtoInShape) {
  auto r = parse(
      "PROTO G [] { IndexedFaceSet {} }\nPROTO C [] { Transform {} }\n"
      "Shape { geometry G {} }\nShape { geometry C {} }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::NodeTypeMismatch);
  EXPECT_EQ(d.line, 5u);
  EXPECT_EQ(d.message, "node not allowed in this field: C in geometry");
}

TEST(ProtoType, ProtoWhoseFirstNodeIsAProtoInstance) {
  auto r = parse(
      "PROTO M [] { Material {} }\nPROTO N [] { M {} }\n"
      "Shape { appearance Appearance { material N {} } }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->protos()[1]->type.categories, kMaterial);
}

TEST(ProtoType, BodyMayHoldAnyNodeAndRoutes) {
  auto r = parse(
      "PROTO P [] {\n"
      "  DEF C Coordinate { point [ 0 0 0 ] }\n"
      "  DEF I CoordinateInterpolator { key [ 0 1 ] }\n"
      "  ROUTE I.value_changed TO C.set_point\n"
      "}\n"
      "Shape { geometry IndexedFaceSet { coord P {} } }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  EXPECT_EQ(p->type.categories, kCoordinate);
  ASSERT_EQ(p->routes.size(), 1u);
  EXPECT_TRUE(r.scene->routes.empty());
  ASSERT_EQ(p->body.size(), 3u);
  EXPECT_EQ(p->body[2].kind, Statement::Kind::Route);
  EXPECT_EQ(p->routes[0].from, p->body[1].node);
  EXPECT_EQ(p->routes[0].to, p->body[0].node);
}

// ---- nesting and scopes (4.8.2, 4.6.3) ----

TEST(ProtoScope, NestedProtoIsLocalToTheBody) {
  auto r = parse(
      "PROTO Outer [ field SFFloat s 1 ] {\n"
      "  PROTO Inner [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS r } } }\n"
      "  Transform { children Inner { r 3 } }\n"
      "}\n"
      "Outer {}\n"
      "Inner {}\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(d.line, 7u);
  EXPECT_EQ(d.column, 1u);
  const ProtoDecl* outer = r.scene->protos()[0];
  ASSERT_EQ(outer->body.size(), 2u);
  EXPECT_EQ(outer->body[0].kind, Statement::Kind::Proto);
  const ProtoDecl* inner = outer->body[0].proto;
  EXPECT_EQ(inner->type.name, "Inner");
  EXPECT_EQ(inner->first_node()->type->name, "Shape");
  const Node* t = outer->first_node();
  const Node* inst = std::get<std::vector<Node*>>(*t->get("children"))[0];
  EXPECT_EQ(inst->type, &inner->type);
  EXPECT_EQ(*inst->get("r"), Value(3.0f));
  EXPECT_EQ(r.scene->protos().size(), 1u);
}

TEST(ProtoScope, IsInsideANestedBodyRefersToTheInnerProto) {
  auto r = parse(
      "PROTO Outer [ field SFFloat s 1 ] {\n"
      "  PROTO Inner [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS s } } }\n"
      "  Group {}\n"
      "}\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsUnknownField);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.message, "IS names a member the PROTO does not declare: s");
}

TEST(ProtoScope, BodiesSeeEarlierOuterProtos) {
  auto r = parse("PROTO A [] { Group {} }\nPROTO B [] { Transform { children A {} } }\nB {}");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const Node* t = r.scene->protos()[1]->first_node();
  const Node* a = std::get<std::vector<Node*>>(*t->get("children"))[0];
  EXPECT_EQ(a->type, &r.scene->protos()[0]->type);
}

TEST(ProtoScope, OuterDefIsNotVisibleInsideABody) {
  auto r = parse("DEF G Group {}\nPROTO P [] { Transform { children USE G } }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UndefinedUse);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 35u);
}

TEST(ProtoScope, BodyDefIsNotVisibleOutside) {
  auto r = parse("PROTO P [] { DEF In Group {} }\nGroup { children USE In }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UndefinedUse);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 18u);
}

TEST(ProtoScope, SameNameInBodyAndFileAreDifferentNodes) {
  auto r = parse(
      "DEF N Transform {}\nPROTO P [] { DEF N Group {} Group { children USE N } }\n"
      "Group { children USE N }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  const Node* body_n = p->body[0].node;
  EXPECT_EQ(std::get<std::vector<Node*>>(*p->body[1].node->get("children"))[0], body_n);
  const Node* file_n = r.scene->roots()[0];
  EXPECT_EQ(std::get<std::vector<Node*>>(*r.scene->roots()[1]->get("children"))[0], file_n);
  EXPECT_NE(body_n, file_n);
}

TEST(ProtoScope, EachInterfaceDefaultHasItsOwnScope) {
  auto r = parse("PROTO P [ field SFNode a DEF X Group {}\n field SFNode b USE X ] { Group {} }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UndefinedUse);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 17u);
}

TEST(ProtoScope, DefaultDefIsNotVisibleInTheBodyNorOutside) {
  auto r = parse(
      "PROTO P [ field SFNode a DEF X Group {} ] { Transform { children USE X } }\n"
      "Group { children USE X }");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UndefinedUse);
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UndefinedUse);
  EXPECT_EQ(r.diagnostics[1].line, 3u);
}

TEST(ProtoScope, DefaultMayUseAnEarlierFileName) {
  auto r = parse("DEF G Group {}\nPROTO P [ field SFNode a USE G ] { Group {} }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(std::get<Node*>(r.scene->protos()[0]->type.fields[0].default_value),
            r.scene->roots()[0]);
}

TEST(ProtoScope, DefInsideADefaultUsedWithinThatDefault) {
  auto r =
      parse("PROTO P [ field MFNode a [ DEF X Group {} Group { children USE X } ] ] { Group {} }");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const auto& list =
      std::get<std::vector<Node*>>(r.scene->protos()[0]->type.fields[0].default_value);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(std::get<std::vector<Node*>>(*list[1]->get("children"))[0], list[0]);
}

// ---- IS (4.8.3) ----

struct IsCase {
  const char* proto_access;  // declared in the PROTO interface
  const char* node_member;   // the member of a Transform in the body
  bool ok;
};

// Table 4.4: which PROTO member may be IS'd to which node member; Transform has
// exposedField translation, field bboxSize, eventIn addChildren, and the exposedField's aliases.
TEST(ProtoIs, AccessCompatibilityTable) {
  const IsCase cases[] = {
      {"exposedField", "translation", true},
      {"exposedField", "bboxCenter", false},
      {"exposedField", "set_translation", false},
      {"exposedField", "translation_changed", false},
      {"field", "translation", true},
      {"field", "bboxCenter", true},
      {"field", "set_translation", false},
      {"field", "translation_changed", false},
      {"eventIn", "translation", true},
      {"eventIn", "set_translation", true},
      {"eventIn", "bboxCenter", false},
      {"eventIn", "translation_changed", false},
      {"eventOut", "translation", true},
      {"eventOut", "translation_changed", true},
      {"eventOut", "bboxCenter", false},
      {"eventOut", "set_translation", false},
  };
  for (const IsCase& c : cases) {
    std::string decl = std::string(c.proto_access) + " SFVec3f m";
    if (std::string_view(c.proto_access) == "field" ||
        std::string_view(c.proto_access) == "exposedField")
      decl += " 0 0 0";
    std::string text = "PROTO P [ " + decl + " ] {\nTransform { " + c.node_member + " IS m } }";
    auto r = parse(text);
    if (c.ok) {
      EXPECT_TRUE(r.diagnostics.empty()) << text << "\n" << dump(r.diagnostics);
      const Node* t = r.scene->protos()[0]->first_node();
      ASSERT_EQ(t->is.size(), 1u) << text;
      EXPECT_EQ(t->is[0].proto_field, 0u);
      std::string member = c.node_member;
      if (member.starts_with("set_")) member = member.substr(4);
      if (member.ends_with("_changed")) member = member.substr(0, member.size() - 8);
      EXPECT_EQ(t->type->fields[t->is[0].field].name, member) << text;
    } else {
      ASSERT_EQ(r.diagnostics.size(), 1u) << text << "\n" << dump(r.diagnostics);
      const Diagnostic& d = r.diagnostics[0];
      EXPECT_EQ(d.code, ErrorCode::IsAccessMismatch) << text;
      EXPECT_EQ(d.line, 3u) << text;
      EXPECT_EQ(d.column, 13u) << text;
      EXPECT_TRUE(r.scene->protos()[0]->first_node()->is.empty()) << text;
    }
  }
}

TEST(ProtoIs, EventsOfTheNodeItself) {
  auto r = parse(
      "PROTO P [ eventIn MFNode add eventOut SFTime tick eventIn SFTime bad ] {\n"
      "  Group { addChildren IS add }\n"
      "  TimeSensor { cycleTime IS tick }\n"
      "  TimeSensor { cycleTime IS bad }\n"
      "}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsAccessMismatch);
  EXPECT_EQ(d.line, 5u);
  EXPECT_EQ(d.column, 16u);
  EXPECT_EQ(d.message,
            "IS connects members of incompatible access types: eventOut cycleTime IS eventIn bad");
}

TEST(ProtoIs, FieldIsEventInMessage) {
  auto r = parse("PROTO P [ field MFNode kids [] ] { Group { addChildren IS kids } }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsAccessMismatch);
  EXPECT_EQ(d.message,
            "IS connects members of incompatible access types: eventIn addChildren IS field kids");
}

TEST(ProtoIs, TypeMismatch) {
  auto r = parse("PROTO P [ field SFFloat size 1 ] { Shape { geometry Box { size IS size } } }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsTypeMismatch);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 59u);
  EXPECT_EQ(d.message, "IS connects members of different types: size (SFVec3f) IS size (SFFloat)");
}

TEST(ProtoIs, SfVersusMfIsAMismatch) {
  auto r = parse("PROTO P [ field MFNode c [] ] { Shape { geometry IS c } }");
  EXPECT_EQ(only(r).code, ErrorCode::IsTypeMismatch);
}

TEST(ProtoIs, UnknownProtoMember) {
  auto r = parse("PROTO P [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS rr } } }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsUnknownField);
  EXPECT_EQ(d.column, 59u);
  EXPECT_EQ(d.message, "IS names a member the PROTO does not declare: rr");
}

TEST(ProtoIs, AliasesOfTheProtoMemberAreNotDeclaredNames) {
  // IS names the PROTO's member as declared: "set_where" is not a declared name.
  auto r = parse(
      "PROTO P [ exposedField SFVec3f where 0 0 0 ] { Transform { set_translation IS set_where } "
      "}");
  EXPECT_EQ(only(r).code, ErrorCode::IsUnknownField);
}

TEST(ProtoIs, UnknownNodeMember) {
  auto r = parse("PROTO P [ field SFFloat r 1 ] { Shape { geometry Sphere { radiuss IS r } } }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UnknownField);
  EXPECT_EQ(d.message, "unknown field: radiuss in Sphere");
}

TEST(ProtoIs, OutsideAProto) {
  auto r = parse("Transform { translation IS t\n scale 2 2 2 }");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::IsOutsideProto);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 13u);
  EXPECT_EQ(d.message, "IS outside a PROTO body: translation");
  EXPECT_EQ(*r.scene->roots()[0]->get("scale"), Value(Vec3f{2, 2, 2}));
  EXPECT_TRUE(r.scene->roots()[0]->is.empty());
}

TEST(ProtoIs, InsideAnInterfaceDefaultIsOutsideAProtoBody) {
  auto r =
      parse("PROTO P [ field SFFloat r 1 field SFNode n Sphere { radius IS r } ] { Group {} }");
  EXPECT_EQ(only(r).code, ErrorCode::IsOutsideProto);
}

TEST(ProtoIs, NeedsAName) {
  auto r = parse("PROTO P [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS } } }");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExpectedToken);
  EXPECT_EQ(r.diagnostics[0].message, "expected: a PROTO member after IS");
}

TEST(ProtoIs, OneProtoMemberToManyNodeMembers) {
  auto r = parse(
      "PROTO P [ exposedField SFColor c 1 0 0 ] {\n"
      "  Shape { appearance Appearance { material Material { diffuseColor IS c emissiveColor IS c "
      "} } }\n"
      "  DirectionalLight { color IS c }\n"
      "}");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  const Node* light = p->body[1].node;
  ASSERT_EQ(light->is.size(), 1u);
  EXPECT_EQ(light->is[0].proto_field, 0u);
}

// ---- EXTERNPROTO (4.9) ----

TEST(ExternProto, UnresolvableUrlWarnsAndUsesTheDeclaredInterface) {
  auto r = parse(
      "EXTERNPROTO Ext [ field SFFloat r exposedField MFString names eventIn SFBool go ]\n"
      "  [ \"nowhere.wrl#Ext\" \"urn:web3d:media:Ext\" ]\n"
      "Ext { r 2.5 names [ \"a\" \"b\" ] }\n"
      "Ext { }\n"
      "Shape { geometry Ext {} appearance Appearance { material Ext {} } }\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::ExternProtoUnresolved);
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "EXTERNPROTO implementation not loaded; using its declared interface: Ext");
  EXPECT_TRUE(r.ok());
  const ProtoDecl* p = r.scene->protos()[0];
  EXPECT_TRUE(p->is_extern());
  EXPECT_EQ(p->type.kind, NodeKind::ExternProto);
  EXPECT_EQ(p->implementation, nullptr);
  EXPECT_EQ(p->first_node(), nullptr);
  EXPECT_EQ(p->urls, (std::vector<std::string>{"nowhere.wrl#Ext", "urn:web3d:media:Ext"}));
  EXPECT_EQ(p->type.categories, kAny);  // unknown: allowed anywhere
  ASSERT_EQ(p->type.fields.size(), 3u);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_EQ(roots[0]->type, &p->type);
  EXPECT_EQ(*roots[0]->get("r"), Value(2.5f));
  EXPECT_EQ(*roots[0]->get("names"), Value(std::vector<std::string>{"a", "b"}));
  // Without an implementation the defaults are the types' empty values.
  EXPECT_EQ(*roots[1]->get("r"), Value(0.0f));
}

TEST(ExternProto, InstanceFieldsFollowTheDeclaredTypes) {
  auto r = parse("EXTERNPROTO E [ field SFVec3f v ] \"nowhere.wrl\"\nE { v 1 2 w 3 }");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExternProtoUnresolved);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::BadFieldValue);
}

TEST(ExternProto, SingleUrlWithoutBrackets) {
  auto r = parse("EXTERNPROTO E [] \"nowhere.wrl\"");
  EXPECT_EQ(only(r).code, ErrorCode::ExternProtoUnresolved);
  EXPECT_EQ(r.scene->protos()[0]->urls, std::vector<std::string>{"nowhere.wrl"});
}

TEST(ExternProto, InterfaceHasNoDefaultValues) {
  // A value after a member is not part of an EXTERNPROTO interface.
  auto r = parse("EXTERNPROTO E [ field SFFloat r 1 ] \"x.wrl\"");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExpectedToken);
}

TEST(ExternProto, ResolvedThroughAResolverWithFragment) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\n"
      "PROTO First [ field SFFloat a 1 ] { Group {} }\n"
      "PROTO Red [ exposedField SFFloat shine 0.5 field SFColor tint 1 0 0 eventOut SFBool x ] {\n"
      "  Material { diffuseColor IS tint shininess IS shine }\n"
      "}\n";
  std::vector<std::string> asked;
  files.asked = &asked;
  ParseOptions options;
  options.resolver = files;
  auto r = parse(
      "EXTERNPROTO Red [ field SFColor tint exposedField SFFloat shine ] \"lib.wrl#Red\"\n"
      "Shape { appearance Appearance { material Red { tint 0 0 1 } } }\n",
      options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  // The resolver is asked for the file; the fragment picks the PROTO in it.
  EXPECT_EQ(asked, std::vector<std::string>{"lib.wrl"});
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  EXPECT_EQ(p->implementation->type.name, "Red");
  EXPECT_EQ(p->type.categories, kMaterial);
  ASSERT_NE(p->first_node(), nullptr);
  EXPECT_EQ(p->first_node()->type->name, "Material");
  // The implementation's defaults are taken over.
  EXPECT_EQ(p->type.fields[1].default_value, Value(0.5f));
  EXPECT_EQ(p->type.fields[0].default_value, Value(Color{1, 0, 0}));
  // The loaded file is a subscene of the world.
  ASSERT_EQ(r.scene->subscenes().size(), 1u);
  EXPECT_EQ(r.scene->subscenes()[0]->url, "mem:lib.wrl");
  EXPECT_EQ(p->implementation, r.scene->subscenes()[0]->protos()[1]);
}

TEST(ExternProto, WithoutFragmentTheFirstProtoIsUsed) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\nPROTO First [ field SFFloat a 1 ] { Group {} }\n"
      "PROTO Second [] { Material {} }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse("EXTERNPROTO Whatever [ field SFFloat a ] \"lib.wrl\"\nWhatever {}", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  EXPECT_EQ(p->implementation->type.name, "First");
  EXPECT_EQ(*r.scene->roots()[0]->get("a"), Value(1.0f));
}

TEST(ExternProto, LaterUrlsAreTriedInOrder) {
  MapResolver files;
  files.files["two.wrl"] = "#VRML V2.0 utf8\nPROTO P [] { Group {} }\n";
  std::vector<std::string> asked;
  files.asked = &asked;
  ParseOptions options;
  options.resolver = files;
  auto r =
      parse("EXTERNPROTO P [] [ \"urn:x\" \"one.wrl#P\" \"two.wrl#P\" \"three.wrl#P\" ]", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(asked, (std::vector<std::string>{"one.wrl", "two.wrl"}));  // urn: skipped
  EXPECT_NE(r.scene->protos()[0]->implementation, nullptr);
}

TEST(ExternProto, FragmentNotInTheFileIsUnresolved) {
  MapResolver files;
  files.files["lib.wrl"] = "#VRML V2.0 utf8\nPROTO P [] { Group {} }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse("EXTERNPROTO Q [] \"lib.wrl#Q\"", options);
  EXPECT_EQ(only(r).code, ErrorCode::ExternProtoUnresolved);
}

TEST(ExternProto, SameFileLoadedOnceForManyExternProtos) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\nPROTO A [] { Group {} }\nPROTO B [] { Transform {} }\n";
  std::vector<std::string> asked;
  files.asked = &asked;
  ParseOptions options;
  options.resolver = files;
  auto r =
      parse("EXTERNPROTO A [] \"lib.wrl#A\"\nEXTERNPROTO B [] \"lib.wrl#B\"\nA {} B {}", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->subscenes().size(), 1u);
  EXPECT_EQ(r.scene->protos()[0]->implementation->type.name, "A");
  EXPECT_EQ(r.scene->protos()[1]->implementation->type.name, "B");
}

// Clause 4.9.2: a declared member the implementation lacks, by name, type or access, is an error
// of that member: a warning at the member's own line and column, the member left unconnected,
// and the EXTERNPROTO still resolved with its other members connected.

// r's only diagnostic is an externproto-mismatch warning at (line, column) about `detail`.
void expect_member_warning(const ParseResult& r, std::uint32_t line, std::uint32_t column,
                           const std::string& detail) {
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::ExternProtoMismatch);
  EXPECT_EQ(d.severity, Severity::Warning);
  EXPECT_EQ(d.line, line);
  EXPECT_EQ(d.column, column);
  EXPECT_EQ(d.message, "EXTERNPROTO interface does not match its implementation: " + detail);
}

TEST(ExternProto, MismatchedTypeIsAWarningAtTheMemberAndTheRestResolves) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 field SFFloat s 2 ] { Group {} }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse(
      "EXTERNPROTO P [ field SFFloat s\n"
      "                field SFVec3f r ] \"lib.wrl#P\"\n"
      "P { r 1 2 3 }\n",
      options);
  // The member's line and column, after the header line.
  expect_member_warning(r, 3, 17, "P.r (P has field SFFloat r; left unconnected)");
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  EXPECT_EQ(p->type.fields[0].default_value, Value(2.0f));  // s: the implementation's default
  EXPECT_EQ(p->type.fields[1].default_value, Value(Vec3f{0, 0, 0}));  // r: its type's empty value
  // The instance keeps the declared type for r (its value parses as an SFVec3f) ...
  const Node* inst = r.scene->roots()[0];
  EXPECT_EQ(*inst->get("r"), Value(Vec3f{1, 2, 3}));
  // ... and r is not connected to the implementation's SFFloat r; s is.
  const InstanceFrame frame{inst, p->implementation, nullptr};
  EXPECT_EQ(instance_field(frame, 0), -1);
  EXPECT_EQ(instance_field(frame, 1), 0);
}

TEST(ExternProto, MismatchedAccessIsLeftUnconnected) {
  MapResolver files;
  files.files["lib.wrl"] = "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 ] { Group {} }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse("EXTERNPROTO P [ exposedField SFFloat r ] \"lib.wrl#P\"\nP {}", options);
  expect_member_warning(r, 2, 17, "P.r (P has field SFFloat r; left unconnected)");
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  const InstanceFrame frame{r.scene->roots()[0], p->implementation, nullptr};
  EXPECT_EQ(instance_field(frame, 0), -1);
}

// externproto.wrl of xj3d's parsetest (corpus/others): `marking` is declared and given a value,
// and the PROTO it names has no such member.
TEST(ExternProto, MemberMissingFromTheImplementationKeepsTheInstance) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\n"
      "PROTO myproto [ eventIn SFFloat in field SFColor color 0 1 0 eventOut SFInt32 out ]\n"
      "{ Shape { appearance Appearance { material Material { diffuseColor IS color\n"
      "                                                       transparency IS in } }\n"
      "          geometry Box {} } }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse(
      "EXTERNPROTO EXP [\n"
      "\teventIn SFFloat in\n"
      "\tfield SFColor color\n"
      "\tfield SFString marking\n"
      "\teventOut SFInt32 out\n"
      "] \"lib.wrl#myproto\"\n"
      "DEF TESTER EXP { marking \"test\" color 1 0 0 }\n"
      "DEF TIMER TimeSensor {}\n"
      "ROUTE TIMER.fraction_changed TO TESTER.in\n",
      options);
  expect_member_warning(r, 5, 2, "EXP.marking (myproto has no such member; left unconnected)");
  EXPECT_FALSE(has_errors(r.diagnostics));
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  EXPECT_EQ(p->implementation->type.name, "myproto");
  ASSERT_NE(p->first_node(), nullptr);
  EXPECT_EQ(p->first_node()->type->name, "Shape");
  EXPECT_EQ(p->type.categories, kChildren);
  // The instance is made, with the declared member's value; the matching members connect.
  const Node* inst = r.scene->roots()[0];
  EXPECT_EQ(*inst->get("marking"), Value(std::string("test")));
  const InstanceFrame frame{inst, p->implementation, nullptr};
  EXPECT_EQ(instance_field(frame, 0), 0);  // in
  EXPECT_EQ(instance_field(frame, 1), 1);  // color
  EXPECT_EQ(instance_field(frame, 2), 3);  // out
  const Node* material =
      std::get<Node*>(*std::get<Node*>(*p->first_node()->get("appearance"))->get("material"));
  const FieldView color = field_view(material, "diffuseColor", &frame);
  ASSERT_NE(color.value, nullptr);
  EXPECT_EQ(*color.value, Value(Color{1, 0, 0}));
  // The ROUTE into the instance's eventIn is kept.
  ASSERT_EQ(r.scene->routes.size(), 1u);
}

TEST(ExternProto, SubsetOfTheImplementationIsFine) {
  MapResolver files;
  files.files["lib.wrl"] =
      "#VRML V2.0 utf8\nPROTO P [ field SFFloat r 1 field SFFloat s 2 ] { Group {} }\n";
  ParseOptions options;
  options.resolver = files;
  auto r = parse("EXTERNPROTO P [ field SFFloat s ] \"lib.wrl#P\"\nP {}", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(*r.scene->roots()[0]->get("s"), Value(2.0f));
}

TEST(ExternProto, NotLoadedWhenDisabled) {
  MapResolver files;
  files.files["lib.wrl"] = "#VRML V2.0 utf8\nPROTO P [] { Group {} }\n";
  std::vector<std::string> asked;
  files.asked = &asked;
  ParseOptions options;
  options.resolver = files;
  options.load_externprotos = false;
  auto r = parse("EXTERNPROTO P [] \"lib.wrl#P\"", options);
  EXPECT_EQ(only(r).code, ErrorCode::ExternProtoUnresolved);
  EXPECT_TRUE(asked.empty());
}

TEST(ExternProto, NetworkUrlWithDefaultResolverIsUnresolved) {
  auto r = parse("EXTERNPROTO P [] \"http://example.com/lib.wrl#P\"");
  EXPECT_EQ(only(r).code, ErrorCode::ExternProtoUnresolved);
}

TEST(ExternProto, ResolvedFromALocalFileWithFragment) {
  auto r = parse_file(HANIM_TEST_DATA "/vrml/good/externproto-fragment.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  auto protos = r.scene->protos();
  ASSERT_EQ(protos.size(), 2u);
  ASSERT_NE(protos[0]->implementation, nullptr);
  EXPECT_EQ(protos[0]->implementation->type.name, "Ball");
  EXPECT_EQ(protos[0]->type.categories, kChildren);
  ASSERT_NE(protos[1]->implementation, nullptr);
  EXPECT_EQ(protos[1]->implementation->type.name, "Red");
  EXPECT_EQ(protos[1]->type.categories, kMaterial);
  EXPECT_EQ(protos[0]->implementation, r.scene->subscenes()[0]->protos()[1]);
  EXPECT_TRUE(r.scene->subscenes()[0]->url.ends_with("/good/proto-library.wrl"))
      << r.scene->subscenes()[0]->url;
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(*roots[0]->get("radius"), Value(3.0f));
  EXPECT_EQ(*roots[0]->get("where"), Value(Vec3f{0, 1, 0}));  // the implementation's default
}

TEST(ExternProto, MismatchFromALocalFile) {
  ParseOptions options;
  options.resolver = FileResolver({HANIM_TEST_DATA "/vrml"});
  auto r = parse_file(HANIM_TEST_DATA "/vrml/bad/externproto-mismatch.wrl", options);
  expect_member_warning(r, 3, 20, "Ball.radius (Ball has field SFFloat radius; left unconnected)");
  EXPECT_TRUE(r.diagnostics[0].file.ends_with("bad/externproto-mismatch.wrl"))
      << r.diagnostics[0].file;
  ASSERT_NE(r.scene->protos()[0]->implementation, nullptr);
}

// ---- EXTERNPROTO of a built-in node by URN (issue 14) ----

TEST(ExternProtoUrn, Vrml97NodeUrnResolvesToTheBuiltInNode) {
  auto r = parse(
      "EXTERNPROTO CherryShape [ field SFNode appearance field SFNode geometry ]\n"
      "  [ \"urn:web3d:vrml97:node:Shape\" ]\n"
      "CherryShape { geometry Sphere { radius 2 } }\n"
      "Group { children CherryShape {} }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  ASSERT_NE(p->implementation, nullptr);
  EXPECT_EQ(p->type.categories, builtin_node_type("Shape")->categories);
  const Node* body = p->first_node();
  ASSERT_NE(body, nullptr);
  EXPECT_EQ(body->type, builtin_node_type("Shape"));
  // Every declared member is IS-bound to the built-in member of its name.
  ASSERT_EQ(body->is.size(), 2u);
  EXPECT_EQ(body->is[0].field, body->type->find_exact("appearance"));
  EXPECT_EQ(body->is[0].proto_field, 0u);
  EXPECT_EQ(body->is[1].field, body->type->find_exact("geometry"));
  EXPECT_EQ(body->is[1].proto_field, 1u);
  // The synthesised PROTO is not a statement of the world: it is written back as it was read.
  EXPECT_EQ(r.scene->protos().size(), 1u);
  // A geometry field accepts geometry only, as Shape's does.
  EXPECT_EQ(p->type.fields[1].accepts, kGeometry);
}

TEST(ExternProtoUrn, DefaultsAreTheBuiltInNodes) {
  auto r = parse(
      "EXTERNPROTO M [ exposedField SFColor diffuseColor exposedField SFFloat shininess ]\n"
      "  \"urn:web3d:vrml97:node:Material\"\n"
      "Shape { appearance Appearance { material M { shininess 0.7 } } }\n");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  const ProtoDecl* p = r.scene->protos()[0];
  EXPECT_EQ(p->type.fields[0].default_value, Value(Color{0.8f, 0.8f, 0.8f}));
  EXPECT_EQ(p->type.fields[1].default_value, Value(0.2f));
  EXPECT_EQ(p->type.categories, kMaterial);
  const Node* body = p->first_node();
  // Members not declared (transparency, emissiveColor, ...) keep the built-in node's defaults.
  EXPECT_EQ(*body->get("transparency"), Value(0.0f));
  EXPECT_EQ(*body->get("ambientIntensity"), Value(0.2f));
}

TEST(ExternProtoUrn, X3dNodeUrnOfAVrml97Node) {
  auto r = parse(
      "EXTERNPROTO T [ exposedField MFNode children ] \"urn:web3d:x3d:node:Transform\"\n"
      "EXTERNPROTO U [ ] \"urn:web3d:x3d:node:NoSuchX3dNode\"\n");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExternProtoUnresolved);
  EXPECT_EQ(r.diagnostics[0].message,
            "EXTERNPROTO implementation not loaded; using its declared interface: U");
  ASSERT_NE(r.scene->protos()[0]->first_node(), nullptr);
  EXPECT_EQ(r.scene->protos()[0]->first_node()->type->name, "Transform");
  EXPECT_EQ(r.scene->protos()[1]->implementation, nullptr);
}

TEST(ExternProtoUrn, UrlsAreTriedInOrderTheFirstThatResolvesWins) {
  MapResolver files;
  files.files["lib.wrl"] = "#VRML V2.0 utf8\nPROTO G [ field MFNode children [] ] { Group {} }\n";
  std::vector<std::string> asked;
  files.asked = &asked;
  ParseOptions options;
  options.resolver = files;
  // A file that fails to load and an unknown URN move on; the node URN resolves.
  auto r = parse(
      "EXTERNPROTO S [ field MFNode children ]\n"
      "  [ \"not_existing.wrl\" \"urn:not_existing\" \"urn:web3d:vrml97:node:Transform\"\n"
      "    \"lib.wrl#G\" ]\n"
      // A file that loads comes before a node URN: the file wins.
      "EXTERNPROTO F [ field MFNode children ]\n"
      "  [ \"lib.wrl#G\" \"urn:web3d:vrml97:node:Transform\" ]\n",
      options);
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(asked, (std::vector<std::string>{"not_existing.wrl", "lib.wrl"}));
  EXPECT_EQ(r.scene->protos()[0]->first_node()->type->name, "Transform");
  EXPECT_EQ(r.scene->protos()[1]->implementation->type.name, "G");
  EXPECT_EQ(r.scene->protos()[1]->first_node()->type->name, "Group");
}

TEST(ExternProtoUrn, MembersAreCheckedAgainstTheBuiltInInterface) {
  auto r = parse(
      "EXTERNPROTO S [ field SFNode geometry field SFFloat nothing field SFColor appearance\n"
      "                eventIn SFNode set_geometry eventOut SFNode geometry_changed ]\n"
      "  \"urn:web3d:vrml97:node:Shape\"\n"
      "EXTERNPROTO B [ exposedField SFVec3f size ] \"urn:web3d:vrml97:node:Box\"\n"
      "S { geometry Box {} nothing 2 }\n");
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ExternProtoMismatch);
  EXPECT_EQ(r.diagnostics[0].severity, Severity::Warning);
  EXPECT_EQ(r.diagnostics[0].message,
            "EXTERNPROTO interface does not match its implementation: S.nothing (Shape has no "
            "such member; left unconnected)");
  // At the member (the header line comes first).
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].column, 39u);
  EXPECT_EQ(r.diagnostics[1].message,
            "EXTERNPROTO interface does not match its implementation: S.appearance (Shape has "
            "exposedField SFNode appearance; left unconnected)");
  EXPECT_EQ(r.diagnostics[1].column, 61u);
  // Box's size is a field: an exposedField of the interface cannot be IS-bound to it.
  EXPECT_EQ(r.diagnostics[2].message,
            "EXTERNPROTO interface does not match its implementation: B.size (Box has field "
            "SFVec3f size; left unconnected)");
  EXPECT_EQ(r.diagnostics[2].line, 5u);
  EXPECT_EQ(r.diagnostics[2].column, 17u);
  // The node still resolves; what matched is bound (the exposedField's event aliases too).
  const Node* body = r.scene->protos()[0]->first_node();
  ASSERT_NE(body, nullptr);
  ASSERT_EQ(body->is.size(), 3u);
  EXPECT_EQ(body->is[0].proto_field, 0u);
  EXPECT_EQ(body->is[1].proto_field, 3u);
  EXPECT_EQ(body->is[2].proto_field, 4u);
}

TEST(ExternProtoUrn, NotLoadedWhenExternProtosAreOff) {
  ParseOptions options;
  options.load_externprotos = false;
  auto r = parse("EXTERNPROTO S [ ] \"urn:web3d:vrml97:node:Shape\"", options);
  EXPECT_EQ(only(r).code, ErrorCode::ExternProtoUnresolved);
}

}  // namespace
}  // namespace hanim::vrml
