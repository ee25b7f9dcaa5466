#include "hanim/codec/crc32c.hpp"

#include <array>
#include <cstring>

namespace hanim::codec {

namespace {
constexpr std::uint32_t kPolynomial = 0x82F63B78u;  // 0x1EDC6F41 bit-reversed

// Slicing by 16: table[k][b] is the CRC register after byte b followed by k zero bytes, so
// sixteen independent lookups consume sixteen bytes per step (the byte-at-a-time loop is one long
// chain of dependent loads and was the largest single cost of decoding a keyed block). 16 rather
// than 8: the web player has no crc32 instruction, and for raw streams (the most bytes per pose)
// the check was most of its decoding (docs/PERFORMANCE.md, "Decoding in wasm beside native").
constexpr std::size_t kSlices = 16;
constexpr std::array<std::array<std::uint32_t, 256>, kSlices> make_tables() {
  std::array<std::array<std::uint32_t, 256>, kSlices> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t r = i;
    for (int bit = 0; bit < 8; ++bit) r = (r & 1u) ? (r >> 1) ^ kPolynomial : r >> 1;
    t[0][i] = r;
  }
  for (std::size_t k = 1; k < kSlices; ++k)
    for (std::uint32_t i = 0; i < 256; ++i)
      t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFFu];
  return t;
}
constexpr auto kTables = make_tables();

std::uint32_t load_le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

std::uint32_t crc_portable(const std::uint8_t* p, std::size_t n, std::uint32_t r) {
  const auto& t = kTables;
  for (; n >= 16; n -= 16, p += 16) {
    const std::uint32_t a = r ^ load_le32(p), b = load_le32(p + 4), c = load_le32(p + 8),
                        d = load_le32(p + 12);
    // Balanced, with the twelve lookups that do not depend on the register apart: the chain from
    // one step's register to the next is then four lookups and two XORs, not sixteen XORs in a
    // row (no compiler reassociates them; the chain was the portable code's whole cost).
    const std::uint32_t rest =
        ((t[11][b & 0xFFu] ^ t[10][(b >> 8) & 0xFFu]) ^ (t[9][(b >> 16) & 0xFFu] ^ t[8][b >> 24])) ^
        ((t[7][c & 0xFFu] ^ t[6][(c >> 8) & 0xFFu]) ^ (t[5][(c >> 16) & 0xFFu] ^ t[4][c >> 24])) ^
        ((t[3][d & 0xFFu] ^ t[2][(d >> 8) & 0xFFu]) ^ (t[1][(d >> 16) & 0xFFu] ^ t[0][d >> 24]));
    r = rest ^ ((t[15][a & 0xFFu] ^ t[14][(a >> 8) & 0xFFu]) ^
                (t[13][(a >> 16) & 0xFFu] ^ t[12][a >> 24]));
  }
  for (; n >= 8; n -= 8, p += 8) {
    const std::uint32_t lo = r ^ (std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 |
                                  std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24);
    r = kTables[7][lo & 0xFFu] ^ kTables[6][(lo >> 8) & 0xFFu] ^ kTables[5][(lo >> 16) & 0xFFu] ^
        kTables[4][lo >> 24] ^ kTables[3][p[4]] ^ kTables[2][p[5]] ^ kTables[1][p[6]] ^
        kTables[0][p[7]];
  }
  for (; n > 0; --n, ++p) r = kTables[0][(r ^ *p) & 0xFFu] ^ (r >> 8);
  return r;
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// The SSE4.2 crc32 instruction computes exactly this CRC (Castagnoli, reflected), 8 bytes per
// instruction; used when the processor has it.
__attribute__((target("sse4.2"))) std::uint32_t crc_sse42(const std::uint8_t* p, std::size_t n,
                                                          std::uint32_t r) {
  std::uint64_t r64 = r;
  for (; n >= 8; n -= 8, p += 8) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);  // x86 is little-endian
    r64 = __builtin_ia32_crc32di(r64, v);
  }
  r = static_cast<std::uint32_t>(r64);
  for (; n > 0; --n, ++p) r = __builtin_ia32_crc32qi(r, *p);
  return r;
}
// Static initialisation may run before the CPU model is filled in: initialise it first.
const bool kHaveSse42 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("sse4.2") != 0;
}();
#endif
}  // namespace

namespace detail {
std::uint32_t crc32c_portable(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  return ~crc_portable(bytes.data(), bytes.size(), ~crc);
}
}  // namespace detail

std::uint32_t crc32c(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  // The inversions at both ends make the running value composable (see the header).
  const std::uint32_t r = ~crc;
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (kHaveSse42) return ~crc_sse42(bytes.data(), bytes.size(), r);
#endif
  return ~crc_portable(bytes.data(), bytes.size(), r);
}

}  // namespace hanim::codec
