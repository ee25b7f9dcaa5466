// The streaming client (libcurl underneath). A receive-and-decode thread fetches a stream, feeds
// the bytes to a codec::Decoder and puts decoded blocks into a bounded jitter buffer keyed by
// timestamp; playback takes frames from it in presentation order. Given a manifest it picks the
// representation (throughput measured per connection burst and per window, decode cost) and
// switches at block boundaries with a new request that starts with a fresh definition; the
// choice can also be forced, from the start (ClientOptions::representation) or while it runs
// (StreamClient::set_representation). Lost connections are retried with back-off from the last
// received timestamp. Every buffer is bounded whatever the server sends. No exceptions escape;
// thread-safe unless noted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hanim/codec/format.hpp"
#include "hanim/net/manifest.hpp"
#include "hanim/stream/pose.hpp"

namespace hanim::net {

struct ClientOptions {
  // A manifest (".../manifest.json": adaptive) or one representation's URL (http:// only).
  std::string url;
  double max_recv_bits_per_s = 0;  // CURLOPT_MAX_RECV_SPEED_LARGE, bits/s (0: none)
  double lead_s = 4;               // asked of the server (?lead=): how far ahead it may send
  std::size_t buffer_blocks = 32;  // jitter buffer capacity; the receiver waits when full
  std::size_t max_block_values = 1u << 20;  // decoder limit per block (floats)
  int connect_timeout_ms = 2000;
  int max_reconnects = 30;  // consecutive failures before giving up
  int backoff_initial_ms = 100, backoff_max_ms = 2000;
  // With a manifest: force this id from the start (no adaptation; start() fails when the
  // manifest has no such representation). Ignored for a representation's URL.
  std::string representation;
  double throughput_margin = 1.25;   // a representation fits when rate x margin <= throughput
  double max_decode_fraction = 0.5;  // ... and decoding takes at most this share of real time
};

// Counters since start(). bytes: HTTP bodies and response headers as received.
struct ClientStats {
  double startup_ms = -1;  // start() to the first decoded block (-1: none yet)
  // Stalls: times playback ran dry after its first frame (next_frame() returned Buffering
  // where a frame was due), and their total length so far.
  std::uint64_t stalls = 0;
  double stall_ms = 0;
  std::uint64_t switches = 0, reconnects = 0, damaged = 0;  // switches: forced ones included
  // With a manifest: the representation forced now (empty: chosen by adaptation), and the one
  // the current request is for (empty before the first request and without a manifest).
  std::string forced, requested;
  std::uint64_t bytes = 0, blocks = 0;
  std::vector<std::string> block_representations;  // per accepted block, in order
  double throughput_bytes_per_s = 0;               // the current estimate
  bool ended = false, failed = false;
  std::string error;  // why it failed
};

// The frames the client plays are stream::Pose (what stream::PoseRecorder collects).
using stream::Pose;

enum class PoseStatus {
  Ok,         // a new frame
  Buffering,  // stall: `out` keeps the last pose (if any); the clock does not advance
  Waiting,    // nothing decoded yet (startup)
  Ended,      // the stream is over (or failed: see stats().failed)
};

class StreamClient {
 public:
  explicit StreamClient(ClientOptions options);
  ~StreamClient();  // stops
  StreamClient(const StreamClient&) = delete;
  StreamClient& operator=(const StreamClient&) = delete;

  // Fetches the manifest (when the URL names one) and starts the receive thread. False with
  // `error` set when the manifest cannot be fetched or parsed, or the URL is not http://.
  bool start(std::string& error);
  void stop();

  // The next frame in timestamp order (playback at the caller's pace: call once per frame
  // period). Frames are never returned out of order or twice; a frame missing from the buffer
  // when its turn comes is waited for (Buffering, counted as a stall) unless a later block is
  // already there, in which case the gap is skipped.
  PoseStatus next_frame(Pose& out);
  // Forces representation `id` of the manifest (adaptation stops), or with "" returns to the
  // automatic choice; safe from any thread once start() has returned true. The change takes
  // effect at the next block boundary: the response being received is ended (a block partly
  // received is dropped) and a new request for the new choice starts with its channel
  // definition, from the frame after the last block received. Nothing changes once the whole
  // stream has been received (stats().ended). False with `error` set, and the choice as it was,
  // when the URL was not a manifest, start() has not succeeded, or the manifest has no `id`.
  bool set_representation(const std::string& id, std::string& error);
  // Waits up to timeout_ms for the first decoded block. False on timeout or failure.
  bool wait_started(int timeout_ms);

  ClientStats stats() const;
  // The manifest in use (empty representations when the URL was a representation).
  Manifest manifest() const;
  // Frame rate of the stream (0 before the first definition).
  double frame_rate() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Picks the representation for a throughput estimate (bytes/s; <= 0 unknown: the cheapest):
// the lowest max_error_mm (unknown errors rank after known ones, then by higher rate) among
// those with bytes_per_s x margin <= throughput and decode fraction <= max_decode (a negative
// decode fraction means not measured); the cheapest when none fits. Index into reps.
std::size_t choose_representation(const std::vector<Representation>& reps, double throughput,
                                  double margin, const std::vector<double>& decode_fraction,
                                  double max_decode);

// Fetches a small resource (manifest, skeleton) with libcurl: at most max_bytes. False with
// `error` on any failure or a non-2xx status.
bool http_get(const std::string& url, std::string& body, std::string& error,
              std::size_t max_bytes = 1u << 20, int timeout_ms = 5000);

}  // namespace hanim::net
