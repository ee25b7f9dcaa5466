// The wire vocabulary: error codes, packet headers, channel definitions and their validation,
// node patterns and mode names.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
using hanim::codec::test::humanoid_channels;

StreamDefinition paper30() {
  return make_definition(*mode_from_name("paper30"), {30, 1}, humanoid_channels()).value();
}

TEST(codec_ErrorCodes, NamesAndTextsAreUniqueAndSet) {
  std::set<std::string_view> names, texts;
  for (int v = 0; v < 64; ++v) {
    const auto code = static_cast<ErrorCode>(v);
    if (code_name(code) == "unknown") continue;
    EXPECT_TRUE(names.insert(code_name(code)).second) << code_name(code);
    EXPECT_TRUE(texts.insert(message_text(code)).second) << message_text(code);
  }
  EXPECT_EQ(names.size(), 25u);
  EXPECT_EQ(code_name(ErrorCode::PayloadCrcMismatch), "payload-crc-mismatch");
  EXPECT_EQ(message_text(ErrorCode::Truncated), "stream ended inside a packet");
  EXPECT_EQ(code_name(static_cast<ErrorCode>(999)), "unknown");
  EXPECT_EQ(severity(ErrorCode::BlocksMissing), Severity::Warning);
  EXPECT_EQ(severity(ErrorCode::UnknownPacketType), Severity::Warning);
  EXPECT_EQ(severity(ErrorCode::PayloadCrcMismatch), Severity::Error);
}

TEST(codec_PacketHeader, RoundTripAndLayout) {
  const std::vector<std::uint8_t> payload = {1, 2, 3, 4, 5};
  std::vector<std::uint8_t> out;
  ASSERT_EQ(append_packet(PacketType::Data, payload, out), ErrorCode::Ok);
  ASSERT_EQ(out.size(), kPacketHeaderBytes + payload.size());
  EXPECT_EQ(out[0], 0x89);
  EXPECT_EQ(out[1], 'H');
  EXPECT_EQ(out[2], 'M');
  EXPECT_EQ(out[3], 'S');
  EXPECT_EQ(out[4], kFormatVersion);  // version: the newest by default
  EXPECT_EQ(out[5], 2);               // data
  EXPECT_EQ(out[6] | out[7], 0);
  EXPECT_EQ(out[8], 5);  // little-endian length
  EXPECT_EQ(out[9] | out[10] | out[11], 0);
  const auto h = parse_packet_header(out);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->payload_length, 5u);
  EXPECT_EQ(h->type, 2);
  EXPECT_EQ(h->header_crc, crc32c(std::span(out).first(12)));
  EXPECT_EQ(h->packet_crc, crc32c(std::span(out).subspan(20), crc32c(std::span(out).first(16))));

  out[8] ^= 0x10;
  EXPECT_EQ(parse_packet_header(out).error(), ErrorCode::HeaderCrcMismatch);
  out[0] = 0;
  EXPECT_EQ(parse_packet_header(out).error(), ErrorCode::SkippedBytes);
  EXPECT_EQ(parse_packet_header(std::span(out).first(19)).error(), ErrorCode::InvalidArgument);
}

TEST(codec_Definition, PayloadRoundTrip) {
  for (const char* name : {"raw", "paper30", "paper15", "paper6", "paper30q", "paper15q"}) {
    const auto def = make_definition(*mode_from_name(name), {30, 1}, humanoid_channels());
    ASSERT_TRUE(def.ok()) << name;
    std::vector<std::uint8_t> payload;
    append_definition_payload(*def, payload);
    EXPECT_EQ(payload.size(), definition_packet_sizes(*def).payload_bytes);
    const auto back = parse_definition_payload(payload);
    ASSERT_TRUE(back.ok()) << name << " " << code_name(back.error());
    EXPECT_EQ(*back, *def) << name;
  }
}

TEST(codec_Definition, ParseRejectsEveryTruncationAndTrailingBytes) {
  std::vector<std::uint8_t> payload;
  append_definition_payload(paper30(), payload);
  for (std::size_t n = 0; n < payload.size(); ++n)
    EXPECT_EQ(parse_definition_payload(std::span(payload).first(n)).error(),
              ErrorCode::BadDefinition)
        << n;
  payload.push_back(0);
  EXPECT_EQ(parse_definition_payload(payload).error(), ErrorCode::BadDefinition);
}

TEST(codec_Definition, ParseChecksDataSizeField) {
  std::vector<std::uint8_t> payload;
  const StreamDefinition def = paper30();
  append_definition_payload(def, payload);
  // First channel entry starts after id, rate, F, K, nodes, N; its data size follows its id.
  const std::size_t entry = 2 + 4 + 4 + 2 + 2 + 2 * def.nodes.size() + 2;
  EXPECT_EQ(payload[entry + 2], 132);  // root position: 11 nodes x 12 bytes
  payload[entry + 2] = 133;
  EXPECT_EQ(parse_definition_payload(payload).error(), ErrorCode::BadDefinition);
}

TEST(codec_Definition, ParseBoundsCountsBeforeAllocating) {
  // A payload claiming 4096 frames, 4096 nodes and nothing else: rejected, no huge allocation.
  std::vector<std::uint8_t> p = {1, 0, 30, 0, 0, 0, 1, 0, 0, 0, 0x00, 0x10, 0x00, 0x10};
  EXPECT_EQ(parse_definition_payload(p).error(), ErrorCode::BadDefinition);
  p[10] = 0xFF;  // 0x10FF frames: over the cap
  EXPECT_EQ(parse_definition_payload(p).error(), ErrorCode::LimitExceeded);
}

// Version 3's compact definition (FORMAT.md 4.2): the same definitions as versions 1 and 2,
// whatever their names, identifiers, compressions and node patterns.
std::vector<StreamDefinition> v3_definitions() {
  std::vector<StreamDefinition> defs;
  for (const char* name : {"raw", "paper30", "paper6", "paper15q", "keyed"})
    defs.push_back(
        make_definition(*mode_from_name(name), {30000, 1001}, humanoid_channels()).value());
  StreamDefinition odd = defs.back();
  odd.frames_per_block = 40;
  odd.nodes = {0, 1, 7, 39};                // not the default pattern: sent explicitly
  odd.channels[0].name = "mixamorig:Hips";  // a literal, then prefixes shared with it
  odd.channels[1].name = "mixamorig:Hips";
  odd.channels[2].name = "mixamorig:LeftHandMiddle1";  // prefix + a literal suffix
  odd.channels[3].name = "mixamorig:LeftArm";          // prefix + a table suffix
  odd.channels[4].name = "Hips";                       // a table name
  odd.channels[5].id = 700;                            // identifiers out of sequence
  odd.channels[6].id = 900;
  odd.channels[7].name = std::string(255, 'x');  // the longest name
  odd.channels.push_back({65535, "Toes_R", ChannelType::SFVec3f, ChannelClass::JointTranslation,
                          Compression::KeyedVec});
  EXPECT_EQ(validate_definition(odd), ErrorCode::Ok);
  defs.push_back(odd);
  return defs;
}

TEST(codec_DefinitionV3, PayloadRoundTripAndSize) {
  for (const StreamDefinition& def : v3_definitions()) {
    std::vector<std::uint8_t> payload;
    append_definition_payload(def, payload, kFormatVersion3);
    EXPECT_EQ(payload.size(), definition_packet_sizes(def, kFormatVersion3).payload_bytes);
    const auto back = parse_definition_payload(payload, {}, kFormatVersion3);
    ASSERT_TRUE(back.ok()) << code_name(back.error());
    EXPECT_EQ(*back, def);
    // Without the version (net's catalog): found by trying version 1's layout first.
    EXPECT_EQ(parse_definition_payload(payload).value(), def);
    std::vector<std::uint8_t> v2;
    append_definition_payload(def, v2, kFormatVersion2);
    EXPECT_LT(payload.size(), v2.size());
  }
  // The keyed humanoid of 23 channels: 2 id + 5 rate (30000, 1001) + 1 F + 1 flags + 1 N, then
  // per channel a flags byte and a table index, plus the first two channels' compressions
  // (0x41, then 0x40): 10 + 46 + 2 = 58 bytes.
  std::vector<std::uint8_t> payload;
  append_definition_payload(v3_definitions()[4], payload, kFormatVersion3);
  EXPECT_EQ(payload.size(), 58u);
}

TEST(codec_DefinitionV3, ParseRejectsEveryTruncationTrailingBytesAndBadFields) {
  for (const StreamDefinition& def : v3_definitions()) {
    std::vector<std::uint8_t> payload;
    append_definition_payload(def, payload, kFormatVersion3);
    for (std::size_t n = 0; n < payload.size(); ++n)
      EXPECT_FALSE(parse_definition_payload(std::span(payload).first(n), {}, kFormatVersion3).ok())
          << n;
    payload.push_back(0);
    EXPECT_EQ(parse_definition_payload(payload, {}, kFormatVersion3).error(),
              ErrorCode::BadDefinition);
  }
  std::vector<std::uint8_t> p;
  append_definition_payload(v3_definitions()[4], p, kFormatVersion3);
  // id 1 0, rate 0xB0 0xEA 0x01 (30000) 0xE9 0x07 (1001), F 30, flags 0, N 23, then channel 0.
  ASSERT_EQ(p[6], 0x07);
  ASSERT_EQ(p[10], 0x04);  // channel 0: class 1, compression follows
  auto bad = [&](std::size_t at, std::uint8_t value, ErrorCode want) {
    std::vector<std::uint8_t> q = p;
    q[at] = value;
    EXPECT_EQ(parse_definition_payload(q, {}, kFormatVersion3).error(), want) << at;
  };
  bad(8, 0x02, ErrorCode::BadDefinition);            // a reserved definition flag
  bad(10, 0x00, ErrorCode::BadDefinition);           // the first channel without a compression
  bad(10, 0x24, ErrorCode::BadDefinition);           // a reserved channel flag
  bad(10, 0x14, ErrorCode::BadDefinition);           // the first channel with a prefix
  bad(11, 0x7F, ErrorCode::UnsupportedCompression);  // a reserved compression
  bad(12, 246, ErrorCode::BadDefinition);            // past the name table
  bad(7, 0, ErrorCode::BadDefinition);               // F = 0
  bad(9, 0x80, ErrorCode::BadDefinition);            // N's varint runs on
}

TEST(codec_DefinitionV3, NameTableIsFrozen) {
  const auto table = definition_name_table();
  ASSERT_EQ(table.size(), 246u);
  EXPECT_EQ(table[0], "HumanoidRoot");
  EXPECT_EQ(table[93], "r_pinky3");
  EXPECT_EQ(table[94], "humanoid_root");
  EXPECT_EQ(table[139], "Hips");
  EXPECT_EQ(table[245], "Toes_R");
  std::set<std::string_view> unique(table.begin(), table.end());
  EXPECT_EQ(unique.size(), table.size());
}

// The stream fuzzer's version 3 seed (tests/fuzz/seeds/stream, written by hand from FORMAT.md
// 4.2) is the stream it was meant to be: explicit nodes, a literal name, a shared prefix, a
// table name, an identifier out of sequence, the definition sent again unchanged, two blocks.
TEST(codec_DefinitionV3, FuzzSeedIsTheStreamItSaysItIs) {
  const auto path = std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "fuzz" / "seeds" /
                    "stream" / "v3_every_definition_field.hms";
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  ASSERT_FALSE(bytes.empty()) << path;
  const hanim::codec::test::Decoded d = hanim::codec::test::decode_all(bytes);
  ASSERT_TRUE(d.errors.empty()) << code_name(d.errors[0].code);
  ASSERT_EQ(d.definitions.size(), 1u);
  const StreamDefinition& def = d.definitions[0];
  EXPECT_EQ(def.id, 7);
  EXPECT_EQ(def.frames_per_block, 3);
  EXPECT_EQ(def.nodes, (std::vector<std::uint16_t>{0, 2}));
  ASSERT_EQ(def.channels.size(), 3u);
  EXPECT_EQ(def.channels[0].name, "mixamorig:Hips");
  EXPECT_EQ(def.channels[0].id, 5);
  EXPECT_EQ(def.channels[1].name, "mixamorig:Hips");
  EXPECT_EQ(def.channels[1].compression, Compression::Polar8);
  EXPECT_EQ(def.channels[2].name, "LeftArm");
  EXPECT_EQ(def.channels[2].id, 7);
  ASSERT_EQ(d.blocks.size(), 2u);
  EXPECT_EQ(d.blocks[1].first_frame, 3u);
  EXPECT_EQ(d.blocks[0].format_version, kFormatVersion3);
}

TEST(codec_Definition, Validation) {
  const StreamDefinition good = paper30();
  EXPECT_EQ(validate_definition(good), ErrorCode::Ok);
  auto with = [&](auto change) {
    StreamDefinition d = good;
    change(d);
    return validate_definition(d);
  };
  EXPECT_EQ(with([](auto& d) { d.channels[3].id = d.channels[2].id; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[3].name = ""; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[3].name = "l hip"; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[3].name = std::string(256, 'a'); }),
            ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[0].type = ChannelType::SFRotation; }),
            ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[0].compression = Compression::Polar8; }),
            ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[2].type = static_cast<ChannelType>(7); }),
            ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels[2].compression = static_cast<Compression>(0x20); }),
            ErrorCode::UnsupportedCompression);
  EXPECT_EQ(with([](auto& d) { d.rate.denominator = 0; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.nodes = {0, 2, 2, 29}; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.nodes = {1, 29}; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.nodes = {0, 28}; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.nodes.clear(); }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.channels.clear(); }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) { d.frames_per_block = 0; }), ErrorCode::BadDefinition);
  EXPECT_EQ(with([](auto& d) {
              d.frames_per_block = 5000;
              d.nodes = {0, 4999};
            }),
            ErrorCode::LimitExceeded);
  EXPECT_EQ(with([](auto& d) { d.channels.resize(kMaxChannels + 1, d.channels[2]); }),
            ErrorCode::LimitExceeded);
  Limits small;
  small.max_payload_bytes = 900;  // paper30 needs 12 + 915
  EXPECT_EQ(validate_definition(good, small), ErrorCode::LimitExceeded);
  small = {};
  small.max_block_values = 30 * 91 - 1;
  EXPECT_EQ(validate_definition(good, small), ErrorCode::LimitExceeded);
}

TEST(codec_NodePatterns, PaperPatternsAndSixFrames) {
  using V = std::vector<std::uint16_t>;
  EXPECT_EQ(default_node_pattern(30), (V{0, 2, 5, 8, 11, 14, 18, 21, 24, 27, 29}));
  EXPECT_EQ(default_node_pattern(15), (V{0, 2, 5, 9, 12, 14}));
  EXPECT_EQ(default_node_pattern(6), (V{0, 2, 3, 5}));
  EXPECT_EQ(default_node_pattern(1), (V{0}));
  EXPECT_EQ(default_node_pattern(4), (V{0, 1, 2, 3}));
  EXPECT_EQ(default_node_pattern(5), (V{0, 2, 4}));
  EXPECT_TRUE(default_node_pattern(0).empty());
}

TEST(codec_NodePatterns, EveryBlockLengthGivesAValidPattern) {
  for (std::uint32_t f = 1; f <= kMaxFramesPerBlock; ++f) {
    StreamDefinition d = paper30();
    d.frames_per_block = static_cast<std::uint16_t>(f);
    d.nodes = default_node_pattern(d.frames_per_block);
    Limits big;
    big.max_block_values = 1u << 24;
    big.max_payload_bytes = kMaxPayloadBytes;
    ASSERT_EQ(validate_definition(d, big), ErrorCode::Ok) << f;
    if (f >= 5) {  // end intervals of 2 frames, interior of 3 or 4 (the paper's spacing)
      EXPECT_EQ(d.nodes[1], 2);
      EXPECT_EQ(d.nodes[d.nodes.size() - 2], f - 3);
      for (std::size_t i = 2; i < d.nodes.size() - 1; ++i) {
        EXPECT_GE(d.nodes[i] - d.nodes[i - 1], 1) << f;
        EXPECT_LE(d.nodes[i] - d.nodes[i - 1], 4) << f;
      }
    }
  }
}

TEST(codec_Modes, NamesAndCompressions) {
  EXPECT_EQ(mode_from_name("paper30"), (Mode{Method::Paper, 30, Interpolation::Cubic}));
  EXPECT_EQ(mode_from_name("paper15q"), (Mode{Method::PaperQuaternion, 15, Interpolation::Cubic}));
  EXPECT_EQ(mode_from_name("raw")->method, Method::Raw);
  EXPECT_FALSE(mode_from_name("paper31").has_value());
  const Mode p{Method::Paper, 30, Interpolation::Cubic};
  EXPECT_EQ(compression_for(p, ChannelClass::RootPosition), Compression::Float32NodesCubic);
  EXPECT_EQ(compression_for(p, ChannelClass::RootOrientation), Compression::Polar8);
  EXPECT_EQ(compression_for(p, ChannelClass::JointRotation), Compression::Polar8NodesCubic);
  const Mode l{Method::Paper, 30, Interpolation::Linear};
  EXPECT_EQ(compression_for(l, ChannelClass::JointRotation), Compression::Polar8NodesLinear);
  EXPECT_EQ(compression_for(l, ChannelClass::RootPosition), Compression::Float32NodesLinear);
  const Mode q{Method::PaperQuaternion, 15, Interpolation::Cubic};
  EXPECT_EQ(compression_for(q, ChannelClass::JointRotation), Compression::Polar8NodesQuatCubic);
  EXPECT_EQ(compression_name(Compression::Polar8NodesCubic), "polar8-nodes-cubic");
  EXPECT_EQ(compression_name(static_cast<Compression>(0x42)), "reserved");
}

}  // namespace
