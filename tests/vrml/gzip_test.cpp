// gzip-compressed worlds (clause 4.2.1 allows them): detected by magic bytes, inflated as read.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hanim/vrml/parser.hpp"
#include "vrml_test_util.hpp"

namespace hanim::vrml {
namespace {

using namespace test_util;

namespace fs = std::filesystem;

const std::string kWorld =
    "#VRML V2.0 utf8 zipped\n"
    "DEF T Transform { translation 1 2 3 children [ Shape { geometry Box {} } ] }\n"
    "Group {}\n";

TEST(Gzip, CompressedWorldFromAFile) {
  TempDir dir;
  std::string path = dir.write("w.wrl.gz", gzip(kWorld));
  auto r = parse_file(path);
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->header_comment, "zipped");
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[0]->def_name, "T");
  EXPECT_EQ(*roots[0]->get("translation"), Value(Vec3f{1, 2, 3}));
  EXPECT_EQ(r.bytes_read, kWorld.size());  // decompressed bytes
}

TEST(Gzip, DetectedByContentNotByName) {
  TempDir dir;
  std::string path = dir.write("plain-name.wrl", gzip(kWorld));
  auto r = parse_file(path);
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

TEST(Gzip, UncompressedFileNamedGz) {
  TempDir dir;
  std::string path = dir.write("w.wrl.gz", kWorld);
  auto r = parse_file(path);
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

TEST(Gzip, ThroughParseString) {
  std::string z = gzip(kWorld);
  auto r = parse_string(z, "mem.wrl.gz");
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  EXPECT_EQ(r.scene->roots().size(), 2u);
}

TEST(Gzip, LargeWorldAcrossManyBuffers) {
  std::string text = "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coordIndex [\n";
  const int n = 300000;
  for (int i = 0; i < n; ++i) text += std::to_string(i % 1000) + (i % 10 == 9 ? "\n" : " ");
  text += "] } }\nBogus {}\n";
  TempDir dir;
  std::string path = dir.write("big.wrl.gz", gzip(text));
  auto r = parse_file(path);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnknownNodeType);
  EXPECT_EQ(r.diagnostics[0].line, 3u + n / 10 + 1);
  const Node* ifs = std::get<Node*>(*r.scene->roots()[0]->get("geometry"));
  const auto& idx = std::get<std::vector<std::int32_t>>(*ifs->get("coordIndex"));
  ASSERT_EQ(idx.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(idx[123456], 456);
  EXPECT_EQ(r.bytes_read, text.size());
}

TEST(Gzip, ConcatenatedMembersAreOneStream) {
  TempDir dir;
  std::string path =
      dir.write("two.wrl.gz", gzip("#VRML V2.0 utf8\nGroup {}\n") + gzip("Transform {}\n"));
  auto r = parse_file(path);
  ASSERT_TRUE(r.diagnostics.empty()) << dump(r.diagnostics);
  auto roots = r.scene->roots();
  ASSERT_EQ(roots.size(), 2u);
  EXPECT_EQ(roots[1]->type->name, "Transform");
}

TEST(Gzip, TruncatedStreamIsAGzipError) {
  std::string z = gzip(kWorld);
  TempDir dir;
  std::string path = dir.write("cut.wrl.gz", z.substr(0, z.size() - 12));  // trailer and more
  auto r = parse_file(path);
  bool found = false;
  for (const auto& d : r.diagnostics)
    if (d.code == ErrorCode::GzipError) {
      found = true;
      EXPECT_EQ(d.severity, Severity::Error);
      EXPECT_EQ(d.file, path);
      EXPECT_EQ(d.message.rfind("corrupt gzip data: the stream ends early, at line ", 0), 0u)
          << d.message;
    }
  EXPECT_TRUE(found) << dump(r.diagnostics);
  EXPECT_FALSE(r.ok());
}

TEST(Gzip, TruncatedRightAfterTheHeader) {
  std::string z = gzip(kWorld);
  TempDir dir;
  std::string path = dir.write("cut.wrl.gz", z.substr(0, 10));
  auto r = parse_file(path);
  ASSERT_FALSE(r.diagnostics.empty());
  bool found = false;
  for (const auto& d : r.diagnostics) found = found || d.code == ErrorCode::GzipError;
  EXPECT_TRUE(found) << dump(r.diagnostics);
}

TEST(Gzip, CorruptDataIsAGzipError) {
  std::string z = gzip(kWorld);
  for (std::size_t i = 12; i < z.size() - 8; ++i) z[i] = static_cast<char>(z[i] ^ 0x5A);
  TempDir dir;
  std::string path = dir.write("bad.wrl.gz", z);
  auto r = parse_file(path);
  bool found = false;
  for (const auto& d : r.diagnostics) found = found || d.code == ErrorCode::GzipError;
  EXPECT_TRUE(found) << dump(r.diagnostics);
  EXPECT_FALSE(r.ok());
}

// Damage that still inflates shows only at the member's CRC at its end, after the garbled text
// was parsed. The gzip error comes first and once; the garbled text's diagnostics (here one per
// line) are left out instead of coming before it.
TEST(Gzip, GarbledTextIsReportedAsOneGzipErrorFirst) {
  std::string good = "#VRML V2.0 utf8\n", garbled = good;
  for (int i = 0; i < 40; ++i) {
    good += "Group {}\n";
    garbled += "Gr@up ]}\n";
  }
  std::string z = gzip(garbled);
  // The trailer's CRC-32 is that of the intended text: the stream is damaged, not the text.
  const uLong crc =
      crc32(0, reinterpret_cast<const Bytef*>(good.data()), static_cast<uInt>(good.size()));
  for (int k = 0; k < 4; ++k) z[z.size() - 8 + k] = static_cast<char>((crc >> (8 * k)) & 0xff);
  TempDir dir;
  std::string path = dir.write("garbled.wrl.gz", z);
  auto r = parse_file(path);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.code, ErrorCode::GzipError);
  EXPECT_EQ(d.line, 42u);
  EXPECT_EQ(d.message,
            "corrupt gzip data: incorrect data check, at line 42 of the inflated text; 120 "
            "diagnostic(s) of that text left out: it cannot be trusted");
  EXPECT_FALSE(r.ok());
}

TEST(Gzip, FlippedByteInABigWorldGivesOneGzipErrorFirst) {
  std::string text = "#VRML V2.0 utf8\n";
  for (int i = 0; i < 3000; ++i)
    text += "Transform { translation " + std::to_string(i) +
            " 0 0 children Shape { geometry "
            "Sphere { radius " +
            std::to_string(i % 7 + 1) + " } } }\n";
  std::string z = gzip(text);
  for (std::size_t at : {z.size() / 3, z.size() / 2, 2 * z.size() / 3}) {
    std::string bad = z;
    bad[at] = static_cast<char>(bad[at] ^ 0x24);
    TempDir dir;
    std::string path = dir.write("flip.wrl.gz", bad);
    auto r = parse_file(path);
    ASSERT_FALSE(r.diagnostics.empty()) << at;
    EXPECT_EQ(r.diagnostics[0].code, ErrorCode::GzipError) << at << "\n" << dump(r.diagnostics);
    EXPECT_EQ(r.diagnostics.size(), 1u) << at << "\n" << dump(r.diagnostics);
  }
}

TEST(Gzip, OnlyTheMagicBytes) {
  TempDir dir;
  std::string path = dir.write("magic.wrl.gz", std::string("\x1f\x8b", 2));
  auto r = parse_file(path);
  EXPECT_FALSE(r.ok());
  ASSERT_FALSE(r.diagnostics.empty());
}

TEST(Gzip, CompressedEmptyFileIsAnEmptyFile) {
  TempDir dir;
  std::string path = dir.write("empty.wrl.gz", gzip(""));
  auto r = parse_file(path);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::BadHeader);
  EXPECT_EQ(r.diagnostics[0].message, "missing or malformed '#VRML V2.0 utf8' header: empty file");
}

TEST(Gzip, CompressedVrml1IsUnsupported) {
  TempDir dir;
  std::string path = dir.write("v1.wrl.gz", gzip("#VRML V1.0 ascii\nSeparator {}\n"));
  auto r = parse_file(path);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::UnsupportedVersion);
}

TEST(Gzip, DecompressedSizeCountsAgainstTheInputLimit) {
  // A small file that inflates to far more than the limit (a "zip bomb").
  std::string text = "#VRML V2.0 utf8\n" + std::string(4u << 20, ' ') + "Group {}\n";
  std::string z = gzip(text);
  ASSERT_LT(z.size(), 64u * 1024);
  TempDir dir;
  std::string path = dir.write("bomb.wrl.gz", z);
  ParseOptions options;
  options.limits.max_input_bytes = 1u << 20;
  auto r = parse_file(path, options);
  ASSERT_EQ(r.diagnostics.size(), 1u) << dump(r.diagnostics);
  EXPECT_EQ(r.diagnostics[0].code, ErrorCode::LimitInputSize);
  EXPECT_EQ(r.diagnostics[0].message, "input too large: 1048576 bytes");
  EXPECT_TRUE(r.scene->roots().empty());
}

}  // namespace
}  // namespace hanim::vrml
