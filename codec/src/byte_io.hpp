// Private: little-endian writing and bounds-checked reading. The reader never reads past its
// span; after the first short read it stays failed and returns zeros, so parsers check ok()
// once per step instead of before every field.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <vector>

namespace hanim::codec::detail {

static_assert(std::numeric_limits<float>::is_iec559, "the format stores IEEE 754 binary32");

inline void put_u8(std::vector<std::uint8_t>& out, std::uint8_t v) {
  out.push_back(v);
}
inline void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void put_f32(std::vector<std::uint8_t>& out, float v) {
  // __builtin_bit_cast (g++ and clang): emscripten 3.1.6's libc++ has no std::bit_cast.
  put_u32(out, __builtin_bit_cast(std::uint32_t, v));
}
inline void store_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

inline std::uint16_t load_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t load_u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
         (std::uint32_t(p[3]) << 24);
}
inline std::uint64_t load_u64(const std::uint8_t* p) {
  return std::uint64_t(load_u32(p)) | (std::uint64_t(load_u32(p + 4)) << 32);
}
inline float load_f32(const std::uint8_t* p) {
  return __builtin_bit_cast(float, load_u32(p));
}

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  bool ok() const { return ok_; }
  std::size_t remaining() const { return ok_ ? bytes_.size() - pos_ : 0; }
  bool at_end() const { return ok_ && pos_ == bytes_.size(); }

  // The next n bytes, or nullptr (and failed) when fewer are left.
  const std::uint8_t* take(std::size_t n) {
    if (!ok_ || n > bytes_.size() - pos_) {
      ok_ = false;
      return nullptr;
    }
    const std::uint8_t* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::uint8_t u8() {
    const std::uint8_t* p = take(1);
    return p ? *p : 0;
  }
  std::uint16_t u16() {
    const std::uint8_t* p = take(2);
    return p ? load_u16(p) : 0;
  }
  std::uint32_t u32() {
    const std::uint8_t* p = take(4);
    return p ? load_u32(p) : 0;
  }
  std::uint64_t u64() {
    const std::uint8_t* p = take(8);
    return p ? load_u64(p) : 0;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// LEB128 (FORMAT.md 4.2, 5.1): 7 bits a byte, low first.
inline void put_varint(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (; v >= 0x80; v >>= 7) out.push_back(static_cast<std::uint8_t>(v | 0x80));
  out.push_back(static_cast<std::uint8_t>(v));
}

// At most 5 bytes and at most `max`; false (the reader failed or the value is out of range)
// otherwise.
inline bool get_varint(Reader& r, std::uint32_t max, std::uint32_t& v) {
  std::uint64_t value = 0;
  for (int i = 0; i < 5; ++i) {
    const std::uint8_t b = r.u8();
    if (!r.ok()) return false;
    value |= std::uint64_t(b & 0x7F) << (7 * i);
    if (!(b & 0x80)) {
      if (value > max) return false;
      v = static_cast<std::uint32_t>(value);
      return true;
    }
  }
  return false;
}

}  // namespace hanim::codec::detail
