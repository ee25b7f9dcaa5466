// hanim_codec_bench: speed of hanim::codec on a synthetic 22-joint humanoid (23 channels).
//
//   decode/MODE  decoding one 1-second block (30 frames at 30 fps) of MODE from bytes already in
//                memory, amortised: pose_time is the time per decoded pose (frame), poses/s its
//                inverse. The packets are pushed one at a time as a network reader would.
//   encode/MODE  encoding 30 frames into one data packet: poses/s and output bytes/s.
//   crc32c       checksum throughput over 64 KiB.
//   decode/keyed_*  the keyed coding (0x40/0x41, bit-packed) of the same clip within 1e-3 rad /
//                1e-3 units, axis/angle output (_aa) or quaternions (_quat, what forward
//                kinematics reads; the decoder writes them straight into the block's floats).
//   decode_file/NAME[_quat]  every data block of each stream file named in $HANIM_BENCH_STREAMS
//                (colon-separated .hms paths, e.g. written by `hanim encode --tolerance-mm`):
//                real motion at a real operating point and block length (amortised over the
//                file's blocks, whatever their length; a file of fewer than 64 blocks is
//                looped, its blocks sent again with later first frames, so the timer is not
//                paused after every block); scripts/rd_table.sh sets it.
// The decoded blocks are the paper's Table 1 blocks (paper30: 915 payload bytes per block).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "../codec/synthetic.hpp"

namespace {

namespace codec = hanim::codec;
namespace t = hanim::codec::test;

constexpr std::size_t kFrames = 30;   // one block of paper30 / raw at 30 fps
constexpr std::size_t kBlocks = 600;  // distinct blocks, so timestamps keep increasing

codec::StreamDefinition definition(const std::string& mode) {
  return codec::make_definition(*codec::mode_from_name(mode), {30, 1}, t::humanoid_channels())
      .value();
}

// A keyed stream of the synthetic clip: every channel within 1e-3 (radians or units).
std::vector<std::uint8_t> keyed_stream(const codec::StreamDefinition& def,
                                       std::span<const float> clip) {
  std::vector<std::uint8_t> out;
  auto enc = codec::Encoder::create(def).value();
  (void)enc.set_tolerances(std::vector<double>(def.channels.size(), 1e-3));
  enc.write_definition(out);
  const std::size_t vpf = enc.values_per_frame();
  for (std::size_t i = 0; i + vpf <= clip.size(); i += vpf)
    (void)enc.add_frame(clip.subspan(i, vpf), out);
  (void)enc.flush(out);
  return out;
}

// A stream of at least `min_blocks` data blocks: `stream`'s definition, then its data packets
// again and again, each copy's first frames moved on past the previous copy's (as a looping
// broadcast sends them; the packets rewritten with their CRCs). For the short clips of the
// corpus (1-3 blocks): decode_stream pauses the timer to start the stream over after its last
// block, and that pause and its timer reads cost as much as a block's decoding when it comes
// after every block.
std::vector<std::uint8_t> looped(const std::vector<std::uint8_t>& stream, std::size_t min_blocks) {
  const auto spans = t::packet_spans(stream);
  std::vector<t::PacketSpan> data;
  for (std::size_t i = 1; i < spans.size(); ++i)
    if (spans[i].type == std::uint8_t(codec::PacketType::Data)) data.push_back(spans[i]);
  if (spans.empty() || data.empty() || data.size() >= min_blocks || data.size() + 1 != spans.size())
    return stream;
  auto first_frame = [&](const t::PacketSpan& sp) {
    std::uint64_t f = 0;
    for (int b = 7; b >= 0; --b) f = f << 8 | stream[sp.offset + codec::kPacketHeaderBytes + b];
    return f;
  };
  auto frame_count = [&](const t::PacketSpan& sp) {
    const std::size_t at = sp.offset + codec::kPacketHeaderBytes + 10;
    return std::uint64_t(stream[at]) | std::uint64_t(stream[at + 1]) << 8;
  };
  const std::uint64_t start = first_frame(data.front());
  const std::uint64_t span = first_frame(data.back()) + frame_count(data.back()) - start;
  std::vector<std::uint8_t> out(stream.begin(), stream.begin() + std::ptrdiff_t(spans[0].size));
  for (std::size_t copy = 0; copy * data.size() < min_blocks; ++copy)
    for (const t::PacketSpan& sp : data) {
      const std::uint8_t version = stream[sp.offset + 4];
      std::vector<std::uint8_t> payload(
          stream.begin() + std::ptrdiff_t(sp.offset + codec::kPacketHeaderBytes),
          stream.begin() + std::ptrdiff_t(sp.offset + sp.size));
      const std::uint64_t f = first_frame(sp) + copy * span;
      for (int b = 0; b < 8; ++b) payload[std::size_t(b)] = std::uint8_t(f >> (8 * b));
      (void)codec::append_packet(codec::PacketType::Data, payload, out, version);
    }
  return out;
}

// Decodes the data packets of `stream` one by one (its first packet is the definition); reports
// time per decoded pose and the mean packet size.
void decode_stream(benchmark::State& state, const std::vector<std::uint8_t>& original,
                   codec::RotationOutput output) {
  const std::vector<std::uint8_t> stream = looped(original, 64);
  const auto spans = t::packet_spans(stream);
  const std::span<const std::uint8_t> bytes(stream);
  if (spans.size() < 2) {
    state.SkipWithError("no data packets");
    return;
  }
  codec::Decoder decoder;
  decoder.set_rotation_output(output);
  auto restart = [&] {
    decoder.reset();
    decoder.push(bytes.subspan(spans[0].offset, spans[0].size));
    if (decoder.next() != codec::DecodeEvent::Definition) state.SkipWithError("no definition");
  };
  restart();
  std::size_t next = 1, poses = 0, packet_bytes = 0;
  for (auto _ : state) {
    if (next == spans.size()) {
      state.PauseTiming();
      restart();
      next = 1;
      state.ResumeTiming();
    }
    decoder.push(bytes.subspan(spans[next].offset, spans[next].size));
    packet_bytes += spans[next].size;
    ++next;
    if (decoder.next() != codec::DecodeEvent::Block) {
      state.SkipWithError("block not decoded");
      break;
    }
    poses += decoder.block().frame_count;
    benchmark::DoNotOptimize(decoder.block().values.data());
  }
  state.counters["poses/s"] = benchmark::Counter(double(poses), benchmark::Counter::kIsRate);
  state.counters["pose_time"] =
      benchmark::Counter(double(poses), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["packet_B"] =
      double(packet_bytes) / double(std::max<std::size_t>(1, state.iterations()));
  state.counters["channels"] =
      decoder.definition() ? double(decoder.definition()->channels.size()) : 0.0;
}

void decode(benchmark::State& state, const std::string& mode) {
  const codec::StreamDefinition def = definition(mode);
  const auto clip = t::synthetic_clip(def.channels, kFrames * kBlocks, 30.0);
  const std::vector<std::uint8_t> stream = t::encode_clip(def, clip);
  const auto spans = t::packet_spans(stream);
  const std::span<const std::uint8_t> bytes(stream);

  codec::Decoder decoder;
  auto restart = [&] {
    decoder.reset();
    decoder.push(bytes.subspan(spans[0].offset, spans[0].size));
    if (decoder.next() != codec::DecodeEvent::Definition) state.SkipWithError("no definition");
  };
  restart();
  std::size_t next = 1;
  for (auto _ : state) {
    if (next == spans.size()) {
      state.PauseTiming();
      restart();
      next = 1;
      state.ResumeTiming();
    }
    decoder.push(bytes.subspan(spans[next].offset, spans[next].size));
    ++next;
    if (decoder.next() != codec::DecodeEvent::Block) {
      state.SkipWithError("block not decoded");
      break;
    }
    benchmark::DoNotOptimize(decoder.block().values.data());
  }
  const double poses = double(state.iterations()) * kFrames;
  state.counters["poses/s"] = benchmark::Counter(poses, benchmark::Counter::kIsRate);
  state.counters["pose_time"] =
      benchmark::Counter(poses, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["payload_B"] = double(codec::data_packet_sizes(def).payload_bytes);
}

void encode(benchmark::State& state, const std::string& mode) {
  const codec::StreamDefinition def = definition(mode);
  const auto clip = t::synthetic_clip(def.channels, kFrames, 30.0);
  auto encoder = codec::Encoder::create(def).value();
  std::vector<std::uint8_t> out;
  std::size_t bytes = 0;
  for (auto _ : state) {
    out.clear();
    const auto sizes = encoder.encode_block(clip, out);
    if (!sizes.ok()) {
      state.SkipWithError("encode failed");
      break;
    }
    bytes += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  const double poses = double(state.iterations()) * kFrames;
  state.counters["poses/s"] = benchmark::Counter(poses, benchmark::Counter::kIsRate);
  state.counters["pose_time"] =
      benchmark::Counter(poses, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

void crc(benchmark::State& state) {
  std::vector<std::uint8_t> data(64 * 1024);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 131);
  for (auto _ : state) benchmark::DoNotOptimize(codec::crc32c(data));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}

const bool registered = [] {
  for (const bool quat : {false, true}) {
    benchmark::RegisterBenchmark(
        quat ? "decode/keyed_quat" : "decode/keyed_aa", [quat](benchmark::State& s) {
          const codec::StreamDefinition def = definition("keyed");
          const auto clip = t::synthetic_clip(def.channels, kFrames * kBlocks, 30.0);
          decode_stream(
              s, keyed_stream(def, clip),
              quat ? codec::RotationOutput::Quaternion : codec::RotationOutput::AxisAngle);
        });
  }
  if (const char* env = std::getenv("HANIM_BENCH_STREAMS"); env && *env) {
    std::string list = env;
    for (std::size_t start = 0; start <= list.size();) {
      std::size_t end = list.find(':', start);
      if (end == std::string::npos) end = list.size();
      const std::string path = list.substr(start, end - start);
      start = end + 1;
      if (path.empty()) continue;
      std::ifstream in(path, std::ios::binary);
      auto bytes = std::make_shared<std::vector<std::uint8_t>>(std::istreambuf_iterator<char>(in),
                                                               std::istreambuf_iterator<char>());
      const std::string name = path.substr(path.find_last_of('/') + 1);
      for (const bool quat : {false, true})
        benchmark::RegisterBenchmark(("decode_file/" + name + (quat ? "_quat" : "")).c_str(),
                                     [bytes, quat](benchmark::State& s) {
                                       decode_stream(s, *bytes,
                                                     quat ? codec::RotationOutput::Quaternion
                                                          : codec::RotationOutput::AxisAngle);
                                     });
    }
  }
  for (const char* mode : {"paper30", "paper30q", "raw"}) {
    benchmark::RegisterBenchmark((std::string("decode/") + mode).c_str(),
                                 [mode](benchmark::State& s) { decode(s, mode); });
    benchmark::RegisterBenchmark((std::string("encode/") + mode).c_str(),
                                 [mode](benchmark::State& s) { encode(s, mode); });
  }
  benchmark::RegisterBenchmark("crc32c", crc);
  return true;
}();

}  // namespace
