// The HTTP/1.1 stream server (cpp-httplib underneath; see docs/ARCHITECTURE.md for why):
//
//   GET /streams                        JSON list of the served streams
//   GET /streams/NAME/manifest.json     the stream's manifest (manifest.hpp)
//   GET /streams/NAME/skeleton.bvh      the source skeleton, one rest frame (for writing BVH)
//   GET /streams/NAME/REP[?t=S&lead=L]  one representation as a continuous chunked response: the
//                                       channel definition, then data packets paced to real
//                                       time, starting with the block that holds second S, sent
//                                       L seconds ahead (default lead_blocks blocks; <= max_lead_s)
//
// Only names added to the server are served (no file system behind the URLs). Each connection
// holds one worker thread; at most max_connections are served at once, a short backlog waits,
// and the rest get 503 from an overflow thread. Slow readers are dropped after write_timeout_s
// without a byte accepted; they never hold up another connection.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "hanim/net/catalog.hpp"

namespace hanim::net {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  int port = 0;                       // 0: any free port (start() returns it)
  std::size_t max_connections = 256;  // worker threads
  std::size_t backlog = 64;           // accepted connections waiting for a worker
  std::uint32_t lead_blocks = 2;      // default send-ahead for stored streams, in blocks
  double max_lead_s = 10;             // the most a client may ask for with ?lead=
  int read_timeout_s = 5;             // for the request line and headers
  int write_timeout_s = 10;           // a client that accepts nothing this long is dropped
};

// What the server made of one request: httplib's own reading of the request line (the method
// and the percent-decoded path without query, which the routes match) and the status answered.
struct RequestRecord {
  std::string method, path;
  int status = 0;
};

struct ServerStats {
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
  bool add(StoredStream stream);
  bool add(std::shared_ptr<LiveStream> stream);

  // Binds and serves on an owned thread. The bound port, or -1 with `error` set.
  int start(std::string& error);
  // Ends every response and joins the threads. Idempotent.
  void stop();
  ServerStats stats() const;

  // Answers one request given as the raw bytes a connection would deliver (request line,
  // headers, body), without a socket, and returns the response bytes as they would be sent, cut
  // after `max_response_bytes`. Streams are sent unpaced (every block at once). Runs the same
  // parsing, routing and handlers as a connection; for fuzzing and tests. Not while started.
  // `routed`, when given, receives the request as the server parsed and routed it (left
  // default-constructed when no request line was complete).
  std::string respond(std::string_view request, std::size_t max_response_bytes,
                      RequestRecord* routed = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hanim::net
