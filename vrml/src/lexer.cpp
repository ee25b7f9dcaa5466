#include "lexer.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>

#include "hanim/core/charconv.hpp"

namespace hanim::vrml::detail {

namespace {

inline bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
inline bool is_hex(char c) {
  return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
}  // namespace

Lexer::Lexer(InputStream* input, std::uint64_t* shared_total, std::uint64_t max_total,
             std::size_t chunk)
    : input_(input),
      shared_total_(shared_total),
      max_total_(max_total),
      chunk_(chunk),
      buf_(chunk + kLookahead + 1) {}

bool Lexer::fill(std::size_t need) {
  if (end_ - pos_ >= need) return true;
  if (eof_) return false;
  // Move the unread tail to the front, then read whole chunks after it.
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    base_ += pos_;
    end_ -= pos_;
    pos_ = 0;
  }
  if (buf_.size() < need + chunk_ + 1) buf_.resize(need + chunk_ + 1);
  while (end_ - pos_ < need && !eof_) {
    std::size_t room = buf_.size() - 1 - end_;
    std::size_t got = input_->read(buf_.data() + end_, room);
    if (got == 0) {
      eof_ = true;
      break;
    }
    total_ += got;
    *shared_total_ += got;
    if (*shared_total_ > max_total_) {
      // Treat the rest as absent; the parser reports the limit.
      input_too_large_ = true;
      eof_ = true;
      break;
    }
    end_ += got;
  }
  buf_[end_] = '\0';
  return end_ - pos_ >= need;
}

std::string Lexer::peek_first_line() {
  fill(kLookahead);
  std::size_t p = pos_;
  while (p < end_ && buf_[p] != '\n' && buf_[p] != '\r' && p - pos_ < kLookahead) ++p;
  return std::string(buf_.data() + pos_, p - pos_);
}

void Lexer::skip_line() {
  while (pos_ < end_ && buf_[pos_] != '\n' && buf_[pos_] != '\r') ++pos_;
  skip_space();  // counts the line break
}

void Lexer::skip_rest_of_line() {
  for (;;) {
    if (pos_ >= end_ && !fill(1)) return;
    if (buf_[pos_] == '\n' || buf_[pos_] == '\r') return;
    ++pos_;
  }
}

void Lexer::skip_space_slow() {
  for (;;) {
    if (pos_ >= end_) {
      if (!fill(1)) return;
    }
    char c = buf_[pos_];
    if (c == ' ' || c == '\t' || c == ',') {
      ++pos_;
    } else if (c == '\n' || c == '\r') {
      ++pos_;
      // "\r\n" is one line break; a lone '\r' is one too.
      if (c == '\r') {
        if (pos_ >= end_) fill(1);
        if (pos_ < end_ && buf_[pos_] == '\n') ++pos_;
      }
      ++line_;
      line_start_ = base_ + pos_;
    } else if (c == '#') {
      while (true) {
        if (pos_ >= end_ && !fill(1)) return;
        char d = buf_[pos_];
        if (d == '\n' || d == '\r') break;
        ++pos_;
      }
    } else {
      break;
    }
  }
  if (end_ - pos_ < kLookahead) fill(kLookahead);
}

std::string_view Lexer::identifier() {
  std::size_t start = pos_;
  if (pos_ >= end_ || !is_id_first(static_cast<unsigned char>(buf_[pos_]))) return {};
  ++pos_;
  while (pos_ < end_ && is_id_rest(static_cast<unsigned char>(buf_[pos_]))) ++pos_;
  return std::string_view(buf_.data() + start, pos_ - start);
}

std::string_view Lexer::number_text() {
  std::size_t p = pos_;
  if (p < end_ && (buf_[p] == '+' || buf_[p] == '-')) ++p;
  if (p + 1 < end_ && buf_[p] == '0' && (buf_[p + 1] == 'x' || buf_[p + 1] == 'X')) {
    std::size_t q = p + 2;
    while (q < end_ && is_hex(buf_[q])) ++q;
    if (q == p + 2) return {};
    std::string_view text(buf_.data() + pos_, q - pos_);
    pos_ = q;
    return text;
  }
  std::size_t digits = 0;
  while (p < end_ && is_digit(buf_[p])) ++p, ++digits;
  if (p < end_ && buf_[p] == '.') {
    ++p;
    while (p < end_ && is_digit(buf_[p])) ++p, ++digits;
  }
  if (digits == 0) return {};
  if (p < end_ && (buf_[p] == 'e' || buf_[p] == 'E')) {
    std::size_t q = p + 1;
    if (q < end_ && (buf_[q] == '+' || buf_[q] == '-')) ++q;
    if (q < end_ && is_digit(buf_[q])) {
      while (q < end_ && is_digit(buf_[q])) ++q;
      p = q;
    }
  }
  std::string_view text(buf_.data() + pos_, p - pos_);
  pos_ = p;
  return text;
}

namespace {
// A number followed directly by an identifier character ("1.5abc") is not a number.
inline bool ends_cleanly(const char* p) {
  return !is_id_rest(static_cast<unsigned char>(*p));
}

// The power of ten of a decimal number's leading digit ("123.4" 2, "0.05e-3" -5), saturated;
// only its sign matters: the number is at least 1 exactly when it is >= 0. [b, e) is a number
// token (digits, optional '.', optional exponent) with at most a '-' in front.
std::int64_t decimal_exponent(const char* b, const char* e) {
  if (b != e && *b == '-') ++b;
  std::int64_t leading = 0;  // power of ten of the first non-zero digit before any exponent
  bool seen = false, after_point = false;
  std::int64_t int_digits = 0, zeros_after_point = 0;
  for (; b != e && *b != 'e' && *b != 'E'; ++b) {
    if (*b == '.') {
      after_point = true;
    } else if (!seen && *b == '0') {
      if (after_point) ++zeros_after_point;
    } else if (!seen) {
      seen = true;
      if (after_point) leading = -(zeros_after_point + 1);
      int_digits = after_point ? 0 : 1;
    } else if (!after_point) {
      ++int_digits;
    }
  }
  if (seen && int_digits > 0) leading = int_digits - 1;
  std::int64_t exponent = 0;  // 64 bits on every target (wasm32's long has 32)
  if (b != e) {
    ++b;
    bool neg = b != e && *b == '-';
    if (b != e && (*b == '-' || *b == '+')) ++b;
    for (; b != e; ++b)
      exponent = std::min<std::int64_t>(exponent * 10 + (*b - '0'), std::int64_t{1} << 40);
    if (neg) exponent = -exponent;
  }
  return leading + exponent;
}

template <typename F>
bool parse_real(std::string_view text, F& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  if (b != e && *b == '+') ++b;
  if (b + 1 < e && b[0] == '0' && (b[1] == 'x' || b[1] == 'X')) {
    // Hex integers are valid floats in VRML ("0x10" is 16).
    std::uint64_t v = 0;
    auto r = std::from_chars(b + 2, e, v, 16);
    if (r.ec != std::errc() || r.ptr != e) return false;
    out = static_cast<F>(v);
    return true;
  }
  auto r = core::from_chars(b, e, out);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {
    // Too large or too small for F: the largest finite value or zero, with the sign. (This once
    // called strtod, which reads LC_NUMERIC's decimal point: under de_DE "1.5e-50" was 1.)
    const bool negative = *b == '-';
    const F v = decimal_exponent(b, e) >= 0 ? std::numeric_limits<F>::max() : F(0);
    out = negative ? -v : v;
    return true;
  }
  return r.ec == std::errc();
}
}  // namespace

bool Lexer::read_float(float& out) {
  // Fast path (Clinger): up to 7 significant digits and a power of ten up to 10 are exact in
  // float, so one multiply or divide gives the correctly rounded result. Most numbers in real
  // worlds take this path; everything else goes through core::from_chars.
  std::size_t p = pos_;
  bool negative = false;
  if (p < end_ && (buf_[p] == '+' || buf_[p] == '-')) negative = buf_[p++] == '-';
  std::uint32_t mantissa = 0;
  int digits = 0, scale = 0;
  std::size_t first = p;
  while (p < end_ && is_digit(buf_[p])) {
    if (mantissa != 0 || buf_[p] != '0') ++digits;
    mantissa = mantissa * 10 + static_cast<std::uint32_t>(buf_[p] - '0');
    ++p;
    if (digits > 7) break;
  }
  std::size_t int_digits = p - first;
  std::size_t frac_digits = 0;
  if (digits <= 7 && p < end_ && buf_[p] == '.') {
    ++p;
    std::size_t f = p;
    while (p < end_ && is_digit(buf_[p]) && digits <= 7) {
      if (mantissa != 0 || buf_[p] != '0') ++digits;
      mantissa = mantissa * 10 + static_cast<std::uint32_t>(buf_[p] - '0');
      --scale;
      ++p;
    }
    frac_digits = p - f;
  }
  if (digits <= 7 && (int_digits + frac_digits) > 0 && scale >= -10 &&
      (p >= end_ || (buf_[p] != 'e' && buf_[p] != 'E' && buf_[p] != 'x' && buf_[p] != 'X' &&
                     !is_digit(buf_[p]))) &&
      ends_cleanly(buf_.data() + p)) {
    static constexpr float kPow10[] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f,
                                       1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
    float v = static_cast<float>(mantissa);
    if (scale < 0) v /= kPow10[-scale];
    out = negative ? -v : v;
    pos_ = p;
    return true;
  }
  std::size_t start = pos_;
  std::string_view t = number_text();
  if (t.empty() || !ends_cleanly(buf_.data() + pos_) || !parse_real(t, out)) {
    pos_ = start;
    return false;
  }
  return true;
}

bool Lexer::read_double(double& out) {
  std::size_t start = pos_;
  std::string_view t = number_text();
  if (t.empty() || !ends_cleanly(buf_.data() + pos_) || !parse_real(t, out)) {
    pos_ = start;
    return false;
  }
  return true;
}

namespace {
bool parse_integer(std::string_view text, std::int64_t& out) {
  const char* b = text.data();
  const char* e = b + text.size();
  bool negative = false;
  if (b != e && (*b == '+' || *b == '-')) negative = *b++ == '-';
  int base = 10;
  if (b + 1 < e && b[0] == '0' && (b[1] == 'x' || b[1] == 'X')) {
    base = 16;
    b += 2;
  }
  std::uint64_t v = 0;
  auto r = std::from_chars(b, e, v, base);
  if (r.ec != std::errc() || r.ptr != e) return false;
  if (v > (1ull << 32)) return false;
  out = negative ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
  return true;
}
}  // namespace

bool Lexer::read_int32(std::int32_t& out) {
  // Decimal in one pass (the common case: coordIndex arrays); hex through the general path.
  std::size_t p = pos_;
  bool negative = false;
  if (p < end_ && (buf_[p] == '+' || buf_[p] == '-')) negative = buf_[p++] == '-';
  if (p < end_ && is_digit(buf_[p]) &&
      !(buf_[p] == '0' && p + 1 < end_ && (buf_[p + 1] == 'x' || buf_[p + 1] == 'X'))) {
    std::int64_t v = 0;
    std::size_t first = p;
    while (p < end_ && is_digit(buf_[p]) && p - first < 12) v = v * 10 + (buf_[p++] - '0');
    if (negative) v = -v;
    // "1.5" or "1e3" is a float, not an integer with junk after it.
    if (p < end_ && (buf_[p] == '.' || buf_[p] == 'e' || buf_[p] == 'E')) return false;
    if (!ends_cleanly(buf_.data() + p) || v < std::numeric_limits<std::int32_t>::min() ||
        v > std::numeric_limits<std::int32_t>::max())
      return false;
    out = static_cast<std::int32_t>(v);
    pos_ = p;
    return true;
  }
  std::size_t start = pos_;
  std::string_view t = number_text();
  std::int64_t v = 0;
  if (t.empty() || !ends_cleanly(buf_.data() + pos_) || !parse_integer(t, v)) {
    pos_ = start;
    return false;
  }
  // Hex values up to 0xFFFFFFFF wrap to negative int32 (as C does).
  if (v >= 0 && v <= 0xFFFFFFFFll) {
    out = static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
    return true;
  }
  if (v < std::numeric_limits<std::int32_t>::min() ||
      v > std::numeric_limits<std::int32_t>::max()) {
    pos_ = start;
    return false;
  }
  out = static_cast<std::int32_t>(v);
  return true;
}

bool Lexer::read_uint32(std::uint32_t& out) {
  std::size_t start = pos_;
  std::string_view t = number_text();
  std::int64_t v = 0;
  if (t.empty() || !ends_cleanly(buf_.data() + pos_) || !parse_integer(t, v) || v < 0 ||
      v > 0xFFFFFFFFll) {
    pos_ = start;
    return false;
  }
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool Lexer::read_string(std::string& out, std::uint64_t max_bytes) {
  too_long_ = false;
  out.clear();
  if (peek() != '"') return false;
  ++pos_;
  // Past max_bytes the string is still scanned to its closing quote (so parsing resumes after
  // it) but no longer kept.
  bool discard = false;
  auto keep = [&](const char* p, std::size_t n) {
    if (discard) return;
    out.append(p, n);
    if (out.size() > max_bytes) {
      discard = too_long_ = true;
      std::string().swap(out);
    }
  };
  for (;;) {
    if (pos_ >= end_ && !fill(1)) return false;
    // Take the run up to the next quote, backslash or line break in one go.
    std::size_t run = pos_;
    while (run < end_ && buf_[run] != '"' && buf_[run] != '\\' && buf_[run] != '\n' &&
           buf_[run] != '\r')
      ++run;
    keep(buf_.data() + pos_, run - pos_);
    pos_ = run;
    if (pos_ >= end_) continue;
    char c = buf_[pos_];
    if (c == '"') {
      ++pos_;
      return !discard;
    }
    if (c == '\\') {
      ++pos_;
      if (pos_ >= end_ && !fill(1)) return false;
      // Only \" and \\ are escapes; a backslash before anything else stands for itself.
      char d = buf_[pos_];
      if (d == '"' || d == '\\') {
        keep(&d, 1);
        ++pos_;
      } else {
        keep("\\", 1);
      }
      continue;
    }
    // Strings may span lines; keep the line count right.
    keep("\n", 1);
    ++pos_;
    if (c == '\r') {
      if (pos_ >= end_) fill(1);
      if (pos_ < end_ && buf_[pos_] == '\n') ++pos_;
    }
    ++line_;
    line_start_ = base_ + pos_;
  }
}

void Lexer::skip_token() {
  skip_space();
  if (at_end()) return;
  char c = peek();  // may be a NUL byte of the input: it is skipped like any other byte
  if (c == '"') {
    std::string ignored;
    read_string(ignored, std::numeric_limits<std::uint64_t>::max());
    return;
  }
  if (c == '{' || c == '}' || c == '[' || c == ']' || c == '.') {
    ++pos_;
    return;
  }
  if (!identifier().empty()) return;
  if (!number_text().empty()) return;
  ++pos_;  // anything else: one byte
}

bool Lexer::skip_balanced() {
  return skip_nested(0);
}
bool Lexer::skip_balanced_rest() {
  return skip_nested(1);
}

bool Lexer::skip_nested(int depth) {
  for (;;) {
    skip_space();
    if (at_end()) return false;
    char c = peek();
    if (c == '{' || c == '[') {
      ++depth;
      ++pos_;
    } else if (c == '}' || c == ']') {
      --depth;
      ++pos_;
      if (depth <= 0) return true;
    } else {
      skip_token();
    }
  }
}

}  // namespace hanim::vrml::detail
