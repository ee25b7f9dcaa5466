#include "hanim/codec/crc32c.hpp"

#include <array>

namespace hanim::codec {

namespace {
constexpr std::uint32_t kPolynomial = 0x82F63B78u;  // 0x1EDC6F41 bit-reversed

// One entry per byte value: the CRC of that byte shifted through the register, so the loop
// below does one lookup per input byte instead of eight shift/xor steps.
constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t r = i;
    for (int bit = 0; bit < 8; ++bit) r = (r & 1u) ? (r >> 1) ^ kPolynomial : r >> 1;
    table[i] = r;
  }
  return table;
}
constexpr auto kTable = make_table();
}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  // The inversions at both ends make the running value composable (see the header).
  std::uint32_t r = ~crc;
  for (const std::uint8_t b : bytes) r = kTable[(r ^ b) & 0xFFu] ^ (r >> 8);
  return ~r;
}

}  // namespace hanim::codec
