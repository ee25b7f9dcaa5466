// CRC-32C against published check values (RFC 3720 B.4 and the "123456789" check).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "hanim/codec/crc32c.hpp"

namespace {

using hanim::codec::crc32c;

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(codec_Crc32c, CheckValue) {
  EXPECT_EQ(crc32c(bytes_of("123456789")), 0xE3069283u);
}

TEST(codec_Crc32c, EmptyIsZero) {
  EXPECT_EQ(crc32c({}), 0u);
}

TEST(codec_Crc32c, Rfc3720Vectors) {
  std::array<std::uint8_t, 32> b{};
  EXPECT_EQ(crc32c(b), 0x8A9136AAu);  // 32 zero bytes
  b.fill(0xFF);
  EXPECT_EQ(crc32c(b), 0x62A8AB43u);
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(crc32c(b), 0x46DD794Eu);  // incrementing
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(31 - i);
  EXPECT_EQ(crc32c(b), 0x113FDB5Cu);  // decrementing
}

TEST(codec_Crc32c, PiecesChain) {
  const auto all = bytes_of("The quick brown fox jumps over the lazy dog");
  for (std::size_t cut = 0; cut <= all.size(); ++cut)
    EXPECT_EQ(crc32c(all.subspan(cut), crc32c(all.first(cut))), crc32c(all)) << cut;
}

TEST(codec_Crc32c, DetectsEverySingleBitFlip) {
  std::vector<std::uint8_t> b(64);
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const std::uint32_t good = crc32c(b);
  for (std::size_t bit = 0; bit < b.size() * 8; ++bit) {
    b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_NE(crc32c(b), good) << bit;
    b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

TEST(codec_Crc32c, PortablePathAgreesWithTheFastOne) {
  // Not periodic, so no two stretches of the input hold the same bytes.
  std::vector<std::uint8_t> data(70001);
  std::uint32_t x = 12345;
  for (auto& b : data) b = static_cast<std::uint8_t>((x = x * 1103515245u + 12345u) >> 24);
  // Every tail length after the 16- and 8-byte steps, and long inputs.
  for (std::size_t n : {0u, 1u, 7u, 8u, 9u, 63u, 511u, 512u, 513u, 527u, 528u, 543u, 544u, 545u,
                        1000u, 4096u, 21613u, 70001u}) {
    const std::span<const std::uint8_t> part(data.data(), n);
    EXPECT_EQ(hanim::codec::detail::crc32c_portable(part), crc32c(part)) << n;
    EXPECT_EQ(hanim::codec::detail::crc32c_portable(part, 0x12345678u), crc32c(part, 0x12345678u));
  }
  EXPECT_EQ(hanim::codec::detail::crc32c_portable(bytes_of("123456789")), 0xE3069283u);
}

}  // namespace
