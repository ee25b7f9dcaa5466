// The paper's Table 1, exactly: a 22-joint humanoid (HumanoidRoot + 21 joints = 23 channels:
// root position, root orientation, 21 joint rotations) in 1-second blocks. "Payload" is the
// channel data Table 1 counts; the packet and block headers are reported beside it.
#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
using hanim::codec::test::humanoid_channels;

StreamDefinition def_of(const char* mode, std::uint16_t frames_per_block, std::uint32_t fps) {
  Mode m = *mode_from_name(mode);
  m.frames_per_block = frames_per_block;
  return make_definition(m, {fps, 1}, humanoid_channels()).value();
}

TEST(codec_Table1, ChannelLayout) {
  const auto ch = humanoid_channels();
  ASSERT_EQ(ch.size(), 23u);
  EXPECT_EQ(ch[0].channel_class, ChannelClass::RootPosition);
  EXPECT_EQ(ch[1].channel_class, ChannelClass::RootOrientation);
  for (std::size_t i = 2; i < ch.size(); ++i)
    EXPECT_EQ(ch[i].channel_class, ChannelClass::JointRotation);
  // 12 bytes root position + 22 SFRotations x 16 bytes per uncompressed frame.
  EXPECT_EQ(values_per_frame(def_of("raw", 30, 30)) * 4, 364u);
}

TEST(codec_Table1, UncompressedPayload) {
  EXPECT_EQ(data_packet_sizes(def_of("raw", 30, 30)).payload_bytes, 10920u);  // 30 fps
  EXPECT_EQ(data_packet_sizes(def_of("raw", 15, 15)).payload_bytes, 5460u);   // 15 fps
}

TEST(codec_Table1, CompressedPayload) {
  const StreamDefinition p30 = def_of("paper30", 30, 30);
  EXPECT_EQ(data_packet_sizes(p30).payload_bytes, 11u * 12 + 30 * 3 + 21 * 11 * 3);
  EXPECT_EQ(data_packet_sizes(p30).payload_bytes, 915u);
  EXPECT_EQ(channel_data_size(p30, p30.channels[0]), 132u);
  EXPECT_EQ(channel_data_size(p30, p30.channels[1]), 90u);
  EXPECT_EQ(channel_data_size(p30, p30.channels[2]), 33u);

  const StreamDefinition p15 = def_of("paper15", 15, 15);
  EXPECT_EQ(data_packet_sizes(p15).payload_bytes, 6u * 12 + 15 * 3 + 21 * 6 * 3);
  EXPECT_EQ(data_packet_sizes(p15).payload_bytes, 495u);
  // The quaternion variant sends the same bytes.
  EXPECT_EQ(data_packet_sizes(def_of("paper30q", 30, 30)).payload_bytes, 915u);
  EXPECT_EQ(data_packet_sizes(def_of("paper15q", 15, 15)).payload_bytes, 495u);
}

TEST(codec_Table1, HeadersAreReportedSeparately) {
  const PacketSizes s = data_packet_sizes(def_of("paper30", 30, 30));
  EXPECT_EQ(s.header_bytes, kPacketHeaderBytes + kBlockHeaderBytes);
  EXPECT_EQ(s.header_bytes, 32u);
  EXPECT_EQ(s.packet_bytes, 915u + 32u);
}

// The sizes the encoder returns are the bytes it really writes, and the decoder agrees.
TEST(codec_Table1, EncodedPacketsHaveTheseSizes) {
  struct Row {
    const char* mode;
    std::uint16_t frames;
    std::uint32_t fps;
    std::size_t payload;
  };
  for (const Row& row : {Row{"raw", 30, 30, 10920}, Row{"raw", 15, 15, 5460},
                         Row{"paper30", 30, 30, 915}, Row{"paper15", 15, 15, 495}}) {
    const StreamDefinition def = def_of(row.mode, row.frames, row.fps);
    auto enc = Encoder::create(def);
    ASSERT_TRUE(enc.ok());
    std::vector<std::uint8_t> out;
    const PacketSizes d = enc->write_definition(out);
    EXPECT_EQ(d.packet_bytes, out.size());
    const std::size_t after_definition = out.size();
    const auto clip = hanim::codec::test::synthetic_clip(def.channels, row.frames, row.fps);
    const auto sizes = enc->encode_block(clip, out);
    ASSERT_TRUE(sizes.ok());
    EXPECT_EQ(sizes->payload_bytes, row.payload) << row.mode;
    EXPECT_EQ(sizes->header_bytes, 32u);
    EXPECT_EQ(out.size() - after_definition, row.payload + 32) << row.mode;

    const auto decoded = hanim::codec::test::decode_all(out);
    ASSERT_EQ(decoded.blocks.size(), 1u);
    EXPECT_EQ(decoded.blocks[0].payload_bytes, row.payload);
    EXPECT_EQ(decoded.blocks[0].packet_bytes, row.payload + 32);
    EXPECT_TRUE(decoded.errors.empty());
  }
}

}  // namespace
