// Golden streams of format version 1, kept in tests/data/codec/. They are decoded and checked
// against values computed here, and must equal what the encoder writes today: a change to any
// byte of the format shows up as a failure. To regenerate after an intended change (which also
// needs a new format version, see docs/FORMAT.md "Version policy"):
//   HANIM_UPDATE_GOLDEN=1 ./hanim_codec_tests --gtest_filter='codec_Golden*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

std::filesystem::path golden_path(const std::string& name) {
  return std::filesystem::path(HANIM_TEST_DATA) / "codec" / name;
}

bool update_requested() {
  const char* env = std::getenv("HANIM_UPDATE_GOLDEN");
  return env != nullptr && std::string(env) == "1";
}

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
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
  const auto path = golden_path(g.file);
  if (update_requested()) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(encoded.data()), std::streamsize(encoded.size()));
    ASSERT_TRUE(out.good()) << "cannot write " << path;
  }
  const Bytes golden = read_file(path);
  ASSERT_FALSE(golden.empty()) << path << " is missing; run with HANIM_UPDATE_GOLDEN=1";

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
