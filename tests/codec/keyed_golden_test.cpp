// The golden streams of the keyed codings, one per format version, both 2.5 s of the 22-joint
// humanoid plus a moving joint translation (class 4), keyed-quat / keyed-vec, every channel
// coded within 1e-3 (radians, metres) of the same source clip:
// - golden_v1_keyed.hms: version 1 (range coded), as the encoder of commit 156bf26 wrote it and
//   restored byte for byte from git. Nothing writes version 1 any more; it must decode to the
//   floats the decoder of its time gave (their checksum below was printed by the codec library
//   of commit fbda369^ decoding this file) and stay within the bound of the source clip.
// - golden_v2_keyed.hms: version 2 (bit-packed), which must decode to the floats the bit-packed
//   decoder gave before the version change (keyed_spec_test.cpp also decodes it by FORMAT.md 6.2
//   alone and compares); today's encoder writes the same data payloads (version 3 changed the
//   definition only).
// - golden_v3_keyed.hms: version 3 (compact definition, FORMAT.md 4.2), which today's encoder,
//   asked for version 3, must write exactly and which decodes to the same floats as version 2.
// - golden_v4_keyed.hms: version 4 (the keyed segment's fields coded compactly, FORMAT.md 6.2.7),
//   which today's encoder writes by default, exactly; smaller than version 3's data packets.
// All are write-once (golden_file.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "golden_file.hpp"
#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

constexpr std::size_t kFrames = 75;
constexpr double kTolerance = 1e-3;

StreamDefinition golden_definition() {
  std::vector<Channel> ch = t::humanoid_channels();
  ch.push_back({23, "sacroiliac", ChannelType::SFVec3f, ChannelClass::JointTranslation, {}});
  return make_definition(*mode_from_name("keyed"), {30, 1}, ch).value();
}

// The humanoid's frames, then the translation: a 3 cm bob.
std::vector<float> golden_clip(const StreamDefinition& def) {
  std::vector<Channel> humanoid(def.channels.begin(), def.channels.end() - 1);
  const std::vector<float> body = t::synthetic_clip(humanoid, kFrames, 30.0);
  const std::size_t n = body.size() / kFrames;
  std::vector<float> clip;
  for (std::size_t f = 0; f < kFrames; ++f) {
    clip.insert(clip.end(), body.begin() + f * n, body.begin() + (f + 1) * n);
    const double s = double(f) / 30.0;
    clip.insert(clip.end(), {0.0f, static_cast<float>(0.1 + 0.03 * std::sin(5.0 * s)), 0.02f});
  }
  return clip;
}

Bytes encode(const StreamDefinition& def, const std::vector<float>& clip,
             std::uint8_t version = kFormatVersion) {
  auto enc = Encoder::create(def).value();
  EXPECT_EQ(enc.set_format_version(version), ErrorCode::Ok);
  EXPECT_EQ(enc.set_tolerances(std::vector<double>(def.channels.size(), kTolerance)),
            ErrorCode::Ok);
  Bytes out;
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f < kFrames; ++f)
    EXPECT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());
  EXPECT_TRUE(enc.flush(out).ok());
  return out;
}

std::filesystem::path golden_path(const char* name) {
  return std::filesystem::path(HANIM_TEST_DATA) / "codec" / name;
}

// FNV-1a (64 bit) over the bit patterns of every decoded float, blocks in order.
std::uint64_t checksum(std::span<const std::uint8_t> stream, RotationOutput output) {
  Decoder d;
  d.set_rotation_output(output);
  d.push(stream);
  d.finish();
  std::uint64_t h = 1469598103934665603ull;
  for (DecodeEvent e; (e = d.next()) != DecodeEvent::NeedInput;) {
    if (e != DecodeEvent::Block) continue;
    for (const float v : d.block().values) {
      std::uint32_t u;
      std::memcpy(&u, &v, 4);
      for (int i = 0; i < 4; ++i) h = (h ^ ((u >> (8 * i)) & 0xFF)) * 1099511628211ull;
    }
  }
  return h;
}

// The golden decodes without errors as one definition and 3 blocks of `version`, every frame of
// every channel within the bound of the source clip (which moves every channel by far more
// than the bound, so no constant or frame-0-repeating output passes).
void expect_within_bound(const Bytes& golden, std::uint8_t version) {
  const StreamDefinition def = golden_definition();
  const std::vector<float> clip = golden_clip(def);
  const t::Decoded d = t::decode_all(golden);
  ASSERT_TRUE(d.errors.empty()) << code_name(d.errors[0].code);
  ASSERT_EQ(d.definitions.size(), 1u);
  EXPECT_EQ(d.definitions[0], def);
  ASSERT_EQ(d.blocks.size(), 3u);
  EXPECT_EQ(d.blocks[2].frame_count, 15u);
  const std::size_t vpf = values_per_frame(def);
  for (std::size_t c = 0; c < def.channels.size(); ++c) {
    const std::size_t o = value_offset(def, c);
    double moved = 0;
    for (std::size_t f = 1; f < kFrames; ++f) {
      const float* a = clip.data() + o;
      const float* b = clip.data() + f * vpf + o;
      if (def.channels[c].type == ChannelType::SFRotation) {
        moved =
            std::max(moved, t::rotation_distance(t::rotation_at({a, 4}), t::rotation_at({b, 4})));
      } else {
        const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
        moved = std::max(moved, std::sqrt(dx * dx + dy * dy + dz * dz));
      }
    }
    EXPECT_GT(moved, 20 * kTolerance) << "channel " << c;
  }
  std::size_t compared = 0;
  for (const DecodedBlock& b : d.blocks) {
    EXPECT_EQ(b.format_version, version);
    ASSERT_EQ(b.values.size(), b.frame_count * vpf);
    for (std::size_t f = 0; f < b.frame_count; ++f) {
      const float* want = clip.data() + (b.first_frame + f) * vpf;
      const float* got = b.values.data() + f * vpf;
      for (std::size_t c = 0; c < def.channels.size(); ++c) {
        const std::size_t o = value_offset(def, c);
        double e;
        if (def.channels[c].type == ChannelType::SFRotation) {
          e = t::rotation_distance(t::rotation_at({want + o, 4}), t::rotation_at({got + o, 4}));
        } else {
          const double dx = want[o] - got[o], dy = want[o + 1] - got[o + 1],
                       dz = want[o + 2] - got[o + 2];
          e = std::sqrt(dx * dx + dy * dy + dz * dz);
        }
        EXPECT_LE(e, kTolerance * 1.001 + 2e-6)
            << "block " << b.first_frame << " f " << f << " ch " << c;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, kFrames * def.channels.size());
}

TEST(codec_KeyedGolden, Version1DecodesAsBefore) {
  const t::GoldenFile file = t::load_codec_golden(golden_path("golden_v1_keyed.hms"), {}, false);
  ASSERT_TRUE(file.problem.empty()) << file.problem;
  // Every packet says version 1.
  for (std::size_t p = 0; p + kPacketHeaderBytes <= file.bytes.size();) {
    const auto h = parse_packet_header(std::span(file.bytes).subspan(p));
    ASSERT_TRUE(h.ok()) << "packet at " << p;
    EXPECT_EQ(h->version, kFormatVersion1);
    p += kPacketHeaderBytes + h->payload_length;
  }
  expect_within_bound(file.bytes, kFormatVersion1);
  // The floats themselves, bit for bit, as the range decoder of fbda369^ gave them (its probe,
  // built with g++ 12 -std=c++20 at -O0 and -O2 alike, printed these).
  EXPECT_EQ(checksum(file.bytes, RotationOutput::AxisAngle), 0xd3b4827be06d8f33ull);
  EXPECT_EQ(checksum(file.bytes, RotationOutput::Quaternion), 0x461d606b16f4d411ull);
}

// The packets of a stream: version, type and payload of each.
struct Packet {
  std::uint8_t version, type;
  Bytes payload;
};
std::vector<Packet> packets(const Bytes& stream) {
  std::vector<Packet> out;
  for (std::size_t p = 0; p + kPacketHeaderBytes <= stream.size();) {
    const auto h = parse_packet_header(std::span(stream).subspan(p));
    EXPECT_TRUE(h.ok()) << "packet at " << p;
    if (!h.ok()) break;
    const auto* body = stream.data() + p + kPacketHeaderBytes;
    out.push_back({h->version, h->type, Bytes(body, body + h->payload_length)});
    p += kPacketHeaderBytes + h->payload_length;
  }
  return out;
}

// The floats, bit for bit, as the bit-packed decoder gave them for these payloads before they
// were labelled version 2 (the library of commit 2e18116 on fbda369's golden_v1_keyed.hms).
constexpr std::uint64_t kBitPackedAxisAngle = 0x81033d3231510160ull;
constexpr std::uint64_t kBitPackedQuaternion = 0xfae68bb56c9c0c56ull;

TEST(codec_KeyedGolden, Version2DecodesWithinTheBoundAndEncoderWritesItsDataPayloads) {
  const StreamDefinition def = golden_definition();
  const Bytes encoded = encode(def, golden_clip(def), kFormatVersion3);
  const t::GoldenFile file = t::load_codec_golden(golden_path("golden_v2_keyed.hms"), {}, false);
  ASSERT_TRUE(file.problem.empty()) << file.problem;
  expect_within_bound(file.bytes, kFormatVersion2);
  EXPECT_EQ(checksum(file.bytes, RotationOutput::AxisAngle), kBitPackedAxisAngle);
  EXPECT_EQ(checksum(file.bytes, RotationOutput::Quaternion), kBitPackedQuaternion);
  // Version 3 changed the definition's layout only: today's data packets carry version 2's
  // payloads byte for byte, and its definition means the same definition.
  const std::vector<Packet> v2 = packets(file.bytes), now = packets(encoded);
  ASSERT_EQ(v2.size(), now.size());
  ASSERT_EQ(v2.size(), 4u);
  for (std::size_t i = 0; i < v2.size(); ++i) {
    EXPECT_EQ(v2[i].version, kFormatVersion2);
    EXPECT_EQ(now[i].version, kFormatVersion3);
    EXPECT_EQ(v2[i].type, now[i].type);
    if (i > 0) {
      EXPECT_EQ(v2[i].payload, now[i].payload) << "data packet " << i;
    }
  }
  EXPECT_EQ(parse_definition_payload(v2[0].payload, {}, kFormatVersion2).value(), def);
  EXPECT_EQ(parse_definition_payload(now[0].payload, {}, kFormatVersion3).value(), def);
  EXPECT_LT(now[0].payload.size() * 5, v2[0].payload.size()) << "the compact definition";
}

TEST(codec_KeyedGolden, Version3DecodesLikeVersion2AndEncoderWritesTheSameBytes) {
  const StreamDefinition def = golden_definition();
  const Bytes encoded = encode(def, golden_clip(def), kFormatVersion3);
  const t::GoldenFile file = t::load_codec_golden(golden_path("golden_v3_keyed.hms"), encoded,
                                                  t::write_codec_golden_requested());
  ASSERT_TRUE(file.problem.empty()) << file.problem;
  expect_within_bound(file.bytes, kFormatVersion3);
  EXPECT_EQ(checksum(file.bytes, RotationOutput::AxisAngle), kBitPackedAxisAngle);
  EXPECT_EQ(checksum(file.bytes, RotationOutput::Quaternion), kBitPackedQuaternion);
  EXPECT_EQ(encoded, file.bytes) << "the keyed encoder no longer writes golden_v3_keyed.hms: a "
                                    "layout change needs a new format version";
}

// Version 4 (6.2.7) is what the encoder writes by default: the golden, byte for byte. Its
// definition is version 3's (only the version byte and the CRCs differ), its data packets are
// smaller than version 3's, and it decodes within the bound; keyed_spec_test.cpp decodes it by
// FORMAT.md alone.
TEST(codec_KeyedGolden, Version4IsWhatTheEncoderWritesAndSmallerThanVersion3) {
  const StreamDefinition def = golden_definition();
  const Bytes encoded = encode(def, golden_clip(def));
  EXPECT_EQ(format_version_for(def), kFormatVersion4);
  const t::GoldenFile file = t::load_codec_golden(golden_path("golden_v4_keyed.hms"), encoded,
                                                  t::write_codec_golden_requested());
  ASSERT_TRUE(file.problem.empty()) << file.problem;
  expect_within_bound(file.bytes, kFormatVersion4);
  EXPECT_EQ(encoded, file.bytes) << "the keyed encoder no longer writes golden_v4_keyed.hms: a "
                                    "layout change needs a new format version";
  const std::vector<Packet> v3 = packets(encode(def, golden_clip(def), kFormatVersion3)),
                            v4 = packets(file.bytes);
  ASSERT_EQ(v3.size(), 4u);
  ASSERT_EQ(v4.size(), 4u);
  EXPECT_EQ(v3[0].payload, v4[0].payload);
  std::size_t v3_data = 0, v4_data = 0;
  for (std::size_t i = 0; i < v4.size(); ++i) {
    EXPECT_EQ(v4[i].version, kFormatVersion4);
    if (i > 0) v3_data += v3[i].payload.size(), v4_data += v4[i].payload.size();
  }
  EXPECT_LT(v4_data, v3_data);
}

}  // namespace
