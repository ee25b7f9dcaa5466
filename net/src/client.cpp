#include "hanim/net/client.hpp"

#include <curl/curl.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <new>
#include <random>
#include <system_error>
#include <thread>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/errors.hpp"
#include "hanim/core/diagnostics.hpp"

namespace hanim::net {

namespace {

using Code = ClientErrorCode;

constexpr core::CodeText<Code> kClientRows[] = {
    {Code::NotHttp, "not-http", "only http:// URLs are supported"},
    {Code::NotAManifest, "not-a-manifest", "the manifest does not parse"},
    {Code::NoRepresentations, "no-representations", "the manifest has no representations"},
    {Code::NoSuchRepresentation, "no-such-representation", "no such representation"},
    {Code::NotStarted, "not-started", "the client has not started"},
    {Code::NotAdaptive, "not-adaptive", "not a manifest: one representation only"},
    {Code::ConnectionRefused, "connection-refused", "connection refused"},
    {Code::ConnectTimeout, "connect-timeout", "no connection within the connect timeout"},
    {Code::CannotConnect, "cannot-connect", "cannot connect"},
    {Code::CannotResolve, "cannot-resolve", "cannot resolve the host name"},
    {Code::NoResponse, "no-response", "the server closed the connection without a response"},
    {Code::ConnectionCut, "connection-cut", "the connection was cut"},
    {Code::Transfer, "transfer", "the transfer failed"},
    {Code::HttpStatus, "http-status", "the server answered with an error status"},
    {Code::Redirect, "redirect", "a redirect (redirects are not followed)"},
    {Code::ResponseTooLarge, "response-too-large", "response over the size limit"},
    {Code::NotAStream, "not-a-stream", "not a hanim stream"},
    {Code::EmptyResponse, "empty-response", "the server's response is empty"},
    {Code::EndedBeforeFirstBlock, "ended-before-first-block",
     "the stream ended before its first block"},
    {Code::Silent, "silent", "the server accepted the connection but sent no response"},
    {Code::Stalled, "stalled", "the response stalled"},
    {Code::Trickle, "trickle", "no complete packet within the packet timeout"},
    {Code::TimelineJump, "timeline-jump", "a block beyond the stream's timeline"},
    {Code::BadFrameRate, "bad-frame-rate", "the stream's frame rate is out of range"},
    {Code::FrameBudget, "frame-budget", "the stream's frame budget is reached"},
    {Code::TooManyFailures, "too-many-failures", "too many failed connections in a row"},
    {Code::TooManyReconnects, "too-many-reconnects", "too many reconnects in all"},
    {Code::OutOfMemory, "out-of-memory", "out of memory"},
    {Code::Internal, "internal", "internal error"},
};
constexpr core::CodeTable kClientCodes(kClientRows);
static_assert(kClientCodes.distinct(), "a code, name or text twice in the client table");

// A failure: its code and its one-line message (the code's detail).
struct Why {
  Code code = Code::None;
  std::string text;
};

void set_code(Code* out, Code code) {
  if (out) *out = code;
}

using Clock = std::chrono::steady_clock;

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

void global_init() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

struct GetState {
  std::string* body;
  std::size_t max;
  bool overflow = false;
};

std::size_t get_write(char* p, std::size_t, std::size_t n, void* user) {
  auto* s = static_cast<GetState*>(user);
  if (s->body->size() + n > s->max) {
    s->overflow = true;
    return 0;
  }
  s->body->append(p, n);
  return n;
}

// Representations ranked best first: known errors ascending, unknown ones after, ties by rate.
bool better(const Representation& a, const Representation& b) {
  const bool ka = a.max_error_mm >= 0, kb = b.max_error_mm >= 0;
  if (ka != kb) return ka;
  if (ka && a.max_error_mm != b.max_error_mm) return a.max_error_mm < b.max_error_mm;
  return a.bytes_per_s > b.bytes_per_s;
}

std::string format_s(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}

// Why a transfer failed at the connection level, as one specific phrase (the caller adds the
// stall and trickle cases it alone can tell apart). Call before curl_easy_cleanup.
Why transfer_error(CURL* h, CURLcode rc, int connect_timeout_ms) {
  long os_errno = 0;
  curl_easy_getinfo(h, CURLINFO_OS_ERRNO, &os_errno);
  curl_off_t connect_us = 0;
  curl_easy_getinfo(h, CURLINFO_CONNECT_TIME_T, &connect_us);
  const Why timeout{Code::ConnectTimeout, "connect timeout: no connection in " +
                                              std::to_string(connect_timeout_ms) + " ms"};
  switch (rc) {
    case CURLE_COULDNT_CONNECT:
      if (os_errno == ECONNREFUSED) return {Code::ConnectionRefused, "connection refused"};
      if (os_errno == ETIMEDOUT || os_errno == 0) return timeout;
      return {Code::CannotConnect, std::string("cannot connect: ") + std::strerror(int(os_errno))};
    case CURLE_OPERATION_TIMEDOUT:
      if (connect_us == 0) return timeout;
      break;
    case CURLE_COULDNT_RESOLVE_HOST:
      return {Code::CannotResolve, "cannot resolve the host name"};
    case CURLE_GOT_NOTHING:
      return {Code::NoResponse, "the server closed the connection without a response"};
    case CURLE_PARTIAL_FILE:
    case CURLE_RECV_ERROR:
      return {Code::ConnectionCut,
              std::string("the connection was cut (") + curl_easy_strerror(rc) + ")"};
    default:
      break;
  }
  return {Code::Transfer, curl_easy_strerror(rc)};
}

// "HTTP 302: redirected to X (redirects are not followed)" for a 3xx, else "HTTP 404".
Why status_error(CURL* h, long status) {
  Why e{Code::HttpStatus, "HTTP " + std::to_string(status)};
  if (status >= 300 && status < 400) {
    char* location = nullptr;
    curl_easy_getinfo(h, CURLINFO_REDIRECT_URL, &location);
    e.code = Code::Redirect;
    e.text += location ? std::string(": redirected to ") + location : std::string(": a redirect");
    e.text += " (redirects are not followed)";
  }
  return e;
}

}  // namespace

std::string_view code_name(ClientErrorCode code) {
  return kClientCodes.name(code);
}

std::string_view message_text(ClientErrorCode code) {
  return kClientCodes.text(code);
}

bool http_get(const std::string& url, std::string& body, std::string& error, std::size_t max_bytes,
              int timeout_ms, ClientErrorCode* code) {
  set_code(code, Code::None);
  try {
    global_init();
    CURL* h = curl_easy_init();
    if (!h) {
      error = "curl_easy_init failed";
      set_code(code, Code::Internal);
      return false;
    }
    body.clear();
    GetState st{&body, max_bytes};
    curl_easy_setopt(h, CURLOPT_URL, url.c_str());
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, long(timeout_ms));
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, long(std::min(timeout_ms, 2000)));
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, get_write);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &st);
    curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http");
    const CURLcode rc = curl_easy_perform(h);
    long status = 0;
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
    const Why failed = rc == CURLE_OK ? Why{} : transfer_error(h, rc, std::min(timeout_ms, 2000));
    const Why bad_status = status_error(h, status);
    curl_easy_cleanup(h);
    if (st.overflow) {
      error = url + ": response over " + std::to_string(max_bytes) + " bytes";
      set_code(code, Code::ResponseTooLarge);
      return false;
    }
    if (rc != CURLE_OK) {
      error = url + ": " + failed.text;
      set_code(code, failed.code);
      return false;
    }
    if (status < 200 || status > 299) {
      error = url + ": " + bad_status.text;
      set_code(code, bad_status.code);
      return false;
    }
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";  // short: no allocation
    set_code(code, Code::OutOfMemory);
    return false;
  }
}

std::size_t choose_representation(const std::vector<Representation>& reps, double throughput,
                                  double margin, const std::vector<double>& decode_fraction,
                                  double max_decode) {
  std::size_t cheapest = 0, best = reps.size();
  for (std::size_t i = 0; i < reps.size(); ++i) {
    if (reps[i].bytes_per_s < reps[cheapest].bytes_per_s) cheapest = i;
    const bool fits = throughput > 0 && reps[i].bytes_per_s * margin <= throughput;
    const double cost = i < decode_fraction.size() ? decode_fraction[i] : -1;
    if (!fits || cost > max_decode) continue;
    if (best == reps.size() || better(reps[i], reps[best])) best = i;
  }
  return best == reps.size() ? cheapest : best;
}

struct StreamClient::Impl {
  struct Buffered {
    std::uint64_t first = 0, count = 0;
    std::shared_ptr<const codec::StreamDefinition> def;
    std::size_t vpf = 0;
    std::vector<float> values;
    std::string rep;
  };
  // One HTTP response being received.
  struct Conn {
    Impl* self = nullptr;
    codec::Decoder decoder;
    std::shared_ptr<const codec::StreamDefinition> def;
    std::size_t rep = 0;
    Clock::time_point start;
    bool have_t0 = false;
    std::uint64_t t0 = 0;  // first block's timestamp
    double lead_s = 0;
    std::uint64_t bytes = 0;
    // What the response brought: valid packets (definitions and blocks), blocks new to the
    // stream, blocks already received, damaged packets (and the last one's code).
    std::uint64_t packets = 0, new_blocks = 0, repeats = 0, damaged = 0;
    codec::ErrorCode last_damage = codec::ErrorCode::Ok;
    Clock::time_point last_packet;  // the last complete packet (or the start): the trickle clock
    bool got_header = false;
    double retry_after_s = 0;  // a Retry-After header's seconds (0: none)
    std::string why;           // why this connection was given up, when the client did (a trickle)
    std::string fatal;         // why the stream cannot go on (no reconnect): set by the callbacks
    Code why_code = Code::None, fatal_code = Code::None;  // their codes
    // The burst: what the server sends at once (lead) measures the link.
    bool burst_done = false;
    Clock::time_point first_cb, last_cb;
    std::uint64_t first_cb_bytes = 0, callbacks = 0;
    int switch_to = -1;
  };

  ClientOptions options;
  Manifest manifest;
  bool adaptive = false;
  std::string base;  // URL prefix the representations' urls are relative to
  std::vector<Representation> reps;
  double declared_s = 0;  // the manifest's duration of a stored stream (0: none declared)

  mutable std::mutex mu;
  std::condition_variable cv;
  std::deque<Buffered> buffer;
  std::size_t buffered_bytes = 0;  // decoded values in `buffer`
  std::uint64_t received_end = 0;  // frame after the newest block received
  bool have_received = false;
  std::uint64_t cursor = 0;
  bool playing = false, in_stall = false, have_last = false;
  Clock::time_point stall_start;
  Pose last;
  ClientStats stats;
  double fps = 0;
  // The timeline played so far (frames and skipped gaps), in seconds and in decoded bytes: what
  // the stream budget (max_stream_s, max_stream_bytes) bounds.
  double played_s = 0, played_bytes = 0;
  // Playback is over now, whatever is buffered: the budget was reached, memory ran out, or the
  // server sent what no honest stream holds.
  bool cut_short = false;

  std::vector<double> decode_fraction;  // per rep, EWMA; -1 unmeasured
  std::vector<Clock::time_point> banned_until;
  std::vector<double> ban_s;
  Clock::time_point last_switch;
  std::deque<std::pair<Clock::time_point, std::uint64_t>> window;  // (time, total bytes)
  std::uint64_t total_bytes = 0;

  // The representation forced now (index into reps; -1: adaptation). Written by start() and
  // set_representation(), read by the receive thread at every slice, progress callback and block.
  std::atomic<int> forced{-1};
  bool running = false;  // start() succeeded

  Clock::time_point started;
  double link_free_s = 0;  // the modelled link is busy until then (seconds since started)
  std::thread thread;
  std::atomic<bool> stop{false};

  // The first failure wins: later ones are consequences. Caller holds mu. Never throws: under
  // memory exhaustion the message may be shortened to "out of memory".
  void fail_locked(Code code, const std::string& why, Code cause = Code::None) noexcept {
    if (stats.failed) return;
    stats.failed = true;
    stats.error_code = code;
    stats.cause = cause;
    try {
      stats.error = why;
    } catch (...) {
      stats.error.clear();
      stats.error.append("out of memory");  // fits the small-string buffer: no allocation
    }
  }
  void fail(Code code, const std::string& why, Code cause = Code::None) noexcept {
    std::lock_guard<std::mutex> lock(mu);
    fail_locked(code, why, cause);
  }

  static std::size_t on_write(char* p, std::size_t, std::size_t n, void* user);
  std::size_t write(Conn& c, const char* p, std::size_t n);
  static std::size_t on_header(char* p, std::size_t, std::size_t n, void* user) {
    auto* c = static_cast<Conn*>(user);
    c->got_header = true;
    // Retry-After (seconds) of a 503: the back-off waits at least that long (up to its max).
    constexpr char kRetry[] = "retry-after:";
    if (n > sizeof kRetry) {
      bool match = true;
      for (std::size_t i = 0; i + 1 < sizeof kRetry && match; ++i)
        match = std::tolower(static_cast<unsigned char>(p[i])) == kRetry[i];
      if (match) {
        double v = 0;
        for (std::size_t i = sizeof kRetry - 1; i < n && v < 1e6; ++i)
          if (p[i] >= '0' && p[i] <= '9')
            v = v * 10 + (p[i] - '0');
          else if (p[i] != ' ')
            break;
        c->retry_after_s = v;
      }
    }
    std::lock_guard<std::mutex> lock(c->self->mu);
    c->self->stats.bytes += n;
    return n;
  }
  static int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
    Conn& c = *static_cast<Conn*>(user);
    // Also while no bytes come (an idle live stream, a stalled link): a forced switch need not
    // wait for the next block to arrive.
    if (c.self->stop || c.self->forced_elsewhere(c)) return 1;
    return c.self->trickled(c) ? 1 : 0;
  }
  // A stalled connection (a response begun, then no byte for 5 s) or a trickle (bytes, but no
  // complete packet within packet_timeout_ms): sets c.why. Receive thread only.
  bool trickled(Conn& c) noexcept {
    const Clock::time_point now = Clock::now();
    try {
      if (c.got_header && now - (c.callbacks ? c.last_cb : c.start) >= std::chrono::seconds(5)) {
        c.why_code = Code::Stalled;
        c.why =
            "stalled: no byte for 5 s (" + std::to_string(c.bytes) + " bytes on this connection)";
        return true;
      }
      const auto limit = std::chrono::milliseconds(options.packet_timeout_ms);
      if (options.packet_timeout_ms <= 0 || now - c.last_packet < limit) return false;
      c.why_code = Code::Trickle;
      c.why = "trickle: no complete packet in " + format_s(options.packet_timeout_ms / 1000.0) +
              " s (" + std::to_string(c.bytes) + " bytes on this connection)";
    } catch (...) {
      c.why.clear();
    }
    return true;
  }
  // A forced choice other than this connection's representation: marks the switch (run() then
  // reconnects from the last block received). Receive thread only.
  bool forced_elsewhere(Conn& c) {
    const int f = forced.load();
    if (f < 0 || std::size_t(f) == c.rep) return false;
    c.switch_to = f;
    return true;
  }
  bool accept_block(Conn& c, const codec::DecodedBlock& b, double decode_s);
  int find(const std::string& id) const {
    for (std::size_t i = 0; i < reps.size(); ++i)
      if (reps[i].id == id) return int(i);
    return -1;
  }
  void adapt(Conn& c, Clock::time_point now);
  void run();
  void run_connections();
  std::string rep_url(std::size_t rep, bool resume) const;
  PoseStatus next_frame(Pose& out);
};

std::string StreamClient::Impl::rep_url(std::size_t rep, bool resume) const {
  std::string url = adaptive ? base + reps[rep].url : options.url;
  char q[96];
  std::snprintf(q, sizeof q, "%clead=%.3f", url.find('?') == std::string::npos ? '?' : '&',
                options.lead_s);
  url += q;
  if (resume && fps > 0) {
    std::snprintf(q, sizeof q, "&t=%.6f", double(received_end) / fps);
    url += q;
  }
  return url;
}

std::size_t StreamClient::Impl::on_write(char* p, std::size_t, std::size_t n, void* user) {
  Conn& c = *static_cast<Conn*>(user);
  // No exception may cross libcurl (C): an allocation failure ends the stream with its reason.
  try {
    return c.self->write(c, p, n);
  } catch (const std::bad_alloc&) {
    c.fatal_code = Code::OutOfMemory;
    c.fatal.clear();
    c.fatal.append("out of memory");  // no allocation (small-string buffer)
  } catch (...) {
    c.fatal_code = Code::Internal;
    c.fatal.clear();
    c.fatal.append("internal error");
  }
  return 0;
}

std::size_t StreamClient::Impl::write(Conn& c, const char* p, std::size_t n) {
  Impl& d = *this;
  // libcurl's own limiter (CURLOPT_MAX_RECV_SPEED_LARGE, set too) averages over seconds and reads
  // whatever the socket holds in one go, so a burst of a few kilobytes passes unthrottled. To
  // model a slow link the bytes are also handed on in 256-byte slices through a token bucket of
  // one slice: the decoder sees them at the link's pace, and TCP holds the server back.
  constexpr std::size_t kSlice = 256;
  const double limit = d.options.max_recv_bits_per_s / 8;
  for (std::size_t at = 0; at < n; at += kSlice) {
    const std::size_t len = std::min(kSlice, n - at);
    if (d.forced_elsewhere(c)) return 0;  // ends this response; the rest is fetched again
    if (limit > 0) {
      const double ready = d.link_free_s;
      for (;;) {
        const double wait = ready - seconds(Clock::now() - d.started);
        if (wait <= 0 || d.stop) break;
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.05)));
      }
      d.link_free_s = std::max(ready, seconds(Clock::now() - d.started)) + len / limit;
    }
    if (d.stop) return 0;
    const Clock::time_point now = Clock::now();
    {
      std::lock_guard<std::mutex> lock(d.mu);
      d.stats.bytes += len;
      d.total_bytes += len;
      d.window.emplace_back(now, d.total_bytes);
      while (d.window.size() > 2 && now - d.window.front().first > std::chrono::seconds(3))
        d.window.pop_front();
    }
    if (c.callbacks++ == 0) {
      c.first_cb = now;
      c.first_cb_bytes = len;
    }
    c.last_cb = now;
    c.bytes += len;
    c.decoder.push(std::span(reinterpret_cast<const std::uint8_t*>(p + at), len));
    for (;;) {
      const Clock::time_point t = Clock::now();
      const codec::DecodeEvent e = c.decoder.next();
      if (e == codec::DecodeEvent::NeedInput) break;
      if (e == codec::DecodeEvent::Definition) {
        const codec::StreamDefinition& def = *c.decoder.definition();
        const double rate = def.rate.fps();
        if (!(rate >= kMinFrameRate && rate <= kMaxFrameRate)) {
          // 1/4294967295 fps would make a player wait 136 years for its next frame.
          c.fatal_code = Code::BadFrameRate;
          c.fatal = "frame rate " + std::to_string(def.rate.numerator) + "/" +
                    std::to_string(def.rate.denominator) + " (" + format_s(rate) +
                    " fps) outside " + format_s(kMinFrameRate) + "-" + format_s(kMaxFrameRate) +
                    " fps: the stream's definition is refused";
          return 0;
        }
        c.def = std::make_shared<const codec::StreamDefinition>(def);
        ++c.packets;
        c.last_packet = Clock::now();
      } else if (e == codec::DecodeEvent::Block) {
        ++c.packets;
        if (!d.accept_block(c, c.decoder.block(), seconds(Clock::now() - t))) return 0;
        c.last_packet = c.last_cb = Clock::now();  // after any wait for room in the buffer
        if (c.switch_to >= 0) return 0;  // ends this response; run() reconnects at the boundary
      } else if (codec::severity(c.decoder.error().code) == codec::Severity::Error) {
        const codec::StreamError& err = c.decoder.error();
        ++c.damaged;
        c.last_damage = err.code;
        std::lock_guard<std::mutex> lock(d.mu);
        ++d.stats.damaged;
        d.stats.damage = std::string(codec::code_name(err.code)) + " at byte " +
                         std::to_string(err.offset) + " of the response";
      }
      if (d.stop) return 0;
    }
    if (d.trickled(c)) return 0;
  }
  return n;
}

bool StreamClient::Impl::accept_block(Conn& c, const codec::DecodedBlock& b, double decode_s) {
  if (!c.def || b.frame_count == 0) return true;
  const double rate = c.def->rate.fps();
  const double block_s = c.def->frames_per_block / rate;
  {
    double& f = decode_fraction[c.rep];
    const double x = decode_s / block_s;
    f = f < 0 ? x : 0.8 * f + 0.2 * x;
  }
  if (!c.have_t0) c.have_t0 = true, c.t0 = b.first_frame;
  std::unique_lock<std::mutex> lock(mu);
  fps = rate;
  const std::uint64_t end = b.first_frame + b.frame_count;
  if (have_received && end <= received_end) {
    ++c.repeats;  // a repeat after a resume: not progress
    return true;
  }
  // A block far beyond the stream's timeline is damage, not a reason to hold (or record) all
  // the frames up to it. The decoder now expects frames after it, so the rest of this response
  // is lost too, and a server that sends it cannot be trusted with the timeline: the stream
  // fails (what was received before still plays).
  const double margin = options.max_gap_s * rate;
  std::string beyond;
  if (have_received && double(b.first_frame) > double(received_end) + margin) {
    beyond = "block at frame " + std::to_string(b.first_frame) + " is " +
             std::to_string(b.first_frame - received_end) +
             " frames past the newest block (more than max_gap_s = " + format_s(options.max_gap_s) +
             " s)";
  } else if (declared_s > 0 && double(b.first_frame) > (declared_s + options.max_gap_s) * rate) {
    beyond = "block at frame " + std::to_string(b.first_frame) + " starts past the declared " +
             format_s(declared_s) + " s (+ max_gap_s = " + format_s(options.max_gap_s) + " s)";
  }
  if (!beyond.empty()) {
    ++c.damaged;
    ++stats.damaged;
    stats.damage = beyond;
    c.fatal_code = Code::TimelineJump;
    c.fatal = beyond + ": the stream's timeline cannot be trusted";
    return false;
  }
  // The jitter buffer is bounded in blocks and bytes: wait for playback (TCP then holds the
  // server back).
  const std::size_t bytes = b.values.size() * sizeof(float);
  while ((buffer.size() >= options.buffer_blocks ||
          (!buffer.empty() && buffered_bytes + bytes > options.buffer_bytes)) &&
         !stop)
    cv.wait_for(lock, std::chrono::milliseconds(50));
  if (stop) return false;
  Buffered x;
  x.first = b.first_frame;
  x.count = b.frame_count;
  x.def = c.def;
  x.vpf = b.values_per_frame;
  x.values = b.values;
  x.rep = adaptive ? reps[c.rep].id : std::string("stream");
  // Keep the deque in timestamp order (blocks arrive in order except after a switch overlap).
  auto at = std::upper_bound(buffer.begin(), buffer.end(), x.first,
                             [](std::uint64_t f, const Buffered& y) { return f < y.first; });
  if (stats.block_representations.size() < kMaxListedBlocks)
    stats.block_representations.push_back(x.rep);
  buffer.insert(at, std::move(x));
  buffered_bytes += bytes;
  ++stats.blocks;
  ++c.new_blocks;
  received_end = std::max(received_end, end);
  have_received = true;
  if (stats.startup_ms < 0) stats.startup_ms = seconds(Clock::now() - started) * 1000;
  cv.notify_all();
  lock.unlock();
  adapt(c, Clock::now());
  return true;
}

void StreamClient::Impl::adapt(Conn& c, Clock::time_point now) {
  if (!c.def) return;
  const double rate = c.def->rate.fps();
  const double block_s = c.def->frames_per_block / rate;
  const double media_s = double(received_end - c.t0) / rate;
  std::lock_guard<std::mutex> lock(mu);
  // The burst ends with the block that reaches the lead: its arrival spread measures the link
  // (the first read is what the kernel had already buffered, so it is left out when the burst
  // spans several reads).
  if (!c.burst_done && media_s + 1e-9 >= c.lead_s) {
    c.burst_done = true;
    const double span = seconds(c.last_cb - c.first_cb);
    double est;
    if (c.callbacks >= 3 && span >= 0.05)
      est = double(c.bytes - c.first_cb_bytes) / span;
    else
      est = double(c.bytes) / std::max(span, 0.005);  // arrived at once: a lower bound
    stats.throughput_bytes_per_s = est;
  }
  // Late: the block came a whole block after the server's schedule, so the link is the limit;
  // the bytes of the last two seconds are its capacity.
  const double scheduled = double(received_end - c.t0) / rate - c.lead_s;
  const double late = seconds(now - c.start) - scheduled;
  if (c.burst_done && late > block_s && window.size() >= 2) {
    const auto& [t0, b0] = window.front();
    const double span = seconds(now - t0);
    if (span >= 1) stats.throughput_bytes_per_s = double(total_bytes - b0) / span;
  }
  if (!adaptive || forced_elsewhere(c) || forced >= 0 || reps.size() < 2 || !c.burst_done) return;
  // Candidates: not banned.
  std::vector<Representation> allowed;
  std::vector<double> cost;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < reps.size(); ++i) {
    if (i != c.rep && now < banned_until[i]) continue;
    allowed.push_back(reps[i]);
    cost.push_back(decode_fraction[i]);
    index.push_back(i);
  }
  const std::size_t pick =
      index[choose_representation(allowed, stats.throughput_bytes_per_s, options.throughput_margin,
                                  cost, options.max_decode_fraction)];
  if (pick == c.rep) return;
  const bool up = better(reps[pick], reps[c.rep]);
  if (up && now - last_switch < std::chrono::seconds(2)) return;  // hysteresis: settle first
  if (!up) {
    // Down: the current one did not fit. Ban it, longer each time, so a steady link settles.
    ban_s[c.rep] = ban_s[c.rep] > 0 ? std::min(ban_s[c.rep] * 2, 120.0) : 10;
    banned_until[c.rep] = now + std::chrono::milliseconds(std::int64_t(ban_s[c.rep] * 1000));
  }
  c.switch_to = int(pick);
}

void StreamClient::Impl::run() {
  // The receive thread's boundary: nothing escapes it (std::terminate otherwise).
  try {
    run_connections();
  } catch (const std::bad_alloc&) {
    fail(Code::OutOfMemory, "out of memory");
  } catch (...) {
    fail(Code::Internal, "internal error in the receive thread");
  }
  std::lock_guard<std::mutex> lock(mu);
  stats.ended = true;
  cv.notify_all();
}

void StreamClient::Impl::run_connections() {
  std::size_t rep = 0;
  if (adaptive) rep = choose_representation(reps, 0, options.throughput_margin, {}, 1);  // cheapest
  int failures = 0, backoff_ms = std::max(1, options.backoff_initial_ms);
  std::minstd_rand jitter(
      std::uint32_t(Clock::now().time_since_epoch().count() ^ std::uintptr_t(this)));
  struct CurlDeleter {
    void operator()(CURL* h) const { curl_easy_cleanup(h); }
  };
  while (!stop) {
    // The newest forced choice: over the one that ended the last response (keys pressed twice),
    // and after a lost connection.
    if (const int f = forced; f >= 0) rep = std::size_t(f);
    auto c = std::make_unique<Conn>();
    c->self = this;
    c->rep = rep;
    c->decoder = codec::Decoder(codec::Limits{1u << 20, std::uint32_t(options.max_block_values)});
    c->lead_s = options.lead_s;
    c->start = c->last_packet = Clock::now();
    std::unique_ptr<CURL, CurlDeleter> handle(curl_easy_init());
    CURL* h = handle.get();
    if (!h) {
      fail(Code::Internal, "curl_easy_init failed");
      break;
    }
    bool resume = false;
    {
      std::lock_guard<std::mutex> lock(mu);
      resume = have_received;
    }
    const std::string url = rep_url(rep, resume);
    if (adaptive) {
      std::lock_guard<std::mutex> lock(mu);
      stats.requested = reps[rep].id;
    }
    curl_easy_setopt(h, CURLOPT_URL, url.c_str());
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http");
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, long(options.connect_timeout_ms));
    // A connection that delivers under 1 byte/s for 5 s is dead (stored and live streams send
    // a block at least every block period); one that delivers bytes but no whole packet within
    // packet_timeout_ms is a trickle (trickled()).
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_LIMIT, 1L);
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_TIME, 5L);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_write);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, c.get());
    curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(h, CURLOPT_HEADERDATA, c.get());
    curl_easy_setopt(h, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(h, CURLOPT_XFERINFOFUNCTION, on_progress);
    curl_easy_setopt(h, CURLOPT_XFERINFODATA, c.get());
    curl_easy_setopt(h, CURLOPT_FAILONERROR, 1L);
    if (options.max_recv_bits_per_s > 0) {
      curl_easy_setopt(h, CURLOPT_MAX_RECV_SPEED_LARGE,
                       curl_off_t(std::max(1.0, options.max_recv_bits_per_s / 8)));
    }
    const CURLcode rc = curl_easy_perform(h);
    long status = 0;
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
    if (stop) break;
    if (!c->fatal.empty()) {
      // The server sent what no honest stream holds (a timeline jump, a frame rate out of
      // range): nothing more of it is played, the blocks buffered from it included, so the
      // player ends with the error at once instead of playing on to it.
      std::lock_guard<std::mutex> lock(mu);
      fail_locked(c->fatal_code, url + ": " + c->fatal);
      cut_short = true;
      cv.notify_all();
      break;
    }
    if (c->switch_to >= 0) {
      std::lock_guard<std::mutex> lock(mu);
      rep = std::size_t(c->switch_to);
      ++stats.switches;
      last_switch = Clock::now();
      failures = 0;
      backoff_ms = std::max(1, options.backoff_initial_ms);
      continue;
    }
    if (rc == CURLE_OK) {
      // The server ended the response: a packet cut short at its end, or a run of bytes that
      // never became one, is damage too (the decoder reports a run when it ends).
      c->decoder.finish();
      for (codec::DecodeEvent e; (e = c->decoder.next()) != codec::DecodeEvent::NeedInput;) {
        if (e != codec::DecodeEvent::Error ||
            codec::severity(c->decoder.error().code) != codec::Severity::Error)
          continue;
        const codec::StreamError& err = c->decoder.error();
        ++c->damaged;
        c->last_damage = err.code;
        std::lock_guard<std::mutex> lock(mu);
        ++stats.damaged;
        stats.damage = std::string(codec::code_name(err.code)) + " at byte " +
                       std::to_string(err.offset) + " of the response";
      }
    }
    bool received = false;
    {
      std::lock_guard<std::mutex> lock(mu);
      received = have_received;
    }
    // What went wrong, specifically; None when the server ended the stream.
    Why why;
    bool permanent = false;  // an answer that asking again will not change
    if (rc == CURLE_OK && status >= 300 && status < 400) {
      why = status_error(h, status);
      permanent = true;
    } else if (rc == CURLE_OK) {
      if (c->packets == 0 && c->bytes > 0) {
        why = {Code::NotAStream, "not a hanim stream: " + std::to_string(c->bytes) +
                                     " bytes with no valid packet (the decoder: " +
                                     std::string(codec::code_name(c->last_damage)) + ")"};
        permanent = true;
      } else if (!received) {
        why = c->bytes == 0
                  ? Why{Code::EmptyResponse, "the server's response is empty"}
                  : Why{Code::EndedBeforeFirstBlock, "the stream ended before its first block (" +
                                                         std::to_string(c->bytes) + " bytes)"};
        permanent = true;
      }
    } else if (rc == CURLE_HTTP_RETURNED_ERROR) {
      why = status_error(h, status);
      permanent = status < 500;
    } else if (c->why_code != Code::None) {
      // A trickle or a stall the client saw (its text lost only if memory ran out).
      why = {c->why_code, c->why.empty() ? std::string(message_text(c->why_code)) : c->why};
    } else if (rc == CURLE_OPERATION_TIMEDOUT && !c->got_header &&
               transfer_error(h, rc, options.connect_timeout_ms).code != Code::ConnectTimeout) {
      why = {Code::Silent, "the server accepted the connection but sent no response in 5 s"};
    } else if (rc == CURLE_OPERATION_TIMEDOUT && c->got_header) {
      why = {Code::Stalled, "stalled: under 1 byte/s for 5 s (" + std::to_string(c->bytes) +
                                " bytes on this connection)"};
    } else {
      why = transfer_error(h, rc, options.connect_timeout_ms);
    }
    handle.reset();
    if (why.code == Code::None) break;  // the server ended the stream
    if (permanent) {
      fail(why.code, url + ": " + why.text);
      break;
    }
    // A connection that brought a new block resets the count of failures before it; one that
    // brought only blocks already received (a server that re-sends and hangs up) or damage
    // does not.
    if (c->new_blocks > 0) {
      failures = 0;
      backoff_ms = std::max(1, options.backoff_initial_ms);
    } else if (c->repeats > 0) {
      why.text += " (it brought only blocks already received)";
    } else if (c->damaged > 0) {
      why.text += " (it brought only damaged packets)";
    }
    std::uint64_t reconnects = 0;
    {
      std::lock_guard<std::mutex> lock(mu);
      reconnects = stats.reconnects;
    }
    if (++failures > options.max_reconnects) {
      fail(Code::TooManyFailures,
           url + ": gave up after " + std::to_string(failures) +
               " failed connections in a row (max_reconnects = " +
               std::to_string(options.max_reconnects) + "); the last: " + why.text,
           why.code);
      break;
    }
    if (reconnects >= std::uint64_t(std::max(0, options.max_reconnects_total))) {
      fail(Code::TooManyReconnects,
           url + ": gave up after " + std::to_string(reconnects) +
               " reconnects in all (max_reconnects_total); the last: " + why.text,
           why.code);
      break;
    }
    // Exponential back-off with jitter (uniform in [b/2, b]), at least a Retry-After.
    const int cap = std::max(1, options.backoff_max_ms);
    int wait_ms = backoff_ms / 2 + int(jitter() % std::uint32_t(backoff_ms / 2 + 1));
    wait_ms = std::max(wait_ms, int(std::min(c->retry_after_s * 1000, double(cap))));
    {
      std::unique_lock<std::mutex> lock(mu);
      ++stats.reconnects;
      cv.wait_for(lock, std::chrono::milliseconds(wait_ms), [&] { return bool(stop); });
    }
    backoff_ms = std::min(backoff_ms * 2, cap);
  }
}

StreamClient::StreamClient(ClientOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->options.buffer_blocks = std::max<std::size_t>(impl_->options.buffer_blocks, 2);
}

StreamClient::~StreamClient() {
  stop();
}

bool StreamClient::start(std::string& error, ClientErrorCode* code) {
  set_code(code, Code::None);
  try {
    global_init();
    Impl& d = *impl_;
    const std::string& url = d.options.url;
    if (url.rfind("http://", 0) != 0) {
      error = "only http:// URLs are supported";
      set_code(code, Code::NotHttp);
      return false;
    }
    d.started = Clock::now();
    const std::string path = url.substr(0, url.find('?'));
    if (path.size() >= 13 && path.compare(path.size() - 13, 13, "manifest.json") == 0) {
      std::string body;
      if (!http_get(url, body, error, 1u << 20, 5000, code)) return false;
      ManifestError why;
      auto m = parse_manifest(body, why);
      if (!m) {
        error = url + ": not a manifest: " + why.message;
        set_code(code, Code::NotAManifest);
        return false;
      }
      if (m->representations.empty()) {
        error = url + ": the manifest has no representations";
        set_code(code, Code::NoRepresentations);
        return false;
      }
      d.manifest = *m;
      d.reps = m->representations;
      d.adaptive = true;
      d.base = path.substr(0, path.rfind('/') + 1);
      if (!m->live && m->duration_s > 0 && std::isfinite(m->duration_s))
        d.declared_s = m->duration_s;
      if (!d.options.representation.empty()) {
        const int i = d.find(d.options.representation);
        if (i < 0) {
          error = url + ": no representation '" + d.options.representation + "' in the manifest";
          set_code(code, Code::NoSuchRepresentation);
          return false;
        }
        d.forced = i;
      }
    }
    const std::size_t n = std::max<std::size_t>(1, d.reps.size());
    d.decode_fraction.assign(n, -1);
    d.banned_until.assign(n, Clock::time_point{});
    d.ban_s.assign(n, 0);
    d.thread = std::thread([&d] { d.run(); });
    d.running = true;
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    set_code(code, Code::OutOfMemory);
    return false;
  } catch (const std::system_error&) {
    error = "cannot start the receive thread";
    set_code(code, Code::Internal);
    return false;
  }
}

bool StreamClient::set_representation(const std::string& id, std::string& error,
                                      ClientErrorCode* code) {
  set_code(code, Code::None);
  try {
    Impl& d = *impl_;
    if (!d.running || !d.adaptive) {
      error = d.running ? "not a manifest: one representation only" : "not started";
      set_code(code, d.running ? Code::NotAdaptive : Code::NotStarted);
      return false;
    }
    const int i = id.empty() ? -1 : d.find(id);
    if (!id.empty() && i < 0) {
      error = "no representation '" + id + "' in the manifest";
      set_code(code, Code::NoSuchRepresentation);
      return false;
    }
    d.forced = i;
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    set_code(code, Code::OutOfMemory);
    return false;
  }
}

void StreamClient::stop() {
  Impl& d = *impl_;
  d.stop = true;
  d.cv.notify_all();
  if (d.thread.joinable()) d.thread.join();
}

bool StreamClient::wait_started(int timeout_ms) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mu);
  return d.cv.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    return d.have_received || d.stats.ended;
  }) && d.have_received;
}

PoseStatus StreamClient::next_frame(Pose& out) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mu);
  try {
    return d.next_frame(out);
  } catch (const std::bad_alloc&) {
    d.fail_locked(Code::OutOfMemory, "out of memory");
    d.cut_short = true;  // plays nothing more
    d.stop = true;
    d.cv.notify_all();
    return PoseStatus::Ended;
  }
}

// next_frame() with mu held.
PoseStatus StreamClient::Impl::next_frame(Pose& out) {
  Impl& d = *this;
  if (d.cut_short) return PoseStatus::Ended;
  if (d.buffer.empty() && !d.playing)
    return d.stats.ended ? PoseStatus::Ended : PoseStatus::Waiting;
  if (!d.playing) {
    d.playing = true;
    d.cursor = d.buffer.front().first;
  }
  // Blocks already played are dropped (frees room for the receiver).
  while (!d.buffer.empty() && d.buffer.front().first + d.buffer.front().count <= d.cursor) {
    d.buffered_bytes -= d.buffer.front().values.size() * sizeof(float);
    d.buffer.pop_front(), d.cv.notify_all();
  }
  const Impl::Buffered* hit = nullptr;
  for (const Impl::Buffered& b : d.buffer)
    if (b.first <= d.cursor && d.cursor < b.first + b.count) hit = &b;
  std::uint64_t skipped = 0;
  if (!hit && !d.buffer.empty() && d.buffer.front().first > d.cursor) {
    // A lost block: skip the gap rather than wait for it (the gap counts in the budget: a
    // recorder holds the frame before it over the gap).
    skipped = d.buffer.front().first - d.cursor;
    hit = &d.buffer.front();
  }
  if (!hit) {
    if (d.stats.ended) return PoseStatus::Ended;
    if (!d.in_stall) {
      d.in_stall = true;
      ++d.stats.stalls;
      d.stall_start = Clock::now();
    }
    if (d.have_last) out = d.last;
    return PoseStatus::Buffering;
  }
  // The stream's budget: the timeline played, gaps included, in seconds and decoded bytes.
  const double rate = hit->def ? hit->def->rate.fps() : 0;
  const double frame_s = rate > 0 ? 1 / rate : 0;
  const double frame_bytes = double(hit->vpf * sizeof(float));
  const double next_s = d.played_s + double(skipped + 1) * frame_s;
  const double next_bytes = d.played_bytes + double(skipped + 1) * frame_bytes;
  if (next_s > d.options.max_stream_s + 1e-9 || next_bytes > double(d.options.max_stream_bytes)) {
    const bool by_time = next_s > d.options.max_stream_s + 1e-9;
    d.fail_locked(Code::FrameBudget,
                  "frame budget reached: " +
                      (by_time ? format_s(d.options.max_stream_s) + " s of motion (max_stream_s)"
                               : std::to_string(d.options.max_stream_bytes) +
                                     " bytes of decoded frames (max_stream_bytes)") +
                      " played");
    d.cut_short = true;
    d.stop = true;  // the receive thread ends too
    d.cv.notify_all();
    return PoseStatus::Ended;
  }
  d.played_s = next_s;
  d.played_bytes = next_bytes;
  d.cursor += skipped;
  if (d.in_stall) {
    d.in_stall = false;
    d.stats.stall_ms += seconds(Clock::now() - d.stall_start) * 1000;
  }
  const std::size_t f = std::size_t(d.cursor - hit->first);
  d.last.frame = d.cursor;
  d.last.def = hit->def;
  d.last.values.assign(hit->values.begin() + std::ptrdiff_t(f * hit->vpf),
                       hit->values.begin() + std::ptrdiff_t((f + 1) * hit->vpf));
  d.last.representation = hit->rep;
  d.have_last = true;
  ++d.cursor;
  out = d.last;
  return PoseStatus::Ok;
}

ClientStats StreamClient::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  try {
    ClientStats s = impl_->stats;
    const int f = impl_->forced;
    if (f >= 0) s.forced = impl_->reps[std::size_t(f)].id;
    if (impl_->in_stall) s.stall_ms += seconds(Clock::now() - impl_->stall_start) * 1000;
    return s;
  } catch (const std::bad_alloc&) {
    ClientStats s;  // the counters without the strings and the list
    s.failed = true;
    s.error_code = Code::OutOfMemory;
    s.error.append("out of memory");  // no allocation (small-string buffer)
    s.ended = impl_->stats.ended;
    s.blocks = impl_->stats.blocks;
    s.bytes = impl_->stats.bytes;
    s.damaged = impl_->stats.damaged;
    return s;
  }
}

Manifest StreamClient::manifest() const {
  try {
    return impl_->manifest;
  } catch (const std::bad_alloc&) {
    return {};
  }
}

double StreamClient::frame_rate() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->fps;
}

}  // namespace hanim::net
