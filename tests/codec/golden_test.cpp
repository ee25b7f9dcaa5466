// Golden streams of format version 1 (the paper's codings), kept in tests/data/codec/. They are
// decoded and checked against values computed here, and must equal what the encoder writes
// today: a change to any byte of the format shows up as a failure. They never change: a layout
// change needs a new format version with goldens of its own (docs/FORMAT.md section 12), and
// codec goldens are write-once (golden_file.hpp: HANIM_WRITE_CODEC_GOLDEN=1 writes a missing
// one, nothing overwrites one).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "golden_file.hpp"
#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

std::filesystem::path golden_path(const std::string& name) {
  return std::filesystem::path(HANIM_TEST_DATA) / "codec" / name;
}

struct Golden {
  std::string file;
  StreamDefinition def;
  std::size_t frames;
};

// 2.5 s of the 22-joint humanoid in paper30: blocks at frames 0, 30 and 60 (15 real frames).
Golden paper30() {
  return {"golden_v1_paper30.hms",
          make_definition(*mode_from_name("paper30"), {30, 1}, t::humanoid_channels()).value(), 75};
}

// Every compression identifier of version 1 once, 6 frames per block, 14 frames (last block 2).
Golden mixed() {
  StreamDefinition def;
  def.id = 7;
  def.rate = {30000, 1001};
  def.frames_per_block = 6;
  def.nodes = default_node_pattern(6);
  def.channels = t::humanoid_channels(7);
  const Compression joints[] = {Compression::Raw,
                                Compression::Float32NodesCubic,
                                Compression::Float32NodesLinear,
                                Compression::Polar8NodesCubic,
                                Compression::Polar8NodesLinear,
                                Compression::Polar8NodesQuatCubic,
                                Compression::Polar8NodesQuatLinear};
  def.channels[0].compression = Compression::Raw;
  def.channels[1].compression = Compression::Polar8;
  for (std::size_t j = 0; j < 7; ++j) def.channels[2 + j].compression = joints[j];
  EXPECT_EQ(validate_definition(def), ErrorCode::Ok);
  return {"golden_v1_mixed.hms", def, 14};
}

void check_golden(const Golden& g) {
  const double fps = g.def.rate.fps();
  const auto clip = t::synthetic_clip(g.def.channels, g.frames, fps);
  const Bytes encoded = t::encode_clip(g.def, clip);
  const t::GoldenFile file =
      t::load_codec_golden(golden_path(g.file), encoded, t::write_codec_golden_requested());
  ASSERT_TRUE(file.problem.empty()) << file.problem;
  const Bytes& golden = file.bytes;

  // Decoded from the file alone, against values computed here.
  const t::Decoded d = t::decode_all(golden);
  ASSERT_TRUE(d.errors.empty()) << code_name(d.errors[0].code);
  ASSERT_EQ(d.definitions.size(), 1u);
  EXPECT_EQ(d.definitions[0], g.def);
  const std::size_t F = g.def.frames_per_block;
  ASSERT_EQ(d.blocks.size(), (g.frames + F - 1) / F);
  const std::size_t vpf = values_per_frame(g.def);
  std::vector<bool> is_node(F, false);
  for (const auto n : g.def.nodes) is_node[n] = true;
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const DecodedBlock& blk = d.blocks[b];
    EXPECT_EQ(blk.first_frame, b * F);
    EXPECT_EQ(blk.frame_count, std::min(F, g.frames - b * F));
    for (std::size_t f = 0; f < blk.frame_count; ++f) {
      const float* in = clip.data() + (b * F + f) * vpf;
      const auto out = blk.frame(f);
      for (std::size_t c = 0; c < g.def.channels.size(); ++c) {
        const Channel& ch = g.def.channels[c];
        const std::size_t o = value_offset(g.def, c);
        const std::size_t n = value_count(ch.type);
        const bool exact = ch.compression == Compression::Raw ||
                           ch.compression == Compression::Polar8 || is_node[f];
        if (!exact) {
          const double tol = ch.type == ChannelType::SFVec3f ? 0.02 : 0.07;
          for (std::size_t k = 0; k < n; ++k) EXPECT_NEAR(out[o + k], in[o + k], tol);
          continue;
        }
        std::vector<float> want(in + o, in + o + n);
        if (is_polar(ch.compression)) {
          const AxisAngle q = dequantize_polar(quantize_polar(t::rotation_at(want)));
          want = {q.x, q.y, q.z, q.angle};
        }
        for (std::size_t k = 0; k < n; ++k)
          EXPECT_EQ(out[o + k], want[k])
              << g.file << " block " << b << " frame " << f << " ch " << c;
      }
    }
  }

  // The file's first header, byte for byte as FORMAT.md describes it.
  ASSERT_GE(golden.size(), kPacketHeaderBytes);
  EXPECT_EQ(Bytes(golden.begin(), golden.begin() + 6), (Bytes{0x89, 'H', 'M', 'S', 1, 1}));
  // And the encoder still writes exactly these bytes.
  EXPECT_EQ(golden, encoded) << "the encoder's output changed: that is a format change";
}

TEST(codec_Golden, Paper30Version1) {
  check_golden(paper30());
}
TEST(codec_Golden, EveryCompressionVersion1) {
  check_golden(mixed());
}

}  // namespace

namespace {

// Every codec golden as it was first written (size and CRC-32C of the whole file): write-once
// means no golden ever changes, and a new one is added to this table when it is written.
TEST(codec_Golden, FilesAreTheOnesFirstWritten) {
  struct Entry {
    const char* file;
    std::size_t size;
    std::uint32_t crc;
  };
  static constexpr Entry kGoldens[] = {
      {"golden_v1_paper30.hms", 3324, 0x74897cb1}, {"golden_v1_mixed.hms", 1390, 0xf2111c03},
      {"golden_v1_keyed.hms", 3909, 0xf78ccf56},  // commit 156bf26 (range coded keyed)
      {"golden_v2_keyed.hms", 4644, 0x2ee6c287},  // bit-packed keyed (fbda369's layout)
      {"golden_v3_keyed.hms", 4219, 0x6e50e194},  // compact definition (issue 17)
      {"golden_v4_keyed.hms", 4108, 0xbcea0da1},  // compact keyed fields (issue 17)
      {"golden_v5_scene.hms", 5916, 0x40dc90a0},  // three characters in one stream (issue 17)
  };
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(golden_path(""))) {
    if (e.path().extension() != ".hms") continue;
    ++files;
    const Entry* entry = nullptr;
    for (const Entry& g : kGoldens)
      if (e.path().filename() == g.file) entry = &g;
    ASSERT_NE(entry, nullptr) << e.path() << " is not in the table of goldens";
    const t::GoldenFile f = t::load_codec_golden(e.path(), {}, false);
    ASSERT_TRUE(f.problem.empty()) << f.problem;
    EXPECT_EQ(f.bytes.size(), entry->size) << entry->file;
    EXPECT_EQ(crc32c(f.bytes), entry->crc) << entry->file;
  }
  EXPECT_EQ(files, std::size(kGoldens));
}

// The write-once rule itself, in a directory of its own.
TEST(codec_GoldenFile, WritesOnlyAMissingGoldenAndOnlyWhenAsked) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "hanim_codec_golden_file";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = dir / "g.hms";
  const Bytes first = {1, 2, 3}, second = {4, 5};

  t::GoldenFile g = t::load_codec_golden(path, first, false);
  EXPECT_FALSE(g.problem.empty());
  EXPECT_FALSE(std::filesystem::exists(path));

  g = t::load_codec_golden(path, first, true);
  EXPECT_TRUE(g.problem.empty()) << g.problem;
  EXPECT_TRUE(g.written);
  EXPECT_EQ(g.bytes, first);

  g = t::load_codec_golden(path, second, true);  // exists: never written again
  EXPECT_TRUE(g.problem.empty()) << g.problem;
  EXPECT_FALSE(g.written);
  EXPECT_EQ(g.bytes, first);
  std::filesystem::remove_all(dir);
}

// Only HANIM_WRITE_CODEC_GOLDEN=1 asks for a write; the render goldens' switch does not.
TEST(codec_GoldenFile, TheSwitchIsItsOwn) {
  const char* old_write = std::getenv("HANIM_WRITE_CODEC_GOLDEN");
  const char* old_update = std::getenv("HANIM_UPDATE_GOLDEN");
  const std::string saved_write = old_write ? old_write : "",
                    saved_update = old_update ? old_update : "";
  ::unsetenv("HANIM_WRITE_CODEC_GOLDEN");
  ::setenv("HANIM_UPDATE_GOLDEN", "1", 1);
  EXPECT_FALSE(t::write_codec_golden_requested());
  ::setenv("HANIM_WRITE_CODEC_GOLDEN", "1", 1);
  EXPECT_TRUE(t::write_codec_golden_requested());
  if (old_write)
    ::setenv("HANIM_WRITE_CODEC_GOLDEN", saved_write.c_str(), 1);
  else
    ::unsetenv("HANIM_WRITE_CODEC_GOLDEN");
  if (old_update)
    ::setenv("HANIM_UPDATE_GOLDEN", saved_update.c_str(), 1);
  else
    ::unsetenv("HANIM_UPDATE_GOLDEN");
}

}  // namespace
