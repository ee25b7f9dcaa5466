// The streaming client over libcurl: hanim::stream's ClientCore (stream/client_core.hpp: the
// jitter buffer, the choice of representation, reconnects, the stream's budget, the stats) fed by
// a libcurl transport on a receive-and-decode thread. It fetches the manifest (when the URL names
// one), then the stream; decoded blocks go into the core's bounded jitter buffer keyed by
// timestamp and playback takes frames from it in presentation order. The representation is
// picked by throughput and decode cost and switched at block boundaries with a new request that
// starts with a fresh definition; the choice can also be forced, from the start
// (ClientOptions::representation) or while it runs (StreamClient::set_representation). Lost
// connections are retried with back-off from the last received timestamp, within a bounded
// number of attempts. Every buffer, and the timeline a stream may make a player hold, is bounded
// whatever the server sends (ClientOptions). No exception escapes (an allocation failure is
// stats().failed, "out of memory ..."); thread-safe unless noted.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hanim/codec/format.hpp"
#include "hanim/net/manifest.hpp"
#include "hanim/stream/client_core.hpp"
#include "hanim/stream/pose.hpp"

namespace hanim::net {

// The client's logic and its vocabulary are hanim::stream's (shared with the web player).
using stream::choose_representation;
using stream::ClientErrorCode;
using stream::ClientStats;
using stream::code_name;
using stream::kMaxFrameRate;
using stream::kMaxListedBlocks;
using stream::kMinFrameRate;
using stream::message_text;
using stream::PoseStatus;

// The logic's options (stream::ClientOptions: url, buffers, reconnects, budget, adaptation)
// and the libcurl transport's. url: http:// only.
struct ClientOptions : stream::ClientOptions {
  // A modelled slow link: CURLOPT_MAX_RECV_SPEED_LARGE and 256-byte slices through a token
  // bucket, bits/s (0: none).
  double max_recv_bits_per_s = 0;
  int connect_timeout_ms = 2000;
};

// The frames the client plays are stream::Pose (what stream::PoseRecorder collects).
using stream::Pose;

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

// Fetches a small resource (manifest, skeleton) with libcurl: at most max_bytes. False with
// `error` on any failure or a non-2xx status (a redirect is not followed: its status and
// Location are the error); `*code` (when given) is its code, None on success.
[[nodiscard]] bool http_get(const std::string& url, std::string& body, std::string& error,
                            std::size_t max_bytes = 1u << 20, int timeout_ms = 5000,
                            ClientErrorCode* code = nullptr);

}  // namespace hanim::net
