// Header line (ISO/IEC 14772-1:1997, clause 4.2.1 and 5.1): "#VRML V2.0 utf8", optional comment.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "hanim/vrml/diagnostics.hpp"
#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

TEST(Header, PlainHeaderHasEmptyComment) {
  auto r = parse_string("#VRML V2.0 utf8\nGroup {}\n", "h.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->header_comment, "");
  ASSERT_EQ(r.scene->roots().size(), 1u);
  EXPECT_EQ(r.scene->roots()[0]->type->name, "Group");
}

TEST(Header, TrailingTextIsKeptAsComment) {
  auto r = parse_string("#VRML V2.0 utf8 Produced by hand  \nGroup {}\n", "h.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->header_comment, "Produced by hand");
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Header, TabSeparatedCommentAndCrlfLineEnd) {
  auto r = parse_string("#VRML V2.0 utf8\tcomment text\r\nGroup {}\r\n", "h.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->header_comment, "comment text");
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Header, HeaderOnlyFileIsAnEmptyWorld) {
  auto r = parse_string("#VRML V2.0 utf8", "h.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_TRUE(r.scene->statements.empty());
  EXPECT_TRUE(r.ok());
}

TEST(Header, Utf8BomIsReadWithAWarning) {
  auto r = parse_string("\xEF\xBB\xBF#VRML V2.0 utf8 bom\nGroup {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(format(r.diagnostics[0]),
            "h.wrl:1:1: warning: UTF-8 byte-order mark before the header; skipped");
  EXPECT_EQ(code_name(r.diagnostics[0].code), "byte-order-mark");
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.scene->header_comment, "bom");
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Header, BomDoesNotShiftLineNumbers) {
  auto r = parse_string("\xEF\xBB\xBF#VRML V2.0 utf8\n  Bogus {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 2u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::ByteOrderMark);
  EXPECT_EQ(r.diagnostics[1].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.diagnostics[1].line, 2u);
  EXPECT_EQ(r.diagnostics[1].column, 3u);
}

// Clause 4.2.1 wants exactly one space between the words; a file that spaces them otherwise is
// still unmistakably VRML97 utf8, so it is read with a warning that says what is wrong (it used
// to be refused as "unsupported VRML/X3D version").
TEST(Header, ExtraSpacesInTheHeaderAreAWarningNotAnUnsupportedVersion) {
  auto r = parse_string("#VRML    V2.0 utf8\nGroup {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(format(r.diagnostics[0]),
            "h.wrl:1:1: warning: header words not separated by exactly one space as in '#VRML "
            "V2.0 utf8'; read anyway: #VRML    V2.0 utf8");
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::HeaderSpacing);
  EXPECT_TRUE(r.ok());
  ASSERT_EQ(r.scene->roots().size(), 1u);
  EXPECT_EQ(r.scene->roots()[0]->type->name, "Group");
}

TEST(Header, TabsBetweenTheHeaderWordsKeepTheComment) {
  auto r = parse_string("#VRML\tV2.0  utf8   made by hand\nGroup {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::HeaderSpacing);
  EXPECT_EQ(r.scene->header_comment, "made by hand");
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Header, SpacedHeaderOfAnotherVersionIsStillUnsupported) {
  for (const char* text : {"#VRML  V1.0 ascii\n", "#VRML V2.0  utf16\n", "#VRML V2.0 utf8x\n"}) {
    auto r = parse_string(text, "h.wrl");
    ASSERT_EQ(r.diagnostics.size(), 1u) << text << dump(r.diagnostics);
    EXPECT_EQ(r.diagnostics[0].severity, Severity::Error) << text;
    EXPECT_NE(r.diagnostics[0].code, ErrorCode::HeaderSpacing) << text;
  }
}

TEST(Header, Vrml1IsUnsupportedVersion) {
  auto r = parse_string("#VRML V1.0 ascii\nSeparator { Cube {} }\n", "v1.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::UnsupportedVersion);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.file, "v1.wrl");
  EXPECT_EQ(d.line, 1u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "unsupported VRML/X3D version: #VRML V1.0 ascii");
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.scene->statements.empty());
}

TEST(Header, X3dIsUnsupportedVersion) {
  auto r = parse_string("#X3D V3.0 utf8\nGroup {}\n", "x.x3dv");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnsupportedVersion);
  EXPECT_EQ(r.diagnostics[0].message,
            "unsupported VRML/X3D version: #X3D V3.0 utf8 (an X3D file, not VRML97; nothing of "
            "it is read)");
  EXPECT_TRUE(r.scene->statements.empty());
}

// An X3D statement in a VRML97 file is one error naming it, and the statement's line is
// skipped; before, each of its words was read as a node type (a cascade of expected-token,
// unknown-node-type and unexpected-character errors).
TEST(Header, EachX3dStatementIsOneErrorNamingIt) {
  auto r = parse_string(
      "#VRML V2.0 utf8\n"
      "PROFILE Immersive\n"
      "COMPONENT H-Anim:1\n"
      "META \"creator\" \"someone\"\n"
      "IMPORT Inl.Exported AS Local\n"
      "DEF T Transform {}\n"
      "EXPORT T AS Outside\n"
      "Group {}\n",
      "x.wrl");
  std::vector<std::string> got;
  for (const auto& d : r.diagnostics) got.push_back(format(d));
  const std::vector<std::string> want = {
      "x.wrl:2:1: error: X3D statement, not VRML97; its line is skipped: PROFILE",
      "x.wrl:3:1: error: X3D statement, not VRML97; its line is skipped: COMPONENT",
      "x.wrl:4:1: error: X3D statement, not VRML97; its line is skipped: META",
      "x.wrl:5:1: error: X3D statement, not VRML97; its line is skipped: IMPORT",
      "x.wrl:7:1: error: X3D statement, not VRML97; its line is skipped: EXPORT",
  };
  EXPECT_EQ(got, want) << dump(r.diagnostics);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[0]->def_name, "T");
  EXPECT_EQ(roots[1]->type->name, "Group");
}

TEST(Header, AProtoNamedLikeAnX3dStatementIsANode) {
  auto r = parse_string("#VRML V2.0 utf8\nPROTO META [] { Group {} }\nMETA {}\n", "x.wrl");
  EXPECT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 1u);
}

TEST(Header, Utf8MustBeFollowedBySpaceOrEnd) {
  auto r = parse_string("#VRML V2.0 utf8x\nGroup {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnsupportedVersion);
  EXPECT_TRUE(r.scene->statements.empty());
}

TEST(Header, MissingHeaderIsBadHeader) {
  auto r = parse_string("Group {}\n", "nohdr.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::BadHeader);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.line, 1u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_EQ(d.message, "missing or malformed '#VRML V2.0 utf8' header: Group {}");
  EXPECT_TRUE(r.scene->statements.empty());
}

TEST(Header, HeaderNotOnFirstLineIsBadHeader) {
  auto r = parse_string("\n#VRML V2.0 utf8\nGroup {}\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::BadHeader);
}

TEST(Header, LeadingSpaceBeforeHeaderIsBadHeader) {
  auto r = parse_string(" #VRML V2.0 utf8\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::BadHeader);
}

TEST(Header, WrongCaseIsNotTheHeader) {
  auto r = parse_string("#vrml V2.0 utf8\n", "h.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::BadHeader);
}

TEST(Header, EmptyFileIsBadHeader) {
  auto r = parse_string("", "empty.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::BadHeader);
  EXPECT_EQ(d.severity, Severity::Error);
  EXPECT_EQ(d.message, "missing or malformed '#VRML V2.0 utf8' header: empty file");
  EXPECT_EQ(d.line, 1u);
  EXPECT_EQ(d.column, 1u);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.scene, nullptr);
}

TEST(Header, FormatOfTheDiagnostic) {
  auto r = parse_string("#X3D V3.3 utf8\n", "dir/x.wrl");
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(format(r.diagnostics[0]),
            "dir/x.wrl:1:1: error: unsupported VRML/X3D version: #X3D V3.3 utf8 (an X3D file, "
            "not VRML97; nothing of it is read)");
  EXPECT_EQ(code_name(r.diagnostics[0].code), "unsupported-version");
}

TEST(Header, BytesReadCountsTheWholeWorld) {
  std::string text = "#VRML V2.0 utf8\nGroup {}\n";
  auto r = parse_string(text, "h.wrl");
  EXPECT_EQ(r.bytes_read, text.size());
}

TEST(Diagnostics, CodeNamesAndNumbersAreStable) {
  EXPECT_EQ(static_cast<int>(ErrorCode::FileNotFound), 1);
  EXPECT_EQ(static_cast<int>(ErrorCode::UnexpectedCharacter), 20);
  EXPECT_EQ(static_cast<int>(ErrorCode::ExpectedToken), 40);
  EXPECT_EQ(static_cast<int>(ErrorCode::UndefinedUse), 60);
  EXPECT_EQ(static_cast<int>(ErrorCode::RouteUnknownNode), 80);
  EXPECT_EQ(static_cast<int>(ErrorCode::InlineUnresolved), 100);
  EXPECT_EQ(static_cast<int>(ErrorCode::LimitNestingDepth), 120);
  EXPECT_EQ(static_cast<int>(ErrorCode::ScriptInterface), 140);
  EXPECT_EQ(code_name(ErrorCode::UnknownNodeType), "unknown-node-type");
  EXPECT_EQ(message_text(ErrorCode::UnknownNodeType), "unknown node type");
  EXPECT_EQ(code_name(ErrorCode::UnexpectedEndOfFile), "unexpected-eof");
  EXPECT_EQ(code_name(ErrorCode::RouteNotEventIn), "route-not-eventin");
}

TEST(Diagnostics, EveryCodeHasADistinctName) {
  const ErrorCode all[] = {
      ErrorCode::FileNotFound,        ErrorCode::AccessDenied,
      ErrorCode::NetworkDisabled,     ErrorCode::BadHeader,
      ErrorCode::UnsupportedVersion,  ErrorCode::GzipError,
      ErrorCode::InvalidUtf8,         ErrorCode::HeaderSpacing,
      ErrorCode::ByteOrderMark,       ErrorCode::NotRegularFile,
      ErrorCode::UrlControlCharacter, ErrorCode::UnexpectedCharacter,
      ErrorCode::UnterminatedString,  ErrorCode::BadNumber,
      ErrorCode::UnexpectedEndOfFile, ErrorCode::ExpectedToken,
      ErrorCode::UnknownNodeType,     ErrorCode::UnknownField,
      ErrorCode::BadFieldValue,       ErrorCode::DuplicateField,
      ErrorCode::FieldNotSettable,    ErrorCode::ReservedKeyword,
      ErrorCode::X3dStatement,        ErrorCode::UndefinedUse,
      ErrorCode::DuplicateProto,      ErrorCode::DuplicateInterfaceField,
      ErrorCode::IsOutsideProto,      ErrorCode::IsUnknownField,
      ErrorCode::IsTypeMismatch,      ErrorCode::IsAccessMismatch,
      ErrorCode::EmptyProtoBody,      ErrorCode::ExternProtoUnresolved,
      ErrorCode::ExternProtoMismatch, ErrorCode::NodeTypeMismatch,
      ErrorCode::RouteUnknownNode,    ErrorCode::RouteUnknownField,
      ErrorCode::RouteNotEventOut,    ErrorCode::RouteNotEventIn,
      ErrorCode::RouteTypeMismatch,   ErrorCode::InlineUnresolved,
      ErrorCode::InlineCycle,         ErrorCode::LimitNestingDepth,
      ErrorCode::LimitNodeCount,      ErrorCode::LimitStringSize,
      ErrorCode::LimitArraySize,      ErrorCode::LimitInlineDepth,
      ErrorCode::LimitInputSize,      ErrorCode::LimitDiagnostics,
      ErrorCode::LimitMemory,         ErrorCode::ScriptInterface,
      ErrorCode::RouteInNodeList,
  };
  std::set<std::string_view> names, texts;
  for (ErrorCode c : all) {
    EXPECT_NE(code_name(c), "unknown") << static_cast<int>(c);
    EXPECT_NE(message_text(c), "unknown diagnostic") << static_cast<int>(c);
    EXPECT_TRUE(names.insert(code_name(c)).second) << code_name(c);
    texts.insert(message_text(c));
  }
  EXPECT_EQ(texts.size(), std::size(all));
}

TEST(Diagnostics, FormatLeavesOutMissingPosition) {
  Diagnostic d{Severity::Warning, ErrorCode::FileNotFound, "a.wrl", 0, 0, "cannot read file"};
  EXPECT_EQ(format(d), "a.wrl: warning: cannot read file");
  d.line = 3;
  EXPECT_EQ(format(d), "a.wrl:3: warning: cannot read file");
  d.column = 7;
  d.severity = Severity::Error;
  EXPECT_EQ(format(d), "a.wrl:3:7: error: cannot read file");
  // Unnamed input: the position alone (this printed ":3:7: error: ..." before the formatter was
  // shared with hanim's).
  d.file.clear();
  EXPECT_EQ(format(d), "3:7: error: cannot read file");
}

TEST(Diagnostics, HasErrorsIgnoresWarnings) {
  std::vector<Diagnostic> ds;
  EXPECT_FALSE(has_errors(ds));
  ds.push_back(Diagnostic{Severity::Warning, ErrorCode::DuplicateField, "a", 1, 1, "x"});
  EXPECT_FALSE(has_errors(ds));
  ds.push_back(Diagnostic{Severity::Error, ErrorCode::UnknownField, "a", 1, 1, "x"});
  EXPECT_TRUE(has_errors(ds));
}

}  // namespace
}  // namespace hanim::vrml
