// The server's static files (the web player, worlds): which paths may name a file, how it is
// opened inside its root, and the HTTP details of serving it (validators, gzip negotiation).
// Private to hanim::net; server.cpp routes to it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hanim/vrml/resolver.hpp"

namespace hanim::net::detail {

enum class StaticStatus {
  Ok,
  NotFound,  // missing, refused (outside the root, a link out, hidden, a type not served, ...)
  BadPath,   // a control character in the path: 400
  NoRoot,    // the root folder does not exist
};

struct StaticFile {
  std::unique_ptr<vrml::InputStream> stream;  // positioned at the start; owns the descriptor
  std::uint64_t size = 0;                     // the opened file's size (Content-Length)
  std::string_view type;                      // static_file_type of the name asked for
  std::string etag;                           // a strong entity tag, quoted
  std::string last_modified;                  // an IMF-fixdate
  bool gzip = false;                          // the FILE.gz variant was opened
};

// Opens `rel` (the decoded path below the route's prefix; empty or ending in '/' means its
// index.html) inside `root`, preferring rel.gz when `accept_gzip`. Never throws; on anything
// but Ok, `out` holds nothing.
[[nodiscard]] StaticStatus open_static(const std::string& root, std::string rel, bool accept_gzip,
                                       std::uint64_t max_bytes, StaticFile& out);

// Whether an Accept-Encoding value admits gzip (gzip, x-gzip or *, with a q other than 0).
[[nodiscard]] bool accepts_gzip(std::string_view accept_encoding);
// Whether an If-None-Match value matches `etag` (weak comparison, or "*").
[[nodiscard]] bool etag_matches(std::string_view if_none_match, std::string_view etag);

}  // namespace hanim::net::detail
