// Humanoid recognition on the real H-Anim worlds of the corpus: each has one humanoid whose
// skeleton has the joints PROVENANCE.md counts ("Joint nodes n (m named)": the m named ones are
// the skeleton; files that name joints only by DEF count all n).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>

#include "corpus.hpp"
#include "hanim/hanim/recognize.hpp"
#include "hanim/hanim/skeleton.hpp"
#include "hanim/vrml/parser.hpp"

namespace hanim {
namespace {

TEST(CorpusHumanoids, JointCountsAgreeWithProvenance) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  std::ifstream in(test::corpus_dir() / "PROVENANCE.md");
  ASSERT_TRUE(in);
  const std::regex row(R"(^\| `(wrl/[^`]+)` \|.*)");
  const std::regex joints(R"(Humanoid x1, Joint nodes (\d+) \((\d+) named\))");
  int checked = 0;
  for (std::string line; std::getline(in, line);) {
    std::smatch m, j;
    if (!std::regex_match(line, m, row) || !std::regex_search(line, j, joints)) continue;
    std::string rel = m[1];
    SCOPED_TRACE(rel);
    auto r = vrml::parse_file((test::corpus_dir() / rel).string());
    auto found = find_humanoids(*r.scene);
    ASSERT_EQ(found.size(), 1u);
    std::size_t named = std::stoul(j[2]);
    std::size_t expected = named ? named : std::stoul(j[1]);
    EXPECT_EQ(found[0].joint_names.size(), expected);
    EXPECT_EQ(found[0].joint_parents.size(), found[0].joint_names.size());
    ASSERT_FALSE(found[0].joint_parents.empty());
    EXPECT_EQ(found[0].joint_parents[0], -1) << "the first joint is the root";
    for (std::size_t i = 1; i < found[0].joint_parents.size(); ++i)
      EXPECT_LT(found[0].joint_parents[i], static_cast<int>(i)) << "parents come first";
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

TEST(Humanoids, NancyJointOrder) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  auto r = vrml::parse_file((test::corpus_dir() / "wrl/nancy_h-anim.wrl").string());
  auto found = find_humanoids(*r.scene);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].name, "nancy");
  EXPECT_EQ(found[0].version, "1.1");
  ASSERT_GE(found[0].joint_names.size(), 3u);
  EXPECT_EQ(found[0].joint_names[0], "HumanoidRoot");
  EXPECT_EQ(found[0].joint_names[1], "sacroiliac");
  EXPECT_EQ(found[0].joint_parents[2], 1);  // l_hip under sacroiliac
}

TEST(Humanoids, SampleFigure) {
  auto r = vrml::parse_file(HANIM_SOURCE_DIR "/samples/figure.wrl");
  ASSERT_TRUE(r.ok());
  auto found = find_humanoids(*r.scene);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].version, "1.0");
  EXPECT_EQ(found[0].joint_names.size(), 17u);
}

TEST(Humanoids, RecognisedByInterfaceThroughUnresolvedExternproto) {
  const char* world = R"(#VRML V2.0 utf8
EXTERNPROTO Joint [ exposedField SFString name exposedField MFNode children ] "http://example.invalid/j.wrl#Joint"
EXTERNPROTO Humanoid [ exposedField SFString name exposedField SFString version
                       exposedField MFNode humanoidBody exposedField MFNode joints ] "urn:none"
DEF H Humanoid { name "x" version "1.1" humanoidBody [
  DEF R Joint { name "HumanoidRoot" children [ Joint { name "sacroiliac" } Joint { name "vl5" } ] } ]
  joints [ USE R ] }
)";
  auto r = vrml::parse_string(world, "ext.wrl");
  auto found = find_humanoids(*r.scene);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].joint_names, (std::vector<std::string>{"HumanoidRoot", "sacroiliac", "vl5"}));
  EXPECT_EQ(found[0].joint_parents, (std::vector<int>{-1, 0, 0}));
}

TEST(Humanoids, AGroupNamedHumanoidIsNotOne) {
  auto r = vrml::parse_string(
      "#VRML V2.0 utf8\nPROTO Humanoid [ field SFInt32 x 0 ] { Group {} }\n"
      "Humanoid {}\n",
      "h.wrl");
  EXPECT_TRUE(find_humanoids(*r.scene).empty());
}

}  // namespace
}  // namespace hanim

// The checked-in table of every corpus humanoid: name, version, LOA and the joint names in
// order. Regenerate on purpose with HANIM_UPDATE_EXPECTED=1 and review the diff by hand.
namespace hanim {
namespace {

std::string humanoid_row(const std::string& rel, const Skeleton& s,
                         const std::vector<Diagnostic>& ds) {
  std::string codes;
  for (const Diagnostic& d : ds)
    codes += (codes.empty() ? "" : ",") + std::string(code_name(d.code));
  std::string row = rel + "\t" + s.name + "\t" + s.version + "\t" +
                    std::to_string(s.joint_count()) + "\t" +
                    std::to_string(s.level_of_articulation) + "\t" +
                    std::to_string(s.segments.size()) + "\t" + (codes.empty() ? "-" : codes) + "\t";
  for (std::size_t j = 0; j < s.joint_count(); ++j)
    row += (j ? " " : "") + s.joint_names[j] + ":" +
           (s.parents[j] < 0 ? std::string("-") : std::to_string(s.parents[j]));
  return row;
}

TEST(CorpusHumanoids, EveryHumanoidMatchesTheCheckedInTable) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  const std::string table = std::string(HANIM_TEST_DATA) + "/hanim/corpus_humanoids.tsv";
  std::vector<std::string> rows;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::corpus_dir()))
    if (e.is_regular_file() && (e.path().extension() == ".wrl" || e.path().extension() == ".WRL"))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    auto parsed = vrml::parse_file(f.string());
    const std::string rel = std::filesystem::relative(f, test::corpus_dir()).generic_string();
    for (const SkeletonResult& r : build_skeletons(*parsed.scene))
      rows.push_back(humanoid_row(rel, r.skeleton, r.diagnostics));
  }
  const char* header =
      "# file\tname\tversion\tjoints\tloa\tsegments\tdiagnostics\tjoint:parent ... "
      "(HANIM_UPDATE_EXPECTED=1 regenerates; reviewed by hand)";
  if (const char* u = std::getenv("HANIM_UPDATE_EXPECTED"); u && std::string(u) == "1") {
    std::ofstream out(table);
    out << header << "\n";
    for (const std::string& r : rows) out << r << "\n";
    GTEST_SKIP() << "wrote " << table;
  }
  std::ifstream in(table);
  ASSERT_TRUE(in) << table;
  std::vector<std::string> expected;
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#') expected.push_back(line);
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i], expected[i]);
  EXPECT_GE(rows.size(), 11u) << "every humanoid world of the corpus";
}

}  // namespace
}  // namespace hanim
