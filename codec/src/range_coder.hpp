// Private: the binary adaptive range coder of the keyed codings (FORMAT.md section 6.2.1) and
// the integer binarisations built on it. One coder state per block segment; models start at
// probability 1/2 in every block, so a block decodes without any earlier one.
//
// The decoder never reads outside its span: bytes past the end read as zero (the encoder drops
// trailing zero bytes, so a correct stream relies on that), and decoding damaged bytes yields
// garbage values but never an out-of-bounds access; callers range-check what they decode.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace hanim::codec::detail {

inline constexpr int kProbBits = 12;                  // probabilities of a 0 in 1/4096
inline constexpr std::uint32_t kProbInit = 1u << 11;  // 1/2
inline constexpr int kAdaptShift = 4;                 // fast adaptation: blocks are short
inline constexpr std::uint32_t kTop = 1u << 24;       // renormalise below this range

struct BitModel {
  std::uint16_t p = kProbInit;  // probability that the next bit is 0, in 1/4096
};

class RangeEncoder {
 public:
  explicit RangeEncoder(std::vector<std::uint8_t>& out) : out_(out), start_(out.size()) {}

  void bit(BitModel& m, unsigned b) {
    const std::uint32_t bound = (range_ >> kProbBits) * m.p;
    if (b == 0) {
      range_ = bound;
      m.p = static_cast<std::uint16_t>(m.p + (((1u << kProbBits) - m.p) >> kAdaptShift));
    } else {
      low_ += bound;
      range_ -= bound;
      m.p = static_cast<std::uint16_t>(m.p - (m.p >> kAdaptShift));
    }
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
  // `count` bits of v, most significant first, each with probability 1/2.
  void direct(std::uint32_t v, int count) {
    for (int i = count - 1; i >= 0; --i) {
      range_ >>= 1;
      if ((v >> i) & 1u) low_ += range_;
      while (range_ < kTop) {
        range_ <<= 8;
        shift_low();
      }
    }
  }
  // Ends the segment: picks the value in [low, low + range) with the most trailing zero bits,
  // writes it, drops the first byte (always 0) and trailing zero bytes (the decoder reads
  // missing bytes as 0).
  void finish() {
    for (int n = 32; n > 0; --n) {
      const std::uint64_t mask = (std::uint64_t(1) << n) - 1;
      const std::uint64_t v = (low_ + mask) & ~mask;
      if (v >= low_ && v - low_ < range_) {
        low_ = v;
        break;
      }
    }
    for (int i = 0; i < 5; ++i) shift_low();
    // The first byte written is the initial cache, 0 by construction.
    out_.erase(out_.begin() + static_cast<std::ptrdiff_t>(start_));
    while (out_.size() > start_ && out_.back() == 0) out_.pop_back();
  }

 private:
  void shift_low() {
    if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const auto carry = static_cast<std::uint8_t>(low_ >> 32);
      std::uint8_t temp = cache_;
      do {
        out_.push_back(static_cast<std::uint8_t>(temp + carry));
        temp = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = static_cast<std::uint8_t>(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }

  std::vector<std::uint8_t>& out_;
  std::size_t start_;
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
};

class RangeDecoder {
 public:
  explicit RangeDecoder(std::span<const std::uint8_t> in) : in_(in) {
    for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next();
  }
  unsigned bit(BitModel& m) {
    const std::uint32_t bound = (range_ >> kProbBits) * m.p;
    unsigned b;
    if (code_ < bound) {
      range_ = bound;
      m.p = static_cast<std::uint16_t>(m.p + (((1u << kProbBits) - m.p) >> kAdaptShift));
      b = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      m.p = static_cast<std::uint16_t>(m.p - (m.p >> kAdaptShift));
      b = 1;
    }
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next();
    }
    return b;
  }
  std::uint32_t direct(int count) {
    std::uint32_t v = 0;
    for (int i = 0; i < count; ++i) {
      range_ >>= 1;
      unsigned b = 0;
      if (code_ >= range_) {
        code_ -= range_;
        b = 1;
      }
      v = (v << 1) | b;
      while (range_ < kTop) {
        range_ <<= 8;
        code_ = (code_ << 8) | next();
      }
    }
    return v;
  }
  // Bytes asked for beyond the end (a correct stream needs at most 4 of them).
  std::size_t overrun() const { return pos_ > in_.size() ? pos_ - in_.size() : 0; }

 private:
  std::uint32_t next() {
    const std::size_t p = pos_++;
    return p < in_.size() ? in_[p] : 0u;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  std::uint32_t code_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
};

// Cost of coding a bit, in 1/256 bit, for the encoder's estimates: -log2(p / 4096) * 256 for
// p = 0..4095 in steps of 16.
struct BitCost {
  std::array<std::uint16_t, 257> table{};
  BitCost();
  std::uint32_t zero(const BitModel& m) const { return table[m.p >> 4]; }
  std::uint32_t one(const BitModel& m) const { return table[((1u << kProbBits) - m.p) >> 4]; }
};
const BitCost& bit_cost();

// A cost-counting stand-in for RangeEncoder: the same model updates, no bytes.
class CostCounter {
 public:
  void bit(BitModel& m, unsigned b) {
    const BitCost& c = bit_cost();
    if (b == 0) {
      cost_ += c.zero(m);
      m.p = static_cast<std::uint16_t>(m.p + (((1u << kProbBits) - m.p) >> kAdaptShift));
    } else {
      cost_ += c.one(m);
      m.p = static_cast<std::uint16_t>(m.p - (m.p >> kAdaptShift));
    }
  }
  void direct(std::uint32_t, int count) { cost_ += 256u * static_cast<std::uint32_t>(count); }
  std::uint64_t cost() const { return cost_; }  // 1/256 bit

 private:
  std::uint64_t cost_ = 0;
};

// Signed integers (FORMAT.md 6.2.1): a zero flag; then the sign and the magnitude m >= 1 as
// e = floor(log2 m) in unary (adaptive, one model per position, capped at kMaxExponent where no
// terminating 0 follows) and the e bits below the leading one as direct bits.
inline constexpr int kMaxExponent = 30;
inline constexpr int kUnaryModels = 16;
struct IntModel {
  BitModel zero, sign;
  std::array<BitModel, kUnaryModels> unary;
};

template <class Coder>
void put_int(Coder& c, IntModel& m, std::int64_t v) {
  c.bit(m.zero, v != 0);
  if (v == 0) return;
  c.bit(m.sign, v < 0);
  const std::uint64_t mag = v < 0 ? std::uint64_t(-v) : std::uint64_t(v);  // 1 .. 2^31 - 1
  int e = 0;
  while (e < kMaxExponent && (mag >> (e + 1)) != 0) ++e;
  for (int i = 0; i < e; ++i) c.bit(m.unary[std::min(i, kUnaryModels - 1)], 1);
  if (e < kMaxExponent) c.bit(m.unary[std::min(e, kUnaryModels - 1)], 0);
  if (e > 0) c.direct(static_cast<std::uint32_t>(mag - (std::uint64_t(1) << e)), e);
}

inline std::int64_t get_int(RangeDecoder& d, IntModel& m) {
  if (d.bit(m.zero) == 0) return 0;
  const bool negative = d.bit(m.sign) != 0;
  int e = 0;
  while (e < kMaxExponent && d.bit(m.unary[std::min(e, kUnaryModels - 1)]) != 0) ++e;
  const std::int64_t mag = (std::int64_t(1) << e) + (e > 0 ? d.direct(e) : 0);
  return negative ? -mag : mag;
}

}  // namespace hanim::codec::detail
