// The HTTP/1.1 stream server (Boost.Beast's request parser on Boost.Asio; see
// docs/ARCHITECTURE.md for why):
//
//   GET /streams                        JSON list of the served streams
//   GET /streams/NAME/manifest.json     the stream's manifest (manifest.hpp)
//   GET /streams/NAME/skeleton.bvh      the source skeleton, one rest frame (for writing BVH)
//   GET /streams/NAME/REP[?t=S&lead=L]  one representation as a continuous chunked response: the
//                                       channel definition, then data packets paced to real
//                                       time, starting with the block that holds second S, sent
//                                       L seconds ahead (default lead_blocks blocks; <= max_lead_s)
//   GET /streams/NAME/REP/definition   the representation's channel definition packet
//   GET /streams/NAME/REP/blocks/SEQ   block SEQ alone (one data packet; SEQ counts from the
//                                       stream's first block, 0), immutable, for caches; a live
//                                       block up to max_block_ahead past the edge is waited for
//                                       (docs/FORMAT.md "Streaming over HTTP", docs/ERRORS.md)
//   GET /worlds/PATH                    a file under world_root (a world and what it references)
//   GET /player/PATH, GET /PATH         a file under web_root (the web player); `/`, `/player`
//                                       and `/player/` are its index.html
//
// The stream routes take precedence: `/streams` and everything under `/streams/` is never a
// file, and `/worlds/` is never the web root's. Streams are only names added to the server.
// Files (web_root, world_root; each route off when its root is empty) are served by
// static_file_type's table only: a GET or HEAD of a regular file inside the root, opened through
// hanim::vrml::FileResolver (resolved, checked inside the root, walked from it with O_NOFOLLOW),
// at most max_file_bytes, with no path segment empty or starting with '.' (no "..", no hidden
// files), no control character (400) and no backslash; anything else is 404 "not found" (a
// missing web_root: 404 saying the player is not built and how to build it, not naming the
// folder). A file is sent with Content-Length, an ETag (size and mtime), Last-Modified and
// Cache-Control: no-cache (the names carry no hash, so a client revalidates, and If-None-Match
// gets 304); when the client accepts gzip and FILE.gz exists beside it, FILE.gz is sent with
// Content-Encoding: gzip (`hanim pack --web` writes them). No ranges.
//
// Event-driven: a few threads run every connection (no thread per connection); a paced stream
// waits on a timer. Every request is bounded in bytes and time as it arrives (the limits below, and
// the table in docs/ERRORS.md): a request head over max_head_bytes or max_headers is answered 431
// and the connection closed, without buffering more than the limit; a head not complete
// read_timeout_s after its first byte, and a connection idle idle_timeout_s between requests, are
// closed; a method other than GET/HEAD is answered at once (411 without Content-Length, else 405;
// 413 for a body over max_body_bytes) and closed, its body never waited for. Over max_connections,
// the longest-idle keep-alive connection is closed for the newcomer (failing that, one that has
// sent nothing for a second since it connected); when there is none, and over max_per_address from
// one address, the newcomer gets 503 with Retry-After at once, its request unread. Slow readers
// are dropped after write_timeout_s without a write completing; they never hold up another
// connection. A live response waits for its stream's next block on one watch per live
// representation, which polls the stream every live_poll_ms and wakes its readers; so does a
// block request ahead of the live edge (at most max_block_waiters at once, each up to
// block_wait_ms). Blocks and definitions are sent with an ETag and Cache-Control: public,
// max-age=31536000, immutable; every refusal on a block route with Cache-Control: no-store.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hanim/net/catalog.hpp"

namespace hanim::net {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  int port = 0;                         // 0: any free port (start() returns it)
  std::size_t max_connections = 10000;  // open at once; also bounded by RLIMIT_NOFILE - 64
  std::size_t max_per_address = 64;     // open at once from one client address
  std::size_t backlog = 4096;           // the listen() backlog (the kernel may cap it: somaxconn)
  std::size_t threads = 0;              // threads running connections; 0: min(cores, 4)
  std::uint32_t lead_blocks = 2;        // default send-ahead for stored streams, in blocks
  double max_lead_s = 10;               // the most a client may ask for with ?lead=
  int read_timeout_s = 5;               // the whole request head, from its first byte, in seconds
  int idle_timeout_s = 5;             // waiting for a request's first byte (keep-alive), in seconds
  int write_timeout_s = 10;           // one write not completed this long: the client is dropped
  std::size_t max_head_bytes = 8192;  // request line + headers, bytes (431 over it)
  std::size_t max_headers = 64;       // header fields per request (431 over it)
  std::size_t max_body_bytes = 4096;  // a request body (GET only: never needed; 413 over it)
  std::size_t max_requests_per_connection = 100;  // then the connection is closed
  // Block routes (/streams/NAME/REP/blocks/SEQ): a live block at most this many ahead of the
  // live edge is waited for (beyond: 404); at most max_block_waiters requests wait at once
  // (over: 503); a wait ends after block_wait_ms (503 then).
  std::uint32_t max_block_ahead = 3;
  std::size_t max_block_waiters = 4096;
  int block_wait_ms = 10000;
  int live_poll_ms = 5;    // how often a live representation is looked at for new blocks, ms
  std::string web_root;    // the web player's files at / and /player/; empty: not served
  std::string world_root;  // files at /worlds/; empty: not served
  std::uint64_t max_file_bytes = std::uint64_t{256} << 20;  // a larger file is 404
};

// The Content-Type a file named `name` is served with (by its extension, case-insensitive), or
// empty when files of that name are not served: .html/.htm "text/html; charset=utf-8", .js/.mjs
// "text/javascript", .wasm "application/wasm", .json "application/json", .css
// "text/css; charset=utf-8", .png, .jpg/.jpeg, .gif, .svg "image/svg+xml", .wrl "model/vrml",
// .wrz and .gz "application/gzip" (sent as stored, not as a Content-Encoding: the player
// gunzips worlds itself), .bvh "text/plain; charset=utf-8", .hms and .data
// "application/octet-stream".
[[nodiscard]] std::string_view static_file_type(std::string_view name);

// What the server made of one request: the parser's reading of the request line (the method
// and the percent-decoded path without query, which the routes match) and the status answered.
struct RequestRecord {
  std::string method, path;
  int status = 0;
};

struct ServerStats {
  // requests: request heads read; rejected: connections answered 503 (over a connection cap).
  std::uint64_t requests = 0, streams_started = 0, rejected = 0, bytes_sent = 0;
  std::uint64_t active_streams = 0;
};

class StreamServer {
 public:
  explicit StreamServer(ServerOptions options = {});
  ~StreamServer();  // stops
  StreamServer(const StreamServer&) = delete;
  StreamServer& operator=(const StreamServer&) = delete;

  // Adds a stream before start() (its name must be safe_name() and new: false otherwise).
  [[nodiscard]] bool add(StoredStream stream);
  [[nodiscard]] bool add(std::shared_ptr<LiveStream> stream);

  // Binds and serves on owned threads. The bound port, or -1 with `error` set.
  [[nodiscard]] int start(std::string& error);
  // Ends every response, closes every connection and joins the threads. Idempotent.
  void stop();
  [[nodiscard]] ServerStats stats() const;

  // Answers one request given as the raw bytes a connection would deliver (request line,
  // headers, body), without a socket, and returns the response bytes as they would be sent, cut
  // after `max_response_bytes`. The bytes are fed as a connection receives them, through the same
  // request reader, limits, routing and handlers. Streams are sent unpaced (every block at once;
  // a live stream what it holds now) and the clock is never read. Input that ends before a
  // complete request is answered 400 (nothing when it is empty). For fuzzing and tests. Not
  // while started. `routed`, when given, receives the request as the server parsed and routed
  // it (left default-constructed when no request line was complete).
  [[nodiscard]] std::string respond(std::string_view request, std::size_t max_response_bytes,
                                    RequestRecord* routed = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hanim::net
