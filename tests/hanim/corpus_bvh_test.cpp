// The BVH files of the shared corpus: each loads cleanly with the joint, End Site, channel and
// frame counts of tests/data/bvh/corpus_expected.tsv (taken from the corpus's PROVENANCE.md),
// writes back exactly, and survives BVH -> clip -> BVH text -> clip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "corpus.hpp"
#include "hanim/hanim/bvh.hpp"

namespace hanim {
namespace {

struct Row {
  std::size_t joints = 0, end_sites = 0, channels = 0, frames = 0;
  std::string root;
  double frame_time = 0;
};

std::map<std::string, Row> expected_table() {
  std::map<std::string, Row> rows;
  std::ifstream in(std::string(HANIM_TEST_DATA) + "/bvh/corpus_expected.tsv");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string file;
    Row r;
    fields >> file >> r.joints >> r.end_sites >> r.channels >> r.frames >> r.root >> r.frame_time;
    if (fields) rows[file] = r;
  }
  return rows;
}

std::vector<std::filesystem::path> corpus_files() {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(test::corpus_dir() / "bvh"))
    if (e.path().extension() == ".bvh") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string all(const BvhReadResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics) s += format(d) + "\n";
  return s;
}

TEST(CorpusBvh, CountsMatchTheTable) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  const auto table = expected_table();
  ASSERT_GE(table.size(), 17u);
  std::size_t seen = 0;
  for (const auto& path : corpus_files()) {
    const std::string name = path.filename().string();
    SCOPED_TRACE(name);
    auto it = table.find(name);
    ASSERT_NE(it, table.end()) << "not in corpus_expected.tsv";
    ++seen;
    const Row& want = it->second;
    auto r = read_bvh_file(path.string());
    ASSERT_TRUE(r.ok) << all(r);
    EXPECT_TRUE(r.diagnostics.empty()) << all(r);
    const auto& s = r.document.skeleton;
    EXPECT_EQ(s.joints.size(), want.joints);
    EXPECT_EQ(s.end_sites.size(), want.end_sites);
    EXPECT_EQ(s.channel_count(), want.channels);
    EXPECT_EQ(r.document.frame_count, want.frames);
    EXPECT_EQ(r.document.values.size(), want.frames * want.channels);
    ASSERT_FALSE(s.joints.empty());
    EXPECT_EQ(s.joints[0].name, want.root);
    EXPECT_NEAR(r.document.frame_time, want.frame_time, 1e-6);
  }
  EXPECT_EQ(seen, table.size()) << "a file of the table is missing from the corpus";
}

TEST(CorpusBvh, CrlfFilesHaveNoDiagnostics) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  for (const char* name : {"dme_blender_example.bvh", "fairmotion_pfnn_hierarchy.bvh"}) {
    SCOPED_TRACE(name);
    const auto path = test::corpus_dir() / "bvh" / name;
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    ASSERT_NE(text.str().find("\r\n"), std::string::npos) << "expected a CRLF file";
    auto r = read_bvh(text.str(), name);
    EXPECT_TRUE(r.ok);
    EXPECT_TRUE(r.diagnostics.empty()) << all(r);
    EXPECT_EQ(r.document.skeleton.joints.size(), 31u);
  }
}

TEST(CorpusBvh, WriteReadIsExact) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  for (const auto& path : corpus_files()) {
    SCOPED_TRACE(path.filename().string());
    auto r = read_bvh_file(path.string());
    ASSERT_TRUE(r.ok) << all(r);
    const std::string text = write_bvh(r.document);
    auto back = read_bvh(text);
    ASSERT_TRUE(back.ok) << all(back);
    EXPECT_TRUE(back.diagnostics.empty()) << all(back);
    EXPECT_TRUE(back.document == r.document);
    EXPECT_EQ(write_bvh(back.document), text);
  }
}

TEST(CorpusBvh, TruncatedFilesReportAndKeepWholeFrames) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  std::ifstream in(test::corpus_dir() / "bvh" / "cmu_01_01.bvh", std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  ASSERT_GT(text.size(), 1000u);
  // The data starts after the "Frame Time:" line.
  const std::size_t data = text.find('\n', text.find("Frame Time:")) + 1;
  const std::size_t last_value = text.find_last_of(" \t", text.size() - 3) + 1;
  // Densely through the hierarchy (cheap: parsing stops at the cut), then 100 cuts in the data.
  std::vector<std::size_t> cuts;
  for (std::size_t n = 0; n <= data + 200; n += 7) cuts.push_back(n);
  for (std::size_t n = data + 200; n < last_value; n += (last_value - data) / 100)
    cuts.push_back(n);
  cuts.push_back(last_value - 1);
  for (std::size_t n : cuts) {
    SCOPED_TRACE(n);
    auto r = read_bvh(std::string_view(text).substr(0, n));
    ASSERT_FALSE(r.diagnostics.empty());
    EXPECT_EQ(r.document.values.size(),
              r.document.frame_count * r.document.skeleton.channel_count());
    if (n <= data) continue;
    // Inside the data: every complete row is kept, with a warning; usable once there is one.
    const auto rows =
        static_cast<std::size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(data),
                                            text.begin() + static_cast<std::ptrdiff_t>(n), '\n'));
    EXPECT_GE(r.document.frame_count, rows);
    EXPECT_LE(r.document.frame_count, rows + 1);
    EXPECT_EQ(r.ok, r.document.frame_count > 0) << all(r);
  }
}

bool near_rel(float a, float b, float rel) {
  return std::fabs(a - b) <= rel * std::max(1.0f, std::max(std::fabs(a), std::fabs(b)));
}

TEST(CorpusBvh, ClipRoundTrip) {
  HANIM_REQUIRE_CORPUS_OR_SKIP();
  for (const auto& path : corpus_files()) {
    SCOPED_TRACE(path.filename().string());
    auto r = read_bvh_file(path.string());
    ASSERT_TRUE(r.ok) << all(r);
    const Clip clip = bvh_to_clip(r.document);
    ASSERT_EQ(clip.frame_count, r.document.frame_count);
    ASSERT_EQ(clip.rotations.size(), clip.frame_count * clip.joint_count());
    BvhDocument doc;
    std::vector<Diagnostic> diags;
    ASSERT_TRUE(clip_to_bvh(clip, r.document.skeleton, doc, diags));
    auto reread = read_bvh(write_bvh(doc));
    ASSERT_TRUE(reread.ok) << all(reread);
    const Clip again = bvh_to_clip(reread.document);
    ASSERT_EQ(again.joint_names, clip.joint_names);
    ASSERT_EQ(again.joint_parents, clip.joint_parents);
    ASSERT_EQ(again.rotations.size(), clip.rotations.size());
    ASSERT_EQ(again.translations.size(), clip.translations.size());
    EXPECT_NEAR(again.frame_rate, clip.frame_rate, 1e-9 * clip.frame_rate);
    float worst = 0;
    std::size_t worst_at = 0;
    for (std::size_t i = 0; i < clip.rotations.size(); ++i) {
      const float a = angle_between(clip.rotations[i], again.rotations[i]);
      if (a > worst) {
        worst = a;
        worst_at = i;
      }
    }
    EXPECT_LE(worst, 1e-5f) << "frame " << worst_at / clip.joint_count() << " joint "
                            << clip.joint_names[worst_at % clip.joint_count()];
    std::size_t bad = 0;
    auto check = [&bad](Vec3 a, Vec3 b) {
      bad += !(near_rel(a.x, b.x, 1e-4f) && near_rel(a.y, b.y, 1e-4f) && near_rel(a.z, b.z, 1e-4f));
    };
    for (std::size_t f = 0; f < clip.frame_count; ++f)
      check(clip.root_translation[f], again.root_translation[f]);
    for (std::size_t i = 0; i < clip.translations.size(); ++i)
      check(clip.translations[i], again.translations[i]);
    EXPECT_EQ(bad, 0u);
  }
}

}  // namespace
}  // namespace hanim
