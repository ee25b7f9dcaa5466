// Encode then decode synthetic motion in every mode: node frames come back within the
// quantisation, other frames follow the spline (or line) through the decoded nodes, and the
// stream-level behaviour (timestamps, padding, re-sent and changed definitions) holds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Case {
  std::string name;
  Interpolation interpolation;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

std::string case_name(const testing::TestParamInfo<Case>& info) {
  return info.param.name + (info.param.interpolation == Interpolation::Linear ? "_linear" : "");
}

class codec_ModeRoundTrip : public testing::TestWithParam<Case> {};

TEST_P(codec_ModeRoundTrip, NodeFramesWithinQuantisationOthersClose) {
  Mode mode = *mode_from_name(GetParam().name);
  mode.interpolation = GetParam().interpolation;
  const auto def = make_definition(mode, {30, 1}, t::humanoid_channels());
  ASSERT_TRUE(def.ok());
  const std::size_t frames = 105;  // 3.5 s: the last block is partial (padded)
  const auto clip = t::synthetic_clip(def->channels, frames, 30.0);
  const auto stream = t::encode_clip(*def, clip);
  const t::Decoded d = t::decode_all(stream);
  ASSERT_TRUE(d.errors.empty()) << code_name(d.errors[0].code);
  ASSERT_EQ(d.definitions.size(), 1u);
  EXPECT_EQ(d.definitions[0], *def);

  const std::size_t F = def->frames_per_block;
  ASSERT_EQ(d.blocks.size(), (frames + F - 1) / F);
  const std::size_t vpf = values_per_frame(*def);
  std::vector<int> node_of(F, -1);
  for (std::size_t k = 0; k < def->nodes.size(); ++k) node_of[def->nodes[k]] = int(k);

  double worst_rotation = 0, worst_position = 0;
  for (std::size_t b = 0; b < d.blocks.size(); ++b) {
    const DecodedBlock& blk = d.blocks[b];
    EXPECT_EQ(blk.first_frame, b * F);
    EXPECT_EQ(blk.frame_count, std::min(F, frames - b * F));
    ASSERT_EQ(blk.values.size(), blk.frame_count * vpf);
    for (std::size_t f = 0; f < blk.frame_count; ++f) {
      const float* in = clip.data() + (b * F + f) * vpf;
      const auto out = blk.frame(f);
      for (std::size_t c = 0; c < def->channels.size(); ++c) {
        const Channel& ch = def->channels[c];
        const std::size_t o = value_offset(*def, c);
        const bool at_node = !uses_nodes(ch.compression) || node_of[f] >= 0;
        if (ch.compression == Compression::Raw) {
          for (std::size_t k = 0; k < value_count(ch.type); ++k) ASSERT_EQ(out[o + k], in[o + k]);
        } else if (ch.type == ChannelType::SFVec3f) {
          for (std::size_t k = 0; k < 3; ++k) {
            if (at_node) {
              ASSERT_EQ(out[o + k], in[o + k]) << f;
            }
            worst_position = std::max(worst_position, double(std::abs(out[o + k] - in[o + k])));
          }
        } else {
          const AxisAngle got = t::rotation_at(out.subspan(o));
          const AxisAngle want = t::rotation_at(std::span(in + o, 4));
          if (at_node) {
            const AxisAngle q = dequantize_polar(quantize_polar(want));
            ASSERT_EQ(got, q) << "block " << b << " frame " << f << " channel " << c;
            ASSERT_LE(t::rotation_distance(got, want), 3.9 * kPolarStep / 2);
          }
          EXPECT_NEAR(std::sqrt(got.x * got.x + got.y * got.y + got.z * got.z), 1.0, 1e-5);
          worst_rotation = std::max(worst_rotation, t::rotation_distance(got, want));
        }
      }
    }
  }
  // Smooth motion: every rebuilt frame is close (bounds measured with margin, see FORMAT.md).
  EXPECT_LT(worst_rotation, 4.0 * kDeg) << GetParam().name;
  EXPECT_LT(worst_position, 0.02) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(
    Modes, codec_ModeRoundTrip,
    testing::Values(Case{"raw", Interpolation::Cubic}, Case{"paper30", Interpolation::Cubic},
                    Case{"paper15", Interpolation::Cubic}, Case{"paper6", Interpolation::Cubic},
                    Case{"paper30q", Interpolation::Cubic}, Case{"paper15q", Interpolation::Cubic},
                    Case{"paper6q", Interpolation::Cubic}, Case{"paper30", Interpolation::Linear},
                    Case{"paper15", Interpolation::Linear},
                    Case{"paper30q", Interpolation::Linear}),
    case_name);

// The decoder's interpolated frames are the clamped spline (or the line) through the decoded
// node components, axis renormalised: checked against the public ClampedSpline, independently.
TEST(codec_Interpolation, IsTheLiteralAxisAngleSpline) {
  for (const Interpolation interp : {Interpolation::Cubic, Interpolation::Linear}) {
    Mode mode = *mode_from_name("paper30");
    mode.interpolation = interp;
    const auto def = make_definition(mode, {30, 1}, t::humanoid_channels(4)).value();
    const auto clip = t::synthetic_clip(def.channels, 30, 30.0);
    const t::Decoded d = t::decode_all(t::encode_clip(def, clip));
    ASSERT_EQ(d.blocks.size(), 1u);
    const std::size_t vpf = values_per_frame(def);
    std::vector<double> nt(def.nodes.begin(), def.nodes.end());
    for (std::size_t c = 0; c < def.channels.size(); ++c) {
      const std::size_t o = value_offset(def, c);
      const std::size_t n = value_count(def.channels[c].type);
      if (def.channels[c].compression == Compression::Polar8) continue;  // every frame
      std::vector<std::vector<double>> comp(n);
      for (const auto f : def.nodes) {
        const float* in = clip.data() + f * vpf + o;
        float node[4] = {in[0], in[1], in[2], n == 4 ? in[3] : 0.0f};
        if (n == 4) {
          const AxisAngle q = dequantize_polar(quantize_polar({in[0], in[1], in[2], in[3]}));
          node[0] = q.x, node[1] = q.y, node[2] = q.z, node[3] = q.angle;
        }
        for (std::size_t k = 0; k < n; ++k) comp[k].push_back(node[k]);
      }
      for (std::size_t f = 0; f < 30; ++f) {
        double v[4] = {0, 0, 0, 0};
        for (std::size_t k = 0; k < n; ++k) {
          if (interp == Interpolation::Cubic) {
            v[k] = ClampedSpline::fit(nt, comp[k])->value(double(f));
          } else {
            std::size_t i = 0;
            while (i + 2 < nt.size() && nt[i + 1] <= f) ++i;
            const double a = (f - nt[i]) / (nt[i + 1] - nt[i]);
            v[k] = comp[k][i] * (1 - a) + comp[k][i + 1] * a;
          }
        }
        if (n == 4) {
          const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
          for (int k = 0; k < 3; ++k) v[k] /= len;
        }
        const auto out = d.blocks[0].frame(f);
        for (std::size_t k = 0; k < n; ++k)
          EXPECT_NEAR(out[o + k], v[k], 2e-6) << "channel " << c << " frame " << f << " " << k;
      }
    }
  }
}

// A joint turning through 180 degrees: the canonical axis flips sign there, so the literal
// axis/angle spline passes between opposite axes; the quaternion variant does not.
TEST(codec_Interpolation, QuaternionVariantFixesFlipsNear180Degrees) {
  std::vector<Channel> ch = {
      {7, "l_shoulder", ChannelType::SFRotation, ChannelClass::JointRotation, {}}};
  std::vector<float> clip;
  for (int f = 0; f < 30; ++f) {
    const double a = std::numbers::pi + 0.6 * std::sin(2 * std::numbers::pi * f / 30.0);
    clip.insert(clip.end(), {0.0f, 1.0f, 0.0f, float(a)});
  }
  double worst[2] = {0, 0};
  for (int variant = 0; variant < 2; ++variant) {
    const auto def =
        make_definition(*mode_from_name(variant ? "paper30q" : "paper30"), {30, 1}, ch);
    const t::Decoded d = t::decode_all(t::encode_clip(*def, clip));
    ASSERT_EQ(d.blocks.size(), 1u);
    for (int f = 0; f < 30; ++f)
      worst[variant] = std::max(
          worst[variant], t::rotation_distance(t::rotation_at(d.blocks[0].frame(f)),
                                               t::rotation_at(std::span(clip).subspan(4 * f))));
  }
  // Measured: 16.4 degrees for the literal reading, 2.6 for quaternions (about what the zero end
  // slopes cost on this motion anywhere, 180 degrees or not).
  EXPECT_GT(worst[0], 10.0 * kDeg) << worst[0] / kDeg;
  EXPECT_LT(worst[1], 3.5 * kDeg) << worst[1] / kDeg;
}

TEST(codec_Stream, LiveEncoderEmitsOnePacketPerBlock) {
  const auto def = make_definition(*mode_from_name("paper15"), {15, 1}, t::humanoid_channels());
  auto enc = Encoder::create(*def, 1000);
  ASSERT_TRUE(enc.ok());
  const auto clip = t::synthetic_clip(def->channels, 40, 15.0);
  std::vector<std::uint8_t> out;
  const std::size_t vpf = enc->values_per_frame();
  for (std::size_t f = 0; f < 40; ++f) {
    const auto r = enc->add_frame(std::span(clip).subspan(f * vpf, vpf), out);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->packet_bytes, (f + 1) % 15 == 0 ? 495u + 32u : 0u) << f;
  }
  EXPECT_EQ(enc->pending_frames(), 10u);
  EXPECT_EQ(enc->next_frame(), 1030u);
  EXPECT_EQ(enc->flush(out)->payload_bytes, 495u);  // a partial block costs a full one
  EXPECT_EQ(enc->next_frame(), 1040u);
  EXPECT_EQ(enc->flush(out)->packet_bytes, 0u);

  std::vector<float> bad(vpf, 0.0f);
  EXPECT_EQ(enc->add_frame(std::span(bad).first(vpf - 1), out).error(), ErrorCode::InvalidFrame);
  bad[5] = NAN;
  EXPECT_EQ(enc->add_frame(bad, out).error(), ErrorCode::InvalidFrame);
  EXPECT_EQ(enc->encode_block({}, out).error(), ErrorCode::InvalidArgument);
  EXPECT_EQ(enc->pending_frames(), 0u);
}

TEST(codec_Stream, PushingByteByByteGivesTheSameResult) {
  const auto def = make_definition(*mode_from_name("paper15q"), {30, 1}, t::humanoid_channels());
  const auto clip = t::synthetic_clip(def->channels, 50, 30.0);
  const auto stream = t::encode_clip(*def, clip);
  const t::Decoded whole = t::decode_all(stream);
  Decoder dec;
  t::Decoded bytewise;
  for (const std::uint8_t b : stream) {
    dec.push(std::span(&b, 1));
    t::collect(dec, bytewise);
  }
  dec.finish();
  t::collect(dec, bytewise);
  EXPECT_TRUE(bytewise.errors.empty());
  ASSERT_EQ(bytewise.blocks.size(), whole.blocks.size());
  for (std::size_t i = 0; i < whole.blocks.size(); ++i)
    EXPECT_EQ(bytewise.blocks[i].values, whole.blocks[i].values);
  EXPECT_EQ(dec.bytes_pushed(), stream.size());
}

TEST(codec_Stream, ResentDefinitionIsSilentAndLateJoinersWaitForIt) {
  const auto def = make_definition(*mode_from_name("paper30"), {30, 1}, t::humanoid_channels());
  auto enc = Encoder::create(*def).value();
  const auto clip = t::synthetic_clip(def->channels, 120, 30.0);
  std::vector<std::uint8_t> out;
  std::vector<std::size_t> def_at;  // where each definition packet starts
  for (int b = 0; b < 4; ++b) {
    if (b % 2 == 0) {
      def_at.push_back(out.size());
      enc.write_definition(out);
    }
    ASSERT_TRUE(enc.encode_block(std::span(clip).subspan(b * 30 * 91, 30 * 91), out).ok());
  }
  const t::Decoded all = t::decode_all(out);
  EXPECT_TRUE(all.errors.empty());
  EXPECT_EQ(all.definitions.size(), 1u);
  EXPECT_EQ(all.blocks.size(), 4u);

  // Joining after the first definition: block 0 is lost, block 1 reported, then it decodes.
  const auto spans = t::packet_spans(out);
  const t::Decoded late = t::decode_all(std::span(out).subspan(spans[1].offset));
  using K = t::Decoded::Kind;
  EXPECT_EQ(late.kinds, (std::vector<K>{K::Error, K::Error, K::Definition, K::Block, K::Block}));
  ASSERT_EQ(late.errors.size(), 2u);
  EXPECT_EQ(late.errors[0].code, ErrorCode::NoDefinition);
  EXPECT_EQ(late.errors[1].code, ErrorCode::NoDefinition);
  EXPECT_EQ(late.errors[1].offset, spans[2].offset - spans[1].offset);
  EXPECT_EQ(late.errors[1].length, spans[2].size);
  EXPECT_EQ(late.blocks[0].first_frame, 60u);
}

TEST(codec_Stream, RedefineMidStreamKeepsTimestamps) {
  const auto d30 = make_definition(*mode_from_name("paper30"), {30, 1}, t::humanoid_channels());
  auto d15 = make_definition(*mode_from_name("paper15"), {30, 1}, t::humanoid_channels());
  auto enc = Encoder::create(*d30).value();
  const auto clip = t::synthetic_clip(d30->channels, 90, 30.0);
  std::vector<std::uint8_t> out;
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f < 45; ++f)
    ASSERT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());
  const auto sizes = enc.redefine(*d15, out);
  ASSERT_TRUE(sizes.ok());
  EXPECT_EQ(enc.definition().id, 2);
  for (std::size_t f = 45; f < 90; ++f)
    ASSERT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());

  const t::Decoded d = t::decode_all(out);
  EXPECT_TRUE(d.errors.empty());
  ASSERT_EQ(d.definitions.size(), 2u);
  EXPECT_EQ(d.definitions[1].frames_per_block, 15);
  ASSERT_EQ(d.blocks.size(), 5u);
  const std::uint64_t firsts[] = {0, 30, 45, 60, 75};
  const std::size_t counts[] = {30, 15, 15, 15, 15};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(d.blocks[i].first_frame, firsts[i]);
    EXPECT_EQ(d.blocks[i].frame_count, counts[i]);
    EXPECT_EQ(d.blocks[i].definition_id, i < 2 ? 1 : 2);
  }

  StreamDefinition bad = *d15;
  bad.channels.clear();
  EXPECT_EQ(enc.redefine(bad, out).error(), ErrorCode::BadDefinition);
  EXPECT_EQ(enc.definition().id, 2);
}

TEST(codec_Stream, SinkReceivesEveryEvent) {
  struct Sink : DecoderSink {
    int defs = 0, blocks = 0, errors = 0;
    void on_definition(const StreamDefinition&) override { ++defs; }
    void on_block(const StreamDefinition& d, const DecodedBlock& b) override {
      EXPECT_EQ(d.id, b.definition_id);
      ++blocks;
    }
    void on_error(const StreamError&) override { ++errors; }
  } sink;
  const auto def = make_definition(*mode_from_name("paper6"), {30, 1}, t::humanoid_channels(3));
  auto stream = t::encode_clip(*def, t::synthetic_clip(def->channels, 20, 30.0));
  stream.insert(stream.begin() + 10, 0x00);  // breaks the definition packet
  Decoder dec;
  dec.push(stream);
  dec.finish();
  EXPECT_EQ(dec.drain(sink), 0u);
  EXPECT_EQ(sink.defs, 0);
  EXPECT_EQ(sink.errors, 1 + 4);  // the damaged definition, then four blocks without one
}

}  // namespace
