// BVH reading and writing, and conversion to and from Clip. The reading policy is described in
// bvh.hpp; it follows ../shared/tools/motion_error.py wherever that script accepts a file.
#include "hanim/hanim/bvh.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <numbers>
#include <system_error>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "hanim/core/charconv.hpp"
#include "hanim/core/file.hpp"

namespace hanim {

std::size_t BvhSkeleton::channel_count() const {
  std::size_t n = 0;
  for (const auto& j : joints) n += j.channels.size();
  return n;
}

namespace {

constexpr std::string_view kChannelNames[6] = {"Xposition", "Yposition", "Zposition",
                                               "Xrotation", "Yrotation", "Zrotation"};
constexpr double kDefaultFrameTime = 1.0 / 30;

bool is_position(BvhChannel c) {
  return c <= BvhChannel::Zposition;
}
int axis_of(BvhChannel c) {
  return static_cast<int>(c) % 3;
}

// Whitespace inside a line; line breaks are handled apart because they count lines.
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\f' || c == '\v';
}
bool is_break(char c) {
  return c == '\n' || c == '\r';
}
bool is_space(char c) {
  return is_blank(c) || is_break(c);
}
bool is_brace(char c) {
  return c == '{' || c == '}';
}

char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}
bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}
bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

bool channel_from_name(std::string_view name, BvhChannel& out) {
  for (int i = 0; i < 6; ++i) {
    if (iequals(name, kChannelNames[i])) {
      out = static_cast<BvhChannel>(i);
      return true;
    }
  }
  return false;
}

// A whole token as a finite number. from_chars takes no leading '+', which some writers emit.
template <typename T>
bool parse_number(std::string_view s, T& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+' && e - b > 1 && b[1] != '-') ++b;
  if constexpr (std::is_floating_point_v<T>) {
    auto [ptr, ec] = core::from_chars(b, e, out);  // emscripten's libc++ has no float from_chars
    return ec == std::errc() && ptr == e && std::isfinite(out);
  } else {
    auto [ptr, ec] = std::from_chars(b, e, out);
    return ec == std::errc() && ptr == e;
  }
}

// Shown in messages; long garbage is cut and control bytes written \xNN, so one diagnostic stays
// one line of text.
std::string shown(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (const char c : s.substr(0, kMax)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  if (s.size() > kMax) out += "...";
  out += '\'';
  return out;
}

// UTF-16 text (a byte order mark, or a NUL in the first character's other byte: BVH starts with
// ASCII) as UTF-8; empty when `text` is not UTF-16. Unpaired surrogates become U+FFFD.
std::string utf16_to_utf8(std::string_view text, bool& big_endian) {
  std::string out;
  if (text.size() < 2) return out;
  const auto b0 = static_cast<unsigned char>(text[0]), b1 = static_cast<unsigned char>(text[1]);
  std::size_t i = 0;
  if ((b0 == 0xFF && b1 == 0xFE) || (b0 == 0xFE && b1 == 0xFF)) {
    big_endian = b0 == 0xFE;
    i = 2;
  } else if ((b0 != 0) != (b1 != 0)) {
    big_endian = b0 == 0;
  } else {
    return out;
  }
  const auto unit = [&](std::size_t at) {
    const auto lo = static_cast<unsigned char>(text[at + (big_endian ? 1 : 0)]);
    const auto hi = static_cast<unsigned char>(text[at + (big_endian ? 0 : 1)]);
    return static_cast<std::uint32_t>(hi << 8 | lo);
  };
  const auto put = [&](std::uint32_t c) {
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | c >> 6);
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | c >> 12);
      out += static_cast<char>(0x80 | (c >> 6 & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | c >> 18);
      out += static_cast<char>(0x80 | (c >> 12 & 0x3F));
      out += static_cast<char>(0x80 | (c >> 6 & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  };
  out.reserve(text.size() / 2);
  for (; i + 1 < text.size(); i += 2) {
    const std::uint32_t u = unit(i);
    if (u >= 0xD800 && u < 0xDC00 && i + 3 < text.size()) {
      const std::uint32_t v = unit(i + 2);
      if (v >= 0xDC00 && v < 0xE000) {
        put(0x10000 + ((u - 0xD800) << 10) + (v - 0xDC00));
        i += 2;
        continue;
      }
    }
    put(u >= 0xD800 && u < 0xE000 ? 0xFFFD : u);
  }
  return out;
}

class Reader {
 public:
  Reader(std::string_view text, std::string file, BvhReadResult& out)
      : text_(text), file_(std::move(file)), out_(out), doc_(out.document) {}

  void run() {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = line_start_ = 3;  // UTF-8 byte order mark
    const bool hierarchy = parse_hierarchy();
    unique_names();
    if (hierarchy) parse_motion();
    out_.ok = !has_errors(out_.diagnostics);
  }

 private:
  struct Token {
    std::string_view text;
    std::uint32_t line = 0, column = 0;
  };
  // An open block: a joint, or an End Site (end >= 0).
  struct Block {
    int joint = -1;
    int end = -1;
    bool has_offset = false, has_channels = false;
    Token opened;
  };

  void report(Severity s, ErrorCode code, std::uint32_t line, std::uint32_t column,
              const std::string& detail) {
    Diagnostic d;
    d.severity = s;
    d.code = code;
    d.file = file_;
    d.line = line;
    d.column = column;
    d.message = std::string(message_text(code));
    if (!detail.empty()) d.message += ": " + detail;
    out_.diagnostics.push_back(std::move(d));
  }
  bool error(ErrorCode code, const Token& at, const std::string& detail) {
    report(Severity::Error, code, at.line, at.column, detail);
    return false;
  }
  void warn(ErrorCode code, const Token& at, const std::string& detail) {
    report(Severity::Warning, code, at.line, at.column, detail);
  }

  std::uint32_t column() const { return static_cast<std::uint32_t>(pos_ - line_start_ + 1); }
  bool at_end() const { return pos_ >= text_.size(); }

  // Consumes one line break at pos_ (CRLF, CR or LF).
  void take_break() {
    if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
    ++pos_;
    ++line_;
    line_start_ = pos_;
  }

  void skip_space() {
    while (!at_end() && is_space(text_[pos_])) {
      if (is_break(text_[pos_]))
        take_break();
      else
        ++pos_;
    }
  }

  // Braces are tokens of their own wherever they stand; anything else runs to whitespace.
  Token next_token() {
    skip_space();
    Token t{{}, line_, column()};
    const std::size_t start = pos_;
    if (!at_end() && is_brace(text_[pos_])) {
      ++pos_;
    } else {
      while (!at_end() && !is_space(text_[pos_]) && !is_brace(text_[pos_])) ++pos_;
    }
    t.text = text_.substr(start, pos_ - start);
    return t;
  }

  // A joint name: the rest of the line up to a brace, runs of blanks made one space (as the
  // reference reads "JOINT Left Arm" as "Left Arm"). Empty when the line has no name.
  std::string rest_of_line() {
    std::string name;
    while (!at_end() && !is_break(text_[pos_]) && !is_brace(text_[pos_])) {
      const char c = text_[pos_++];
      if (is_blank(c)) {
        if (!name.empty() && name.back() != ' ') name += ' ';
      } else {
        name += c;
      }
    }
    if (!name.empty() && name.back() == ' ') name.pop_back();
    return name;
  }

  void skip_line() {
    while (!at_end() && !is_break(text_[pos_])) ++pos_;
    if (!at_end()) take_break();
  }

  bool expect_open(const Token& after) {
    Token t = next_token();
    if (t.text != "{")
      return error(
          ErrorCode::BvhSyntax, t.text.empty() ? after : t,
          "expected '{' after " + shown(after.text) +
              (t.text.empty() ? ", found the end of the file" : ", found " + shown(t.text)));
    return true;
  }

  bool open_joint(const Token& keyword, int parent, std::vector<Block>& stack) {
    std::string name = rest_of_line();
    BvhJoint j;
    j.parent = parent;
    if (name.empty()) {
      name = "joint" + std::to_string(doc_.skeleton.joints.size());
      warn(ErrorCode::BvhSyntax, keyword, shown(keyword.text) + " without a name; named " + name);
    }
    j.name = std::move(name);
    doc_.skeleton.joints.push_back(std::move(j));
    joint_at_.push_back(keyword);
    if (!expect_open(keyword)) return false;
    stack.push_back({static_cast<int>(doc_.skeleton.joints.size() - 1), -1, false, false, keyword});
    return true;
  }

  bool read_offset(const Token& keyword, Block& b) {
    float v[3];
    for (float& x : v) {
      Token t = next_token();
      if (t.text.empty() || is_brace(t.text[0]) ||
          !(std::isdigit(static_cast<unsigned char>(t.text[0])) || t.text[0] == '-' ||
            t.text[0] == '+' || t.text[0] == '.'))
        return error(ErrorCode::BvhSyntax, t.text.empty() ? keyword : t,
                     "OFFSET needs three numbers");
      if (!parse_number(t.text, x)) return error(ErrorCode::BvhBadNumber, t, shown(t.text));
    }
    if (b.has_offset) warn(ErrorCode::BvhSyntax, keyword, "second OFFSET in a block; it is used");
    b.has_offset = true;
    const Vec3 offset{v[0], v[1], v[2]};
    if (b.end >= 0)
      doc_.skeleton.end_sites[static_cast<std::size_t>(b.end)].offset = offset;
    else
      doc_.skeleton.joints[static_cast<std::size_t>(b.joint)].offset = offset;
    return true;
  }

  bool read_channels(const Token& keyword, Block& b) {
    if (b.end >= 0) return error(ErrorCode::BvhSyntax, keyword, "CHANNELS inside an End Site");
    Token count = next_token();
    unsigned n = 0;
    if (!parse_number(count.text, n) || n > 6)
      return error(ErrorCode::BvhSyntax, count.text.empty() ? keyword : count,
                   "CHANNELS needs a count from 0 to 6, found " + shown(count.text));
    std::vector<BvhChannel> channels(n);
    for (BvhChannel& c : channels) {
      Token t = next_token();
      if (!channel_from_name(t.text, c))
        return error(ErrorCode::BvhUnknownChannel, t.text.empty() ? keyword : t,
                     t.text.empty() ? std::string("end of file") : shown(t.text));
    }
    auto& joint = doc_.skeleton.joints[static_cast<std::size_t>(b.joint)];
    if (b.has_channels)
      warn(ErrorCode::BvhSyntax, keyword,
           "second CHANNELS for joint " + shown(joint.name) + "; it is used");
    b.has_channels = true;
    joint.channels = std::move(channels);
    return true;
  }

  void close_block(const Block& b) {
    if (b.has_offset) return;
    if (b.end >= 0)
      warn(ErrorCode::BvhSyntax, b.opened, "End Site without OFFSET; (0, 0, 0) used");
    else
      warn(ErrorCode::BvhSyntax, b.opened,
           "joint " + shown(doc_.skeleton.joints[static_cast<std::size_t>(b.joint)].name) +
               " without OFFSET; (0, 0, 0) used");
  }

  // The stream, the decoder and eval match joints by name, so a name used twice would give both
  // joints one motion: the second and later uses become "name#2", "name#3", ... (as the H-Anim
  // reader does), skipping names the file uses elsewhere.
  void unique_names() {
    auto& joints = doc_.skeleton.joints;
    std::unordered_set<std::string_view> taken;
    bool repeated = false;
    for (const auto& j : joints) repeated |= !taken.insert(j.name).second;
    if (!repeated) return;
    std::vector<std::string> renamed(joints.size());
    std::unordered_set<std::string_view> seen;
    std::unordered_map<std::string_view, int> next;  // per name: the suffix to try next
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const std::string_view name = joints[i].name;
      if (seen.insert(name).second) continue;
      int& k = next.try_emplace(name, 2).first->second;
      std::string unique;
      do unique = std::string(name) + "#" + std::to_string(k++);
      while (taken.count(unique));
      renamed[i] = std::move(unique);
      taken.insert(renamed[i]);
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      if (renamed[i].empty()) continue;
      warn(ErrorCode::DuplicateJointName, joint_at_[i],
           shown(joints[i].name) + " (renamed " + shown(renamed[i]) + ")");
      joints[i].name = std::move(renamed[i]);
    }
  }

  // Up to and including the MOTION keyword. False after an error.
  bool parse_hierarchy() {
    Token first = next_token();
    if (first.text.empty()) return error(ErrorCode::BvhSyntax, first, "empty input");
    if (!iequals(first.text, "HIERARCHY")) {
      warn(ErrorCode::BvhSyntax, first, "missing HIERARCHY; found " + shown(first.text));
      pos_ -= first.text.size();  // read it again as a statement
    }
    std::vector<Block> stack;  // explicit, so deep nesting cannot overflow the call stack
    for (;;) {
      Token t = next_token();
      if (t.text.empty()) {
        if (!stack.empty())
          return error(ErrorCode::BvhSyntax, stack.back().opened,
                       shown(stack.back().opened.text) + " block not closed");
        return error(ErrorCode::BvhSyntax, t, "no MOTION section");
      }
      if (stack.empty()) {
        if (iequals(t.text, "ROOT")) {
          if (!open_joint(t, -1, stack)) return false;
        } else if (iequals(t.text, "MOTION")) {
          if (doc_.skeleton.joints.empty()) return error(ErrorCode::BvhSyntax, t, "no ROOT joint");
          motion_ = t;
          skip_line();
          return true;
        } else if (iequals(t.text, "JOINT")) {
          return error(ErrorCode::BvhSyntax, t, "JOINT outside of a ROOT");
        } else {
          return error(ErrorCode::BvhSyntax, t, "unexpected " + shown(t.text));
        }
        continue;
      }
      Block& b = stack.back();
      if (iequals(t.text, "OFFSET")) {
        if (!read_offset(t, b)) return false;
      } else if (iequals(t.text, "CHANNELS")) {
        if (!read_channels(t, b)) return false;
      } else if (iequals(t.text, "JOINT")) {
        if (b.end >= 0) return error(ErrorCode::BvhSyntax, t, "JOINT inside an End Site");
        if (!open_joint(t, b.joint, stack)) return false;
      } else if (iequals(t.text, "End")) {
        if (b.end >= 0) return error(ErrorCode::BvhSyntax, t, "End Site inside an End Site");
        rest_of_line();  // "Site"
        doc_.skeleton.end_sites.push_back({b.joint, {}});
        const int parent = b.joint;
        if (!expect_open(t)) return false;
        stack.push_back(
            {parent, static_cast<int>(doc_.skeleton.end_sites.size() - 1), false, false, t});
      } else if (t.text == "}") {
        close_block(b);
        stack.pop_back();
      } else if (iequals(t.text, "MOTION") || iequals(t.text, "ROOT")) {
        return error(ErrorCode::BvhSyntax, t,
                     shown(t.text) + " inside the block opened at line " +
                         std::to_string(b.opened.line) + " (a '}' is missing)");
      } else {
        return error(ErrorCode::BvhSyntax, t, "unexpected " + shown(t.text));
      }
    }
  }

  // The current line without its break, leading blanks skipped.
  std::string_view line_text() {
    while (!at_end() && is_blank(text_[pos_])) ++pos_;
    std::size_t e = pos_;
    while (e < text_.size() && !is_break(text_[e])) ++e;
    return text_.substr(pos_, e - pos_);
  }

  // "Frames: N" and "Frame Time: T" (either order), then the data rows, which start at the first
  // line that starts like a number.
  void parse_motion() {
    bool have_frames = false, have_time = false;
    std::size_t header_frames = 0;
    Token frames_at = motion_;
    while (!at_end()) {
      const std::size_t line_begin = pos_;
      std::string_view s = line_text();
      const Token here{s, line_, column()};
      if (s.empty()) {
        skip_line();
        continue;
      }
      if (istarts_with(s, "frames")) {
        frames_at = here;
        std::string_view v = after_colon(s.substr(6));
        have_frames = parse_number(v, header_frames);
        if (!have_frames)
          warn(ErrorCode::BvhBadNumber, here,
               "Frames: " + shown(v) + " is not a frame count; the data rows are counted");
        skip_line();
        continue;
      }
      if (istarts_with(s, "frame")) {
        std::string_view rest = s.substr(5);
        while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
        if (istarts_with(rest, "time")) {
          std::string_view v = after_colon(rest.substr(4));
          have_time = true;
          if (!parse_number(v, doc_.frame_time) || doc_.frame_time <= 0) {
            warn(ErrorCode::BvhBadFrameTime, here, shown(v) + "; 1/30 s used");
            doc_.frame_time = kDefaultFrameTime;
          }
          skip_line();
          continue;
        }
      }
      const char c = s.front();
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
        pos_ = line_begin;  // the data starts here
        break;
      }
      report(Severity::Error, ErrorCode::BvhSyntax, here.line, here.column,
             "unexpected " + shown(s) + " in the MOTION header");
      return;
    }
    if (!have_time) {
      warn(ErrorCode::BvhBadFrameTime, motion_, "no Frame Time line; 1/30 s used");
      doc_.frame_time = kDefaultFrameTime;
    }
    parse_data(have_frames, header_frames, frames_at);
  }

  static std::string_view after_colon(std::string_view s) {
    while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
    if (!s.empty() && s.front() == ':') s.remove_prefix(1);
    while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
    return s;
  }

  // The hot loop: one pass over the rows, numbers parsed in place into doc_.values.
  void parse_data(bool have_frames, std::size_t header_frames, const Token& frames_at) {
    const std::size_t nch = doc_.skeleton.channel_count();
    if (nch == 0) {
      error(ErrorCode::BvhNoFrames, motion_, "the skeleton has no channels");
      return;
    }
    std::vector<double>& values = doc_.values;
    // A value takes at least two bytes, which bounds what a lying Frames: line can reserve.
    const std::size_t room = (text_.size() - pos_) / 2 + nch;
    values.reserve(have_frames && header_frames <= room / nch ? header_frames * nch : room);

    const char* const begin = text_.data();
    const char* const end = begin + text_.size();
    const char* p = begin + pos_;
    std::uint32_t line = line_;
    std::size_t rows = 0;
    std::size_t odd_row = std::numeric_limits<std::size_t>::max();  // first row of != nch values
    std::uint32_t odd_line = 0;
    std::size_t odd_count = 0, before_odd = 0;
    std::uint32_t first_line = 0, last_line = 0;
    while (p < end) {
      const char* const row_start = p;
      const std::size_t before = values.size();
      for (;;) {
        while (p < end && is_blank(*p)) ++p;
        if (p == end || is_break(*p)) break;
        const char* q = *p == '+' && p + 1 < end && p[1] != '-' ? p + 1 : p;
        double v;
        auto [ptr, ec] = core::from_chars(q, end, v);
        if (ec != std::errc() || (ptr < end && !is_space(*ptr)) || !std::isfinite(v)) {
          const char* e = p;
          while (e < end && !is_space(*e)) ++e;
          const auto col = static_cast<std::uint32_t>(p - row_start + 1);
          const std::string bad = shown(std::string_view(p, static_cast<std::size_t>(e - p)));
          if (e == end) {  // the input stops inside a number: a truncated file
            report(Severity::Warning, ErrorCode::BvhBadNumber, line, col,
                   bad + " at the end of the input; its row is dropped");
            values.resize(before);
            p = end;
            break;
          }
          report(
              Severity::Error, ErrorCode::BvhBadNumber, line, col,
              bad + "; the " + std::to_string(before / nch) + " frames before this line are kept");
          values.resize(before / nch * nch);
          doc_.frame_count = before / nch;
          return;
        }
        values.push_back(v);
        p = ptr;
      }
      const std::size_t count = values.size() - before;
      if (count) {
        if (count != nch && unset(odd_row)) {
          odd_row = rows;
          odd_line = line;
          odd_count = count;
          before_odd = before;
        }
        if (!rows) first_line = line;
        last_line = line;
        ++rows;
      }
      if (p < end) {
        if (*p == '\r' && p + 1 < end && p[1] == '\n') ++p;
        ++p;
      }
      ++line;
    }

    std::size_t available = rows;
    const Token odd{{}, odd_line, 0};
    if (!unset(odd_row)) {
      const std::string what = std::to_string(odd_count) + " values on the line for " +
                               std::to_string(nch) + " channels";
      if (values.size() % nch == 0) {
        available = values.size() / nch;
        warn(ErrorCode::BvhValueCountMismatch, odd,
             what + "; the values are read as one stream of " + std::to_string(available) +
                 " frames");
      } else if (odd_row + 1 == rows && odd_count < nch) {
        available = rows - 1;
        warn(ErrorCode::BvhValueCountMismatch, odd, what + "; the truncated last frame is dropped");
      } else {
        values.resize(before_odd / nch * nch);
        doc_.frame_count = before_odd / nch;
        error(ErrorCode::BvhValueCountMismatch, odd,
              what + "; the " + std::to_string(doc_.frame_count) +
                  " frames before this line are kept");
        return;
      }
    }
    std::size_t frames = available;
    const std::string rows_at =
        rows ? " (lines " + std::to_string(first_line) + "-" + std::to_string(last_line) + ")"
             : std::string();
    if (!have_frames) {
      warn(ErrorCode::BvhFrameCountMismatch, frames_at,
           "no Frames: line; the " + std::to_string(available) + " frames of data" + rows_at +
               " are used");
    } else if (header_frames != available) {
      frames = std::min(header_frames, available);
      warn(ErrorCode::BvhFrameCountMismatch, frames_at,
           "Frames: " + std::to_string(header_frames) + ", the data" + rows_at + " has " +
               std::to_string(available) + "; " + std::to_string(frames) + " used");
    }
    values.resize(frames * nch);
    doc_.frame_count = frames;
    if (frames == 0) error(ErrorCode::BvhNoFrames, frames_at, "");
  }
  static bool unset(std::size_t row) { return row == std::numeric_limits<std::size_t>::max(); }

  std::string_view text_;
  std::string file_;
  BvhReadResult& out_;
  BvhDocument& doc_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 1;
  std::size_t line_start_ = 0;
  Token motion_;
  std::vector<Token> joint_at_;  // each joint's ROOT or JOINT keyword
};

// --- writing ---------------------------------------------------------------------------------

template <typename T>
void append_number(std::string& out, T v) {
  char buf[64];
  std::to_chars_result r;
  if constexpr (std::is_floating_point_v<T>)
    r = core::to_chars(buf, buf + sizeof buf, v);
  else
    r = std::to_chars(buf, buf + sizeof buf, v);
  if (r.ec == std::errc()) out.append(buf, r.ptr);
}

class Writer {
 public:
  Writer(const BvhSkeleton& s, std::string& out) : s_(s), out_(out) {
    const std::size_t n = s.joints.size();
    children_.resize(n);
    ends_.resize(n);
    first_end_.assign(n, kNone);
    for (std::size_t j = 0; j < n; ++j) {
      const int p = s.joints[j].parent;
      if (p >= 0 && static_cast<std::size_t>(p) < j)
        children_[static_cast<std::size_t>(p)].push_back(j);
    }
    for (std::size_t e = 0; e < s.end_sites.size(); ++e) {
      const int p = s.end_sites[e].parent;
      if (p >= 0 && static_cast<std::size_t>(p) < n)
        ends_[static_cast<std::size_t>(p)].push_back(e);
    }
    // Lowest End Site index in each subtree (children have higher indices than parents).
    for (std::size_t j = n; j-- > 0;) {
      if (!ends_[j].empty()) first_end_[j] = std::min(first_end_[j], ends_[j].front());
      const int p = s.joints[j].parent;
      if (p >= 0 && static_cast<std::size_t>(p) < j)
        first_end_[static_cast<std::size_t>(p)] =
            std::min(first_end_[static_cast<std::size_t>(p)], first_end_[j]);
    }
  }

  void write() {
    out_ += "HIERARCHY\n";
    for (std::size_t j = 0; j < s_.joints.size(); ++j) {
      const int p = s_.joints[j].parent;
      if (p < 0 || static_cast<std::size_t>(p) >= j) tree(j);
    }
  }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  // Indentation stops growing here: only a hostile file nests deeper, and its text would
  // otherwise grow with the square of the depth.
  static constexpr std::size_t kMaxIndent = 64;

  void indent(std::size_t depth) { out_.append(std::min(depth, kMaxIndent), '\t'); }

  // One ROOT and everything below it, with an explicit stack (no recursion on deep input).
  // A joint's children and End Sites are interleaved so that reading back gives the same End
  // Site order.
  void tree(std::size_t root) {
    struct Open {
      std::size_t joint, kid = 0, end = 0;
    };
    std::vector<Open> stack;
    open_joint(root, 0);
    stack.push_back({root});
    while (!stack.empty()) {
      Open& o = stack.back();
      const std::size_t depth = stack.size();
      const auto& kids = children_[o.joint];
      const auto& ends = ends_[o.joint];
      if (o.end < ends.size() && (o.kid == kids.size() || ends[o.end] < first_end_[kids[o.kid]])) {
        end_site(ends[o.end++], depth);
      } else if (o.kid < kids.size()) {
        const std::size_t child = kids[o.kid++];
        open_joint(child, depth);
        stack.push_back({child});
      } else {
        indent(depth - 1);
        out_ += "}\n";
        stack.pop_back();
      }
    }
  }

  void open_joint(std::size_t j, std::size_t depth) {
    const BvhJoint& b = s_.joints[j];
    indent(depth);
    out_ += depth == 0 ? "ROOT " : "JOINT ";
    out_ += b.name;
    out_ += '\n';
    indent(depth);
    out_ += "{\n";
    append_offset(depth + 1, b.offset);
    indent(depth + 1);
    out_ += "CHANNELS ";
    append_number(out_, b.channels.size());
    for (BvhChannel c : b.channels) {
      out_ += ' ';
      out_ += kChannelNames[static_cast<int>(c)];
    }
    out_ += '\n';
  }

  void end_site(std::size_t e, std::size_t depth) {
    indent(depth);
    out_ += "End Site\n";
    indent(depth);
    out_ += "{\n";
    append_offset(depth + 1, s_.end_sites[e].offset);
    indent(depth);
    out_ += "}\n";
  }

  void append_offset(std::size_t depth, Vec3 v) {
    indent(depth);
    out_ += "OFFSET ";
    append_number(out_, v.x);
    out_ += ' ';
    append_number(out_, v.y);
    out_ += ' ';
    append_number(out_, v.z);
    out_ += '\n';
  }

  const BvhSkeleton& s_;
  std::string& out_;
  std::vector<std::vector<std::size_t>> children_, ends_;
  std::vector<std::size_t> first_end_;
};

// --- rotations in double ---------------------------------------------------------------------

// Row-major rotation matrix of a unit quaternion, column-vector convention.
void to_matrix(const DQuat& q, double m[3][3]) {
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  m[0][0] = 1 - 2 * (yy + zz);
  m[0][1] = 2 * (xy - wz);
  m[0][2] = 2 * (xz + wy);
  m[1][0] = 2 * (xy + wz);
  m[1][1] = 1 - 2 * (xx + zz);
  m[1][2] = 2 * (yz - wx);
  m[2][0] = 2 * (xz - wy);
  m[2][1] = 2 * (yz + wx);
  m[2][2] = 1 - 2 * (xx + yy);
}

// +1 when (a, b, c) is a cyclic order of the axes (x y z, y z x, z x y), else -1.
double parity(int a, int b) {
  return (a + 1) % 3 == b ? 1.0 : -1.0;
}

// Angles t with R = R_a(t0) R_b(t1) R_c(t2) (a != b, b != c; c == a is a proper Euler order).
// The axes are permuted to x y z (x y x); an odd permutation reverses every angle. The first
// angle comes from entries that stay well scaled, the last from what the first leaves over, so
// near gimbal lock the split is arbitrary but the product is still exact.
void euler_angles(const double r[3][3], int a, int b, int c, double t[3]) {
  const bool proper = a == c;
  const int p[3] = {a, b, proper ? 3 - a - b : c};
  double m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = r[p[i]][p[j]];
  const double s = parity(p[0], p[1]);
  if (!proper) {  // R = Rx(t0) Ry(t1) Rz(t2)
    t[0] = std::atan2(-m[1][2], m[2][2]);
    t[1] = std::atan2(m[0][2], std::hypot(m[0][0], m[0][1]));
    const double c0 = std::cos(t[0]), s0 = std::sin(t[0]);
    t[2] = std::atan2(c0 * m[1][0] + s0 * m[2][0], c0 * m[1][1] + s0 * m[2][1]);
  } else {  // R = Rx(t0) Ry(t1) Rx(t2)
    t[0] = std::atan2(m[1][0], -m[2][0]);
    t[1] = std::atan2(std::hypot(m[1][0], m[2][0]), m[0][0]);
    const double c0 = std::cos(t[0]), s0 = std::sin(t[0]);
    t[2] = std::atan2(-(c0 * m[1][2] + s0 * m[2][2]), c0 * m[1][1] + s0 * m[2][1]);
  }
  for (int i = 0; i < 3; ++i) t[i] *= s;
  // Keep a proper Euler order's middle angle in [0, pi] whatever the parity:
  // R_a(t0 + pi) R_b(-t1) R_a(t2 + pi) is the same rotation.
  if (proper && t[1] < 0) {
    t[1] = -t[1];
    t[0] += t[0] > 0 ? -std::numbers::pi : std::numbers::pi;
    t[2] += t[2] > 0 ? -std::numbers::pi : std::numbers::pi;
  }
}

// Angles t with R ~ R_a(t0) R_b(t1) (a != b), exact when R has that form, with t1 over the full
// circle. R_b keeps e_b fixed, so R e_b = R_a(t0) e_b gives t0; R_a(-t0) R e_c = R_b(t1) e_c,
// for c the axis after b, gives t1. For other rotations this is an approximation.
void two_axis_angles(const double r[3][3], int a, int b, double t[2]) {
  const int d = 3 - a - b;
  const double s = parity(a, b);  // e_a x e_b = s e_d
  t[0] = std::atan2(s * r[d][b], r[b][b]);
  const double c0 = std::cos(t[0]), s0 = std::sin(t[0]);
  // u = R e_c, then rotated by -t0 about a; (a, a1, a2) cyclic.
  const int c = (b + 1) % 3, c2 = (b + 2) % 3;
  double u[3] = {r[0][c], r[1][c], r[2][c]};
  const int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
  const double u1 = c0 * u[a1] + s0 * u[a2], u2 = -s0 * u[a1] + c0 * u[a2];
  u[a1] = u1;
  u[a2] = u2;
  t[1] = std::atan2(u[c2], u[c]);
}

// Channel values (degrees) for the rotation channels of one joint, written into `row` at the
// joint's columns. Repeated adjacent axes act as one (the first carries the angle); with three
// or more runs the first three carry the rotation, with fewer the rotation is exact when the
// channels can express it and approximated otherwise.
void rotation_to_channels(Quat qf, const std::vector<BvhChannel>& channels, double* row) {
  int axes[6], cols[6], runs = 0;
  for (std::size_t i = 0; i < channels.size() && i < 6; ++i) {
    if (is_position(channels[i])) continue;
    const int ax = axis_of(channels[i]);
    row[i] = 0;
    if (runs > 0 && axes[runs - 1] == ax) continue;
    axes[runs] = ax;
    cols[runs] = static_cast<int>(i);
    ++runs;
  }
  if (runs == 0) return;
  DQuat q(qf.w, qf.x, qf.y, qf.z);
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(n > 0) || !std::isfinite(n)) return;
  q = DQuat(q.w / n, q.x / n, q.y / n, q.z / n);
  constexpr double kDegPerRad = 180 / std::numbers::pi;
  if (runs == 1) {
    const double s = axes[0] == 0 ? q.x : axes[0] == 1 ? q.y : q.z;
    double angle = 2 * std::atan2(s, q.w);
    if (angle > std::numbers::pi) angle -= 2 * std::numbers::pi;
    if (angle <= -std::numbers::pi) angle += 2 * std::numbers::pi;
    row[cols[0]] = angle * kDegPerRad;
    return;
  }
  double m[3][3];
  to_matrix(q, m);
  if (runs == 2) {
    double t[2];
    two_axis_angles(m, axes[0], axes[1], t);
    row[cols[0]] = t[0] * kDegPerRad;
    row[cols[1]] = t[1] * kDegPerRad;
    return;
  }
  double t[3];
  euler_angles(m, axes[0], axes[1], axes[2], t);
  for (int i = 0; i < 3; ++i) row[cols[i]] = t[i] * kDegPerRad;
}

Diagnostic mismatch(const std::string& detail) {
  Diagnostic d;
  d.severity = Severity::Error;
  d.code = ErrorCode::ClipMismatch;
  d.message = std::string(message_text(ErrorCode::ClipMismatch)) + ": " + detail;
  return d;
}

}  // namespace

BvhReadResult read_bvh(std::string_view text, std::string file) {
  BvhReadResult result;
  // Windows tools (PowerShell's redirection, .NET's Encoding.Unicode) write UTF-16; its text is
  // ASCII BVH all the same, and its lines and columns are those of the UTF-8 copy.
  bool big_endian = false;
  std::string utf8;
  try {
    utf8 = utf16_to_utf8(text, big_endian);
  } catch (const std::bad_alloc&) {
    Diagnostic d;
    d.code = ErrorCode::BvhSyntax;
    d.file = file;
    d.message = std::string(message_text(d.code)) + ": UTF-16 input too large to convert";
    result.diagnostics.push_back(std::move(d));
    return result;
  }
  if (!utf8.empty()) {
    Reader(utf8, file, result).run();
    Diagnostic d;
    d.severity = Severity::Warning;
    d.code = ErrorCode::BvhSyntax;
    d.file = std::move(file);
    d.line = d.column = 1;
    d.message = std::string(message_text(d.code)) + ": the file is UTF-16 (" +
                (big_endian ? "big" : "little") + "-endian); read as the same text in UTF-8";
    result.diagnostics.insert(result.diagnostics.begin(), std::move(d));
    return result;
  }
  Reader(text, std::move(file), result).run();
  return result;
}

BvhReadResult read_bvh_file(const std::string& path) {
  // A regular file only, checked on the opened descriptor (a FIFO would block for ever).
  std::vector<std::uint8_t> bytes;
  std::string why, text;
  if (core::read_regular_file(path, bytes, why) == core::ReadFileStatus::Ok) {
    try {
      text.assign(bytes.begin(), bytes.end());
    } catch (const std::bad_alloc&) {
      why = "out of memory";
    }
  }
  if (!why.empty()) {
    BvhReadResult r;
    Diagnostic d;
    d.code = ErrorCode::FileNotFound;
    d.file = path;
    d.message = std::string(message_text(d.code)) + ": " + why;
    r.diagnostics.push_back(std::move(d));
    return r;
  }
  bytes = {};
  return read_bvh(text, path);
}

std::string write_bvh(const BvhDocument& doc) {
  std::string out;
  const std::size_t nch = doc.skeleton.channel_count();
  out.reserve(doc.skeleton.joints.size() * 96 + doc.values.size() * 10 + 64);
  Writer(doc.skeleton, out).write();
  out += "MOTION\nFrames: ";
  // Only whole frames that the values hold, so the text always reads back.
  const std::size_t frames = nch ? std::min(doc.frame_count, doc.values.size() / nch) : 0;
  append_number(out, frames);
  out += "\nFrame Time: ";
  append_number(out, doc.frame_time);
  out += '\n';
  for (std::size_t f = 0; f < frames; ++f) {
    const double* row = doc.values.data() + f * nch;
    for (std::size_t c = 0; c < nch; ++c) {
      if (c) out += ' ';
      append_number(out, row[c]);
    }
    out += '\n';
  }
  return out;
}

Clip bvh_to_clip(const BvhDocument& doc) {
  Clip clip;
  const auto& joints = doc.skeleton.joints;
  const std::size_t nj = joints.size();
  const std::size_t nch = doc.skeleton.channel_count();
  const std::size_t frames = nch ? std::min(doc.frame_count, doc.values.size() / nch) : 0;
  clip.frame_rate = doc.frame_time > 0 && std::isfinite(doc.frame_time) ? 1.0 / doc.frame_time
                                                                        : 1.0 / kDefaultFrameTime;
  clip.frame_count = nj ? frames : 0;
  if (!nj) return clip;
  bool translates = false;
  for (std::size_t j = 0; j < nj; ++j) {
    clip.joint_names.push_back(joints[j].name);
    clip.joint_parents.push_back(joints[j].parent);
    if (j > 0)
      for (BvhChannel c : joints[j].channels) translates |= is_position(c);
  }
  clip.root_translation.resize(frames);
  clip.rotations.resize(frames * nj);
  if (translates) clip.translations.resize(frames * nj);
  for (std::size_t f = 0; f < frames; ++f) {
    const double* v = doc.values.data() + f * nch;
    Quat* rot = clip.rotations.data() + f * nj;
    for (std::size_t j = 0; j < nj; ++j) {
      const BvhJoint& b = joints[j];
      DQuat q;
      double t[3] = {b.offset.x, b.offset.y, b.offset.z};
      for (BvhChannel c : b.channels) {
        const double x = *v++;
        if (is_position(c))
          t[axis_of(c)] = x;
        else
          q = q * axis_rotation_deg(axis_of(c), x);
      }
      const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
      rot[j] = Quat(static_cast<float>(q.w / n), static_cast<float>(q.x / n),
                    static_cast<float>(q.y / n), static_cast<float>(q.z / n));
      const Vec3 tv{static_cast<float>(t[0]), static_cast<float>(t[1]), static_cast<float>(t[2])};
      if (j == 0) clip.root_translation[f] = tv;
      if (translates) clip.translations[f * nj + j] = tv;
    }
  }
  return clip;
}

bool clip_to_bvh(const Clip& clip, const BvhSkeleton& skeleton, BvhDocument& out,
                 std::vector<Diagnostic>& diagnostics) {
  const std::size_t nj = skeleton.joints.size();
  if (clip.joint_count() != nj) {
    diagnostics.push_back(mismatch("the clip has " + std::to_string(clip.joint_count()) +
                                   " joints, the skeleton " + std::to_string(nj)));
    return false;
  }
  for (std::size_t j = 0; j < nj; ++j) {
    const BvhJoint& b = skeleton.joints[j];
    if (clip.joint_names[j] != b.name ||
        (j < clip.joint_parents.size() && clip.joint_parents[j] != b.parent)) {
      diagnostics.push_back(mismatch("joint " + std::to_string(j) + " is " +
                                     shown(clip.joint_names[j]) + " in the clip, " + shown(b.name) +
                                     " in the skeleton"));
      return false;
    }
  }
  const std::size_t frames = clip.frame_count;
  if (clip.rotations.size() < frames * nj || clip.root_translation.size() < frames ||
      (!clip.translations.empty() && clip.translations.size() < frames * nj)) {
    diagnostics.push_back(
        mismatch("the clip's arrays hold fewer than " + std::to_string(frames) + " frames"));
    return false;
  }
  const std::size_t nch = skeleton.channel_count();
  out.skeleton = skeleton;
  out.frame_time = clip.frame_rate > 0 && std::isfinite(clip.frame_rate) ? 1.0 / clip.frame_rate
                                                                         : kDefaultFrameTime;
  out.frame_count = frames;
  out.values.assign(frames * nch, 0.0);
  for (std::size_t f = 0; f < frames; ++f) {
    double* row = out.values.data() + f * nch;
    for (std::size_t j = 0; j < nj; ++j) {
      const BvhJoint& b = skeleton.joints[j];
      const Vec3 t = j == 0                      ? clip.root_translation[f]
                     : clip.translations.empty() ? b.offset
                                                 : clip.translations[f * nj + j];
      for (std::size_t c = 0; c < b.channels.size(); ++c)
        if (is_position(b.channels[c])) {
          const int ax = axis_of(b.channels[c]);
          row[c] = ax == 0 ? t.x : ax == 1 ? t.y : t.z;
        }
      rotation_to_channels(clip.rotations[f * nj + j], b.channels, row);
      row += b.channels.size();
    }
  }
  return true;
}

}  // namespace hanim
