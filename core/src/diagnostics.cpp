#include "hanim/core/diagnostics.hpp"

namespace hanim::core {

std::string_view severity_name(Severity severity) {
  return severity == Severity::Error ? "error" : "warning";
}

std::string format_location(const Location& at) {
  std::string out(at.file);
  if (at.line) {
    if (!out.empty()) out += ':';
    out += std::to_string(at.line);
    if (at.column) out += ':' + std::to_string(at.column);
  }
  return out;
}

std::string format(Severity severity, const Location& at, std::string_view message) {
  std::string out = format_location(at);
  if (!out.empty()) out += ": ";
  out += severity_name(severity);
  out += ": ";
  out += message;
  return out;
}

}  // namespace hanim::core
