// The diagnostics machinery every library shares, written once: Severity, a table of codes with
// their stable names and fixed texts, a location and its "file:line:col: severity: message"
// form. Each library keeps its own closed ErrorCode enum and its table (hanim/vrml/diagnostics.hpp,
// hanim/hanim/diagnostics.hpp, hanim/codec/errors.hpp); nothing here allocates except format().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hanim::core {

enum class Severity : std::uint8_t { Warning, Error };

// "warning" or "error".
[[nodiscard]] std::string_view severity_name(Severity severity);

// Where a diagnostic points. A view: the file name is owned by the caller.
struct Location {
  std::string_view file;     // "" when the input came from memory unnamed
  std::uint32_t line = 0;    // 1-based; 0 when there is no position
  std::uint32_t column = 0;  // 1-based, in bytes; 0 when not known (never shown without a line)
};

// "file:line:col" with the parts that are not known left out ("file", "file:3", "3:7", "").
[[nodiscard]] std::string format_location(const Location& at);
// "file:line:col: error: message"; without any location "error: message".
[[nodiscard]] std::string format(Severity severity, const Location& at, std::string_view message);

// One row of a library's code table: the code, its stable identifier ("unknown-node-type", used
// in JSON output and tests) and its fixed message text ("unknown node type").
template <class Code>
struct CodeText {
  Code code;
  std::string_view name;
  std::string_view text;
};

// A library's table of codes, looked up by code. A code missing from the table (a value cast from
// outside the enum) is "unknown" with the text "unknown diagnostic".
template <class Code, std::size_t N>
class CodeTable {
 public:
  // Takes the rows by value so that a table can be a constexpr variable of the library's .cpp.
  constexpr explicit CodeTable(const CodeText<Code> (&rows)[N]) {
    for (std::size_t i = 0; i < N; ++i) rows_[i] = rows[i];
  }
  [[nodiscard]] constexpr const CodeText<Code>* find(Code code) const {
    for (const auto& r : rows_)
      if (r.code == code) return &r;
    return nullptr;
  }
  [[nodiscard]] constexpr std::string_view name(Code code) const {
    const CodeText<Code>* r = find(code);
    return r ? r->name : "unknown";
  }
  [[nodiscard]] constexpr std::string_view text(Code code) const {
    const CodeText<Code>* r = find(code);
    return r ? r->text : "unknown diagnostic";
  }
  // No code, name or text twice (each library static_asserts this on its table).
  [[nodiscard]] constexpr bool distinct() const {
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = i + 1; j < N; ++j)
        if (rows_[i].code == rows_[j].code || rows_[i].name == rows_[j].name ||
            rows_[i].text == rows_[j].text)
          return false;
    return true;
  }

 private:
  CodeText<Code> rows_[N]{};
};

// One diagnostic of a library whose codes are `Code`.
template <class Code>
struct Diagnostic {
  Severity severity = Severity::Error;
  Code code{};
  std::string file;          // the file read, or "" when the input came from memory unnamed
  std::uint32_t line = 0;    // 1-based; 0 when there is no position (e.g. file not found)
  std::uint32_t column = 0;  // 1-based, in bytes; 0 when not known
  std::string message;       // the code's text, then ": " and the detail when there is one

  [[nodiscard]] Location location() const { return {file, line, column}; }
};

// "file:line:col: warning: message" (position parts left out when 0 / empty).
template <class Code>
[[nodiscard]] std::string format(const Diagnostic<Code>& d) {
  return format(d.severity, d.location(), d.message);
}

template <class Code>
[[nodiscard]] bool has_errors(const std::vector<Diagnostic<Code>>& diagnostics) {
  for (const auto& d : diagnostics)
    if (d.severity == Severity::Error) return true;
  return false;
}

}  // namespace hanim::core
