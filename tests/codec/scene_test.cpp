// Several characters in one stream (format version 5, docs/FORMAT.md 4.3 and 5.1): streams
// joined into one decode, character by character, to exactly what each stream decodes to alone;
// the golden golden_v5_scene.hms (write-once, golden_file.hpp) stays what today's writer writes;
// and each bad input of issue 17 item 5 gets its diagnostic while the other characters play.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "golden_file.hpp"
#include "hanim/codec/scene.hpp"
#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

// Character 0: the keyed golden's humanoid (21 joints and a joint translation), 75 frames within
// 1e-3. Character 1: the paper's mode on 12 joints, 45 frames (its second block is short).
// Character 2: keyed on 5 joints within 1e-2, 75 frames.
struct Cast {
  std::vector<StreamDefinition> defs;
  std::vector<std::vector<float>> clips;
  std::vector<Bytes> streams;
};

Bytes encode(const StreamDefinition& def, const std::vector<float>& clip, double tolerance) {
  auto enc = Encoder::create(def).value();
  if (has_variable_channels(def)) {
    // Version 5 blocks carry version 4's keyed segment.
    EXPECT_EQ(enc.set_format_version(kFormatVersion4), ErrorCode::Ok);
    EXPECT_EQ(enc.set_tolerances(std::vector<double>(def.channels.size(), tolerance)),
              ErrorCode::Ok);
  }
  Bytes out;
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f * vpf < clip.size(); ++f)
    EXPECT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());
  EXPECT_TRUE(enc.flush(out).ok());
  return out;
}

Cast cast() {
  Cast c;
  std::vector<Channel> ch0 = t::humanoid_channels();
  ch0.push_back({23, "sacroiliac", ChannelType::SFVec3f, ChannelClass::JointTranslation, {}});
  c.defs.push_back(make_definition(*mode_from_name("keyed"), {30, 1}, ch0).value());
  c.defs.push_back(
      make_definition(*mode_from_name("paper30"), {30, 1}, t::humanoid_channels(12)).value());
  c.defs.push_back(
      make_definition(*mode_from_name("keyed"), {30, 1}, t::humanoid_channels(5)).value());
  const std::size_t frames[3] = {75, 45, 75};
  for (std::size_t i = 0; i < 3; ++i) {
    std::vector<Channel> body = c.defs[i].channels;
    if (i == 0) body.pop_back();
    std::vector<float> clip = t::synthetic_clip(body, frames[i], 30.0 + double(i));
    if (i == 0) {  // the translation: a 3 cm bob after each frame
      const std::size_t n = clip.size() / frames[i];
      std::vector<float> with;
      for (std::size_t f = 0; f < frames[i]; ++f) {
        with.insert(with.end(), clip.begin() + f * n, clip.begin() + (f + 1) * n);
        with.insert(with.end(),
                    {0.0f, static_cast<float>(0.1 + 0.03 * std::sin(5.0 * f / 30.0)), 0.02f});
      }
      clip = std::move(with);
    }
    c.clips.push_back(clip);
    c.streams.push_back(encode(c.defs[i], clip, i == 0 ? 1e-3 : 1e-2));
  }
  return c;
}

// Per character, its blocks in order.
std::map<int, std::vector<DecodedBlock>> by_character(const t::Decoded& d) {
  std::map<int, std::vector<DecodedBlock>> out;
  for (const DecodedBlock& b : d.blocks) out[b.character].push_back(b);
  return out;
}

void expect_same_blocks(const std::vector<DecodedBlock>& got,
                        const std::vector<DecodedBlock>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].first_frame, want[i].first_frame);
    EXPECT_EQ(got[i].frame_count, want[i].frame_count);
    EXPECT_EQ(got[i].values, want[i].values) << "block " << i;
  }
}

// The joined stream decodes to what each stream decodes to alone, character by character.
void expect_cast(const Bytes& scene, const Cast& c) {
  const t::Decoded d = t::decode_all(scene);
  ASSERT_TRUE(d.errors.empty()) << code_name(d.errors[0].code);
  ASSERT_EQ(d.definitions.size(), 3u);
  auto chars = by_character(d);
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(::testing::Message() << "character " << i);
    EXPECT_EQ(d.definitions[std::size_t(i)], c.defs[std::size_t(i)]);
    const t::Decoded alone = t::decode_all(c.streams[std::size_t(i)]);
    ASSERT_TRUE(alone.errors.empty());
    expect_same_blocks(chars[i], alone.blocks);
    for (const DecodedBlock& b : chars[i]) EXPECT_EQ(b.format_version, kFormatVersion5);
  }
  // Three packets: every character at 0 and 30, characters 0 and 2 at 60; last_in_packet marks
  // each packet's last block.
  ASSERT_EQ(d.blocks.size(), 8u);
  std::vector<bool> last;
  for (const DecodedBlock& b : d.blocks) last.push_back(b.last_in_packet);
  EXPECT_EQ(last, (std::vector<bool>{false, false, true, false, false, true, false, true}));
}

TEST(codec_Scene, JoinedStreamsDecodeCharacterByCharacterAsAlone) {
  const Cast c = cast();
  const Result<SceneStream> s = join_streams(c.streams);
  ASSERT_TRUE(s.ok()) << code_name(s.error());
  EXPECT_EQ(s->data_packets, 3u);
  expect_cast(s->bytes, c);
  // Smaller than the three streams side by side: one packet header a block, not three.
  std::size_t apart = 0;
  for (const Bytes& b : c.streams) apart += b.size();
  EXPECT_LT(s->bytes.size(), apart);
  // Pushed a byte at a time, the same blocks.
  Decoder d;
  t::Decoded bytewise;
  for (const std::uint8_t b : s->bytes) {
    d.push(std::span(&b, 1));
    t::collect(d, bytewise);
  }
  ASSERT_EQ(bytewise.blocks.size(), 8u);
  EXPECT_EQ(d.character_count(), 3u);
  for (std::size_t i = 0; i < 3; ++i) ASSERT_NE(d.definition(i), nullptr);
}

// What `hanim inspect` reports for a scene's definition is the packet append_character_definition
// writes: version 3's body and the two character bytes before it.
TEST(codec_Scene, DefinitionSizesOfVersionFiveAreThePacketWritten) {
  const Cast c = cast();
  for (const StreamDefinition& def : c.defs) {
    Bytes packet;
    ASSERT_EQ(append_character_definition(def, 1, 3, packet), ErrorCode::Ok);
    const PacketSizes s = definition_packet_sizes(def, kSceneFormatVersion);
    EXPECT_EQ(s.packet_bytes, packet.size());
    EXPECT_EQ(s.payload_bytes, definition_packet_sizes(def, kFormatVersion3).payload_bytes + 2);
  }
}

TEST(codec_Scene, GoldenVersionFiveDecodesAndIsWhatTheWriterWrites) {
  const Cast c = cast();
  const Result<SceneStream> s = join_streams(c.streams);
  ASSERT_TRUE(s.ok());
  const auto path = std::filesystem::path(HANIM_TEST_DATA) / "codec" / "golden_v5_scene.hms";
  const t::GoldenFile g = t::load_codec_golden(path, s->bytes, t::write_codec_golden_requested());
  ASSERT_TRUE(g.problem.empty()) << g.problem;
  expect_cast(g.bytes, c);
  EXPECT_EQ(g.bytes, s->bytes) << "today's writer no longer writes the golden's bytes";
}

TEST(codec_Scene, JoinRefusesWhatItCannotJoin) {
  const Cast c = cast();
  EXPECT_EQ(join_streams({}).error(), ErrorCode::InvalidArgument);
  std::vector<Bytes> damaged = c.streams;
  damaged[1][30] ^= 1;
  EXPECT_EQ(join_streams(damaged).error(), ErrorCode::InvalidArgument);
  // Another frame rate.
  const StreamDefinition other =
      make_definition(*mode_from_name("paper30"), {25, 1}, t::humanoid_channels(3)).value();
  std::vector<Bytes> rates = c.streams;
  rates[1] = t::encode_clip(other, t::synthetic_clip(other.channels, 30, 25));
  EXPECT_EQ(join_streams(rates).error(), ErrorCode::InvalidArgument);
}

// Packets of a scene, and a scene data packet rebuilt from the parts of another.
struct Parts {
  std::vector<Bytes> definitions;  // per character
  std::vector<Bytes> data;         // per packet
  std::vector<std::vector<SceneBlock>> blocks;
  std::vector<std::uint64_t> first;
  Bytes storage;  // the scene's bytes: blocks' bodies point into it
};
Parts parts(const Bytes& scene) {
  Parts p;
  p.storage = scene;
  for (const t::PacketSpan& ps : t::packet_spans(p.storage)) {
    Bytes packet(p.storage.begin() + std::ptrdiff_t(ps.offset),
                 p.storage.begin() + std::ptrdiff_t(ps.offset + ps.size));
    if (ps.type == 1) {
      p.definitions.push_back(packet);
      continue;
    }
    p.data.push_back(packet);
    // Payload: first frame u64, block count u8, then per block character u8, id, frames, length
    // (LEB128), body.
    const std::uint8_t* q = p.storage.data() + ps.offset + kPacketHeaderBytes;
    std::uint64_t first = 0;
    for (int i = 0; i < 8; ++i) first |= std::uint64_t(q[i]) << (8 * i);
    p.first.push_back(first);
    std::size_t at = 9;
    std::vector<SceneBlock> bs;
    for (int b = 0; b < q[8]; ++b) {
      SceneBlock sb;
      sb.character = q[at++];
      auto var = [&] {
        std::uint32_t v = 0;
        for (int s = 0;; s += 7) {
          const std::uint8_t x = q[at++];
          v |= std::uint32_t(x & 0x7F) << s;
          if (!(x & 0x80)) return v;
        }
      };
      sb.definition_id = std::uint16_t(var());
      sb.frame_count = std::uint16_t(var());
      const std::uint32_t n = var();
      sb.body = {q + at, n};
      at += n;
      bs.push_back(sb);
    }
    p.blocks.push_back(bs);
  }
  return p;
}

Bytes cat(std::initializer_list<const Bytes*> list) {
  Bytes out;
  for (const Bytes* b : list) out.insert(out.end(), b->begin(), b->end());
  return out;
}

std::vector<ErrorCode> codes(const t::Decoded& d) {
  std::vector<ErrorCode> out;
  for (const StreamError& e : d.errors) out.push_back(e.code);
  return out;
}

std::map<int, std::size_t> block_counts(const t::Decoded& d) {
  std::map<int, std::size_t> n;
  for (const DecodedBlock& b : d.blocks) ++n[b.character];
  return n;
}

class codec_SceneBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    c_ = cast();
    scene_ = join_streams(c_.streams).value().bytes;
    p_ = parts(scene_);
    ASSERT_EQ(p_.definitions.size(), 3u);
    ASSERT_EQ(p_.data.size(), 3u);
  }
  Cast c_;
  Bytes scene_;
  Parts p_;
};

TEST_F(codec_SceneBadInput, MissingDefinition) {
  // Character 1's definition lost: its two blocks are reported, the others play.
  const Bytes s =
      cat({&p_.definitions[0], &p_.definitions[2], &p_.data[0], &p_.data[1], &p_.data[2]});
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(codes(d), (std::vector<ErrorCode>{ErrorCode::MissingCharacterDefinition,
                                              ErrorCode::MissingCharacterDefinition}));
  EXPECT_EQ(block_counts(d), (std::map<int, std::size_t>{{0, 3}, {2, 3}}));
  // The error names the block's bytes: inside the first data packet.
  EXPECT_GT(d.errors[0].offset, p_.definitions[0].size() + p_.definitions[2].size());
  EXPECT_GT(d.errors[0].length, 4u);
  // A late definition brings the character in.
  const Bytes late = cat({&p_.definitions[0], &p_.definitions[2], &p_.data[0], &p_.definitions[1],
                          &p_.data[1], &p_.data[2]});
  const t::Decoded d2 = t::decode_all(late);
  EXPECT_EQ(codes(d2), (std::vector<ErrorCode>{ErrorCode::MissingCharacterDefinition}));
  EXPECT_EQ(block_counts(d2), (std::map<int, std::size_t>{{0, 3}, {1, 1}, {2, 3}}));
}

TEST_F(codec_SceneBadInput, DuplicatedDefinitionAndBlock) {
  // Another definition for character 1 under its id: refused, character 1 keeps its own.
  StreamDefinition changed = c_.defs[1];
  changed.channels.pop_back();
  Bytes dup;
  ASSERT_EQ(append_character_definition(changed, 1, 3, dup), ErrorCode::Ok);
  const Bytes s = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &dup,
                       &p_.data[0], &p_.data[1], &p_.data[2]});
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(codes(d), (std::vector<ErrorCode>{ErrorCode::DuplicateCharacter}));
  EXPECT_EQ(block_counts(d), (std::map<int, std::size_t>{{0, 3}, {1, 2}, {2, 3}}));
  // The same definition again is a re-send: nothing reported.
  const Bytes again = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2],
                           &p_.definitions[1], &p_.data[0]});
  EXPECT_TRUE(t::decode_all(again).errors.empty());
  // Two blocks of character 0 in one packet: the second is reported, the rest decodes.
  std::vector<SceneBlock> twice = p_.blocks[0];
  twice.push_back(twice[0]);
  Bytes packet;
  ASSERT_EQ(append_scene_data(p_.first[0], twice, packet), ErrorCode::Ok);
  const Bytes s2 = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &packet});
  const t::Decoded d2 = t::decode_all(s2);
  EXPECT_EQ(codes(d2), (std::vector<ErrorCode>{ErrorCode::DuplicateCharacter}));
  EXPECT_EQ(block_counts(d2), (std::map<int, std::size_t>{{0, 1}, {1, 1}, {2, 1}}));
  EXPECT_TRUE(d2.blocks.back().last_in_packet);
}

TEST_F(codec_SceneBadInput, InconsistentDefinition) {
  // Character 2 of a scene of four, then at another rate, then with another block length: each
  // refused; character 2 keeps its definition.
  Bytes four, rate, length;
  ASSERT_EQ(append_character_definition(c_.defs[2], 2, 4, four), ErrorCode::Ok);
  StreamDefinition r = c_.defs[2];
  r.id = 9;
  r.rate = {25, 1};
  ASSERT_EQ(append_character_definition(r, 2, 3, rate), ErrorCode::Ok);
  StreamDefinition l = c_.defs[2];
  l.id = 9;
  l.frames_per_block = 15;
  l.nodes = default_node_pattern(15);
  ASSERT_EQ(append_character_definition(l, 2, 3, length), ErrorCode::Ok);
  const Bytes s = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &four, &rate,
                       &length, &p_.data[0], &p_.data[1], &p_.data[2]});
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(codes(d), (std::vector<ErrorCode>(3, ErrorCode::InconsistentCharacter)));
  EXPECT_EQ(block_counts(d), (std::map<int, std::size_t>{{0, 3}, {1, 2}, {2, 3}}));
  // A stream of one character (version 4) inside the scene is inconsistent too.
  const Bytes one = cat({&p_.definitions[0], &c_.streams[2], &p_.data[0]});
  const t::Decoded d2 = t::decode_all(one);
  ASSERT_FALSE(d2.errors.empty());
  EXPECT_EQ(d2.errors[0].code, ErrorCode::InconsistentCharacter);
}

TEST_F(codec_SceneBadInput, CharacterOutOfRangeAndUnknownCharacter) {
  // A definition of character 3 of 3: refused.
  Bytes out_of_range = p_.definitions[2];
  out_of_range[kPacketHeaderBytes] = 3;
  Bytes fixed;
  ASSERT_EQ(append_packet(PacketType::ChannelDefinition,
                          std::span(out_of_range).subspan(kPacketHeaderBytes), fixed,
                          kSceneFormatVersion),
            ErrorCode::Ok);
  // A block for character 7 of a scene of 3: reported, the packet's other blocks decode.
  std::vector<SceneBlock> blocks = p_.blocks[0];
  blocks[1].character = 7;
  Bytes packet;
  ASSERT_EQ(append_scene_data(p_.first[0], blocks, packet), ErrorCode::Ok);
  const Bytes s = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &fixed, &packet,
                       &p_.data[1], &p_.data[2]});
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(codes(d),
            (std::vector<ErrorCode>{ErrorCode::CharacterOutOfRange, ErrorCode::UnknownCharacter}));
  EXPECT_EQ(block_counts(d), (std::map<int, std::size_t>{{0, 3}, {1, 1}, {2, 3}}));
  // The writer refuses to write either.
  Bytes none;
  EXPECT_EQ(append_character_definition(c_.defs[0], 3, 3, none), ErrorCode::InvalidArgument);
  EXPECT_EQ(append_character_definition(c_.defs[0], 0, 256, none), ErrorCode::InvalidArgument);
  EXPECT_TRUE(none.empty());
}

TEST_F(codec_SceneBadInput, DamagedBlocksCostOnlyThemselves) {
  // A block whose body is cut: length-mismatch for the paper's fixed size, bad-block for a keyed
  // segment that runs out; the other blocks of the packet decode.
  std::vector<SceneBlock> blocks = p_.blocks[0];
  blocks[1].body = blocks[1].body.first(blocks[1].body.size() - 1);
  blocks[2].body = blocks[2].body.first(2);
  blocks[0].definition_id = 7;
  Bytes packet;
  ASSERT_EQ(append_scene_data(p_.first[0], blocks, packet), ErrorCode::Ok);
  const Bytes s =
      cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &packet, &p_.data[1]});
  const t::Decoded d = t::decode_all(s);
  EXPECT_EQ(codes(d), (std::vector<ErrorCode>{ErrorCode::DefinitionMismatch,
                                              ErrorCode::LengthMismatch, ErrorCode::BadBlock}));
  EXPECT_EQ(block_counts(d), (std::map<int, std::size_t>{{0, 1}, {1, 1}, {2, 1}}));
  // Packets out of order and lost: one timeline for every character.
  const Bytes swapped = cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2],
                             &p_.data[1], &p_.data[0], &p_.data[2]});
  EXPECT_EQ(codes(t::decode_all(swapped)), (std::vector<ErrorCode>{ErrorCode::OutOfOrder}));
  const Bytes lost =
      cat({&p_.definitions[0], &p_.definitions[1], &p_.definitions[2], &p_.data[0], &p_.data[2]});
  const t::Decoded dl = t::decode_all(lost);
  EXPECT_EQ(codes(dl), (std::vector<ErrorCode>{ErrorCode::BlocksMissing}));
  EXPECT_EQ(dl.errors[0].detail, 30u);
  // Data before any definition.
  const Bytes early = cat({&p_.data[0], &p_.definitions[0]});
  EXPECT_EQ(codes(t::decode_all(early)), (std::vector<ErrorCode>{ErrorCode::NoDefinition}));
}

}  // namespace
