#include "hanim/core/charconv.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <iterator>
#include <string_view>

namespace hanim::core {

namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

template <typename F>
std::from_chars_result read(const char* first, const char* last, F& value) noexcept {
  F v;
  const auto r = fast_float::from_chars(first, last, v);
  if (r.ec != std::errc()) return {r.ptr, r.ec};
  // fast_float 3.9 gives infinity or zero where libstdc++ reports that the value is out of range.
  const char* p = first + (first != last && *first == '-');
  const bool literal = p != last && !is_digit(*p) && *p != '.';  // "inf", "nan", ...
  if (!literal && std::isinf(v)) return {r.ptr, std::errc::result_out_of_range};
  if (!literal && v == 0) {
    for (; p != r.ptr && *p != 'e' && *p != 'E'; ++p)
      if (*p >= '1' && *p <= '9') return {r.ptr, std::errc::result_out_of_range};
  }
  value = v;
  return {r.ptr, std::errc()};
}

std::to_chars_result put(char* first, char* last, std::string_view s) noexcept {
  if (static_cast<std::size_t>(last - first) < s.size()) return {last, std::errc::value_too_large};
  std::memcpy(first, s.data(), s.size());
  return {first + s.size(), std::errc()};
}

// fmt's "{}" gives the shortest round-trip digits (Dragonbox) but lays them out its own way
// ("100000" where std::to_chars writes "1e+05"); the digits and exponent are taken from it and
// laid out as std::to_chars does ([charconv.to.chars]: the shorter of %f and %e, %f on a tie).
template <typename F>
std::to_chars_result write(char* first, char* last, F value) noexcept {
  const bool negative = std::signbit(value);
  if (std::isnan(value)) return put(first, last, negative ? "-nan" : "nan");
  if (std::isinf(value)) return put(first, last, negative ? "-inf" : "inf");
  char text[64];
  const char* const text_end = fmt::format_to_n(text, sizeof text, "{}", value).out;
  char digits[32];  // the significant digits, d.ddd x 10^exp10
  int n = 0, seen = 0, first_digit = -1, int_digits = 0;
  bool point = false;
  const char* p = text + negative;
  for (; p != text_end && *p != 'e'; ++p) {
    if (*p == '.') {
      point = true;
      continue;
    }
    if (!point) ++int_digits;
    if (first_digit < 0 && *p == '0') {
      ++seen;
      continue;
    }
    if (first_digit < 0) first_digit = seen;
    ++seen;
    digits[n++] = *p;
  }
  int exp10 = int_digits - 1 - first_digit;
  if (p != text_end) {  // "e+20", "e-07"
    ++p;
    const bool minus = *p++ == '-';
    int e = 0;
    for (; p != text_end; ++p) e = e * 10 + (*p - '0');
    exp10 += minus ? -e : e;
  }
  while (n > 1 && digits[n - 1] == '0') --n;
  if (n == 0) return put(first, last, negative ? "-0" : "0");

  const int abs_exp = exp10 < 0 ? -exp10 : exp10;
  const int sci_len = n + (n > 1) + 2 + (abs_exp >= 100 ? 3 : 2);
  const int fixed_len = exp10 >= 0 ? (n <= exp10 + 1 ? exp10 + 1 : n + 1) : n + 1 - exp10;
  char out[32];  // fixed is chosen only when no longer than scientific: at most 24 bytes
  int len = 0;
  if (negative) out[len++] = '-';
  if (fixed_len <= sci_len && exp10 >= n - 1) {
    // An integer: its exact digits, which are the closest text of that length to the value
    // (the shortest digits padded with zeros may not be: 2^60 is 1152921504606846976).
    const char* const end = fmt::format_to_n(text, sizeof text, "{:.0f}", value).out;
    return put(first, last, std::string_view(text, static_cast<std::size_t>(end - text)));
  } else if (fixed_len <= sci_len && exp10 >= 0) {
    std::memcpy(out + len, digits, static_cast<std::size_t>(exp10 + 1));
    len += exp10 + 1;
    out[len++] = '.';
    std::memcpy(out + len, digits + exp10 + 1, static_cast<std::size_t>(n - exp10 - 1));
    len += n - exp10 - 1;
  } else if (fixed_len <= sci_len) {
    out[len++] = '0';
    out[len++] = '.';
    for (int i = 0; i < -exp10 - 1; ++i) out[len++] = '0';
    std::memcpy(out + len, digits, static_cast<std::size_t>(n));
    len += n;
  } else {
    out[len++] = digits[0];
    if (n > 1) {
      out[len++] = '.';
      std::memcpy(out + len, digits + 1, static_cast<std::size_t>(n - 1));
      len += n - 1;
    }
    out[len++] = 'e';
    out[len++] = exp10 < 0 ? '-' : '+';
    if (abs_exp >= 100) out[len++] = static_cast<char>('0' + abs_exp / 100);
    out[len++] = static_cast<char>('0' + abs_exp / 10 % 10);
    out[len++] = static_cast<char>('0' + abs_exp % 10);
  }
  return put(first, last, std::string_view(out, static_cast<std::size_t>(len)));
}

}  // namespace

std::from_chars_result from_chars(const char* first, const char* last, float& value) noexcept {
  return read(first, last, value);
}
std::from_chars_result from_chars(const char* first, const char* last, double& value) noexcept {
  return read(first, last, value);
}
std::to_chars_result to_chars(char* first, char* last, float value) noexcept {
  return write(first, last, value);
}
std::to_chars_result to_chars(char* first, char* last, double value) noexcept {
  return write(first, last, value);
}

}  // namespace hanim::core
