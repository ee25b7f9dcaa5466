#include "hanim/net/client.hpp"

#include <curl/curl.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <system_error>
#include <thread>

namespace hanim::net {

namespace {

using Code = ClientErrorCode;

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

// The libcurl transport and its receive-and-decode thread around the shared logic. One mutex
// guards the core; the thread takes it per 256-byte slice and per few decoded packets, so
// next_frame() waits at most for one packet's decoding.
struct StreamClient::Impl final : stream::Transport {
  // The decoder steps per pump() between chances for the player to take the lock.
  static constexpr std::size_t kUnits = 16;

  // One HTTP response being received (receive thread only).
  struct Request {
    Impl* self = nullptr;
    std::uint64_t id = 0;
    CURL* h = nullptr;
    bool got_line = false;       // a header line came (the status line included)
    bool head_reported = false;  // on_headers was called
    std::uint64_t head_bytes = 0, bytes = 0;
    double retry_after_s = 0;   // a Retry-After header's seconds (0: none)
    bool stream_ended = false;  // Hanim-Stream-Ended: a block route says the live stream is over
    // Hanim-Epoch: a live response's run (digits; a fixed buffer: nothing may throw in a
    // libcurl callback).
    std::array<char, 32> epoch_digits{};
    std::size_t epoch_size = 0;
  };

  // When the header line `p` (n bytes) is the field `name` (lower case, colon included): the
  // digits that begin its value (after spaces), up to `cap` of them copied to `out`, their
  // count; -1 for another field.
  static int field_digits(const char* p, std::size_t n, std::string_view name, char* out,
                          std::size_t cap) {
    if (n <= name.size()) return -1;
    for (std::size_t i = 0; i < name.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(p[i])) != name[i]) return -1;
    std::size_t i = name.size(), k = 0;
    while (i < n && p[i] == ' ') ++i;
    for (; i < n && k < cap && p[i] >= '0' && p[i] <= '9'; ++i) out[k++] = p[i];
    return int(k);
  }

  ClientOptions options;
  mutable std::mutex mu;
  std::condition_variable cv;
  Clock::time_point epoch = Clock::now();
  std::optional<stream::ClientCore> core;           // guarded by mu
  std::optional<stream::TransportRequest> pending;  // the core's next request (mu)
  std::atomic<bool> stop{false};
  std::thread thread;
  double link_free_s = 0;  // the modelled link is busy until then (receive thread only)

  double now() const { return seconds(Clock::now() - epoch); }

  // The core calls these with mu held.
  void start(const stream::TransportRequest& request) override {
    pending = request;
    cv.notify_all();
  }
  void cancel(std::uint64_t) override {
    // The callbacks see that core->live(id) is false and end the transfer.
    cv.notify_all();
  }

  // The head is complete (or the transfer ended without its end): to the core. Caller holds mu.
  bool report_head_locked(Request& r) {
    long status = 0;
    curl_easy_getinfo(r.h, CURLINFO_RESPONSE_CODE, &status);
    char* location = nullptr;
    curl_easy_getinfo(r.h, CURLINFO_REDIRECT_URL, &location);
    stream::ResponseHead head;
    head.status = int(status);
    head.bytes = r.head_bytes;
    head.retry_after_s = r.retry_after_s;
    head.stream_ended = r.stream_ended;
    head.epoch.assign(r.epoch_digits.data(), r.epoch_size);
    if (location) head.location = location;
    r.head_reported = true;
    core->on_headers(r.id, now(), head);
    cv.notify_all();
    return !stop && core->live(r.id);
  }

  static std::size_t on_header(char* p, std::size_t, std::size_t n, void* user) {
    Request& r = *static_cast<Request*>(user);
    r.got_line = true;
    r.head_bytes += n;
    char digits[32];
    // Retry-After (seconds) of a 503: the back-off waits at least that long (up to its max).
    if (const int k = field_digits(p, n, "retry-after:", digits, 7); k >= 0) {
      double v = 0;
      for (int i = 0; i < k; ++i) v = v * 10 + (digits[i] - '0');
      r.retry_after_s = v;
    }
    if (field_digits(p, n, "hanim-stream-ended:", digits, 0) >= 0) r.stream_ended = true;
    if (const int k =
            field_digits(p, n, "hanim-epoch:", r.epoch_digits.data(), r.epoch_digits.size());
        k >= 0)
      r.epoch_size = std::size_t(k);
    if (!(n == 0 || p[0] == '\r' || p[0] == '\n')) return n;
    long status = 0;
    curl_easy_getinfo(r.h, CURLINFO_RESPONSE_CODE, &status);
    if (status >= 100 && status < 200) return n;  // an interim response: the real head follows
    // A redirect's resolved Location (CURLINFO_REDIRECT_URL) is known once the transfer ends:
    // its head is reported then, and its body dropped.
    if (status >= 300 && status < 400) return n;
    try {
      std::lock_guard<std::mutex> lock(r.self->mu);
      return r.self->report_head_locked(r) ? n : 0;
    } catch (...) {
      return 0;  // no exception may cross libcurl (C)
    }
  }

  static std::size_t on_write(char* p, std::size_t, std::size_t n, void* user) {
    Request& r = *static_cast<Request*>(user);
    // No exception may cross libcurl (C): an allocation failure ends the stream with its reason.
    try {
      return r.self->write(r, p, n);
    } catch (const std::bad_alloc&) {
      std::lock_guard<std::mutex> lock(r.self->mu);
      r.self->core->fail(Code::OutOfMemory, "out of memory");
    } catch (...) {
      std::lock_guard<std::mutex> lock(r.self->mu);
      r.self->core->fail(Code::Internal, "internal error");
    }
    return 0;
  }

  std::size_t write(Request& r, const char* p, std::size_t n) {
    if (!r.head_reported) {
      long status = 0;
      curl_easy_getinfo(r.h, CURLINFO_RESPONSE_CODE, &status);
      if (status >= 300 && status < 400) return n;  // a redirect's body: reported at its end
      std::lock_guard<std::mutex> lock(mu);
      if (!report_head_locked(r)) return 0;
    }
    // libcurl's own limiter (CURLOPT_MAX_RECV_SPEED_LARGE, set too) averages over seconds and
    // reads whatever the socket holds in one go, so a burst of a few kilobytes passes
    // unthrottled. To model a slow link the bytes are also handed on in 256-byte slices through
    // a token bucket of one slice: the decoder sees them at the link's pace, and TCP holds the
    // server back.
    constexpr std::size_t kSlice = 256;
    const double limit = options.max_recv_bits_per_s / 8;
    for (std::size_t at = 0; at < n; at += kSlice) {
      const std::size_t len = std::min(kSlice, n - at);
      if (limit > 0) {
        const double ready = link_free_s;
        for (;;) {
          const double wait = ready - now();
          if (wait <= 0 || stop) break;
          std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait, 0.05)));
        }
        link_free_s = std::max(ready, now()) + len / limit;
      }
      std::unique_lock<std::mutex> lock(mu);
      if (stop || !core->live(r.id)) return 0;  // a switch, a stall, stop: the rest is not wanted
      r.bytes += len;
      core->on_bytes(r.id, now(), std::span(reinterpret_cast<const std::uint8_t*>(p + at), len));
      for (;;) {
        const stream::PumpResult done = core->pump(now(), kUnits);
        cv.notify_all();
        if (stop || !core->live(r.id)) return 0;
        if (done.more) {
          lock.unlock();  // the player's turn
          lock.lock();
        } else if (done.full) {
          // The jitter buffer is full: wait for playback (TCP then holds the server back).
          cv.wait_for(lock, std::chrono::milliseconds(50));
        } else {
          break;
        }
      }
    }
    return n;
  }

  static int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
    Request& r = *static_cast<Request*>(user);
    Impl& d = *r.self;
    if (d.stop) return 1;
    // Also while no bytes come (an idle live stream, a stalled link): the core's stall and
    // trickle clocks, and a forced switch, need not wait for the next byte.
    try {
      std::lock_guard<std::mutex> lock(d.mu);
      d.core->pump(d.now(), 0);
      d.cv.notify_all();
      return d.core->live(r.id) ? 0 : 1;
    } catch (...) {
      return 1;
    }
  }

  struct CurlDeleter {
    void operator()(CURL* h) const { curl_easy_cleanup(h); }
  };
  // One handle for every request (receive thread only): its connection is kept alive between
  // them, so following a stream block by block costs no connection per block.
  std::unique_ptr<CURL, CurlDeleter> easy;

  void perform(const stream::TransportRequest& req) {
    if (easy)
      curl_easy_reset(easy.get());
    else
      easy.reset(curl_easy_init());
    CURL* h = easy.get();
    if (!h) {
      std::lock_guard<std::mutex> lock(mu);
      core->fail(Code::Internal, "curl_easy_init failed");
      return;
    }
    Request r;
    r.self = this;
    r.id = req.id;
    r.h = h;
    curl_easy_setopt(h, CURLOPT_URL, req.url.c_str());
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http");
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, long(options.connect_timeout_ms));
    // A connection that delivers under 1 byte/s for 5 s is dead (stored and live streams send
    // a block at least every block period); one that delivers bytes but no whole packet within
    // packet_timeout_ms is a trickle (the core's clock).
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_LIMIT, 1L);
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_TIME, 5L);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_write);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &r);
    curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, on_header);
    curl_easy_setopt(h, CURLOPT_HEADERDATA, &r);
    curl_easy_setopt(h, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(h, CURLOPT_XFERINFOFUNCTION, on_progress);
    curl_easy_setopt(h, CURLOPT_XFERINFODATA, &r);
    curl_easy_setopt(h, CURLOPT_FAILONERROR, 1L);
    if (options.max_recv_bits_per_s > 0) {
      curl_easy_setopt(h, CURLOPT_MAX_RECV_SPEED_LARGE,
                       curl_off_t(std::max(1.0, options.max_recv_bits_per_s / 8)));
    }
    const CURLcode rc = curl_easy_perform(h);
    std::lock_guard<std::mutex> lock(mu);
    if (stop || !core->live(req.id)) return;  // the core ended it (or stop)
    // A 4xx or 5xx ends the transfer (CURLOPT_FAILONERROR) before the head is complete; a
    // redirect's head waits for the end (its Location).
    long status = 0;
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
    if (!r.head_reported && status > 0 && !report_head_locked(r)) return;
    // What went wrong at the connection, specifically; None when the server ended the response.
    stream::TransportEnd end;
    if (rc == CURLE_OK) {
    } else if (rc == CURLE_OPERATION_TIMEDOUT && !r.got_line &&
               transfer_error(h, rc, options.connect_timeout_ms).code != Code::ConnectTimeout) {
      end = {Code::Silent, "the server accepted the connection but sent no response in 5 s"};
    } else if (rc == CURLE_OPERATION_TIMEDOUT && r.got_line) {
      end = {Code::Stalled, "stalled: under 1 byte/s for 5 s (" + std::to_string(r.bytes) +
                                " bytes on this connection)"};
    } else {
      Why why = transfer_error(h, rc, options.connect_timeout_ms);
      end = {why.code, std::move(why.text)};
    }
    core->on_end(req.id, now(), end);
    cv.notify_all();
  }

  // The receive thread: pumps the core, performs the requests it asks for, and sleeps through
  // its back-offs.
  void run() {
    std::unique_lock<std::mutex> lock(mu, std::defer_lock);
    // The receive thread's boundary: nothing escapes it (std::terminate otherwise).
    try {
      lock.lock();
      while (!stop) {
        const stream::PumpResult done = core->pump(now(), kUnits);
        cv.notify_all();
        if (done.more) {
          lock.unlock();  // the player's turn
          lock.lock();
          continue;
        }
        if (pending) {
          const stream::TransportRequest req = std::move(*pending);
          pending.reset();
          lock.unlock();
          perform(req);
          lock.lock();
          continue;
        }
        if (core->ended()) break;
        const double wait = done.full ? 0.05 : std::min(core->wake_at() - now(), 1.0);
        if (wait > 0) cv.wait_for(lock, std::chrono::duration<double>(wait));
      }
    } catch (const std::bad_alloc&) {
      if (!lock.owns_lock()) lock.lock();
      core->fail(Code::OutOfMemory, "out of memory");
    } catch (...) {
      if (!lock.owns_lock()) lock.lock();
      core->fail(Code::Internal, "internal error in the receive thread");
    }
    if (!lock.owns_lock()) lock.lock();
    core->stop();  // stats().ended
    cv.notify_all();
  }
};

StreamClient::StreamClient(ClientOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->core.emplace(static_cast<const stream::ClientOptions&>(impl_->options), *impl_);
  impl_->core->set_work_clock([] { return seconds(Clock::now().time_since_epoch()); });
}

StreamClient::~StreamClient() {
  stop();
}

bool StreamClient::start(std::string& error, ClientErrorCode* code) {
  set_code(code, Code::None);
  Impl& d = *impl_;
  try {
    global_init();
    const std::string& url = d.options.url;
    if (url.rfind("http://", 0) != 0) {
      error = "only http:// URLs are supported";
      set_code(code, Code::NotHttp);
      return false;
    }
    const double began = d.now();  // startup_ms counts the manifest's fetch too
    std::string body;
    if (stream::ClientCore::names_manifest(url) &&
        !http_get(url, body, error, 1u << 20, 5000, code))
      return false;
    {
      std::lock_guard<std::mutex> lock(d.mu);
      if (!d.core->start(began, body, error, code)) return false;
    }
    d.thread = std::thread([&d] { d.run(); });
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    set_code(code, Code::OutOfMemory);
  } catch (const std::system_error&) {
    error = "cannot start the receive thread";
    set_code(code, Code::Internal);
  }
  std::lock_guard<std::mutex> lock(d.mu);
  d.core->stop();
  return false;
}

bool StreamClient::set_representation(const std::string& id, std::string& error,
                                      ClientErrorCode* code) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mu);
  return d.core->set_representation(d.now(), id, error, code);
}

void StreamClient::stop() {
  Impl& d = *impl_;
  {
    std::lock_guard<std::mutex> lock(d.mu);
    d.stop = true;
    d.core->stop();
    d.cv.notify_all();
  }
  if (d.thread.joinable()) d.thread.join();
}

bool StreamClient::wait_started(int timeout_ms) {
  Impl& d = *impl_;
  std::unique_lock<std::mutex> lock(d.mu);
  return d.cv.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] {
    return d.core->received() || d.core->ended();
  }) && d.core->received();
}

PoseStatus StreamClient::next_frame(Pose& out) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mu);
  const PoseStatus s = d.core->next_frame(d.now(), out);
  d.cv.notify_all();  // room in the jitter buffer for the receive thread
  return s;
}

ClientStats StreamClient::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->core->stats(impl_->now());
}

Manifest StreamClient::manifest() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  try {
    return impl_->core->manifest();
  } catch (const std::bad_alloc&) {
    return {};
  }
}

double StreamClient::frame_rate() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->core->frame_rate();
}

}  // namespace hanim::net
