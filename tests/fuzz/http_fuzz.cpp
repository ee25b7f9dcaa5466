// libFuzzer target: the stream server's request handling (cpp-httplib's request parsing, then
// our routing, name checks, query parsing and stream responses) on any bytes a client could
// send, through StreamServer::respond (no socket; streams unpaced). The server serves one stored
// stream, tests/data/codec/golden_v1_paper30.hms, as "walk". Invariants beyond "no crash": every
// answer starts with an HTTP/1.1 status line of a status the server uses, and nothing but the
// stream's own URLs is answered 200 (no path escapes the catalogue).
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "hanim/net/server.hpp"

namespace {

hanim::net::StreamServer* make_server() {
  auto* server = new hanim::net::StreamServer();
  hanim::net::StoredStream s;
  std::string error;
  if (!hanim::net::load_stored_stream(HANIM_FUZZ_DATA_DIR "/codec/golden_v1_paper30.hms", {}, 0, s,
                                      error))
    std::abort();  // the harness itself is broken
  s.name = "walk";
  if (!server->add(std::move(s))) std::abort();
  return server;
}

// The request line's path, percent-decoded (as the server decodes it) and without its query and
// fragment, must be one of the URLs the server serves.
bool served(std::string_view request) {
  // The request line is split at runs of spaces and tabs, as httplib splits it: the target is
  // the second piece.
  std::string_view line = request.substr(0, request.find_first_of("\r\n"));
  std::string_view target;
  for (int piece = 0; piece < 2 && !line.empty(); ++piece) {
    line.remove_prefix(std::min(line.find_first_not_of(" \t"), line.size()));
    target = line.substr(0, line.find_first_of(" \t"));
    line.remove_prefix(target.size());
  }
  // httplib splits the target at '?' skipping empty pieces: "?/streams" has the path "/streams".
  target.remove_prefix(std::min(target.find_first_not_of('?'), target.size()));
  target = target.substr(0, target.find_first_of("?#"));
  std::string path;
  for (std::size_t i = 0; i < target.size(); ++i) {
    if (target[i] == '%' && i + 2 < target.size() &&
        std::isxdigit(static_cast<unsigned char>(target[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(target[i + 2]))) {
      path += char(std::stoi(std::string(target.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      path += target[i];
    }
  }
  return path == "/streams" || path == "/streams/walk/manifest.json" || path == "/streams/walk/hms";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hanim::net::StreamServer* server = make_server();
  const std::string out =
      server->respond(std::string_view(reinterpret_cast<const char*>(data), size), 1u << 16);
  if (out.empty()) return 0;  // no complete request line: nothing is answered
  if (out.size() < 12 || out.compare(0, 9, "HTTP/1.1 ") != 0) __builtin_trap();
  const std::string status = out.substr(9, 3);
  static const std::string_view known[] = {"200", "400", "404", "405", "413", "414", "416", "431",
                                           "500", "501", "503", "505", "100", "204", "206"};
  bool ok = false;
  for (std::string_view k : known) ok = ok || status == k;
  if (!ok) __builtin_trap();
  if (status == "200" && !served(std::string_view(reinterpret_cast<const char*>(data), size)))
    __builtin_trap();  // something other than the stream's own URLs was answered
  return 0;
}
