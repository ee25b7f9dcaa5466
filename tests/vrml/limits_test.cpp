// ParseOptions.limits: each bound, hit with a small value, gives its own error and the parse
// stays bounded; hostile depth with the default limits must not exhaust the stack.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

int count(const ParseResult& r, ErrorCode code) {
  int n = 0;
  for (const auto& d : r.diagnostics) n += d.code == code;
  return n;
}

// `depth` Groups, each the only child of the one before.
std::string nested_groups(int depth) {
  std::string s;
  for (int i = 1; i < depth; ++i) s += "Group { children ";
  s += "Group {}";
  for (int i = 1; i < depth; ++i) s += "}";
  return s;
}

// ---- nesting ----

TEST(LimitNesting, AtTheLimitIsFine) {
  ParseOptions options;
  options.limits.max_nesting_depth = 3;
  auto r = parse(nested_groups(3), options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
}

TEST(LimitNesting, OneDeeperIsAnErrorAndTheRestStillLoads) {
  ParseOptions options;
  options.limits.max_nesting_depth = 3;
  auto r = parse(nested_groups(5) + "\nTransform {}", options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::LimitNestingDepth);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 1u + 3 * 17);  // the fourth Group
  EXPECT_EQ(d.message, "nesting too deep: 3 levels");
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[1]->type->name, "Transform");
  // Three levels were kept.
  EXPECT_EQ(r.scene->reachable_nodes().size(), 3u + 1u);
}

TEST(LimitNesting, CountsSFNodeFieldsToo) {
  ParseOptions options;
  options.limits.max_nesting_depth = 2;
  auto r =
      parse("Shape { appearance Appearance { material Material {} } geometry Box {} }", options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitNestingDepth);
  EXPECT_EQ(r.diagnostics[0].column, 42u);
  const Node* shape = r.scene->roots()[0];
  EXPECT_NE(std::get<Node*>(*shape->get("geometry")), nullptr);  // after the deep part
}

TEST(LimitNesting, CountsProtoBodies) {
  ParseOptions options;
  options.limits.max_nesting_depth = 2;
  auto r = parse(
      "PROTO A [] { PROTO B [] { PROTO C [] { Group {} } Group {} } Group {} }\nGroup {}", options);
  EXPECT_GE(count(r, ErrorCode::LimitNestingDepth), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(LimitNesting, HundredThousandNestedNodesWithDefaultLimits) {
  auto r = parse(nested_groups(100000) + "\nTransform {}");
  ASSERT_EQ(count(r, ErrorCode::LimitNestingDepth), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].message, "nesting too deep: 512 levels");
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[1]->type->name, "Transform");
  EXPECT_EQ(r.scene->nodes_made(), 512u + 1u);
}

TEST(LimitNesting, HundredThousandNestedListsWithDefaultLimits) {
  std::string s = "Group { children ";
  s += std::string(100000, '[');
  s += std::string(100000, ']');
  s += " }\nTransform {}";
  auto r = parse(s);
  EXPECT_FALSE(r.ok());
  auto roots = r.scene->roots();
  ASSERT_FALSE(roots.empty());
  EXPECT_EQ(roots.back()->type->name, "Transform");
}

TEST(LimitNesting, HundredThousandNestedProtosWithDefaultLimits) {
  std::string s;
  for (int i = 0; i < 100000; ++i) s += "PROTO P" + std::to_string(i) + " [] { ";
  s += "Group {}";
  for (int i = 0; i < 100000; ++i) s += " }";
  s += "\nTransform {}";
  auto r = parse(s);
  EXPECT_GE(count(r, ErrorCode::LimitNestingDepth), 1) << dump(r.diagnostics);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 1u);
  EXPECT_EQ(roots[0]->type->name, "Transform");
}

TEST(LimitNesting, HundredThousandNestedUnknownNodes) {
  std::string s;
  for (int i = 0; i < 100000; ++i) s += "Foo { ";
  for (int i = 0; i < 100000; ++i) s += "} ";
  s += "\nTransform {}";
  auto r = parse(s);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(LimitNesting, HundredThousandNestedDefaultsInAnInterface) {
  std::string s = "PROTO P [ field SFNode n " + nested_groups(100000) + " ] { Group {} }\nGroup {}";
  auto r = parse(s);
  EXPECT_EQ(count(r, ErrorCode::LimitNestingDepth), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

// ---- node count ----

TEST(LimitNodes, StopsAtTheLimit) {
  ParseOptions options;
  options.limits.max_nodes = 5;
  std::string s;
  for (int i = 0; i < 10; ++i) s += "Group {}\n";
  auto r = parse(s, options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::LimitNodeCount);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 7u);  // the sixth node
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "too many nodes: 5");
  EXPECT_EQ(r.scene->roots().size(), 5u);
  EXPECT_EQ(r.scene->nodes_made(), 5u);
}

TEST(LimitNodes, AtTheLimitIsFine) {
  ParseOptions options;
  options.limits.max_nodes = 3;
  auto r = parse("Group { children [ Group {} Group {} ] }", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
}

TEST(LimitNodes, NestedNodesCount) {
  ParseOptions options;
  options.limits.max_nodes = 3;
  auto r = parse("Group { children [ Group {} Group {} Group {} Group {} ] }\nGroup {}", options);
  EXPECT_EQ(count(r, ErrorCode::LimitNodeCount), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->nodes_made(), 3u);
}

TEST(LimitNodes, UseDoesNotCount) {
  ParseOptions options;
  options.limits.max_nodes = 2;
  auto r = parse("DEF A Group {} Group { children [ USE A USE A USE A USE A ] }", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
}

TEST(LimitNodes, InlinedNodesCount) {
  ParseOptions options;
  options.limits.max_nodes = 4;
  options.resolver = [](std::string_view, std::string_view) {
    ResolveResult r;
    r.stream = make_owned_stream("#VRML V2.0 utf8\nGroup {} Group {} Group {} Group {}\n");
    r.url = "part.wrl";
    return r;
  };
  auto r = parse("Inline { url \"part.wrl\" }\n", options);
  ASSERT_EQ(count(r, ErrorCode::LimitNodeCount), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].file, "part.wrl");
}

// ---- string size ----

TEST(LimitString, AtAndOverTheLimit) {
  ParseOptions options;
  options.limits.max_string_bytes = 10;
  auto ok = parse("WorldInfo { title \"0123456789\" }", options);
  EXPECT_TRUE(ok.diagnostics.empty()) << dump(ok.diagnostics);
  auto r = parse("WorldInfo { title \"0123456789A\" }", options);
  ASSERT_GE(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::LimitStringSize);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 19u);
  EXPECT_EQ(d.message, "string too long: 10 bytes");
  EXPECT_EQ(*r.scene->roots()[0]->get("title"), Value(std::string()));
}

// BUG: after LimitStringSize the lexer stops inside the string, so the string's remaining text
// ("A") and its closing quote are parsed as VRML: the quote opens a new string that swallows
// ` info [ ` and the rest, ending in UnexpectedEndOfFile, and the following Group is lost.
// Expected: the over-long string is skipped to its closing quote, info still parses and the
// Group loads, with LimitStringSize the only diagnostic.
TEST(LimitString, ParsingResumesAfterTheOverLongString) {
  ParseOptions options;
  options.limits.max_string_bytes = 10;
  auto r = parse("WorldInfo { title \"0123456789A\" info [ \"short\" ] }\nGroup {}", options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitStringSize);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(*roots[0]->get("info"), Value(std::vector<std::string>{"short"}));
}

TEST(LimitString, HugeStringIsNotKept) {
  ParseOptions options;
  options.limits.max_string_bytes = 1000;
  auto r = parse("WorldInfo { title \"" + std::string(3u << 20, 'x') + "\" }\nGroup {}", options);
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitStringSize);
}

TEST(LimitString, AppliesToEachMFStringElement) {
  ParseOptions options;
  options.limits.max_string_bytes = 4;
  auto r = parse("WorldInfo { info [ \"abcd\" \"abcd\" \"abcde\" ] }", options);
  ASSERT_GE(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitStringSize);
  EXPECT_EQ(r.diagnostics[0].column, 34u);
}

// ---- array size ----

TEST(LimitArray, AtAndOverTheLimit) {
  ParseOptions options;
  options.limits.max_array_elements = 4;
  auto ok = parse("Shape { geometry IndexedFaceSet { coordIndex [ 0 1 2 -1 ] } }", options);
  EXPECT_TRUE(ok.diagnostics.empty()) << dump(ok.diagnostics);
  auto r =
      parse("Shape { geometry IndexedFaceSet { coordIndex [ 0 1 2 3 -1 ] ccw FALSE } }", options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::LimitArraySize);
  EXPECT_EQ(d.line, 2u);
  EXPECT_EQ(d.column, 46u);  // the '['
  EXPECT_EQ(d.message, "array too long: coordIndex over 4 values");
  const Node* ifs = std::get<Node*>(*r.scene->roots()[0]->get("geometry"));
  EXPECT_EQ(*ifs->get("ccw"), Value(false));
  EXPECT_EQ(*ifs->get("coordIndex"), Value(std::vector<std::int32_t>{}));
}

TEST(LimitArray, ImagePixels) {
  ParseOptions options;
  options.limits.max_array_elements = 4;
  auto r = parse(
      "Shape { appearance Appearance { texture PixelTexture { image 3 2 1 0 0 0 0 0 0 "
      "repeatS FALSE } } }",
      options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitArraySize);
  EXPECT_EQ(r.diagnostics[0].message, "array too long: 6 pixels");
}

TEST(LimitArray, HugeImageSizeIsRefusedBeforeAllocating) {
  auto r =
      parse("Shape { appearance Appearance { texture PixelTexture { image 100000 100000 3 0 } } }");
  ASSERT_GE(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitArraySize);
}

// The header says MF values count "floats, ints, ... singly", i.e. an MFVec3f of two vectors is
// six values; the parser counts tuples (two), so the limit is 3x (MFRotation 4x) looser than
// documented. Either the comment or the count is wrong.
TEST(LimitArray, TupleComponentsCountSingly) {
  ParseOptions options;
  options.limits.max_array_elements = 4;
  auto r =
      parse("Shape { geometry PointSet { coord Coordinate { point [ 0 0 0, 1 1 1 ] } } }", options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitArraySize);
}

TEST(LimitArray, MFNodeListsAreBoundedByTheNodeLimit) {
  ParseOptions options;
  options.limits.max_nodes = 10;
  std::string s = "Group { children [";
  for (int i = 0; i < 100; ++i) s += " Group {}";
  s += " ] }";
  auto r = parse(s, options);
  EXPECT_EQ(count(r, ErrorCode::LimitNodeCount), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->nodes_made(), 10u);
}

// ---- input size ----

TEST(LimitInput, PlainInput) {
  ParseOptions options;
  options.limits.max_input_bytes = 100;
  std::string body;
  for (int i = 0; i < 50; ++i) body += "Group {}\n";
  auto r = parse(body, options);
  ASSERT_EQ(count(r, ErrorCode::LimitInputSize), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics.back().code, ErrorCode::LimitInputSize);
  EXPECT_EQ(r.diagnostics.back().message, "input too large: 100 bytes");
  EXPECT_FALSE(r.ok());
  EXPECT_LT(r.scene->roots().size(), 50u);
}

TEST(LimitInput, ExactlyTheLimitIsFine) {
  std::string text = "#VRML V2.0 utf8\nGroup {}\n";
  ParseOptions options;
  options.limits.max_input_bytes = text.size();
  auto r = parse_string(text, "limits.wrl", options);
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
}

TEST(LimitInput, SuccessiveInlinesShareTheBudget) {
  ParseOptions options;
  std::string part = "#VRML V2.0 utf8\n" + std::string(200, '#') + "\nGroup {}\n";
  options.resolver = [&](std::string_view url, std::string_view) {
    ResolveResult r;
    r.stream = make_owned_stream(part);
    r.url = std::string(url);
    return r;
  };
  std::string world = "#VRML V2.0 utf8\nInline { url \"a.wrl\" }\nInline { url \"b.wrl\" }\n";
  options.limits.max_input_bytes = world.size() + part.size() + part.size() / 2;
  auto r = parse_string(world, "limits.wrl", options);
  ASSERT_EQ(count(r, ErrorCode::LimitInputSize), 1) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].file, "b.wrl");
  options.limits.max_input_bytes = world.size() + 2 * part.size();
  auto ok = parse_string(world, "limits.wrl", options);
  EXPECT_TRUE(ok.diagnostics.empty()) << dump(ok.diagnostics);
}

// BUG: max_input_bytes is "all (decompressed) bytes read, all files", but a file's bytes are
// added to the shared count only when the file is finished, so an Inline loaded while its parent
// is being parsed gets the whole budget again: world + Inline may read up to twice the limit
// (and a chain of N nested Inlines N times it) without LimitInputSize.
TEST(LimitInput, ParentBytesCountAgainstItsInlines) {
  ParseOptions options;
  std::string part = "#VRML V2.0 utf8\n" + std::string(200, '#') + "\nGroup {}\n";
  options.resolver = [&](std::string_view, std::string_view) {
    ResolveResult r;
    r.stream = make_owned_stream(part);
    r.url = "part.wrl";
    return r;
  };
  std::string world = "#VRML V2.0 utf8\nInline { url \"a.wrl\" }\n";
  options.limits.max_input_bytes = world.size() + part.size() - 1;
  auto r = parse_string(world, "limits.wrl", options);
  EXPECT_EQ(count(r, ErrorCode::LimitInputSize), 1) << dump(r.diagnostics);
}

// ---- memory ----

TEST(LimitMemory, ManyNodesStopAtTheBudgetOnce) {
  ParseOptions options;
  options.limits.max_memory_bytes = 64 << 10;
  std::string s;
  for (int i = 0; i < 5000; ++i) s += "Group {}\n";
  auto r = parse(s, options);
  EXPECT_EQ(count(r, ErrorCode::LimitMemory), 1) << dump(r.diagnostics);
  EXPECT_FALSE(r.ok());
  EXPECT_GT(r.scene->roots().size(), 10u);  // what fitted is kept
  EXPECT_LT(r.scene->roots().size(), 5000u);
  EXPECT_EQ(r.diagnostics[0].message, "world over its memory budget: 65536 bytes");
}

TEST(LimitMemory, ArraysAndStringsAreCharged) {
  ParseOptions options;
  options.limits.max_memory_bytes = 1 << 20;
  std::string floats = "ScalarInterpolator { key [";
  for (int i = 0; i < 400000; ++i) floats += "1 ";  // 1.6 MB of floats
  auto a = parse(floats + "] }\nGroup {}\n", options);
  EXPECT_EQ(count(a, ErrorCode::LimitMemory), 1) << dump(a.diagnostics);
  auto b = parse("WorldInfo { title \"" + std::string(2 << 20, 'a') + "\" }", options);
  EXPECT_EQ(count(b, ErrorCode::LimitMemory), 1) << dump(b.diagnostics);
  // The same inputs under the default budget are fine.
  EXPECT_TRUE(parse(floats + "] }\n").ok());
}

TEST(LimitMemory, AnImageHeaderAloneAllocatesNothing) {
  // 16384 x 16384 pixels announced, none given: a bad value, not a 1 GiB allocation; and an
  // image over the budget is refused before any pixel is read.
  auto r = parse("PixelTexture { image 16384 16384 1 }");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(count(r, ErrorCode::BadFieldValue), 1) << dump(r.diagnostics);
  ParseOptions options;
  options.limits.max_memory_bytes = 1 << 20;
  auto big = parse("PixelTexture { image 1024 1024 1 0 0 0 }", options);
  EXPECT_EQ(count(big, ErrorCode::LimitMemory), 1) << dump(big.diagnostics);
}

// ---- diagnostics count ----

TEST(LimitDiagnostics, RestAreDroppedWithOneNotice) {
  ParseOptions options;
  options.limits.max_diagnostics = 5;
  std::string s;
  for (int i = 0; i < 20; ++i) s += "Bogus {}\n";
  s += "Group {}\n";
  auto r = parse(s, options);
  ASSERT_EQ(r.diagnostics.size(), 6u) << dump(r.diagnostics);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(r.diagnostics[i].code, ErrorCode::UnknownNodeType);
    EXPECT_EQ(r.diagnostics[i].line, static_cast<std::uint32_t>(i + 2));
  }
  const Diagnostic& last = r.diagnostics[5];
  EXPECT_EQ(last.code, ErrorCode::LimitDiagnostics);
  EXPECT_EQ(last.severity, Severity::Error);
  EXPECT_EQ(last.line, 7u);  // the sixth problem
  EXPECT_EQ(last.message, "too many diagnostics; the rest are dropped");
  // Parsing goes on.
  ASSERT_EQ(r.scene->roots().size(), 1u);
  EXPECT_EQ(r.scene->roots()[0]->type->name, "Group");
}

TEST(LimitDiagnostics, WarningsCountToo) {
  ParseOptions options;
  options.limits.max_diagnostics = 2;
  auto r = parse("Box {} Box {} Box {} Box {}", options);
  ASSERT_EQ(r.diagnostics.size(), 3u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::NodeTypeMismatch);
  EXPECT_EQ(r.diagnostics[2].code, ErrorCode::LimitDiagnostics);
  EXPECT_FALSE(r.ok());
}

TEST(LimitDiagnostics, DefaultLimitBoundsAFloodOfErrors) {
  std::string s;
  for (int i = 0; i < 5000; ++i) s += "} ";
  auto r = parse(s);
  EXPECT_EQ(r.diagnostics.size(), 1001u);
  EXPECT_EQ(r.diagnostics.back().code, ErrorCode::LimitDiagnostics);
}

}  // namespace
}  // namespace hanim::vrml
