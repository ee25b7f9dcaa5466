#include "hanim/net/client.hpp"

#include <curl/curl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/errors.hpp"

namespace hanim::net {

namespace {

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

}  // namespace

bool http_get(const std::string& url, std::string& body, std::string& error, std::size_t max_bytes,
              int timeout_ms) {
  global_init();
  CURL* h = curl_easy_init();
  if (!h) {
    error = "curl_easy_init failed";
    return false;
  }
  body.clear();
  GetState st{&body, max_bytes};
  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, long(timeout_ms));
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, get_write);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &st);
  curl_easy_setopt(h, CURLOPT_PROTOCOLS_STR, "http");
  const CURLcode rc = curl_easy_perform(h);
  long status = 0;
  curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &status);
  curl_easy_cleanup(h);
  if (st.overflow) {
    error = url + ": response over " + std::to_string(max_bytes) + " bytes";
    return false;
  }
  if (rc != CURLE_OK) {
    error = url + ": " + curl_easy_strerror(rc);
    return false;
  }
  if (status < 200 || status > 299) {
    error = url + ": HTTP " + std::to_string(status);
    return false;
  }
  return true;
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
    std::uint64_t bytes = 0, blocks = 0;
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

  mutable std::mutex mu;
  std::condition_variable cv;
  std::deque<Buffered> buffer;
  std::uint64_t received_end = 0;  // frame after the newest block received
  bool have_received = false;
  std::uint64_t cursor = 0;
  bool playing = false, in_stall = false, have_last = false;
  Clock::time_point stall_start;
  Pose last;
  ClientStats stats;
  double fps = 0;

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

  static std::size_t on_write(char* p, std::size_t, std::size_t n, void* user);
  static std::size_t on_header(char*, std::size_t, std::size_t n, void* user) {
    auto* c = static_cast<Conn*>(user);
    std::lock_guard<std::mutex> lock(c->self->mu);
    c->self->stats.bytes += n;
    return n;
  }
  static int on_progress(void* user, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
    Conn& c = *static_cast<Conn*>(user);
    // Also while no bytes come (an idle live stream, a stalled link): a forced switch need not
    // wait for the next block to arrive.
    return c.self->stop || c.self->forced_elsewhere(c) ? 1 : 0;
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
  std::string rep_url(std::size_t rep, bool resume) const;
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
  Impl& d = *c.self;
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
        c.def = std::make_shared<const codec::StreamDefinition>(*c.decoder.definition());
      } else if (e == codec::DecodeEvent::Block) {
        if (!d.accept_block(c, c.decoder.block(), seconds(Clock::now() - t))) return 0;
        if (c.switch_to >= 0) return 0;  // ends this response; run() reconnects at the boundary
      } else if (codec::severity(c.decoder.error().code) == codec::Severity::Error) {
        std::lock_guard<std::mutex> lock(d.mu);
        ++d.stats.damaged;
      }
      if (d.stop) return 0;
    }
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
  ++c.blocks;
  std::unique_lock<std::mutex> lock(mu);
  fps = rate;
  const std::uint64_t end = b.first_frame + b.frame_count;
  if (have_received && end <= received_end) return true;  // a repeat after a resume
  // The jitter buffer is bounded: wait for playback (TCP then holds the server back).
  while (buffer.size() >= options.buffer_blocks && !stop)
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
  stats.block_representations.push_back(x.rep);
  buffer.insert(at, std::move(x));
  ++stats.blocks;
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
  std::size_t rep = 0;
  if (adaptive) rep = choose_representation(reps, 0, options.throughput_margin, {}, 1);  // cheapest
  int failures = 0, backoff_ms = options.backoff_initial_ms;
  bool resume = false;
  while (!stop) {
    // The newest forced choice: over the one that ended the last response (keys pressed twice),
    // and after a lost connection.
    if (const int f = forced; f >= 0) rep = std::size_t(f);
    auto c = std::make_unique<Conn>();
    c->self = this;
    c->rep = rep;
    c->decoder = codec::Decoder(codec::Limits{1u << 20, std::uint32_t(options.max_block_values)});
    c->lead_s = options.lead_s;
    c->start = Clock::now();
    CURL* h = curl_easy_init();
    if (!h) {
      std::lock_guard<std::mutex> lock(mu);
      stats.failed = true;
      stats.error = "curl_easy_init failed";
      break;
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
    // A connection that delivers nothing for 5 s is dead (stored and live streams send a block
    // at least every block period).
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
    curl_easy_cleanup(h);
    if (stop) break;
    if (c->blocks > 0) resume = true;
    if (c->switch_to >= 0) {
      std::lock_guard<std::mutex> lock(mu);
      rep = std::size_t(c->switch_to);
      ++stats.switches;
      last_switch = Clock::now();
      failures = 0;
      backoff_ms = options.backoff_initial_ms;
      continue;
    }
    if (rc == CURLE_OK) {
      break;  // the server ended the stream
    }
    if (status >= 400 && status < 500) {
      std::lock_guard<std::mutex> lock(mu);
      stats.failed = true;
      stats.error = url + ": HTTP " + std::to_string(status);
      break;
    }
    if (c->blocks > 0) failures = 0, backoff_ms = options.backoff_initial_ms;
    if (++failures > options.max_reconnects) {
      std::lock_guard<std::mutex> lock(mu);
      stats.failed = true;
      stats.error = url + ": " + curl_easy_strerror(rc);
      break;
    }
    {
      std::unique_lock<std::mutex> lock(mu);
      ++stats.reconnects;
      cv.wait_for(lock, std::chrono::milliseconds(backoff_ms), [&] { return bool(stop); });
    }
    backoff_ms = std::min(backoff_ms * 2, options.backoff_max_ms);
  }
  std::lock_guard<std::mutex> lock(mu);
  stats.ended = true;
  cv.notify_all();
}

StreamClient::StreamClient(ClientOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->options.buffer_blocks = std::max<std::size_t>(impl_->options.buffer_blocks, 2);
}

StreamClient::~StreamClient() {
  stop();
}

bool StreamClient::start(std::string& error) {
  global_init();
  Impl& d = *impl_;
  const std::string& url = d.options.url;
  if (url.rfind("http://", 0) != 0) {
    error = "only http:// URLs are supported";
    return false;
  }
  d.started = Clock::now();
  const std::string path = url.substr(0, url.find('?'));
  if (path.size() >= 13 && path.compare(path.size() - 13, 13, "manifest.json") == 0) {
    std::string body;
    if (!http_get(url, body, error)) return false;
    ManifestError why;
    auto m = parse_manifest(body, why);
    if (!m) {
      error = url + ": not a manifest: " + why.message;
      return false;
    }
    if (m->representations.empty()) {
      error = url + ": the manifest has no representations";
      return false;
    }
    d.manifest = *m;
    d.reps = m->representations;
    d.adaptive = true;
    d.base = path.substr(0, path.rfind('/') + 1);
    if (!d.options.representation.empty()) {
      const int i = d.find(d.options.representation);
      if (i < 0) {
        error = url + ": no representation '" + d.options.representation + "' in the manifest";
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
}

bool StreamClient::set_representation(const std::string& id, std::string& error) {
  Impl& d = *impl_;
  if (!d.running || !d.adaptive) {
    error = d.running ? "not a manifest: one representation only" : "not started";
    return false;
  }
  const int i = id.empty() ? -1 : d.find(id);
  if (!id.empty() && i < 0) {
    error = "no representation '" + id + "' in the manifest";
    return false;
  }
  d.forced = i;
  return true;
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
  if (d.buffer.empty() && !d.playing)
    return d.stats.ended ? PoseStatus::Ended : PoseStatus::Waiting;
  if (!d.playing) {
    d.playing = true;
    d.cursor = d.buffer.front().first;
  }
  // Blocks already played are dropped (frees room for the receiver).
  while (!d.buffer.empty() && d.buffer.front().first + d.buffer.front().count <= d.cursor)
    d.buffer.pop_front(), d.cv.notify_all();
  const Impl::Buffered* hit = nullptr;
  for (const Impl::Buffered& b : d.buffer)
    if (b.first <= d.cursor && d.cursor < b.first + b.count) hit = &b;
  if (!hit && !d.buffer.empty() && d.buffer.front().first > d.cursor) {
    d.cursor = d.buffer.front().first;  // a lost block: skip the gap rather than wait for it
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
  ClientStats s = impl_->stats;
  const int f = impl_->forced;
  if (f >= 0) s.forced = impl_->reps[std::size_t(f)].id;
  if (impl_->in_stall) s.stall_ms += seconds(Clock::now() - impl_->stall_start) * 1000;
  return s;
}

Manifest StreamClient::manifest() const {
  return impl_->manifest;
}

double StreamClient::frame_rate() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  return impl_->fps;
}

}  // namespace hanim::net
