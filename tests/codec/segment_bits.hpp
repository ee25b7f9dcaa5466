// The keyed segment's bit reader as FORMAT.md 6.2.1 defines it, for readers written from the
// spec alone (keyed_spec_test.cpp, tests/bench/keyed_bits.cpp): no code of hanim::codec.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace hanim::spec {

// Bit i of the segment is bit (i mod 8) of byte i / 8; u(n) least significant bit first.
// Reading past the end gives zero bits and sets past_end().
class SegmentBits {
 public:
  explicit SegmentBits(std::span<const std::uint8_t> s) : s_(s) {}
  std::uint64_t u(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i, ++pos_) {
      if (pos_ >= 8 * s_.size()) {
        past_end_ = true;
        continue;
      }
      v |= std::uint64_t((s_[pos_ / 8] >> (pos_ % 8)) & 1u) << i;
    }
    return v;
  }
  // z(n): u(n) zigzag-decoded.
  std::int64_t z(int n) {
    const std::uint64_t v = u(n);
    return std::int64_t(v >> 1) ^ -std::int64_t(v & 1);
  }
  std::size_t pos() const { return pos_; }
  bool past_end() const { return past_end_; }

 private:
  std::span<const std::uint8_t> s_;
  std::size_t pos_ = 0;
  bool past_end_ = false;
};

}  // namespace hanim::spec
