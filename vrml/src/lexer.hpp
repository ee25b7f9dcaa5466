// The VRML97 lexer (clause 5 and annex A): a scanner over a refilled window of the input, driven
// by the parser, which knows at each point which token it expects. Keeping a window instead of
// the whole file bounds memory by the parsed data, not by the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/vrml/resolver.hpp"

namespace hanim::vrml::detail {

// Character classes of annex A: IdFirstChar and IdRestChars.
inline bool is_id_rest(unsigned char c) {
  if (c <= 0x20 || c == 0x7f) return false;
  switch (c) {
    case '"':
    case '#':
    case '\'':
    case ',':
    case '.':
    case '[':
    case '\\':
    case ']':
    case '{':
    case '}':
      return false;
    default:
      return true;
  }
}
inline bool is_id_first(unsigned char c) {
  return is_id_rest(c) && !(c >= '0' && c <= '9') && c != '+' && c != '-';
}

class Lexer {
 public:
  // Tokens longer than this (identifiers, numbers) are refused; strings may be any length.
  static constexpr std::size_t kLookahead = 4096;

  // `chunk`: bytes read at a time (the window is a little larger); small inputs such as the
  // node table's defaults pass their size so each lexer does not zero a 256 KiB window.
  static constexpr std::size_t kChunk = 1u << 18;
  // Bytes read are added to *shared_total (one counter for a world and all its Inlines, which
  // are read while the world is still open); past max_total the input counts as ended.
  Lexer(InputStream* input, std::uint64_t* shared_total, std::uint64_t max_total,
        std::size_t chunk = kChunk);

  // Skips whitespace, commas and comments, then makes sure the next token is in the window.
  void skip_space() {
    while (pos_ < end_) {
      char c = buf_[pos_];
      if (c == ' ' || c == '\t' || c == ',') {
        ++pos_;
        continue;
      }
      break;
    }
    if (pos_ >= end_ || buf_[pos_] == '\n' || buf_[pos_] == '\r' || buf_[pos_] == '#' ||
        end_ - pos_ < kLookahead)
      skip_space_slow();
  }

  // The next character (after skip_space), or '\0' at the end of input.
  char peek() const { return pos_ < end_ ? buf_[pos_] : '\0'; }
  bool at_end() const { return pos_ >= end_ && eof_; }
  void advance() { ++pos_; }

  // Reads an identifier at the current position; empty if there is none. The view lives until
  // the next call to the lexer.
  std::string_view identifier();
  // Reads a number token's text ([+-]digits, '.', exponent, hex); empty if none.
  std::string_view number_text();
  bool read_float(float& out);
  bool read_double(double& out);
  bool read_int32(std::int32_t& out);    // decimal or 0x hex, range-checked
  bool read_uint32(std::uint32_t& out);  // SFImage pixels: hex up to 0xFFFFFFFF
  // Reads a quoted string with \" and \\ escapes into `out`. Returns false when unterminated
  // or longer than max_bytes (sets too_long()).
  bool read_string(std::string& out, std::uint64_t max_bytes);
  bool too_long() const { return too_long_; }

  // Position of the next character, 1-based.
  std::uint32_t line() const { return line_; }
  std::uint32_t column() const {
    return static_cast<std::uint32_t>(base_ + pos_ - line_start_ + 1);
  }
  std::uint64_t bytes_read() const { return total_; }
  bool input_too_large() const { return input_too_large_; }
  bool input_failed() const { return input_->failed(); }

  // The raw first line (for the header check), looked at before any token; skip_line passes it.
  std::string peek_first_line();
  void skip_line();
  // Skips to the end of the current line, however long (for error recovery).
  void skip_rest_of_line();

  // A position to come back to; valid only while no skip_space or read_string runs in between.
  std::size_t mark() const { return pos_; }
  void reset(std::size_t mark) { pos_ = mark; }

  // Skips a balanced { } or [ ] region starting at the opening bracket (for error recovery),
  // honouring strings and comments. Returns false at the end of input.
  bool skip_balanced();
  // The same, when the opening bracket was already consumed.
  bool skip_balanced_rest();
  // Skips one token of any kind (for error recovery).
  void skip_token();

 private:
  void skip_space_slow();
  bool skip_nested(int depth);
  bool fill(std::size_t need);  // makes [pos_, pos_+need) available unless at the end

  InputStream* input_;
  std::uint64_t* shared_total_;
  std::uint64_t max_total_;
  std::size_t chunk_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t base_ = 0;        // absolute offset of buf_[0]
  std::uint64_t line_start_ = 0;  // absolute offset of the current line's first byte
  std::uint64_t total_ = 0;       // this file's bytes
  std::uint32_t line_ = 1;
  bool eof_ = false;
  bool too_long_ = false;
  bool input_too_large_ = false;
};

}  // namespace hanim::vrml::detail
