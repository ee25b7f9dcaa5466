// JSON output of the commands: nlohmann::ordered_json (keys stay in the order written).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace hanim::cli {

using Json = nlohmann::ordered_json;

// One line of JSON on standard output. Bytes that are not UTF-8 (a Latin-1 file name, a VRML
// string) become U+FFFD instead of failing the dump.
inline std::string json_text(const Json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}
inline void print_json(const Json& j) {
  std::printf("%s\n", json_text(j).c_str());
}

}  // namespace hanim::cli
