// The streaming client (libcurl underneath). A receive-and-decode thread fetches a stream, feeds
// the bytes to a codec::Decoder and puts decoded blocks into a bounded jitter buffer keyed by
// timestamp; playback takes frames from it in presentation order. Given a manifest it picks the
// representation (throughput measured per connection burst and per window, decode cost) and
// switches at block boundaries with a new request that starts with a fresh definition; the
// choice can also be forced, from the start (ClientOptions::representation) or while it runs
// (StreamClient::set_representation). Lost connections are retried with back-off from the last
// received timestamp, within a bounded number of attempts. Every buffer, and the timeline a
// stream may make a player hold, is bounded whatever the server sends (ClientOptions). No
// exception escapes (an allocation failure is stats().failed, "out of memory ..."); thread-safe
// unless noted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/codec/format.hpp"
#include "hanim/net/manifest.hpp"
#include "hanim/stream/pose.hpp"

namespace hanim::net {

// The frame rates a stream may declare: a definition outside [kMinFrameRate, kMaxFrameRate] fps
// is refused (stats().failed) before any of its blocks is played.
inline constexpr double kMinFrameRate = 1, kMaxFrameRate = 1000;

// Why a client call or a stream failed: a closed set, each code with a stable name and a fixed
// text (the table in src/client.cpp; docs/ERRORS.md lists them). Append only; the numeric values
// are stable. The message beside a code (ClientStats::error, start()'s `error`) adds the URL and
// the specifics (status, byte counts, limits).
enum class ClientErrorCode : std::uint16_t {
  None = 0,
  NotHttp,                // the URL is not http://
  NotAManifest,           // a manifest URL whose body does not parse (ManifestErrorCode's text)
  NoRepresentations,      // a manifest without representations
  NoSuchRepresentation,   // a representation id the manifest does not have
  NotStarted,             // set_representation before start() succeeded
  NotAdaptive,            // set_representation on a representation's URL (no manifest)
  ConnectionRefused,      // nothing listens there
  ConnectTimeout,         // no connection within connect_timeout_ms
  CannotConnect,          // another connect failure (the system's text)
  CannotResolve,          // the host name does not resolve
  NoResponse,             // the server closed the connection without a response
  ConnectionCut,          // the connection was cut mid-response
  Transfer,               // another libcurl failure (libcurl's text)
  HttpStatus,             // a status that is not 2xx or 3xx
  Redirect,               // a 3xx (redirects are not followed)
  ResponseTooLarge,       // http_get: a body over max_bytes
  NotAStream,             // bytes, but no valid packet
  EmptyResponse,          // a 2xx with no body
  EndedBeforeFirstBlock,  // the response ended before a whole block
  Silent,                 // accepted the connection, no response in 5 s
  Stalled,                // a response begun, then no byte (or under 1 byte/s) for 5 s
  Trickle,                // bytes, but no complete packet within packet_timeout_ms
  TimelineJump,           // a block beyond max_gap_s or the declared duration
  BadFrameRate,           // a definition's rate outside kMinFrameRate..kMaxFrameRate
  FrameBudget,            // max_stream_s or max_stream_bytes played
  TooManyFailures,        // max_reconnects + 1 failed connections in a row (cause: the last)
  TooManyReconnects,      // max_reconnects_total reconnects in all (cause: the last)
  OutOfMemory,            // an allocation failed
  Internal,               // curl_easy_init failed, no thread could start, or another fault
};

// The code's stable identifier, e.g. "connection-refused" ("unknown" for a value not in the set).
[[nodiscard]] std::string_view code_name(ClientErrorCode code);
// The code's fixed text, e.g. "connection refused".
[[nodiscard]] std::string_view message_text(ClientErrorCode code);

struct ClientOptions {
  // A manifest (".../manifest.json": adaptive) or one representation's URL (http:// only).
  std::string url;
  double max_recv_bits_per_s = 0;        // CURLOPT_MAX_RECV_SPEED_LARGE, bits/s (0: none)
  double lead_s = 4;                     // asked of the server (?lead=): how far ahead it may send
  std::size_t buffer_blocks = 32;        // jitter buffer capacity; the receiver waits when full
  std::size_t buffer_bytes = 64u << 20;  // ... or when its decoded values reach this
  std::size_t max_block_values = 1u << 20;  // decoder limit per block (floats)
  int connect_timeout_ms = 2000;
  // Reconnects. A connection that ends in an error (refused, cut, stalled, a trickle, a 5xx) is
  // a failure; one that brought a new block resets the count of failures before it, one that
  // brought only blocks already received (or damage) does not. After max_reconnects + 1
  // failures in a row, or max_reconnects_total reconnects in all, the client gives up
  // (stats().failed). Before each reconnect it waits a back-off that doubles from
  // backoff_initial_ms up to backoff_max_ms, each wait drawn uniformly from [b/2, b] (jitter),
  // and at least a 503's Retry-After (up to the max). With the defaults the waits before giving
  // up total at most 0.1 + 0.2 + 0.4 + 0.8 + 1.6 + 2 + 2 + 2 = 9.1 s (9 connections).
  int max_reconnects = 8;
  int max_reconnects_total = 200;
  int backoff_initial_ms = 100, backoff_max_ms = 2000;
  // A connection with no complete packet for this long is a trickle: given up (and retried).
  // (Under 1 byte/s for 5 s is a stall, given up sooner.)
  int packet_timeout_ms = 10000;
  // What one stream may make a player hold. Playback ends (stats().failed, "frame budget
  // reached") once the timeline played (frames, and the gaps skipped) reaches max_stream_s of
  // motion or its decoded values max_stream_bytes (what a recorder of every frame would hold):
  // stream::RecorderLimits has the same defaults. A block that starts more than max_gap_s after
  // the newest block received, or after the manifest's declared duration, is damaged: counted,
  // dropped, and the stream fails (its timeline cannot be trusted), before anything is
  // allocated for it.
  double max_stream_s = 6 * 3600;
  std::size_t max_stream_bytes = std::size_t{1} << 30;
  double max_gap_s = 60;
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
  // Per accepted block, in order (the first kMaxListedBlocks).
  std::vector<std::string> block_representations;
  double throughput_bytes_per_s = 0;  // the current estimate
  bool ended = false, failed = false;
  // Why it failed: one line, specific (docs/ERRORS.md "Servers and clients that misbehave"),
  // and its code; for TooManyFailures / TooManyReconnects, `cause` is the last connection's.
  std::string error;
  ClientErrorCode error_code = ClientErrorCode::None, cause = ClientErrorCode::None;
  std::string damage;  // the last damaged packet: the decoder's code name, or the client's why
};
inline constexpr std::size_t kMaxListedBlocks = 1u << 16;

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
  // `error` set when the manifest cannot be fetched or parsed, or the URL is not http://, and
  // `*code` (when given) to its code (None on success).
  [[nodiscard]] bool start(std::string& error, ClientErrorCode* code = nullptr);
  void stop();

  // The next frame in timestamp order (playback at the caller's pace: call once per frame
  // period). Frames are never returned out of order or twice; a frame missing from the buffer
  // when its turn comes is waited for (Buffering, counted as a stall) unless a later block is
  // already there, in which case the gap is skipped. Ended, with stats().failed, once the
  // stream's budget (max_stream_s, max_stream_bytes) is reached.
  [[nodiscard]] PoseStatus next_frame(Pose& out);
  // Forces representation `id` of the manifest (adaptation stops), or with "" returns to the
  // automatic choice; safe from any thread once start() has returned true. The change takes
  // effect at the next block boundary: the response being received is ended (a block partly
  // received is dropped) and a new request for the new choice starts with its channel
  // definition, from the frame after the last block received. Nothing changes once the whole
  // stream has been received (stats().ended). False with `error` set, and the choice as it was,
  // when the URL was not a manifest, start() has not succeeded, or the manifest has no `id`.
  // `*code` as start()'s.
  [[nodiscard]] bool set_representation(const std::string& id, std::string& error,
                                        ClientErrorCode* code = nullptr);
  // Waits up to timeout_ms for the first decoded block. False on timeout or failure.
  [[nodiscard]] bool wait_started(int timeout_ms);

  [[nodiscard]] ClientStats stats() const;
  // The manifest in use (empty representations when the URL was a representation).
  [[nodiscard]] Manifest manifest() const;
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
[[nodiscard]] std::size_t choose_representation(const std::vector<Representation>& reps,
                                                double throughput, double margin,
                                                const std::vector<double>& decode_fraction,
                                                double max_decode);

// Fetches a small resource (manifest, skeleton) with libcurl: at most max_bytes. False with
// `error` on any failure or a non-2xx status (a redirect is not followed: its status and
// Location are the error); `*code` (when given) is its code, None on success.
[[nodiscard]] bool http_get(const std::string& url, std::string& body, std::string& error,
                            std::size_t max_bytes = 1u << 20, int timeout_ms = 5000,
                            ClientErrorCode* code = nullptr);

}  // namespace hanim::net
