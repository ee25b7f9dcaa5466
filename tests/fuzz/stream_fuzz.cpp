// libFuzzer target: the stream decoder on any bytes, pushed whole and again in chunks whose sizes
// come from the input itself (one byte at a time included). Invariant beyond "no crash": how the
// bytes are split never changes what is decoded (same blocks, same values).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "hanim/codec/decoder.hpp"

namespace {
struct Trace {
  std::vector<std::uint64_t> blocks;  // first_frame and character of each block
  std::vector<float> values;
};

Trace run(std::span<const std::uint8_t> bytes, std::size_t chunk_seed) {
  hanim::codec::Limits limits;
  limits.max_payload_bytes = 1u << 16;
  limits.max_block_values = 1u << 16;
  hanim::codec::Decoder d(limits);
  Trace t;
  auto drain = [&] {
    for (hanim::codec::DecodeEvent e; (e = d.next()) != hanim::codec::DecodeEvent::NeedInput;) {
      if (e == hanim::codec::DecodeEvent::Block) {
        t.blocks.push_back(d.block().first_frame);
        t.blocks.push_back(d.block().character);
        t.values.insert(t.values.end(), d.block().values.begin(), d.block().values.end());
      }
    }
  };
  std::size_t at = 0, k = chunk_seed;
  while (at < bytes.size()) {
    const std::size_t n = chunk_seed == 0 ? bytes.size() : 1 + (k = k * 1103515245 + 12345) % 64;
    const std::size_t take = std::min(n, bytes.size() - at);
    d.push(bytes.subspan(at, take));
    at += take;
    drain();
  }
  d.finish();
  drain();
  return t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > (1u << 18)) return 0;
  const std::span<const std::uint8_t> bytes(data, size);
  const Trace whole = run(bytes, 0);
  const Trace chunks = run(bytes, 1 + (size ? data[0] : 0));
  // The blocks decoded and their values must be identical (errors may be reported at other
  // points: a packet cut by a chunk boundary is waited for, not reported).
  if (whole.blocks != chunks.blocks) __builtin_trap();
  if (whole.values.size() != chunks.values.size()) __builtin_trap();
  if (!whole.values.empty() &&
      std::memcmp(whole.values.data(), chunks.values.data(), whole.values.size() * sizeof(float)))
    __builtin_trap();
  return 0;
}
