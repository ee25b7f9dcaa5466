// Error recovery: one mistake costs one diagnostic and the smallest possible part of the scene.
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

std::vector<std::string> root_types(const ParseResult& r) {
  std::vector<std::string> out;
  for (const Node* n : r.scene->roots()) out.push_back(n->type->name);
  return out;
}

TEST(Recovery, UnknownNodeSkipsItsBalancedBraces) {
  auto r = parse(
      "Group {}\n"
      "HAnimHumanoid { name \"}\" joints [ Joint { x 1 } ] # } ]\n"
      "  nested { [ ] } }\n"
      "Transform {}\n");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 3u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "unknown node type: HAnimHumanoid");
  EXPECT_EQ(root_types(r), (std::vector<std::string>{"Group", "Transform"}));
}

TEST(Recovery, UnknownNodeWithDefIsSkippedAndItsNameUndefined) {
  auto r = parse("DEF X Mystery { }\nGroup { children USE X }\n");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.diagnostics[0].column, 7u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UndefinedUse);
  EXPECT_EQ(root_types(r), std::vector<std::string>{"Group"});
}

TEST(Recovery, UnknownNodesInsideAListKeepTheOthers) {
  auto r = parse("Group { children [ Foo { } Shape {} Bar { a [ 1 ] } Transform {} ] }\nGroup {}");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.diagnostics[0].column, 20u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.diagnostics[1].column, 37u);
  ASSERT_EQ(r.scene->roots().size(), 2u);
  const auto& kids = children(r.scene->roots()[0]);
  ASSERT_EQ(kids.size(), 2u);
  EXPECT_EQ(kids[0]->type->name, "Shape");
  EXPECT_EQ(kids[1]->type->name, "Transform");
}

TEST(Recovery, UnknownNodeInAnSFNodeField) {
  auto r =
      parse("Shape { geometry NurbsSurface { controlPoint [ 0 0 0 ] } appearance Appearance {} }");
  EXPECT_EQ(only(r).code, ErrorCode::UnknownNodeType);
  const Node* s = r.scene->roots()[0];
  EXPECT_NE(std::get<Node*>(*s->get("appearance")), nullptr);
}

TEST(Recovery, UnknownNodeWithoutBraces) {
  auto r = parse("Foo\nGroup {}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::ExpectedToken);
  EXPECT_EQ(d.message, "expected: '{' after Foo");
  EXPECT_EQ(root_types(r), std::vector<std::string>{"Group"});
}

TEST(Recovery, UnknownFieldSkipsItsValue) {
  auto r = parse(
      "Transform {\n"
      "  bogus 1 2 3\n"
      "  translation 1 0 0\n"
      "  weird [ 1 2 { } \"]\" ]\n"
      "  scale 2 2 2\n"
      "  strange Shape { geometry Box {} }\n"
      "  children [ Shape {} ]\n"
      "}\nGroup {}");
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  for (const auto& d : r.diagnostics) EXPECT_EQ(d.code, ErrorCode::UnknownField);
  EXPECT_EQ(r.diagnostics[0].line, 3u);
  EXPECT_EQ(r.diagnostics[0].column, 3u);
  EXPECT_EQ(r.diagnostics[0].message, "unknown field: bogus in Transform");
  EXPECT_EQ(r.diagnostics[1].line, 5u);
  EXPECT_EQ(r.diagnostics[2].line, 7u);
  const Node* t = r.scene->roots()[0];
  EXPECT_EQ(*t->get("translation"), Value(Vec3f{1, 0, 0}));
  EXPECT_EQ(*t->get("scale"), Value(Vec3f{2, 2, 2}));
  EXPECT_EQ(children(t).size(), 1u);
  EXPECT_EQ(r.scene->roots().size(), 2u);
  // Nodes of an unknown field are not made.
  EXPECT_EQ(r.scene->nodes_made(), 3u);
}

TEST(Recovery, UnknownFieldAtTheEndOfABody) {
  auto r = parse("Group { children [] extra 1 }\nTransform {}");
  EXPECT_EQ(only(r).code, ErrorCode::UnknownField);
  EXPECT_EQ(root_types(r), (std::vector<std::string>{"Group", "Transform"}));
}

TEST(Recovery, X3dsChildrenOfSwitchAndLodIsAnErrorReadAsTheVrml97Field) {
  // X3D renamed Switch's choice and LOD's level to children. Not VRML97, so an error; but the
  // nodes are kept in choice / level, so the world draws what the file means.
  auto r = parse(
      "Switch { whichChoice 0 children [ Shape { geometry Box {} } Group {} ] }\n"
      "LOD { range [ 10 ] children [ Group {} Group {} ] }\n"
      "Group { choice [ Group {} ] }");
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  for (const auto& d : r.diagnostics) {
    EXPECT_EQ(d.code, ErrorCode::UnknownField);
    EXPECT_EQ(d.severity, Severity::Error);
  }
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].column, 24u);
  EXPECT_EQ(r.diagnostics[0].message,
            "unknown field: children in Switch (X3D's name for choice; read as that)");
  EXPECT_EQ(r.diagnostics[1].message,
            "unknown field: children in LOD (X3D's name for level; read as that)");
  EXPECT_EQ(r.diagnostics[2].message, "unknown field: choice in Group");  // no other renames
  const auto& roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_EQ(std::get<std::vector<Node*>>(*roots[0]->get("choice")).size(), 2u);
  EXPECT_EQ(std::get<std::vector<Node*>>(*roots[1]->get("level")).size(), 2u);
}

TEST(Recovery, AnUnexpectedControlByteIsShownByItsValue) {
  // A NUL in the message would cut the printed line short; control bytes are shown as values.
  auto r = parse(std::string("Group { \0\x01 children [] }\n\x7f Group {}", 35));
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  for (const auto& d : r.diagnostics) EXPECT_EQ(d.code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[0].message, "unexpected character: byte 0x00 in Group");
  EXPECT_EQ(r.diagnostics[1].message, "unexpected character: byte 0x01 in Group");
  EXPECT_EQ(r.diagnostics[2].message, "unexpected character: byte 0x7F");
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

TEST(Recovery, FieldNameCaseMatters) {
  auto r = parse("Transform { Translation 1 2 3 }");
  EXPECT_EQ(only(r).code, ErrorCode::UnknownField);
}

TEST(Recovery, JunkAtTopLevel) {
  auto r = parse("123 Group {}\n\"str\" Transform {}\n] Shape {}\n");
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  for (const auto& d : r.diagnostics) EXPECT_EQ(d.code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].message, "unexpected character: '1'");
  EXPECT_EQ(r.diagnostics[1].line, 3u);
  EXPECT_EQ(r.diagnostics[1].message, "unexpected character: '\"'");
  EXPECT_EQ(r.diagnostics[2].line, 4u);
  EXPECT_EQ(root_types(r), (std::vector<std::string>{"Group", "Transform", "Shape"}));
}

TEST(Recovery, JunkInsideANodeBody) {
  auto r = parse("Group { { stuff } 42 children [ Shape {} ] }\nGroup {}");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[0].message, "unexpected character: '{' in Group");
  EXPECT_EQ(r.diagnostics[0].column, 9u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[1].column, 19u);
  EXPECT_EQ(children(r.scene->roots()[0]).size(), 1u);
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

TEST(Recovery, MissingCloseBracketOfAList) {
  auto r = parse("Group { children [ Shape {} }\nGroup {}");
  const Diagnostic& d = only(r);
  EXPECT_EQ(d.code, ErrorCode::ExpectedToken);
  EXPECT_EQ(d.message, "expected: ']' to close children");
  EXPECT_EQ(d.column, 29u);
  ASSERT_EQ(r.scene->roots().size(), 2u);
  EXPECT_EQ(children(r.scene->roots()[0]).size(), 1u);
}

TEST(Recovery, MissingCloseBraceAtEnd) {
  auto r = parse("Transform { children [ Shape { geometry Box { } ] ");
  ASSERT_GE(r.diagnostics.size(), 1u);
  bool eof = false;
  for (const auto& d : r.diagnostics) eof = eof || d.code == ErrorCode::UnexpectedEndOfFile;
  EXPECT_TRUE(eof) << dump(r.diagnostics);
  ASSERT_EQ(r.scene->roots().size(), 1u);
  EXPECT_FALSE(r.ok());
}

TEST(Recovery, BadValueInsideAProtoBodyKeepsTheProto) {
  auto r = parse("PROTO P [] { Transform { translation x y z scale 2 2 2 } }\nP {}");
  EXPECT_EQ(only(r).code, ErrorCode::BadFieldValue);
  const ProtoDecl* p = r.scene->protos()[0];
  EXPECT_EQ(*p->first_node()->get("scale"), Value(Vec3f{2, 2, 2}));
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Recovery, EveryDiagnosticNamesTheFile) {
  auto r = parse("Foo {} Group { bar 1 } USE X ROUTE A.b TO C.d");
  ASSERT_EQ(r.diagnostics.size(), 4u) << dump(r.diagnostics);
  for (const auto& d : r.diagnostics) {
    EXPECT_EQ(d.file, "test.wrl");
    EXPECT_EQ(d.line, 2u);
    EXPECT_GT(d.column, 0u);
  }
  EXPECT_EQ(r.diagnostics[0].column, 1u);
  EXPECT_EQ(r.diagnostics[1].column, 16u);
  EXPECT_EQ(r.diagnostics[2].column, 24u);
  EXPECT_EQ(r.diagnostics[3].column, 30u);
}

// Parses `text` on a detached thread and reports whether it finished within `limit`, so that a
// parser hang fails the test instead of hanging the suite.
bool parse_terminates(std::string text, std::chrono::seconds limit) {
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> finished = done->get_future();
  std::thread([text = std::move(text), done] {
    ParseOptions options;
    options.load_inlines = false;
    options.load_externprotos = false;
    (void)parse_string(text, "garbage.wrl", options);  // only that it returns matters
    done->set_value();
  }).detach();
  return finished.wait_for(limit) == std::future_status::ready;
}

TEST(Recovery, ControlCharactersAreUnexpected) {
  auto r = parse(std::string("Group { \x01 children [] }\n\x7f Group {}"));
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[0].column, 9u);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[1].line, 3u);
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

// BUG (hang): a NUL byte outside a string makes the parser loop forever. Lexer::peek() returns
// '\0' for a real NUL as well as for the end, and Lexer::skip_token() returns without consuming
// anything when it sees '\0', so parse_statements / parse_node_body / skip_nested report
// UnexpectedCharacter (until max_diagnostics) and retry the same byte endlessly. Minimal inputs:
// "#VRML V2.0 utf8\n\0", "#VRML V2.0 utf8\nGroup { \0 }", "#VRML V2.0 utf8\nFoo { \0 }".
// Expected: one UnexpectedCharacter each, then the parse goes on.
TEST(Recovery, NulByteAtTopLevelTerminates) {
  EXPECT_TRUE(
      parse_terminates(std::string("#VRML V2.0 utf8\n\0 Group {}", 26), std::chrono::seconds(5)));
}

TEST(Recovery, NulByteInANodeBodyTerminates) {
  EXPECT_TRUE(
      parse_terminates(std::string("#VRML V2.0 utf8\nGroup { \0 }", 27), std::chrono::seconds(5)));
}

TEST(Recovery, NulByteInsideAnUnknownNodeTerminates) {
  EXPECT_TRUE(
      parse_terminates(std::string("#VRML V2.0 utf8\nFoo { \0 }", 25), std::chrono::seconds(5)));
}

TEST(Recovery, NulByteIsReportedOnce) {
  std::string text("#VRML V2.0 utf8\n\0 Group {}", 26);
  ASSERT_TRUE(parse_terminates(text, std::chrono::seconds(5)));
  auto r = parse_string(text, "nul.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnexpectedCharacter);
  EXPECT_EQ(r.diagnostics[0].line, 2u);
  EXPECT_EQ(r.diagnostics[0].column, 1u);
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

// Pseudo-random bytes (they include NULs, hence disabled with the NUL bug above).
TEST(Recovery, BinaryGarbageTerminates) {
  std::string junk = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 7919) & 0xFF));
  junk += "\nGroup {}";
  EXPECT_TRUE(parse_terminates(junk, std::chrono::seconds(10)));
}

TEST(Recovery, BinaryGarbageWithoutNulTerminates) {
  std::string junk = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 4096; ++i) {
    char c = static_cast<char>((i * 7919) & 0xFF);
    junk.push_back(c == '\0' ? ' ' : c);
  }
  junk += "\nGroup {}";
  ASSERT_TRUE(parse_terminates(junk, std::chrono::seconds(10)));
  auto r = parse_string(junk, "garbage.wrl");
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.diagnostics.empty());
}

}  // namespace
}  // namespace hanim::vrml
