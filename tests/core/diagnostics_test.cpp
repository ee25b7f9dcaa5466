// hanim::core: the one location formatter and code-table lookup every library uses.
#include <gtest/gtest.h>

#include <vector>

#include "hanim/core/diagnostics.hpp"

namespace hanim::core {
namespace {

enum class Code : std::uint16_t { A = 1, B, C = 10 };
constexpr CodeText<Code> kRows[] = {
    {Code::A, "code-a", "text of a"},
    {Code::B, "code-b", "text of b"},
    {Code::C, "code-c", "text of c"},
};
constexpr CodeTable kTable(kRows);
static_assert(kTable.distinct());
static_assert(kTable.name(Code::C) == "code-c");

TEST(CoreDiagnostics, LocationLeavesOutWhatIsNotKnown) {
  EXPECT_EQ(format_location({"a.wrl", 3, 7}), "a.wrl:3:7");
  EXPECT_EQ(format_location({"a.wrl", 3, 0}), "a.wrl:3");
  EXPECT_EQ(format_location({"a.wrl", 0, 0}), "a.wrl");
  EXPECT_EQ(format_location({"a.wrl", 0, 7}), "a.wrl");  // a column without a line means nothing
  // No file name: the position alone, without a leading ':' (vrml printed ":3:4:").
  EXPECT_EQ(format_location({"", 3, 4}), "3:4");
  EXPECT_EQ(format_location({"", 0, 0}), "");
}

TEST(CoreDiagnostics, FormatIsLocationSeverityMessage) {
  EXPECT_EQ(format(Severity::Error, {"a.wrl", 3, 7}, "bad"), "a.wrl:3:7: error: bad");
  EXPECT_EQ(format(Severity::Warning, {"", 3, 4}, "odd"), "3:4: warning: odd");
  EXPECT_EQ(format(Severity::Warning, {}, "odd"), "warning: odd");
  const Diagnostic<Code> d{Severity::Error, Code::B, "f.bvh", 2, 0, "text of b: x"};
  EXPECT_EQ(format(d), "f.bvh:2: error: text of b: x");
}

TEST(CoreDiagnostics, TableLooksUpNamesAndTexts) {
  EXPECT_EQ(kTable.name(Code::A), "code-a");
  EXPECT_EQ(kTable.text(Code::B), "text of b");
  EXPECT_EQ(kTable.find(Code::C)->name, "code-c");
  const auto outside = static_cast<Code>(5);  // not in the enum's table
  EXPECT_EQ(kTable.find(outside), nullptr);
  EXPECT_EQ(kTable.name(outside), "unknown");
  EXPECT_EQ(kTable.text(outside), "unknown diagnostic");
}

TEST(CoreDiagnostics, DistinctFindsRepeatedCodesNamesAndTexts) {
  constexpr CodeText<Code> same_code[] = {{Code::A, "x", "1"}, {Code::A, "y", "2"}};
  constexpr CodeText<Code> same_name[] = {{Code::A, "x", "1"}, {Code::B, "x", "2"}};
  constexpr CodeText<Code> same_text[] = {{Code::A, "x", "1"}, {Code::B, "y", "1"}};
  static_assert(!CodeTable(same_code).distinct());
  static_assert(!CodeTable(same_name).distinct());
  static_assert(!CodeTable(same_text).distinct());
  EXPECT_TRUE(kTable.distinct());
}

TEST(CoreDiagnostics, HasErrorsIgnoresWarnings) {
  std::vector<Diagnostic<Code>> ds;
  EXPECT_FALSE(has_errors(ds));
  ds.push_back({Severity::Warning, Code::A, "", 0, 0, "w"});
  EXPECT_FALSE(has_errors(ds));
  ds.push_back({Severity::Error, Code::B, "", 0, 0, "e"});
  EXPECT_TRUE(has_errors(ds));
  EXPECT_EQ(severity_name(Severity::Error), "error");
  EXPECT_EQ(severity_name(Severity::Warning), "warning");
}

}  // namespace
}  // namespace hanim::core
