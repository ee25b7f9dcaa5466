// A decoder of format version 3's channel definition (FORMAT.md section 4.2, its name table read
// from FORMAT.md itself; version 4's is the same) and of the keyed segment of versions 2 and 3
// (0x40 keyed-quat, 0x41 keyed-vec) and of version 4 (6.2.7) written from docs/FORMAT.md
// section 6.2 alone: bit by bit, in double precision, no
// shortcuts. Also version 5's container of several characters (4.3 and 5.1), read from the same
// pages: the definitions per character and the data packets' blocks. The library's decoder must
// agree with it on the golden stream and on streams that use every feature of the layout (constant
// channels, two keys, gaps, both prediction orders, escapes, relative keys dropping another
// component than w, long blocks), and must refuse exactly the damaged segments it refuses. If this
// test fails after a change of the decoder, FORMAT.md 6.2 no longer describes it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "segment_bits.hpp"
#include "synthetic.hpp"

namespace {

using namespace hanim::codec;
namespace t = hanim::codec::test;
using Bytes = std::vector<std::uint8_t>;

// What the segments decoded by the reference used (so the test can tell it saw every feature).
struct Features {
  int constant = 0, two_keys = 0, gaps = 0, order2 = 0, escapes = 0, relative_indices = 0,
      vectors = 0, bitmaps = 0, first_cuts = 0;  // the last two: version 4 only
};

using Bits = hanim::spec::SegmentBits;

using Q = std::array<double, 4>;  // x, y, z, w

// 6.2.3 step 5: "smallest three".
Q smallest_three(int i, const std::int64_t* b, double s) {
  static constexpr int kOthers[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  Q q{};
  double sum = 0;
  for (int j = 0; j < 3; ++j) {
    q[std::size_t(kOthers[i][j])] = double(b[j]) * s;
    sum += q[std::size_t(kOthers[i][j])] * q[std::size_t(kOthers[i][j])];
  }
  q[std::size_t(i)] = std::sqrt(std::max(0.0, 1.0 - sum));
  if (sum > 1)
    for (double& c : q) c /= std::sqrt(sum);
  return q;
}

Q hamilton(const Q& a, const Q& b) {
  return {a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
          a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
          a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
          a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
}

// Decodes one segment of a data packet of `version` into frames 0..frames_out-1 (rotations as
// quaternions x, y, z, w, the layout of RotationOutput::Quaternion); nullopt for a bad block.
std::optional<std::vector<double>> reference_decode(const StreamDefinition& def,
                                                    std::span<const std::uint8_t> segment,
                                                    std::size_t frames_out, Features& seen,
                                                    std::uint8_t version) {
  const bool v4 = version >= 4;  // 6.2.7's changes
  const std::size_t F = def.frames_per_block, vpf = values_per_frame(def);
  std::vector<double> out(frames_out * vpf, 0.0);
  Bits in(segment);
  bool has[2] = {false, false};
  for (const Channel& c : def.channels) has[c.compression == Compression::KeyedQuat ? 0 : 1] = true;
  // 6.2.2
  std::uint64_t base[2] = {0, 0}, width[2] = {0, 0};
  for (int set = 0; set < 2; ++set)
    if (has[set]) base[set] = in.u(8), width[set] = in.u(4);
  const int wk = int(in.u(4));
  // 6.2.7: residual width base and spread per set
  std::uint64_t rbase[2] = {0, 0}, rspread[2] = {0, 0};
  if (v4)
    for (int set = 0; set < 2; ++set)
      if (has[set]) rbase[set] = in.u(5), rspread[set] = in.u(3);
  for (std::size_t ci = 0; ci < def.channels.size(); ++ci) {
    const bool rot = def.channels[ci].compression == Compression::KeyedQuat;
    // 1. Step
    const std::uint64_t q = base[rot ? 0 : 1] + in.u(int(width[rot ? 0 : 1]));
    if (q > 255 || (rot && (q < 52 || q > 163))) return std::nullopt;
    static constexpr double m[4] = {1, 1.189207115002721, 1.4142135623730951, 1.681792830507429};
    const double s = std::ldexp(m[q % 4], int(q / 4) - 40);
    // 2. Keys
    const std::size_t K = std::size_t(in.u(wk)) + 1;
    if (K > F) return std::nullopt;
    std::vector<std::size_t> tk(K, 0);
    bool o2 = false;
    if (K >= 2) {
      tk[K - 1] = F - 1;
      if (K >= 3) {
        if (v4 && in.u(1) == 1) {  // 6.2.7: a bitmap of frames 1 .. F-2
          std::size_t k = 1;
          for (std::size_t f = 1; f + 1 < F; ++f)
            if (in.u(1) == 1) {
              if (k + 1 >= K) return std::nullopt;
              tk[k++] = f;
            }
          if (k + 1 != K) return std::nullopt;
          ++seen.bitmaps;
        } else {
          const int g = int(in.u(4));
          for (std::size_t k = 1; k + 1 < K; ++k) tk[k] = tk[k - 1] + std::size_t(in.u(g)) + 1;
          if (tk[K - 2] >= F - 1) return std::nullopt;
        }
        o2 = in.u(1) == 1;
        ++seen.gaps;
      } else {
        ++seen.two_keys;
      }
    } else {
      ++seen.constant;
    }
    seen.order2 += o2;
    seen.vectors += !rot;
    // 3. First key
    int i0 = 3;
    std::int64_t a[3];
    if (rot) {
      i0 = int(in.u(2));
      int W = 41 - int(q / 4);
      if (v4) {  // 6.2.7: W minus a 3-bit cut
        const int cut = int(in.u(3));
        seen.first_cuts += cut > 0;
        W -= cut;
        if (W < 0) return std::nullopt;
      }
      for (std::int64_t& v : a) v = in.z(W);
    } else {
      int w[3];
      for (int& v : w) v = int(in.u(5));
      for (int j = 0; j < 3; ++j) a[j] = in.z(w[j]);
    }
    // 4. Key integers
    std::vector<std::array<std::int64_t, 3>> n(K);
    std::vector<int> idx(K, 3);
    for (int j = 0; j < 3; ++j) n[0][std::size_t(j)] = rot ? 0 : a[j];
    if (K >= 2) {
      if (rot && in.u(1) == 1) {
        for (std::size_t k = 1; k < K; ++k) idx[k] = int(in.u(2));
        ++seen.relative_indices;
      }
      int R[3];
      for (int& r : R) {
        // 6.2.7: the set's base plus an offset
        r = v4 ? int(rbase[rot ? 0 : 1] + in.u(int(rspread[rot ? 0 : 1]))) : int(in.u(5));
        if (r > 31) return std::nullopt;
      }
      const bool e = in.u(1) == 1;
      const int E = e ? int(in.u(5)) : 0;
      std::vector<std::uint64_t> c(3 * (K - 1));
      for (std::size_t k = 1; k < K; ++k)
        for (int j = 0; j < 3; ++j) c[3 * (k - 1) + std::size_t(j)] = in.u(R[j]);
      for (std::size_t k = 1; k < K; ++k)
        for (int j = 0; j < 3; ++j) {
          std::uint64_t& v = c[3 * (k - 1) + std::size_t(j)];
          if (e && R[j] >= 1 && v == (std::uint64_t(1) << R[j]) - 1) {
            v = in.u(E);
            ++seen.escapes;
          }
        }
      for (std::size_t k = 1; k < K; ++k)
        for (int j = 0; j < 3; ++j) {
          const std::uint64_t v = c[3 * (k - 1) + std::size_t(j)];
          const std::int64_t r = std::int64_t(v >> 1) ^ -std::int64_t(v & 1);
          const std::size_t jj = std::size_t(j);
          const std::int64_t p = o2 && k >= 2 ? 2 * n[k - 1][jj] - n[k - 2][jj] : n[k - 1][jj];
          n[k][jj] = p + r;
          if (std::llabs(n[k][jj]) > (std::int64_t(1) << 30)) return std::nullopt;
        }
    }
    // 6.2.1: fields running past the last byte make a bad block.
    if (in.past_end()) return std::nullopt;
    // 5. Key values
    std::vector<Q> y(K);
    if (rot) {
      const Q q0 = smallest_three(i0, a, s);
      y[0] = q0;
      for (std::size_t k = 1; k < K; ++k)
        y[k] = hamilton(q0, smallest_three(idx[k], n[k].data(), s));
      double sign = 1;  // flips at each negative product of consecutive raw keys
      Q prev = y[0];
      for (std::size_t k = 1; k < K; ++k) {
        const Q raw = y[k];
        if (raw[0] * prev[0] + raw[1] * prev[1] + raw[2] * prev[2] + raw[3] * prev[3] < 0)
          sign = -sign;
        prev = raw;
        for (double& v : y[k]) v *= sign;
      }
    } else {
      for (std::size_t k = 0; k < K; ++k)
        y[k] = {double(n[k][0]) * s, double(n[k][1]) * s, double(n[k][2]) * s, 0.0};
    }
    // 6. Frames
    const std::size_t nc = rot ? 4 : 3, off = value_offset(def, ci);
    auto put = [&](std::size_t f, const Q& v) {
      if (f < frames_out)
        for (std::size_t j = 0; j < nc; ++j) out[f * vpf + off + j] = v[j];
    };
    if (K == 1) {
      for (std::size_t f = 0; f < frames_out; ++f) put(f, y[0]);
      continue;
    }
    std::vector<Q> slope(K);
    for (std::size_t k = 0; k < K; ++k) {
      const std::size_t lo = k == 0 ? 0 : k - 1, hi = std::min(k + 1, K - 1);
      for (std::size_t j = 0; j < 4; ++j)
        slope[k][j] = (y[hi][j] - y[lo][j]) / double(tk[hi] - tk[lo]);
    }
    for (std::size_t k = 0; k + 1 < K; ++k) {
      put(tk[k], y[k]);
      const double h = double(tk[k + 1] - tk[k]);
      for (std::size_t f = tk[k] + 1; f < tk[k + 1]; ++f) {
        const double u = double(f - tk[k]) / h;
        Q v;
        for (std::size_t j = 0; j < 4; ++j) {
          const double c1 = h * slope[k][j];
          const double c2 = 3 * (y[k + 1][j] - y[k][j]) - 2 * h * slope[k][j] - h * slope[k + 1][j];
          const double c3 = 2 * (y[k][j] - y[k + 1][j]) + h * slope[k][j] + h * slope[k + 1][j];
          v[j] = y[k][j] + c1 * u + c2 * u * u + c3 * u * u * u;
        }
        if (rot) {
          const double n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
          if (n2 <= 1e-18)
            v = y[k];
          else
            for (double& c : v) c /= std::sqrt(n2);
        }
        put(f, v);
      }
    }
    put(tk[K - 1], y[K - 1]);
  }
  return out;
}

struct Packet {
  std::size_t frame_count = 0;
  Bytes segment;
};

// The data packets of an all-keyed stream (section 5: the segment follows the 12-byte header).
std::vector<Packet> data_packets(const Bytes& stream) {
  std::vector<Packet> out;
  for (const t::PacketSpan& s : t::packet_spans(stream)) {
    if (s.type != std::uint8_t(PacketType::Data)) continue;
    const auto* p = stream.data() + s.offset + kPacketHeaderBytes;
    out.push_back({std::size_t(p[10] | p[11] << 8),
                   Bytes(p + kBlockHeaderBytes, stream.data() + s.offset + s.size)});
  }
  return out;
}

// 4.2's name table, as FORMAT.md lists it: the fenced block whose info string is `names`, pairs
// "index name" separated by white space, indices 0, 1, 2, ... in order.
std::vector<std::string> format_md_names() {
  std::ifstream in(std::filesystem::path(HANIM_SOURCE_DIR) / "docs" / "FORMAT.md");
  std::string line, text;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!inside && line == "```names") {
      inside = true;
    } else if (inside && line == "```") {
      break;
    } else if (inside) {
      text += line + "\n";
    }
  }
  std::istringstream words(text);
  std::vector<std::string> names;
  for (std::size_t index; words >> index;) {
    std::string name;
    words >> name;
    EXPECT_EQ(index, names.size());
    names.push_back(name);
  }
  return names;
}

// A definition as text, so that a difference shows where it is.
std::string describe(const StreamDefinition& d) {
  std::ostringstream o;
  o << "id " << d.id << " rate " << d.rate.numerator << "/" << d.rate.denominator << " F "
    << d.frames_per_block << " nodes";
  for (const auto n : d.nodes) o << " " << n;
  for (const Channel& c : d.channels)
    o << "\n"
      << c.id << " " << c.name << " type " << int(c.type) << " class " << int(c.channel_class)
      << " compression " << int(c.compression);
  return o.str();
}

// 4.2: a version 3 definition payload, byte by byte, or nullopt when FORMAT.md calls it bad.
// (Validation beyond the layout, section 4's constraints, is the library's validate_definition.)
std::optional<StreamDefinition> reference_definition_v3(std::span<const std::uint8_t> p) {
  static const std::vector<std::string> names = format_md_names();
  std::size_t at = 0;
  bool bad = false;
  auto byte = [&]() -> std::uint32_t {
    if (at >= p.size()) {
      bad = true;
      return 0;
    }
    return p[at++];
  };
  auto varint = [&]() -> std::uint64_t {
    std::uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      const std::uint32_t b = byte();
      v |= std::uint64_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) return v;
    }
    bad = true;
    return 0;
  };
  StreamDefinition def;
  const std::uint32_t id_low = byte();
  def.id = static_cast<std::uint16_t>(id_low | byte() << 8);
  const std::uint64_t num = varint(), den = varint(), frames = varint();
  if (num > 0xFFFFFFFFu || den > 0xFFFFFFFFu || frames == 0 || frames > 4096) return std::nullopt;
  def.rate = {std::uint32_t(num), std::uint32_t(den)};
  def.frames_per_block = std::uint16_t(frames);
  const std::uint32_t flags = byte();
  if (bad || (flags & 0xFE)) return std::nullopt;
  if (flags & 1) {
    const std::uint64_t k = varint();
    if (bad || k == 0 || k > frames) return std::nullopt;
    def.nodes = {0};
    for (std::uint64_t i = 1; i < k; ++i) {
      const std::uint64_t gap = varint();
      if (bad || gap == 0 || def.nodes.back() + gap > frames - 1) return std::nullopt;
      def.nodes.push_back(std::uint16_t(def.nodes.back() + gap));
    }
  } else {
    def.nodes = default_node_pattern(def.frames_per_block);  // section 9.1's rule
  }
  const std::uint64_t n = varint();
  if (bad || n == 0 || n > 1024) return std::nullopt;
  for (std::uint64_t i = 0; i < n; ++i) {
    const Channel* prev = def.channels.empty() ? nullptr : &def.channels.back();
    Channel c;
    const std::uint32_t f = byte();
    if (bad || (f & 0xE0)) return std::nullopt;
    c.channel_class = ChannelClass((f & 3) + 1);
    c.type = (f & 3) == 0 || (f & 3) == 3 ? ChannelType::SFVec3f : ChannelType::SFRotation;
    if (f & 4)
      c.compression = Compression(byte());
    else if (prev)
      c.compression = prev->compression;
    else
      return std::nullopt;
    std::uint64_t id = prev ? prev->id + 1u : 0u;
    if (f & 8) id = varint();
    if (id > 0xFFFF) return std::nullopt;
    c.id = std::uint16_t(id);
    if (f & 16) {
      const std::uint32_t shared = byte();
      if (!prev || shared == 0 || shared > prev->name.size()) return std::nullopt;
      c.name = prev->name.substr(0, shared);
    }
    const std::uint32_t code = byte();
    if (code == 255) {
      const std::uint32_t length = byte();
      for (std::uint32_t k = 0; k < length; ++k) c.name += char(byte());
    } else if (code < names.size()) {
      c.name += names[code];
    } else {
      return std::nullopt;
    }
    if (bad) return std::nullopt;
    def.channels.push_back(c);
  }
  if (at != p.size()) return std::nullopt;
  return def;
}

// The library's blocks (quaternion output) against the reference, value by value: equal up to
// float32 rounding of the library's single-precision arithmetic.
void expect_agreement(const Bytes& stream, Features& seen) {
  Decoder dec;
  dec.set_rotation_output(RotationOutput::Quaternion);
  t::Decoded d;
  dec.push(stream);
  t::collect(dec, d);
  dec.finish();
  t::collect(dec, d);
  ASSERT_TRUE(d.errors.empty());
  ASSERT_EQ(d.definitions.size(), 1u);
  const StreamDefinition& def = d.definitions[0];
  for (const Channel& c : def.channels) ASSERT_TRUE(is_variable(c.compression));
  // A version 3 definition reads, by 4.2, as the definition the library found.
  const auto header = parse_packet_header(stream);
  ASSERT_TRUE(header.ok());
  if (header->version >= kFormatVersion3) {
    const auto mine = reference_definition_v3(
        std::span(stream).subspan(kPacketHeaderBytes, header->payload_length));
    ASSERT_TRUE(mine.has_value());
    EXPECT_EQ(describe(*mine), describe(def));
  }
  const std::vector<Packet> packets = data_packets(stream);
  ASSERT_EQ(packets.size(), d.blocks.size());
  ASSERT_FALSE(packets.empty());
  for (std::size_t b = 0; b < packets.size(); ++b) {
    const DecodedBlock& got = d.blocks[b];
    ASSERT_GE(got.format_version, kFormatVersion2);
    ASSERT_LE(got.format_version, kFormatVersion4);
    const auto want =
        reference_decode(def, packets[b].segment, packets[b].frame_count, seen, got.format_version);
    ASSERT_TRUE(want.has_value()) << "block " << b;
    ASSERT_EQ(got.frame_count, packets[b].frame_count);
    ASSERT_EQ(got.values.size(), want->size());
    for (std::size_t i = 0; i < want->size(); ++i)
      ASSERT_NEAR(got.values[i], (*want)[i], 2e-6 * std::max(1.0, std::fabs((*want)[i])))
          << "block " << b << " value " << i;
  }
}

Bytes encode(const StreamDefinition& def, const std::vector<float>& clip, double tol,
             std::uint8_t version = kFormatVersion) {
  auto enc = Encoder::create(def).value();
  EXPECT_EQ(enc.set_format_version(version), ErrorCode::Ok);
  EXPECT_EQ(enc.set_tolerances(std::vector<double>(def.channels.size(), tol)), ErrorCode::Ok);
  Bytes out;
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t f = 0; f * vpf < clip.size(); ++f)
    EXPECT_TRUE(enc.add_frame(std::span(clip).subspan(f * vpf, vpf), out).ok());
  EXPECT_TRUE(enc.flush(out).ok());
  return out;
}

StreamDefinition definition(std::uint16_t frames, std::size_t joints = 21) {
  Mode m = *mode_from_name("keyed");
  m.frames_per_block = frames;
  std::vector<Channel> ch = t::humanoid_channels(joints);
  ch.push_back({500, "sacroiliac", ChannelType::SFVec3f, ChannelClass::JointTranslation, {}});
  return make_definition(m, {30, 1}, ch).value();
}

// Synthetic motion, then: channel 2 still (constant), channel 3 a slow straight swing (two
// keys), channel 4 jumping by 1 rad halfway (an outlier residual: escapes), channel 5 spinning
// half a turn per second (relative keys beyond 90 degrees drop another component than w), the
// joint translation bobbing.
std::vector<float> motion(const StreamDefinition& def, std::size_t frames) {
  std::vector<Channel> body(def.channels.begin(), def.channels.end() - 1);
  const std::vector<float> v = t::synthetic_clip(body, frames, 30.0);
  const std::size_t n = v.size() / frames, vpf = values_per_frame(def);
  std::vector<float> clip;
  for (std::size_t f = 0; f < frames; ++f) {
    clip.insert(clip.end(), v.begin() + std::ptrdiff_t(f * n),
                v.begin() + std::ptrdiff_t(f * n + n));
    const double s = double(f) / 30.0;
    clip.insert(clip.end(), {0.01f, static_cast<float>(0.1 + 0.03 * std::sin(5.0 * s)), 0.02f});
    float* p = clip.data() + f * vpf;
    const std::size_t c2 = value_offset(def, 2), c3 = value_offset(def, 3),
                      c4 = value_offset(def, 4), c5 = value_offset(def, 5);
    p[c2] = 0, p[c2 + 1] = 1, p[c2 + 2] = 0, p[c2 + 3] = 0.5f;
    p[c3] = 1, p[c3 + 1] = 0, p[c3 + 2] = 0, p[c3 + 3] = static_cast<float>(0.2 + 0.01 * s);
    if (f >= frames / 2) p[c4 + 3] += 1.0f;
    p[c5] = 0, p[c5 + 1] = 0, p[c5 + 2] = 1;
    p[c5 + 3] = static_cast<float>(std::fmod(3.14159 * s, 6.28318));
  }
  return clip;
}

TEST(codec_KeyedSpec, GoldenStreamsDecodeAsFormatMdSays) {
  for (const char* name : {"golden_v2_keyed.hms", "golden_v3_keyed.hms", "golden_v4_keyed.hms"}) {
    const auto path = std::filesystem::path(HANIM_TEST_DATA) / "codec" / name;
    std::ifstream in(path, std::ios::binary);
    const Bytes golden{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_FALSE(golden.empty()) << path;
    Features seen;
    expect_agreement(golden, seen);
    EXPECT_GT(seen.gaps, 0);
  }
}

// The stream fuzzer's version 4 seed (tests/fuzz/seeds/stream/v4_keyed_walk.hms: `hanim encode
// samples/walk.bvh --tolerance-mm 0.3`, its definition and first two blocks) is a version 4
// stream whose dense keys use 6.2.7's bitmap and first-key cuts, decoded by FORMAT.md alone.
TEST(codec_KeyedSpec, VersionFourFuzzSeedDecodesAsFormatMdSays) {
  const auto path = std::filesystem::path(HANIM_SOURCE_DIR) / "tests" / "fuzz" / "seeds" /
                    "stream" / "v4_keyed_walk.hms";
  std::ifstream in(path, std::ios::binary);
  const Bytes seed{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(seed.empty()) << path;
  Features seen;
  expect_agreement(seed, seen);
  const auto header = parse_packet_header(seed);
  ASSERT_TRUE(header.ok());
  EXPECT_EQ(header->version, kFormatVersion4);
  EXPECT_GT(seen.bitmaps, 0);
  EXPECT_GT(seen.first_cuts, 0);
}

// 4.2 on definitions that use every field: explicit nodes, literal names, shared prefixes,
// identifiers out of sequence, every class and compression change; and on damaged payloads the
// reference and the library agree on which are definitions.
TEST(codec_KeyedSpec, VersionThreeDefinitionsReadAsFormatMdSays) {
  ASSERT_EQ(format_md_names().size(), definition_name_table().size());
  std::vector<StreamDefinition> defs;
  for (const char* mode : {"keyed", "paper30", "raw"})
    defs.push_back(
        make_definition(*mode_from_name(mode), {30000, 1001}, t::humanoid_channels()).value());
  StreamDefinition odd = definition(40, 6);
  odd.nodes = {0, 3, 39};
  odd.channels[0].name = "mixamorig:Hips";
  odd.channels[1].name = "mixamorig:Hips";
  odd.channels[2].name = "mixamorig:LeftHandMiddle1";
  odd.channels[3].name = "mixamorig:LeftArm";
  odd.channels[4].name = "UpperArm_L";
  odd.channels[5].id = 300;
  ASSERT_EQ(validate_definition(odd), ErrorCode::Ok);
  defs.push_back(odd);
  std::mt19937 rng(5);
  int refused = 0;
  for (const StreamDefinition& def : defs) {
    Bytes payload;
    append_definition_payload(def, payload, kFormatVersion3);
    const auto mine = reference_definition_v3(payload);
    ASSERT_TRUE(mine.has_value());
    EXPECT_EQ(describe(*mine), describe(def));
    for (int trial = 0; trial < 400; ++trial) {
      Bytes damaged = payload;
      if (trial % 2)
        damaged.resize(rng() % payload.size());
      else
        damaged[rng() % damaged.size()] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      const auto want = reference_definition_v3(damaged);
      const auto got = parse_definition_payload(damaged, {}, kFormatVersion3);
      if (!want) {
        EXPECT_FALSE(got.ok()) << trial;
        ++refused;
      } else if (got.ok()) {
        EXPECT_EQ(describe(*got), describe(*want)) << trial;
      } else {  // layout fine, a constraint of section 4 broken
        EXPECT_NE(validate_definition(*want), ErrorCode::Ok) << trial;
      }
    }
  }
  EXPECT_GT(refused, 100);
}

TEST(codec_KeyedSpec, EveryFeatureDecodesAsFormatMdSays) {
  for (const std::uint8_t version : {kFormatVersion3, kFormatVersion4}) {
    Features seen;
    for (const std::uint16_t frames : {std::uint16_t(6), std::uint16_t(30), std::uint16_t(120)}) {
      const StreamDefinition def = definition(frames);
      const std::vector<float> clip = motion(def, 250);
      for (const double tol : {1e-5, 1e-4, 1e-3, 1e-2, 0.1}) {
        SCOPED_TRACE(::testing::Message() << "version " << int(version) << ", " << frames
                                          << " frames per block, tolerance " << tol);
        expect_agreement(encode(def, clip, tol, version), seen);
      }
    }
    // The streams above exercise every branch of the reference decoder.
    EXPECT_GT(seen.constant, 0);
    EXPECT_GT(seen.two_keys, 0);
    EXPECT_GT(seen.gaps, 0);
    EXPECT_GT(seen.order2, 0);
    EXPECT_GT(seen.escapes, 0);
    EXPECT_GT(seen.relative_indices, 0);
    EXPECT_GT(seen.vectors, 0);
    if (version >= kFormatVersion4) {
      EXPECT_GT(seen.bitmaps, 0);
      EXPECT_GT(seen.first_cuts, 0);
    }
  }
}

// Damaged segments under valid checksums: the library refuses (bad-block) exactly those the
// reference finds bad, and decodes the others.
TEST(codec_KeyedSpec, BadBlocksAreWhatFormatMdSays) {
  for (const std::uint8_t version : {kFormatVersion3, kFormatVersion4}) {
    SCOPED_TRACE(::testing::Message() << "version " << int(version));
    const StreamDefinition def = definition(30, 4);
    const Bytes stream = encode(def, motion(def, 60), 1e-3, version);
    const auto spans = t::packet_spans(stream);
    const Bytes def_packet(stream.begin(), stream.begin() + std::ptrdiff_t(spans[0].size));
    const Bytes payload(stream.begin() + std::ptrdiff_t(spans[1].offset + kPacketHeaderBytes),
                        stream.begin() + std::ptrdiff_t(spans[1].offset + spans[1].size));
    std::mt19937 rng(11);
    int bad = 0, good = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      Bytes damaged = payload;
      if (trial % 3 == 0) {  // cut short
        damaged.resize(kBlockHeaderBytes + rng() % (payload.size() - kBlockHeaderBytes));
      } else {  // 1 or 2 flipped bits in the segment
        for (int k = 0; k <= trial % 2; ++k) {
          const std::size_t bit =
              kBlockHeaderBytes * 8 + rng() % ((payload.size() - kBlockHeaderBytes) * 8);
          damaged[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
        }
      }
      Bytes s = def_packet;
      ASSERT_EQ(append_packet(PacketType::Data, damaged, s, version), ErrorCode::Ok);
      const t::Decoded d = t::decode_all(s);
      Features seen;
      const auto want =
          reference_decode(def, std::span(damaged).subspan(kBlockHeaderBytes),
                           std::size_t(damaged[10] | damaged[11] << 8), seen, version);
      ASSERT_EQ(d.blocks.size() + d.errors.size(), 1u);
      if (want) {
        EXPECT_EQ(d.blocks.size(), 1u) << trial;
        ++good;
      } else {
        ASSERT_EQ(d.errors.size(), 1u) << trial;
        EXPECT_EQ(d.errors[0].code, ErrorCode::BadBlock) << trial;
        ++bad;
      }
    }
    EXPECT_GT(bad, 100);  // both outcomes occur
    EXPECT_GT(good, 100);
  }
}

// 4.3 and 5.1: the version 5 golden (three characters: two keyed, one in the paper's mode),
// packet by packet as FORMAT.md lays them out. Each keyed block decodes by 6.2.7 to what the
// library gives for that character; the paper's block has section 5's fixed size.
TEST(codec_KeyedSpec, VersionFiveSceneReadsAsFormatMdSays) {
  const auto path = std::filesystem::path(HANIM_TEST_DATA) / "codec" / "golden_v5_scene.hms";
  std::ifstream in(path, std::ios::binary);
  const Bytes golden{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  ASSERT_FALSE(golden.empty()) << path;
  Decoder dec;
  dec.set_rotation_output(RotationOutput::Quaternion);
  t::Decoded lib;
  dec.push(golden);
  dec.finish();
  t::collect(dec, lib);
  ASSERT_TRUE(lib.errors.empty());
  std::vector<std::vector<const DecodedBlock*>> lib_blocks(3);
  for (const DecodedBlock& b : lib.blocks) {
    ASSERT_LT(b.character, 3);
    lib_blocks[b.character].push_back(&b);
  }

  auto var = [](std::span<const std::uint8_t> p, std::size_t& at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      EXPECT_LT(at, p.size());
      const std::uint8_t b = p[at++];
      v |= std::uint64_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) return v;
    }
    ADD_FAILURE() << "a LEB128 field over 5 bytes";
    return v;
  };
  std::vector<std::optional<StreamDefinition>> defs;
  std::vector<std::size_t> seen_blocks(3, 0);
  std::uint64_t last_first = 0;
  std::size_t packets = 0;
  Features seen;
  for (const t::PacketSpan& ps : t::packet_spans(golden)) {
    const auto p =
        std::span(golden).subspan(ps.offset + kPacketHeaderBytes, ps.size - kPacketHeaderBytes);
    EXPECT_EQ(golden[ps.offset + 4], 5);  // every packet is labelled version 5
    if (ps.type == std::uint8_t(PacketType::ChannelDefinition)) {
      // 4.3: character u8, count u8, then 4.2's payload.
      const std::size_t character = p[0], count = p[1];
      EXPECT_EQ(count, 3u);
      ASSERT_LT(character, count);
      defs.resize(count);
      defs[character] = reference_definition_v3(p.subspan(2));
      ASSERT_TRUE(defs[character].has_value());
      EXPECT_EQ(describe(*defs[character]), describe(lib.definitions[character]));
      continue;
    }
    // 5.1: first frame u64, block count u8, blocks: character u8, definition id, frame count
    // and body length (LEB128), body.
    ++packets;
    std::uint64_t first = 0;
    for (int i = 0; i < 8; ++i) first |= std::uint64_t(p[std::size_t(i)]) << (8 * i);
    EXPECT_TRUE(packets == 1 || first > last_first);
    last_first = first;
    const std::size_t blocks = p[8];
    std::size_t at = 9;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t character = p[at++];
      ASSERT_LT(character, defs.size());
      ASSERT_TRUE(defs[character].has_value());
      const StreamDefinition& def = *defs[character];
      EXPECT_EQ(var(p, at), def.id);
      const std::size_t frames = var(p, at);
      const std::size_t length = var(p, at);
      ASSERT_LE(at + length, p.size());
      const auto body = p.subspan(at, length);
      at += length;
      ASSERT_LT(seen_blocks[character], lib_blocks[character].size());
      const DecodedBlock& got = *lib_blocks[character][seen_blocks[character]++];
      EXPECT_EQ(got.first_frame, first);
      ASSERT_EQ(got.frame_count, frames);
      if (!has_variable_channels(def)) {
        std::size_t fixed = 0;
        for (const Channel& c : def.channels) fixed += channel_data_size(def, c);
        EXPECT_EQ(length, fixed);
        continue;
      }
      for (const Channel& c : def.channels) ASSERT_TRUE(is_variable(c.compression));
      const auto want = reference_decode(def, body, frames, seen, kFormatVersion4);
      ASSERT_TRUE(want.has_value());
      ASSERT_EQ(got.values.size(), want->size());
      for (std::size_t i = 0; i < want->size(); ++i)
        ASSERT_NEAR(got.values[i], (*want)[i], 2e-6 * std::max(1.0, std::fabs((*want)[i])))
            << "character " << character << " value " << i;
    }
    EXPECT_EQ(at, p.size());  // nothing after the last block
  }
  EXPECT_EQ(packets, 3u);
  for (std::size_t c = 0; c < 3; ++c) EXPECT_EQ(seen_blocks[c], lib_blocks[c].size());
}

}  // namespace
