// Bad input: truncation at every byte, every single-bit flip, reordering, oversized lengths,
// other versions, data before a definition, garbage. Each is reported with its code and the
// bytes it cost; only the damaged packet is dropped; the next valid packet decodes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using K = t::Decoded::Kind;
using Bytes = std::vector<std::uint8_t>;

StreamDefinition small_definition() {
  return make_definition(*mode_from_name("paper6"), {6, 1}, t::humanoid_channels(1)).value();
}

// def, d0, d1, def (re-sent), d2: 3 channels, 6 frames per block.
Bytes small_stream() {
  const StreamDefinition def = small_definition();
  auto enc = Encoder::create(def).value();
  const auto clip = t::synthetic_clip(def.channels, 18, 6.0);
  const std::size_t block = 6 * enc.values_per_frame();
  Bytes out;
  enc.write_definition(out);
  for (std::size_t b = 0; b < 3; ++b) {
    if (b == 2) enc.write_definition(out);
    (void)enc.encode_block(std::span(clip).subspan(b * block, block), out);
  }
  return out;
}

// The stream's packets re-assembled in another order (indexes into packet_spans).
Bytes reassemble(const Bytes& stream, const std::vector<std::size_t>& order) {
  const auto spans = t::packet_spans(stream);
  Bytes out;
  for (const std::size_t i : order)
    out.insert(out.end(), stream.begin() + spans[i].offset,
               stream.begin() + spans[i].offset + spans[i].size);
  return out;
}

Bytes payload_of(const Bytes& stream, std::size_t packet) {
  const auto s = t::packet_spans(stream)[packet];
  return Bytes(stream.begin() + s.offset + kPacketHeaderBytes, stream.begin() + s.offset + s.size);
}

Bytes packet(PacketType type, const Bytes& payload, std::uint8_t version = kFormatVersion) {
  Bytes out;
  EXPECT_EQ(append_packet(type, payload, out, version), ErrorCode::Ok);
  return out;
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(codec_Robustness, SmallStreamDecodesClean) {
  const Bytes s = small_stream();
  ASSERT_EQ(t::packet_spans(s).size(), 5u);
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Block, K::Block, K::Block}));
}

TEST(codec_Robustness, TruncationAtEveryByte) {
  const Bytes s = small_stream();
  const auto spans = t::packet_spans(s);
  const t::Decoded clean = t::decode_all(s);
  for (std::size_t n = 0; n <= s.size(); ++n) {
    const t::Decoded d = t::decode_all(std::span(s).first(n));
    std::size_t whole = 0;  // packets entirely inside the prefix
    while (whole < spans.size() && spans[whole].offset + spans[whole].size <= n) ++whole;
    const std::size_t data_packets = whole <= 1 ? 0 : whole <= 3 ? whole - 1 : whole - 2;
    ASSERT_EQ(d.blocks.size(), data_packets) << n;
    for (std::size_t b = 0; b < d.blocks.size(); ++b)
      EXPECT_EQ(d.blocks[b].values, clean.blocks[b].values);
    const bool cut = whole < spans.size() && n > spans[whole].offset;
    ASSERT_EQ(d.errors.size(), cut ? 1u : 0u) << n;
    if (cut) {
      EXPECT_EQ(d.errors[0].code, ErrorCode::Truncated) << n;
      EXPECT_EQ(d.errors[0].offset, spans[whole].offset) << n;
      EXPECT_EQ(d.errors[0].length, n - spans[whole].offset) << n;
      EXPECT_EQ(d.kinds.back(), K::Error);
    }
  }
}

TEST(codec_Robustness, EverySingleBitFlip) {
  const Bytes s = small_stream();
  const auto spans = t::packet_spans(s);
  const t::Decoded clean = t::decode_all(s);
  for (std::size_t bit = 0; bit < s.size() * 8; ++bit) {
    Bytes bad = s;
    const std::size_t at = bit / 8;
    bad[at] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    std::size_t p = 0;
    while (spans[p].offset + spans[p].size <= at) ++p;
    const std::size_t in_packet = at - spans[p].offset;
    const ErrorCode expected = in_packet < 4    ? ErrorCode::SkippedBytes
                               : in_packet < 16 ? ErrorCode::HeaderCrcMismatch
                                                : ErrorCode::PayloadCrcMismatch;
    const t::Decoded d = t::decode_all(bad);
    SCOPED_TRACE(testing::Message() << "bit " << bit << " packet " << p);

    // The damaged packet: one error covering exactly its bytes.
    std::size_t e = 0;
    ASSERT_FALSE(d.errors.empty());
    EXPECT_EQ(d.errors[0].code, expected);
    EXPECT_EQ(d.errors[0].offset, spans[p].offset);
    EXPECT_EQ(d.errors[0].length, spans[p].size);
    ++e;
    // What it costs besides: blocks of a lost first definition wait for the re-sent one; a lost
    // middle block makes the next one report the gap.
    std::vector<K> want;
    std::vector<std::size_t> blocks;
    switch (p) {
      case 0:
        want = {K::Error, K::Error, K::Error, K::Definition, K::Block};
        blocks = {2};
        EXPECT_EQ(d.errors.at(1).code, ErrorCode::NoDefinition);
        EXPECT_EQ(d.errors.at(2).code, ErrorCode::NoDefinition);
        break;
      case 1:
        want = {K::Definition, K::Error, K::Block, K::Block};
        blocks = {1, 2};
        break;
      case 2:
        want = {K::Definition, K::Block, K::Error, K::Error, K::Block};
        blocks = {0, 2};
        EXPECT_EQ(d.errors.at(1).code, ErrorCode::BlocksMissing);
        EXPECT_EQ(d.errors.at(1).detail, 6u);
        break;
      case 3:
        want = {K::Definition, K::Block, K::Block, K::Error, K::Block};
        blocks = {0, 1, 2};
        break;
      default:
        want = {K::Definition, K::Block, K::Block, K::Error};
        blocks = {0, 1};
    }
    EXPECT_EQ(d.kinds, want);
    ASSERT_EQ(d.blocks.size(), blocks.size());
    for (std::size_t i = 0; i < blocks.size(); ++i)
      EXPECT_EQ(d.blocks[i].values, clean.blocks[blocks[i]].values);
  }
}

TEST(codec_Robustness, ReorderedAndDuplicatedPackets) {
  const StreamDefinition def = small_definition();
  auto enc = Encoder::create(def).value();
  Bytes s;
  enc.write_definition(s);
  const auto clip = t::synthetic_clip(def.channels, 24, 6.0);
  for (std::size_t f = 0; f < 24; ++f) (void)enc.add_frame(std::span(clip).subspan(f * 11, 11), s);
  // def, d0, d2, d1, d3, d3
  const t::Decoded d = t::decode_all(reassemble(s, {0, 1, 3, 2, 4, 4}));
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Block, K::Error, K::Block, K::Error,
                                     K::Block, K::Error}));
  ASSERT_EQ(d.errors.size(), 3u);
  EXPECT_EQ(d.errors[0].code, ErrorCode::BlocksMissing);
  EXPECT_EQ(d.errors[0].detail, 6u);
  EXPECT_EQ(d.errors[0].length, 0u);  // a warning: the block itself is kept
  EXPECT_EQ(d.errors[1].code, ErrorCode::OutOfOrder);
  EXPECT_EQ(d.errors[1].detail, 18u);
  EXPECT_EQ(d.errors[2].code, ErrorCode::OutOfOrder);
  ASSERT_EQ(d.blocks.size(), 3u);
  EXPECT_EQ(d.blocks[0].first_frame, 0u);
  EXPECT_EQ(d.blocks[1].first_frame, 12u);
  EXPECT_EQ(d.blocks[2].first_frame, 18u);
}

TEST(codec_Robustness, DataBeforeAnyDefinition) {
  const Bytes s = small_stream();
  const t::Decoded d = t::decode_all(reassemble(s, {1, 0, 2}));
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Error, K::Definition, K::Block}));
  EXPECT_EQ(d.errors[0].code, ErrorCode::NoDefinition);
  EXPECT_EQ(d.errors[0].offset, 0u);
  EXPECT_EQ(d.errors[0].length, t::packet_spans(s)[1].size);
}

TEST(codec_Robustness, OversizedLengthField) {
  const Bytes s = small_stream();
  for (const std::uint32_t length : {0xFFFFFFFFu, kMaxPayloadBytes + 1, (1u << 20) + 1}) {
    Bytes h(kMagic.begin(), kMagic.end());
    h.insert(h.end(), {1, 2, 0, 0});
    for (int i = 0; i < 4; ++i) h.push_back(static_cast<std::uint8_t>(length >> (8 * i)));
    const std::uint32_t crc = crc32c(h);
    for (int i = 0; i < 4; ++i) h.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
    h.insert(h.end(), {0, 0, 0, 0});
    ASSERT_TRUE(parse_packet_header(h).ok());  // a well-formed header, just too long
    const Bytes def = reassemble(s, {0});
    const t::Decoded d = t::decode_all(concat({def, h, reassemble(s, {1})}));
    EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Block})) << length;
    EXPECT_EQ(d.errors[0].code, ErrorCode::PacketTooLarge);
    EXPECT_EQ(d.errors[0].offset, def.size());
    EXPECT_EQ(d.errors[0].length, kPacketHeaderBytes);
  }
  // A lower limit applies too.
  Limits limits;
  limits.max_payload_bytes = 64;
  const t::Decoded d = t::decode_all(s, limits);
  EXPECT_EQ(d.errors.at(0).code, ErrorCode::PacketTooLarge);  // the definition is 78 bytes
}

TEST(codec_Robustness, OtherVersionIsSkippedWhole) {
  const Bytes s = small_stream();
  for (const std::uint8_t version :
       {std::uint8_t(0), std::uint8_t(kNewestFormatVersion + 1), std::uint8_t(255)}) {
    const Bytes other = packet(PacketType::Data, payload_of(s, 1), version);
    const t::Decoded d = t::decode_all(concat({reassemble(s, {0}), other, reassemble(s, {2})}));
    EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Block})) << int(version);
    EXPECT_EQ(d.errors[0].code, ErrorCode::UnsupportedVersion);
    EXPECT_EQ(d.errors[0].length, other.size());
    EXPECT_EQ(d.blocks[0].first_frame, 6u);
  }
}

// Versions 1 and 2 differ only in the keyed segment: a stream without keyed channels is
// written as version 1 and reads the same with its packets relabelled 2, in any mix.
TEST(codec_Robustness, PaperStreamsAreVersion1AndReadTheSameAsVersion2) {
  const Bytes s = small_stream();
  const auto spans = t::packet_spans(s);
  for (const auto& sp : spans) EXPECT_EQ(s[sp.offset + 4], kFormatVersion1);
  Bytes relabelled;
  std::vector<std::uint8_t> block_versions;
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const auto type = static_cast<PacketType>(s[spans[i].offset + 5]);
    const std::uint8_t version = i % 2 ? kFormatVersion2 : kFormatVersion1;
    if (type == PacketType::Data) block_versions.push_back(version);
    const Bytes p = packet(type, payload_of(s, i), version);
    relabelled.insert(relabelled.end(), p.begin(), p.end());
  }
  const t::Decoded a = t::decode_all(s), b = t::decode_all(relabelled);
  EXPECT_TRUE(a.errors.empty());
  EXPECT_EQ(a.kinds, b.kinds);
  ASSERT_EQ(a.blocks.size(), 3u);
  ASSERT_EQ(b.blocks.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.blocks[i].values, b.blocks[i].values);
    EXPECT_EQ(b.blocks[i].format_version, block_versions.at(i));
  }
}

// Version 1 keyed segments (range coded, decode only) damaged under valid checksums: a block or
// bad-block, nothing else (and, under the sanitizers, no read outside the segment).
TEST(codec_Robustness, DamagedVersion1KeyedSegments) {
  std::ifstream in(std::filesystem::path(HANIM_TEST_DATA) / "codec" / "golden_v1_keyed.hms",
                   std::ios::binary);
  const Bytes golden{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(golden.empty());
  const Bytes def = reassemble(golden, {0});
  const Bytes payload = payload_of(golden, 1);
  std::mt19937 rng(5);
  int bad = 0, good = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Bytes damaged = payload;
    if (trial % 3 == 0) {
      damaged.resize(kBlockHeaderBytes + rng() % (payload.size() - kBlockHeaderBytes));
    } else {
      const std::size_t bit =
          kBlockHeaderBytes * 8 + rng() % ((payload.size() - kBlockHeaderBytes) * 8);
      damaged[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    }
    const t::Decoded d =
        t::decode_all(concat({def, packet(PacketType::Data, damaged, kFormatVersion1)}));
    ASSERT_EQ(d.blocks.size() + d.errors.size(), 1u) << trial;
    if (d.errors.empty()) {
      EXPECT_EQ(d.blocks[0].format_version, kFormatVersion1);
      ++good;
    } else {
      EXPECT_EQ(d.errors[0].code, ErrorCode::BadBlock) << trial;
      ++bad;
    }
  }
  EXPECT_GT(good, 0);
  EXPECT_GT(bad, 0);
}

TEST(codec_Robustness, UnknownTypeAndReservedBytes) {
  const Bytes s = small_stream();
  Bytes odd = packet(static_cast<PacketType>(9), {1, 2, 3});
  Bytes reserved = packet(PacketType::Data, payload_of(s, 1));
  reserved[6] = 1;  // then make both CRCs right again
  reserved = [&] {
    Bytes r(reserved.begin(), reserved.begin() + 12);
    const std::uint32_t hc = crc32c(r);
    for (int i = 0; i < 4; ++i) r.push_back(static_cast<std::uint8_t>(hc >> (8 * i)));
    const Bytes p = payload_of(s, 1);
    const std::uint32_t pc = crc32c(p, crc32c(r));
    for (int i = 0; i < 4; ++i) r.push_back(static_cast<std::uint8_t>(pc >> (8 * i)));
    r.insert(r.end(), p.begin(), p.end());
    return r;
  }();
  const t::Decoded d =
      t::decode_all(concat({reassemble(s, {0}), odd, reserved, reassemble(s, {1})}));
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Error, K::Block}));
  EXPECT_EQ(d.errors[0].code, ErrorCode::UnknownPacketType);
  EXPECT_EQ(severity(d.errors[0].code), Severity::Warning);
  EXPECT_EQ(d.errors[1].code, ErrorCode::BadHeader);
}

TEST(codec_Robustness, GarbageAndFalseMagicsBetweenPackets) {
  const Bytes s = small_stream();
  Bytes junk = {1, 2, 3, 0x89, 'H', 'M', 'S', 1, 2, 0, 0, 9, 9, 9, 9, 0, 0, 0, 0, 0, 0, 0, 0, 7};
  const Bytes def = reassemble(s, {0});
  const t::Decoded d = t::decode_all(concat({def, junk, reassemble(s, {1, 2})}));
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Block, K::Block}));
  EXPECT_EQ(d.errors[0].code, ErrorCode::SkippedBytes);
  EXPECT_EQ(d.errors[0].offset, def.size());
  EXPECT_EQ(d.errors[0].length, junk.size());  // one run, the false magic included
  // Junk at the very end that is not a magic prefix.
  const t::Decoded tail = t::decode_all(concat({def, Bytes{5, 6, 7}}));
  EXPECT_EQ(tail.errors.at(0).code, ErrorCode::SkippedBytes);
  EXPECT_EQ(tail.errors.at(0).length, 3u);
}

TEST(codec_Robustness, PacketCutShortFollowedByTheNext) {
  const Bytes s = small_stream();
  const auto spans = t::packet_spans(s);
  Bytes cut = reassemble(s, {1});
  cut.resize(cut.size() - 10);  // a payload that lost its end; the next packet follows at once
  const Bytes def = reassemble(s, {0});
  const t::Decoded d = t::decode_all(concat({def, cut, reassemble(s, {2})}));
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Block}));
  EXPECT_EQ(d.errors[0].code, ErrorCode::PayloadCrcMismatch);
  EXPECT_EQ(d.errors[0].length, cut.size());
  EXPECT_EQ(d.blocks[0].first_frame, 6u);
}

TEST(codec_Robustness, IntactPacketsWithBadContent) {
  const Bytes s = small_stream();
  const Bytes def = reassemble(s, {0});
  const Bytes good = reassemble(s, {2});
  auto decode_with = [&](const Bytes& p) { return t::decode_all(concat({def, p, good})); };
  auto data_with = [&](auto change) {
    Bytes p = payload_of(s, 1);
    change(p);
    return packet(PacketType::Data, p);
  };
  struct Case {
    Bytes packet;
    ErrorCode code;
  };
  Bytes bad_def = payload_of(s, 0);
  bad_def[bad_def.size() - 1] = 0x21;  // last channel: a reserved compression identifier
  Bytes worse_def = payload_of(s, 0);
  worse_def[0] ^= 1;  // definition id changes too, so its data would not match
  worse_def.pop_back();
  const Case cases[] = {
      {data_with([](Bytes& p) { p[8] = 9; }), ErrorCode::DefinitionMismatch},
      {data_with([](Bytes& p) { p.push_back(0); }), ErrorCode::LengthMismatch},
      {data_with([](Bytes& p) { p.resize(5); }), ErrorCode::LengthMismatch},
      {data_with([](Bytes& p) { p[10] = 0, p[11] = 0; }), ErrorCode::BadBlock},  // 0 frames
      {data_with([](Bytes& p) { p[10] = 7; }), ErrorCode::BadBlock},             // 7 of 6
      {data_with([](Bytes& p) { p[12 + 3] = 0xFF, p[12 + 2] = 0xC0; }),
       ErrorCode::BadBlock},  // NaN
      // In the definition's own version (its layout depends on it).
      {packet(PacketType::ChannelDefinition, bad_def, s[4]), ErrorCode::UnsupportedCompression},
      {packet(PacketType::ChannelDefinition, worse_def, s[4]), ErrorCode::BadDefinition},
  };
  for (const Case& c : cases) {
    const t::Decoded d = decode_with(c.packet);
    EXPECT_EQ(d.kinds, (std::vector<K>{K::Definition, K::Error, K::Block})) << code_name(c.code);
    EXPECT_EQ(d.errors.at(0).code, c.code);
    EXPECT_EQ(d.errors.at(0).offset, def.size());
    EXPECT_EQ(d.errors.at(0).length, c.packet.size());
  }
}

// Raw samples are checked for finiteness on their bits, the whole block at once: a NaN or an
// infinity anywhere in it, of either sign, refuses the block; the largest finite float does not.
TEST(codec_Robustness, RawBlockWithANonFiniteValueAnywhere) {
  const StreamDefinition def =
      make_definition(*mode_from_name("raw"), {6, 1}, t::humanoid_channels(2)).value();
  auto enc = Encoder::create(def).value();
  // A whole block (raw's is 30 frames): its payload is the block header and then every sample.
  const auto clip = t::synthetic_clip(def.channels, def.frames_per_block, 6.0);
  Bytes s;
  enc.write_definition(s);
  (void)enc.encode_block(clip, s);
  const Bytes def_packet = reassemble(s, {0});
  const Bytes data = payload_of(s, 1);
  // The raw samples end the payload, after the block header (whatever its version's size).
  const std::size_t values = clip.size();
  ASSERT_GT(data.size(), values * 4);
  const std::size_t first = data.size() - values * 4;
  const std::uint32_t patterns[] = {0x7FC00000u, 0x7F800000u, 0xFF800000u, 0x7F800001u,
                                    0x7F7FFFFFu};
  for (const std::size_t at : {std::size_t(0), values / 2, values - 1})
    for (const std::uint32_t bits : patterns) {
      Bytes p = data;
      for (int i = 0; i < 4; ++i) p[first + 4 * at + i] = std::uint8_t(bits >> (8 * i));
      const t::Decoded d = t::decode_all(concat({def_packet, packet(PacketType::Data, p, s[4])}));
      const bool finite = bits == 0x7F7FFFFFu;
      ASSERT_EQ(d.kinds, (std::vector<K>{K::Definition, finite ? K::Block : K::Error}))
          << "value " << at << " bits " << std::hex << bits;
      if (!finite) {
        EXPECT_EQ(d.errors.at(0).code, ErrorCode::BadBlock);
      }
    }
}

TEST(codec_Robustness, DefinitionOverTheDecodersLimits) {
  const Bytes s = small_stream();
  Limits limits;
  limits.max_block_values = 6 * 11 - 1;
  const t::Decoded d = t::decode_all(reassemble(s, {0, 1}), limits);
  EXPECT_EQ(d.kinds, (std::vector<K>{K::Error, K::Error}));
  EXPECT_EQ(d.errors[0].code, ErrorCode::LimitExceeded);
  EXPECT_EQ(d.errors[1].code, ErrorCode::NoDefinition);
}

// Random damage in random-sized pushes: never a crash, every report inside the input, every
// decoded block well-formed. (Run under ASan/UBSan for the memory side.)
TEST(codec_Robustness, RandomDamageFuzz) {
  const StreamDefinition def =
      make_definition(*mode_from_name("paper6q"), {6, 1}, t::humanoid_channels(2)).value();
  const Bytes clean = t::encode_clip(def, t::synthetic_clip(def.channels, 40, 6.0));
  std::mt19937 rng(4);
  for (int round = 0; round < 3000; ++round) {
    Bytes s = clean;
    const int edits = 1 + int(rng() % 6);
    for (int e = 0; e < edits && !s.empty(); ++e) {
      const std::size_t at = rng() % s.size();
      switch (rng() % 5) {
        case 0:
          s[at] = static_cast<std::uint8_t>(rng());
          break;
        case 1:
          s.erase(s.begin() + at, s.begin() + std::min(s.size(), at + rng() % 40));
          break;
        case 2:
          s.insert(s.begin() + at, static_cast<std::uint8_t>(rng()));
          break;
        case 3: {  // copy a chunk elsewhere (duplicated or shifted packets)
          const std::size_t from = rng() % s.size();
          const Bytes chunk(s.begin() + from, s.begin() + std::min(s.size(), from + rng() % 200));
          s.insert(s.begin() + at, chunk.begin(), chunk.end());
          break;
        }
        default:
          s.resize(at);
          break;
      }
    }
    Decoder dec;
    t::Decoded d;
    std::size_t pos = 0;
    while (pos < s.size()) {
      const std::size_t n = std::min(s.size() - pos, std::size_t(1 + rng() % 300));
      dec.push(std::span(s).subspan(pos, n));
      pos += n;
      t::collect(dec, d);
    }
    dec.finish();
    t::collect(dec, d);
    std::uint64_t accounted = 0;
    for (const StreamError& e : d.errors) {
      ASSERT_NE(e.code, ErrorCode::Ok);
      ASSERT_LE(e.offset + e.length, s.size());
      accounted += e.length;
    }
    for (const DecodedBlock& b : d.blocks) {
      ASSERT_GE(b.frame_count, 1u);
      ASSERT_LE(b.frame_count, 6u);
      ASSERT_EQ(b.values.size(), b.frame_count * b.values_per_frame);
      for (const float v : b.values) ASSERT_TRUE(std::isfinite(v));
      accounted += b.packet_bytes;
    }
    ASSERT_LE(accounted, s.size());
  }
}

}  // namespace

// ---- The keyed codings (0x40, 0x41): the same framing guarantees, and a segment whose bytes
// were damaged before the checksums were computed (a buggy or hostile encoder) decodes to finite
// values or a bad-block error, never a crash or an out-of-bounds read.

// 16 frames of a 3-joint figure in blocks of `frames` (6: 6 + 6 + 4). jump: one joint turns
// suddenly in the middle, which the encoder codes with escaped residuals (exceptions).
Bytes keyed_stream(std::uint16_t frames = 6, bool jump = false) {
  Mode m = *mode_from_name("keyed");
  m.frames_per_block = frames;
  const StreamDefinition def = make_definition(m, {6, 1}, t::humanoid_channels(3)).value();
  auto enc = Encoder::create(def).value();
  (void)enc.set_tolerances(std::vector<double>(def.channels.size(), 1e-3));
  auto clip = t::synthetic_clip(def.channels, 16, 6.0);
  const std::size_t vpf = enc.values_per_frame();
  if (jump)
    for (std::size_t f = 5; f < 16; ++f) clip[f * vpf + value_offset(def, 2) + 3] += 0.8f;
  Bytes out;
  enc.write_definition(out);
  for (std::size_t f = 0; f < 16; ++f)
    (void)enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out);
  (void)enc.flush(out);
  return out;
}

void expect_damage_costs_only_the_packet(const Bytes& s, std::size_t frames_per_block);

TEST(codec_Robustness, KeyedTruncationAndBitFlipsCostOnlyThePacket) {
  const Bytes s = keyed_stream();
  ASSERT_EQ(t::packet_spans(s).size(), 4u);  // definition and 3 blocks (6 + 6 + 4 frames)
  expect_damage_costs_only_the_packet(s, 6);
}

TEST(codec_Robustness, KeyedLongBlocksWithExceptions) {
  const Bytes s = keyed_stream(8, true);
  ASSERT_EQ(t::packet_spans(s).size(), 3u);
  expect_damage_costs_only_the_packet(s, 8);
}

void expect_damage_costs_only_the_packet(const Bytes& s, std::size_t frames_per_block) {
  const auto spans = t::packet_spans(s);
  const t::Decoded clean = t::decode_all(s);
  ASSERT_TRUE(clean.errors.empty());
  for (std::size_t n = 0; n <= s.size(); ++n) {
    const t::Decoded d = t::decode_all(std::span(s).first(n));
    std::size_t whole = 0;
    while (whole < spans.size() && spans[whole].offset + spans[whole].size <= n) ++whole;
    ASSERT_EQ(d.blocks.size(), whole == 0 ? 0 : whole - 1) << n;
    for (std::size_t b = 0; b < d.blocks.size(); ++b)
      EXPECT_EQ(d.blocks[b].values, clean.blocks[b].values);
    const bool cut = whole < spans.size() && n > spans[whole].offset;
    ASSERT_EQ(d.errors.size(), cut ? 1u : 0u) << n;
    if (cut) {
      EXPECT_EQ(d.errors[0].code, ErrorCode::Truncated);
    }
  }
  for (std::size_t bit = 0; bit < s.size() * 8; ++bit) {
    Bytes bad = s;
    bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const t::Decoded d = t::decode_all(bad);
    ASSERT_FALSE(d.errors.empty()) << bit;
    std::size_t p = 0;
    while (spans[p].offset + spans[p].size <= bit / 8) ++p;
    EXPECT_EQ(d.errors[0].offset, spans[p].offset) << bit;
    EXPECT_EQ(d.errors[0].length, spans[p].size) << bit;
    // Blocks that survive are the clean ones.
    for (const DecodedBlock& b : d.blocks) {
      const std::size_t i = b.first_frame / frames_per_block;
      ASSERT_LT(i, clean.blocks.size());
      EXPECT_EQ(b.values, clean.blocks[i].values) << bit;
    }
  }
}

// Every decoded value finite, or the block refused as bad-block / length-mismatch.
void expect_safe(const Bytes& definition_packet, const Bytes& payload) {
  const t::Decoded d =
      t::decode_all(concat({definition_packet, packet(PacketType::Data, payload)}));
  ASSERT_EQ(d.blocks.size() + d.errors.size(), 1u);
  if (!d.errors.empty()) {
    const ErrorCode c = d.errors[0].code;
    EXPECT_TRUE(c == ErrorCode::BadBlock || c == ErrorCode::LengthMismatch) << code_name(c);
    return;
  }
  for (const float v : d.blocks[0].values) ASSERT_TRUE(std::isfinite(v));
}

void expect_damaged_segments_safe(const Bytes& s);

TEST(codec_Robustness, KeyedSegmentsDamagedUnderValidChecksums) {
  expect_damaged_segments_safe(keyed_stream());
  expect_damaged_segments_safe(keyed_stream(8, true));
}

void expect_damaged_segments_safe(const Bytes& s) {
  const auto spans = t::packet_spans(s);
  const Bytes def(s.begin(), s.begin() + spans[0].size);
  for (std::size_t p = 1; p < spans.size(); ++p) {
    const Bytes payload = payload_of(s, p);
    for (std::size_t n = 0; n <= payload.size(); ++n)
      expect_safe(def, Bytes(payload.begin(), payload.begin() + std::ptrdiff_t(n)));
    for (std::size_t bit = kBlockHeaderBytes * 8; bit < payload.size() * 8; ++bit) {
      Bytes bad = payload;
      bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      expect_safe(def, bad);
    }
  }
  // Random segments of every length up to 64 bytes, and all-ones (the longest integers).
  std::mt19937 rng(7);
  const Bytes first = payload_of(s, 1);
  const Bytes header(first.begin(), first.begin() + kBlockHeaderBytes);
  for (int i = 0; i < 2000; ++i) {
    Bytes bad = header;
    const std::size_t n = rng() % 65;
    for (std::size_t k = 0; k < n; ++k) bad.push_back(static_cast<std::uint8_t>(rng()));
    expect_safe(def, bad);
  }
  Bytes ones = header;
  ones.insert(ones.end(), 256, 0xFF);
  expect_safe(def, ones);
}
