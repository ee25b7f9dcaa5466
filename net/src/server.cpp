#include "hanim/net/server.hpp"

#include <sys/resource.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/http/basic_parser.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <list>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include "hanim/codec/format.hpp"
#include "static_files.hpp"

namespace hanim::net {

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using error_code = boost::system::error_code;

// Beast's request parser without a body store: it keeps nothing but the request line and the
// two fields static files read (within the head's limit), counts the header fields, and
// discards a (bounded) body. Beast bounds the head's bytes itself
// (header_limit, checked on every put as bytes arrive) and the body's (body_limit).
class RequestParser final : public http::basic_parser<true> {
 public:
  RequestParser(std::size_t max_head, std::size_t max_fields, std::size_t max_body)
      : max_fields_(max_fields) {
    header_limit(std::uint32_t(std::min<std::size_t>(max_head, 0xffffffffu)));
    body_limit(std::uint64_t(max_body));
    eager(true);
  }
  std::string method, target;
  std::string accept_encoding, if_none_match;  // repeated fields joined with ", "
  int version = 0;
  bool line_done = false;
  bool too_many_fields = false;

 private:
  void on_request_impl(http::verb, beast::string_view m, beast::string_view t, int v,
                       error_code&) override {
    method.assign(m.data(), m.size());
    target.assign(t.data(), t.size());
    version = v;
    line_done = true;
  }
  void on_response_impl(int, beast::string_view, int, error_code& ec) override {
    ec = http::error::bad_version;
  }
  void on_field_impl(http::field f, beast::string_view, beast::string_view value,
                     error_code& ec) override {
    if (++fields_ > max_fields_) {
      too_many_fields = true;
      ec = http::error::header_limit;
      return;
    }
    std::string* keep = f == http::field::accept_encoding ? &accept_encoding
                        : f == http::field::if_none_match ? &if_none_match
                                                          : nullptr;
    if (!keep) return;
    if (!keep->empty()) *keep += ", ";
    keep->append(value.data(), value.size());
  }
  void on_header_impl(error_code&) override {}
  void on_body_init_impl(const boost::optional<std::uint64_t>&, error_code&) override {}
  std::size_t on_body_impl(beast::string_view body, error_code&) override { return body.size(); }
  void on_chunk_header_impl(std::uint64_t, beast::string_view, error_code&) override {}
  std::size_t on_chunk_body_impl(std::uint64_t, beast::string_view body, error_code&) override {
    return body.size();
  }
  void on_finish_impl(error_code&) override {}

  std::size_t max_fields_, fields_ = 0;
};

// One request's reading: bytes go in as they arrive; at most max_head + max_body bytes are ever
// held (beast refuses a longer head, and a body is never kept).
class RequestReader {
 public:
  enum class State { NeedMore, Ready, Error };
  explicit RequestReader(const ServerOptions& o) : o_(o) { reset(); }
  void reset() {
    parser_.emplace(o_.max_head_bytes, o_.max_headers, o_.max_body_bytes);
    if (buffer.empty()) std::string().swap(buffer);  // an idle connection holds no buffer
    error_status = 0;
    started = false;
  }
  // Bytes waiting to be parsed (a pipelined next request stays here).
  std::string buffer;
  // The room left for bytes before the reader must refuse; reads are sized by it.
  std::size_t room() const {
    const std::size_t cap = o_.max_head_bytes + o_.max_body_bytes;
    return buffer.size() >= cap ? 0 : cap - buffer.size();
  }
  // Parses what `buffer` holds. Ready: a request whose method and head are known (a GET's body,
  // if any, read); Error: `error_status` says how to answer.
  State parse() {
    RequestParser& p = *parser_;
    if (!buffer.empty()) started = true;
    while (!buffer.empty() && !p.is_done()) {
      error_code ec;
      const std::size_t n = p.put(asio::buffer(buffer.data(), buffer.size()), ec);
      buffer.erase(0, n);
      if (ec == http::error::need_more) break;
      if (ec) return fail(ec);
      if (n == 0) break;
    }
    if (p.is_header_done()) {
      // Decided on the head alone: a request that is not a GET is answered without its body.
      if (p.method != "GET" && p.method != "HEAD") return State::Ready;
      if (p.is_done()) return State::Ready;
    }
    if (room() == 0)
      return fail(p.is_header_done() ? http::error::body_limit : http::error::header_limit);
    return State::NeedMore;
  }
  // The input ended: a request begun and not complete is a bad request.
  State at_end() { return started ? fail(http::error::partial_message) : State::NeedMore; }
  const RequestParser& parser() const { return *parser_; }
  int error_status = 0;
  bool started = false;  // a byte of this request arrived

 private:
  State fail(error_code ec) {
    if (ec == http::error::header_limit)
      error_status = 431;
    else if (ec == http::error::body_limit)
      error_status = 413;
    else if (ec == http::error::bad_version)
      error_status = 505;
    else
      error_status = 400;
    return State::Error;
  }
  const ServerOptions& o_;
  std::optional<RequestParser> parser_;
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX decoded (malformed escapes kept as they are); in a query value '+' is a space.
std::string percent_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 && hex_digit(s[i + 2]) >= 0) {
      out += char(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else if (plus_is_space && s[i] == '+') {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  return out;
}

// The first value of query parameter `key`, decoded; nullopt when absent.
std::optional<std::string> query_param(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    const std::size_t eq = item.find('=');
    if (percent_decode(item.substr(0, eq), true) == key)
      return eq == std::string_view::npos ? std::string()
                                          : percent_decode(item.substr(eq + 1), true);
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

// A query number in [lo, hi], or `fallback` when absent or not a number.
double query_number(std::string_view query, const char* key, double fallback, double lo,
                    double hi) {
  const std::optional<std::string> v = query_param(query, key);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end || !std::isfinite(d)) return fallback;
  return std::clamp(d, lo, hi);
}

const char* reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 304:
      return "Not Modified";
    case 400:
      return "Bad Request";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 410:
      return "Gone";
    case 411:
      return "Length Required";
    case 413:
      return "Payload Too Large";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    case 505:
      return "HTTP Version Not Supported";
    default:
      return "Error";
  }
}

// A whole response with a body of known length.
std::string simple_response(int status, std::string_view type, std::string_view body, bool close,
                            bool head_only, std::string_view extra = {}) {
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " + reason(status) + "\r\n";
  if (!type.empty()) out += "Content-Type: " + std::string(type) + "\r\n";
  out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  out += extra;
  out += close ? "Connection: close\r\n\r\n" : "\r\n";
  if (!head_only) out += body;
  return out;
}

// What a refused connection gets, written without reading its request.
constexpr std::string_view kBusy =
    "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\nContent-Length: 5\r\n"
    "Retry-After: 1\r\nConnection: close\r\n\r\nbusy\n";

// The readers of one live representation that wait for its next block. One timer per
// representation polls the stream every live_poll_ms and wakes them all when a block (or the
// end) arrives, so a waiting reader costs nothing until then (not a poll of its own).
// `generation` counts the wake-ups: a reader that read nothing at generation g and registers
// while it is already past g is woken at once (the block came in between).
struct LiveWatch {
  std::shared_ptr<LiveStream> stream;
  int rep = 0;
  std::uint64_t seen = ~std::uint64_t(0);  // the frame after the newest block seen (timer only)
  std::optional<asio::steady_timer> timer;
  std::mutex mu;
  std::uint64_t generation = 0;                // guarded by mu
  std::vector<std::function<void()>> waiters;  // guarded by mu

  std::uint64_t current() {
    std::lock_guard<std::mutex> lock(mu);
    return generation;
  }
  // Registers `wake` unless a wake-up happened since generation `g`; false then.
  bool wait(std::uint64_t g, std::function<void()> wake) {
    std::lock_guard<std::mutex> lock(mu);
    if (generation != g) return false;
    waiters.push_back(std::move(wake));
    return true;
  }
  // Wakes every waiting reader (stop(): they see the connection closed and let it go).
  void wake_all() {
    std::vector<std::function<void()>> woken;
    {
      std::lock_guard<std::mutex> lock(mu);
      ++generation;
      woken.swap(waiters);
    }
    for (auto& w : woken) w();
  }
  void tick(int poll_ms) {
    bool ended = false, any = false;
    {
      std::lock_guard<std::mutex> lock(mu);
      any = !waiters.empty();
    }
    if (any) {
      std::vector<std::uint8_t> definition;
      std::vector<std::vector<std::uint8_t>> packets;
      seen = stream->read(rep, seen, definition, packets, 0, ended);
      if (!packets.empty() || ended) wake_all();
    }
    timer->expires_after(std::chrono::milliseconds(poll_ms));
    timer->async_wait([this, poll_ms](error_code ec) {
      if (!ec) tick(poll_ms);
    });
  }
};

// One step of a streamed response.
struct Step {
  enum Kind { Data, WaitUntil, Poll, End } kind = End;
  std::span<const std::uint8_t> view;  // Data: bytes owned by the source (valid until next())
  Clock::time_point due{};             // WaitUntil
};

// The body of a streamed response, packet by packet. Paced, it reads the clock through `now`;
// unpaced (respond()), `now` is never called.
class Source {
 public:
  explicit Source(std::atomic<std::uint64_t>& active) : active_(active) { ++active_; }
  virtual ~Source() { --active_; }
  Source(const Source&) = delete;
  Source& operator=(const Source&) = delete;
  virtual Step next(bool paced) = 0;
  virtual LiveWatch* watch() { return nullptr; }  // a live source's, when the server runs
  // At the End: whether all the bytes promised in the head were given (a file may shrink).
  virtual bool complete() const { return true; }
  std::uint64_t bytes = 0;  // payload bytes handed out

 private:
  std::atomic<std::uint64_t>& active_;
};

class StoredSource final : public Source {
 public:
  StoredSource(std::atomic<std::uint64_t>& active, std::shared_ptr<const StoredStream> s,
               std::size_t rep, double t, double lead)
      : Source(active), s_(std::move(s)), rep_(rep), lead_(lead) {
    const StoredRepresentation& r = s_->reps[rep_];
    fps_ = r.info.frame_rate > 0 ? r.info.frame_rate : 30;
    // The first block sent: the one that holds second t.
    next_ = r.index.packets.size();
    for (std::size_t i = 0; i < r.index.packets.size(); ++i) {
      const PacketRef& p = r.index.packets[i];
      if (!p.definition && double(p.first_frame + p.frame_count) > t * fps_ + 1e-6) {
        next_ = i;
        break;
      }
    }
    t0_ = next_ < r.index.packets.size() ? r.index.packets[next_].first_frame : 0;
    first_ = next_;
  }
  Step next(bool paced) override {
    const StoredRepresentation& r = s_->reps[rep_];
    const auto& packets = r.index.packets;
    if (packets.empty()) return {};
    if (!definition_sent_) {
      definition_sent_ = true;
      return data(packets[0]);
    }
    // The definitions the stream sends after its first ones (a character defined late, one
    // redefined: FORMAT.md 4.3), in force at the first block sent: each, in order, before it.
    while (catch_up_ < first_ && !packets[catch_up_].definition) ++catch_up_;
    if (catch_up_ < first_) return data(packets[catch_up_++]);
    if (next_ >= packets.size()) return {};
    const PacketRef& p = packets[next_];
    if (p.definition) {  // mid-stream, where the stream has it: passed on at once
      ++next_;
      return data(p);
    }
    if (paced) {
      if (!started_) {
        started_ = true;
        start_ = Clock::now();
      }
      // A block timestamped before the first one sent (a stream whose blocks go backwards) is
      // due at once: the difference is taken in signed terms, never as a wrapped unsigned one.
      const double ahead_s =
          p.first_frame > t0_ ? double(p.first_frame - t0_) / fps_ - lead_ : -lead_;
      // Capped at a day, so that no frame rate or timestamp overflows the clock's duration.
      const auto due = start_ + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(std::min(ahead_s, 86400.0)));
      if (Clock::now() < due) return {Step::WaitUntil, {}, due};
    }
    ++next_;
    return data(p);
  }

 private:
  Step data(const PacketRef& p) {
    bytes += p.size;
    return {Step::Data, {s_->reps[rep_].bytes.data() + p.offset, p.size}, {}};
  }
  std::shared_ptr<const StoredStream> s_;
  std::size_t rep_, next_ = 0;
  std::size_t first_ = 0;     // the first block sent
  std::size_t catch_up_ = 1;  // the next packet before it that may be a definition to send
  double fps_ = 30, lead_ = 0;
  std::uint64_t t0_ = 0;
  bool definition_sent_ = false, started_ = false;
  Clock::time_point start_{};
};

class LiveSource final : public Source {
 public:
  LiveSource(std::atomic<std::uint64_t>& active, std::shared_ptr<LiveStream> s, int rep,
             std::string_view query, LiveWatch* watch)
      : Source(active), s_(std::move(s)), rep_(rep), watch_(watch) {
    // ?t= counts in the run named by ?epoch= (when given): another run's time means nothing
    // here (a restarted origin counts from 0 again), so that reader starts at the live edge.
    const std::optional<std::string> epoch = query_param(query, "epoch");
    if (query_param(query, "t") && (!epoch || *epoch == std::to_string(s_->epoch())))
      from_ = std::uint64_t(query_number(query, "t", 0, 0, 1e9) * s_->frame_rate());
  }
  Step next(bool) override {
    if (pending_.empty()) {
      // Never waits here (timeout 0): the stream's watch (or the connection's timer) wakes it.
      bool ended = false;
      std::vector<std::vector<std::uint8_t>> packets;
      from_ = s_->read(rep_, from_, definition_, packets, 0, ended);
      if (!definition_sent_ && !packets.empty()) {
        definition_sent_ = true;
        pending_.push_back(definition_);
      }
      for (auto& p : packets) pending_.push_back(std::move(p));
      if (pending_.empty()) return {ended ? Step::End : Step::Poll, {}, {}};
    }
    current_ = std::move(pending_.front());
    pending_.erase(pending_.begin());
    bytes += current_.size();
    return {Step::Data, current_, {}};
  }
  LiveWatch* watch() override { return watch_; }

 private:
  std::shared_ptr<LiveStream> s_;
  int rep_;
  LiveWatch* watch_;
  std::uint64_t from_ = ~std::uint64_t(0);
  bool definition_sent_ = false;
  std::vector<std::uint8_t> definition_, current_;
  std::vector<std::vector<std::uint8_t>> pending_;
};

// A static file's bytes, read as they are sent (never held whole: a connection holds one
// buffer), `size` of them, the Content-Length its head promised.
class FileSource final : public Source {
 public:
  FileSource(std::atomic<std::uint64_t>& active, std::unique_ptr<vrml::InputStream> stream,
             std::uint64_t size)
      : Source(active), stream_(std::move(stream)), left_(size) {}
  Step next(bool) override {
    if (left_ == 0) return {Step::End, {}, {}};
    if (buffer_.empty()) buffer_.resize(kBuffer);
    const std::size_t n =
        stream_->read(reinterpret_cast<char*>(buffer_.data()),
                      std::size_t(std::min<std::uint64_t>(left_, buffer_.size())));
    if (n == 0) {
      short_ = true;  // shrank or failed: the connection must close (the length was promised)
      return {Step::End, {}, {}};
    }
    left_ -= n;
    bytes += n;
    return {Step::Data, {buffer_.data(), n}, {}};
  }
  bool complete() const override { return !short_; }

 private:
  static constexpr std::size_t kBuffer = 32 * 1024;
  std::unique_ptr<vrml::InputStream> stream_;
  std::uint64_t left_;
  std::vector<std::uint8_t> buffer_;
  bool short_ = false;
};

// What a request is answered: the response head (and a body of known length), then for a
// stream a source of chunks.
struct Reply {
  int status = 0;
  std::string bytes;
  bool close = false;
  bool chunked = true;  // the source's bytes go in chunks (HTTP/1.1); else raw
  bool sized = false;   // raw bytes of a length the head gave: the connection may be kept
  std::unique_ptr<Source> source;
  // A live block not produced yet, within max_block_ahead: the connection waits for it (on the
  // representation's watch, up to block_wait_ms) and is answered then; `bytes` is empty.
  struct Pending {
    std::shared_ptr<LiveStream> stream;
    LiveWatch* watch = nullptr;
    int rep = 0;
    std::uint64_t seq = 0;
    bool head = false;
    std::string if_none_match;
  };
  std::optional<Pending> pending;
};

// FNV-1a, 64 bits: a block's entity tag (its bytes never change under its URL).
std::string bytes_etag(char kind, std::span<const std::uint8_t> bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  char t[32];
  std::snprintf(t, sizeof t, "\"%c%016llx\"", kind, static_cast<unsigned long long>(h));
  return t;
}

// The fields of an immutable block or definition: any cache may keep it for a year.
constexpr std::string_view kImmutable = "Cache-Control: public, max-age=31536000, immutable\r\n";
// An answer about a block that may change (not yet, gone, refused): never cached.
constexpr std::string_view kNoStore = "Cache-Control: no-store\r\n";

// A block or definition: 200 with its bytes, or 304 when If-None-Match has its tag; either way
// the tag and the caching fields (kind: 'b' block, 'd' definition, in the tag).
void immutable_reply(char kind, std::span<const std::uint8_t> bytes, std::string_view if_none_match,
                     bool head, Reply& r) {
  const std::string etag = bytes_etag(kind, bytes);
  const std::string fields = "ETag: " + etag + "\r\n" + std::string(kImmutable);
  if (!if_none_match.empty() && detail::etag_matches(if_none_match, etag)) {
    r.status = 304;
    r.bytes =
        "HTTP/1.1 304 Not Modified\r\n" + fields + (r.close ? "Connection: close\r\n\r\n" : "\r\n");
    return;
  }
  r.status = 200;
  r.bytes =
      simple_response(200, "application/vnd.hanim.stream",
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                      r.close, head, fields);
}

// The packets of a definition slice (PacketIndex joins a scene's definitions in a row into one),
// each with the character it defines (version 5 names it first, FORMAT.md 4.3; older streams
// have one).
std::vector<std::pair<std::size_t, std::span<const std::uint8_t>>> definition_packets(
    std::span<const std::uint8_t> slice) {
  std::vector<std::pair<std::size_t, std::span<const std::uint8_t>>> out;
  for (std::size_t at = 0; at + codec::kPacketHeaderBytes <= slice.size();) {
    const auto h = codec::parse_packet_header(slice.subspan(at));
    if (!h) break;
    const std::size_t size = codec::kPacketHeaderBytes + h->payload_length;
    if (size > slice.size() - at) break;
    const std::size_t c = h->version >= codec::kSceneFormatVersion && h->payload_length > 0
                              ? slice[at + codec::kPacketHeaderBytes]
                              : 0;
    out.emplace_back(c, slice.subspan(at, size));
    at += size;
  }
  return out;
}

// SEQ as a path segment: 1-19 decimal digits (no sign, no '+', no spaces). nullopt otherwise.
// Over 19 digits it is a number no stream reaches: `huge` is set and UINT64_MAX returned.
std::optional<std::uint64_t> parse_seq(std::string_view s, bool& huge) {
  huge = false;
  if (s.empty()) return std::nullopt;
  for (char c : s)
    if (c < '0' || c > '9') return std::nullopt;
  if (s.size() > 18) {
    huge = true;
    return ~std::uint64_t(0);
  }
  std::uint64_t v = 0;
  for (char c : s) v = v * 10 + std::uint64_t(c - '0');
  return v;
}

std::string chunk_header(std::size_t n) {
  char b[24];
  const int len = std::snprintf(b, sizeof b, "%zx\r\n", n);
  return std::string(b, std::size_t(len));
}

}  // namespace

struct StreamServer::Impl {
  class Connection;
  ServerOptions options;
  std::map<std::string, std::shared_ptr<const StoredStream>> stored;
  std::map<std::string, std::shared_ptr<LiveStream>> live;
  std::atomic<bool> stopping{false};
  bool started = false;
  std::atomic<std::uint64_t> requests{0}, streams_started{0}, rejected{0}, bytes_sent{0}, active{0};
  std::atomic<std::uint64_t> files_active{0};  // file bodies being sent (not streams)
  std::atomic<std::size_t> block_waiters{0};   // block requests waiting for their block

  std::optional<asio::io_context> io;
  std::optional<tcp::acceptor> acceptor;
  std::vector<std::unique_ptr<LiveWatch>> watches;  // one per live representation, while started
  std::optional<asio::steady_timer> accept_retry;
  std::vector<std::thread> threads;
  std::size_t cap = 0;         // max_connections, bounded by the fd limit
  std::size_t refuse_cap = 0;  // refused connections lingering at once, also within that limit

  // Every open connection; the idle ones in the order they became idle (oldest first): `idle`
  // between requests (keep-alive), `fresh` before their first request; and the count per client
  // address. Guarded by `mu`; touched on accept, idle changes and close.
  std::mutex mu;
  // Raw pointers: a connection's destructor removes it (under `mu`), so a listed one is alive;
  // weak_from_this() tells whether it is still shared.
  std::list<Connection*> all;
  std::list<Connection*> idle, fresh;
  std::map<asio::ip::address, std::size_t> per_address;
  std::size_t open = 0, refusing = 0;

  Reply handle(const RequestReader& reader, RequestRecord* record);
  // A file under `root` (rel as in detail::open_static); `player`: the web root (its absence is
  // answered with how to build it).
  void serve_file(const RequestParser& p, const std::string& root, std::string rel, bool player,
                  Reply& r);
  Reply error_reply(const RequestReader& reader, RequestRecord* record);
  // A live block's answer now: the block (or 304), a refusal, or (when `may_wait` and it is
  // within max_block_ahead) `pending`; `timed_out`: the wait ended without it (503).
  void live_block(const Reply::Pending& want, bool may_wait, bool timed_out, Reply& r);
  // /streams/NAME/REP/definition and /streams/NAME/REP/blocks/SEQ of a stream that exists
  // (parts: NAME, REP, "definition" | "blocks"[, SEQ]).
  void block_route(const RequestParser& p, std::string_view query,
                   const std::vector<std::string_view>& parts, Reply& r);
  void accept();
  void admit(tcp::socket socket);
};

namespace {
constexpr std::size_t kMaxRefusing = 1024;  // refused connections lingering to drain at once
constexpr std::size_t kDrainBytes = 256 * 1024;
constexpr auto kFreshGrace = std::chrono::seconds(1);  // a new connection's time to send
}  // namespace

// One accepted socket, run on its own strand. Phases: waiting for a request (idle until its
// first byte, then the head deadline), writing a response (the write deadline), pacing a stream
// (a timer until the next packet is due). One timer serves whichever phase it is in; `gen_`
// tells a timer that fired late from the current one.
class StreamServer::Impl::Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(StreamServer::Impl& d, tcp::socket socket, bool refused)
      : d_(d),
        socket_(std::move(socket)),
        timer_(socket_.get_executor()),
        reader_(d.options),
        refused_(refused) {
    error_code ec;
    peer_ = socket_.remote_endpoint(ec).address();
  }
  ~Connection() {
    std::lock_guard<std::mutex> lock(d_.mu);
    if (listed_) d_.all.erase(all_it_);
    if (refused_) {
      --d_.refusing;
      return;
    }
    --d_.open;
    if (auto it = d_.per_address.find(peer_); it != d_.per_address.end() && --it->second == 0)
      d_.per_address.erase(it);
    if (idle_in_) idle_in_->erase(idle_it_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  const asio::ip::address& peer() const { return peer_; }
  // Called under d_.mu right after construction.
  void list(std::list<Connection*>::iterator it) {
    all_it_ = it;
    listed_ = true;
  }

  void start() {
    asio::dispatch(socket_.get_executor(), [self = shared_from_this()] {
      if (self->refused_) return self->refuse();
      error_code ec;
      self->socket_.set_option(tcp::no_delay(true), ec);  // small paced packets: no coalescing
      self->socket_.non_blocking(true, ec);
      self->wait_request();
    });
  }
  // Under d_.mu: taken off its idle list by admit() (to be closed for a newcomer).
  void unlist_idle() { idle_in_ = nullptr; }
  Clock::time_point idle_since() const { return idle_since_; }  // under d_.mu
  // From any thread: closes on the connection's strand (stop(), or evicted while idle).
  void close_soon(bool only_if_idle) {
    asio::post(socket_.get_executor(), [self = shared_from_this(), only_if_idle] {
      if (!only_if_idle || self->idle_) self->close();
    });
  }

 private:
  void arm(Clock::duration after, void (Connection::*on_expiry)()) {
    const std::uint64_t gen = ++gen_;
    timer_.expires_after(after);
    timer_.async_wait([self = shared_from_this(), gen, on_expiry](error_code ec) {
      if (ec || gen != self->gen_ || self->closed_) return;
      (self.get()->*on_expiry)();
    });
  }
  void disarm() {
    ++gen_;
    timer_.cancel();
  }
  void set_idle(bool idle) {
    if (idle == idle_) return;
    std::lock_guard<std::mutex> lock(d_.mu);
    idle_ = idle;
    if (idle) {
      idle_in_ = served_ > 0 ? &d_.idle : &d_.fresh;
      idle_it_ = idle_in_->insert(idle_in_->end(), this);
      idle_since_ = Clock::now();
    } else if (idle_in_) {
      idle_in_->erase(idle_it_);
      idle_in_ = nullptr;
    }
  }

  // A request: parse what is buffered (a pipelined one), else wait for bytes.
  void wait_request() {
    if (closed_) return;
    if (d_.stopping) return close();
    if (!reader_.buffer.empty()) return on_bytes();
    if (!reader_.started) {
      set_idle(true);
      arm(std::chrono::seconds(d_.options.idle_timeout_s), &Connection::close);
    }
    socket_.async_wait(tcp::socket::wait_read,
                       [self = shared_from_this()](error_code ec) { self->readable(ec); });
  }
  void readable(error_code ec) {
    if (closed_) return;
    if (ec) return close();
    // Read at most what the reader has room for: the limits bound memory, not the sender.
    const std::size_t available = socket_.available(ec);
    const std::size_t room =
        std::min<std::size_t>(reader_.room(), std::clamp<std::size_t>(available, 1, 16384));
    if (room == 0) return on_bytes();
    const std::size_t old = reader_.buffer.size();
    reader_.buffer.resize(old + room);
    const std::size_t n = socket_.read_some(asio::buffer(reader_.buffer.data() + old, room), ec);
    reader_.buffer.resize(old + n);
    if (ec == asio::error::would_block || ec == asio::error::try_again) return wait_request();
    if (ec) return close();  // the client went away (a request cut off is not answered)
    on_bytes();
  }
  void on_bytes() {
    if (!reader_.started && !reader_.buffer.empty()) {
      // The first byte of a request: from now on the head deadline, whatever the rate.
      set_idle(false);
      reader_.started = true;
      arm(std::chrono::seconds(d_.options.read_timeout_s), &Connection::close);
    }
    switch (reader_.parse()) {
      case RequestReader::State::NeedMore:
        socket_.async_wait(tcp::socket::wait_read,
                           [self = shared_from_this()](error_code ec) { self->readable(ec); });
        return;
      case RequestReader::State::Error:
        return answer(d_.error_reply(reader_, nullptr));
      case RequestReader::State::Ready:
        return answer(d_.handle(reader_, nullptr));
    }
  }

  void answer(Reply reply) {
    disarm();
    if (reply.pending) return wait_block(std::move(reply));
    ++served_;
    reply_ = std::move(reply);
    if (d_.stopping) reply_.close = true;
    if (served_ >= d_.options.max_requests_per_connection) reply_.close = true;
    write(asio::buffer(reply_.bytes), &Connection::after_head);
  }
  // A block request ahead of the edge: woken by the representation's watch at each new block
  // (then answered if it is there, else waits on), answered 503 at the deadline. It holds a
  // waiter slot (max_block_waiters) until answered.
  void wait_block(Reply reply) {
    waiting_ = std::move(reply);
    block_deadline_ =
        Clock::now() + std::chrono::milliseconds(std::max(1, d_.options.block_wait_ms));
    arm(block_deadline_ - Clock::now(), &Connection::block_timeout);
    watch_block();
  }
  void watch_block() {
    if (closed_ || !waiting_.pending) return;
    LiveWatch* w = waiting_.pending->watch;
    const std::uint64_t generation = w->current();
    Reply now;
    now.close = waiting_.close;
    d_.live_block(*waiting_.pending, true, false, now);
    if (!now.pending) return block_answered(std::move(now));
    const std::uint64_t gen = gen_;  // the deadline's: a wake after it is ignored
    auto wake = [self = shared_from_this(), gen] {
      asio::post(self->socket_.get_executor(), [self, gen] {
        if (!self->closed_ && gen == self->gen_) self->watch_block();
      });
    };
    if (!w->wait(generation, wake)) wake();  // a block came in since the look
  }
  void block_timeout() {
    if (!waiting_.pending) return;
    Reply now;
    now.close = waiting_.close;
    d_.live_block(*waiting_.pending, false, true, now);
    block_answered(std::move(now));
  }
  void block_answered(Reply r) {
    waiting_ = Reply();
    --d_.block_waiters;
    answer(std::move(r));
  }

  // One write with the write deadline; `then` runs when it completed.
  void write(std::vector<asio::const_buffer> buffers, void (Connection::*then)()) {
    arm(std::chrono::seconds(d_.options.write_timeout_s), &Connection::close);
    asio::async_write(socket_, buffers,
                      [self = shared_from_this(), then](error_code ec, std::size_t) {
                        if (self->closed_) return;
                        if (ec) return self->close();
                        self->disarm();
                        (self.get()->*then)();
                      });
  }
  void write(asio::const_buffer b, void (Connection::*then)()) {
    write(std::vector<asio::const_buffer>{b}, then);
  }
  void after_head() {
    if (reply_.source) return pump();
    finish();
  }
  void pump() {
    if (closed_) return;
    if (d_.stopping) return close();
    Source& src = *reply_.source;
    const std::uint64_t before = src.bytes;
    LiveWatch* watch = src.watch();
    const std::uint64_t generation = watch ? watch->current() : 0;
    const Step s = src.next(true);
    d_.bytes_sent += src.bytes - before;
    switch (s.kind) {
      case Step::Data:
        if (s.view.empty()) return pump();
        if (!reply_.chunked)
          return write(asio::buffer(s.view.data(), s.view.size()), &Connection::pump);
        chunk_ = chunk_header(s.view.size());
        return write({asio::buffer(chunk_), asio::buffer(s.view.data(), s.view.size()),
                      asio::buffer("\r\n", 2)},
                     &Connection::pump);
      case Step::WaitUntil: {
        const std::uint64_t gen = ++gen_;
        timer_.expires_at(s.due);
        timer_.async_wait([self = shared_from_this(), gen](error_code ec) {
          if (!ec && gen == self->gen_) self->pump();
        });
        return;
      }
      case Step::Poll: {
        if (!watch)
          return arm(std::chrono::milliseconds(std::max(1, d_.options.live_poll_ms)),
                     &Connection::pump);
        const std::uint64_t gen = ++gen_;  // the write deadline no longer applies
        timer_.cancel();
        // The watch holds the connection while it waits: nothing else does then (no timer or
        // socket operation is pending). stop() wakes every watch's readers, so it is let go.
        auto wake = [self = shared_from_this(), gen] {
          asio::post(self->socket_.get_executor(), [self, gen] {
            if (!self->closed_ && gen == self->gen_) self->pump();
          });
        };
        if (!watch->wait(generation, wake)) wake();  // a block came in since the read
        return;
      }
      case Step::End: {
        const bool whole = reply_.sized && reply_.source->complete();
        reply_.source.reset();
        if (!reply_.chunked) return whole ? finish() : linger_close();
        return write(asio::buffer("0\r\n\r\n", 5), &Connection::finish);
      }
    }
  }
  void finish() {
    reply_.source.reset();
    if (reply_.close || d_.stopping) return linger_close();
    reader_.reset();
    wait_request();
  }

  // Refused over a cap: the 503 is written without reading anything, non-blocking (it fits in
  // any socket buffer), then the connection drains and closes.
  void refuse() {
    ++d_.rejected;
    error_code ec;
    socket_.non_blocking(true, ec);
    ::send(socket_.native_handle(), kBusy.data(), kBusy.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    linger_close();
  }
  // Closing after an answer: the sending side is shut, and what the client still sends is read
  // and dropped for a moment (at most kDrainBytes, one second), so that the kernel does not
  // reset the connection, and discard the answer, for bytes left unread.
  void linger_close() {
    if (closed_) return;
    set_idle(false);
    error_code ec;
    socket_.shutdown(tcp::socket::shutdown_send, ec);
    if (ec) return close();
    arm(std::chrono::seconds(1), &Connection::close);
    drain();
  }
  void drain() {
    socket_.async_wait(tcp::socket::wait_read, [self = shared_from_this()](error_code ec) {
      if (self->closed_) return;
      if (ec) return self->close();
      char sink[4096];
      for (;;) {
        const std::size_t n = self->socket_.read_some(asio::buffer(sink), ec);
        self->drained_ += n;
        if (ec == asio::error::would_block || ec == asio::error::try_again) break;
        if (ec || self->drained_ > kDrainBytes) return self->close();
      }
      self->drain();
    });
  }
  void close() {
    if (closed_) return;
    closed_ = true;
    set_idle(false);
    disarm();
    reply_.source.reset();
    if (waiting_.pending) {
      waiting_ = Reply();
      --d_.block_waiters;
    }
    error_code ec;
    socket_.close(ec);
  }

  StreamServer::Impl& d_;
  tcp::socket socket_;
  asio::steady_timer timer_;
  RequestReader reader_;
  asio::ip::address peer_;
  Reply reply_;
  Reply waiting_;  // a block request waiting for its block (pending set), else empty
  Clock::time_point block_deadline_{};
  std::string chunk_;
  std::uint64_t gen_ = 0;
  std::size_t served_ = 0, drained_ = 0;
  bool refused_, closed_ = false;
  // Guarded by d_.mu (idle_ is also read on the strand, which alone writes it).
  bool idle_ = false, listed_ = false;
  std::list<Connection*>* idle_in_ = nullptr;  // the idle list it is on
  std::list<Connection*>::iterator all_it_, idle_it_;
  Clock::time_point idle_since_{};
};

StreamServer::StreamServer(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

StreamServer::~StreamServer() {
  stop();
}

bool StreamServer::add(StoredStream stream) {
  if (!safe_name(stream.name) || impl_->stored.count(stream.name) || impl_->live.count(stream.name))
    return false;
  std::string name = stream.name;
  impl_->stored[name] = std::make_shared<const StoredStream>(std::move(stream));
  return true;
}

bool StreamServer::add(std::shared_ptr<LiveStream> stream) {
  if (!stream || !safe_name(stream->name()) || impl_->stored.count(stream->name()) ||
      impl_->live.count(stream->name()))
    return false;
  impl_->live[stream->name()] = std::move(stream);
  return true;
}

Reply StreamServer::Impl::error_reply(const RequestReader& reader, RequestRecord* record) {
  Reply r;
  r.status = reader.error_status;
  r.close = true;
  r.bytes =
      simple_response(r.status, "text/plain", std::string(reason(r.status)) + "\n", true, false);
  if (record && reader.parser().line_done) {
    record->method = reader.parser().method;
    record->path = percent_decode(
        std::string_view(reader.parser().target).substr(0, reader.parser().target.find('?')),
        false);
    record->status = r.status;
  }
  return r;
}

Reply StreamServer::Impl::handle(const RequestReader& reader, RequestRecord* record) {
  const RequestParser& p = reader.parser();
  ++requests;
  const std::string_view target = p.target;
  const std::size_t q = target.find('?');
  const std::string path = percent_decode(target.substr(0, q), false);
  const std::string_view query =
      q == std::string_view::npos ? std::string_view() : target.substr(q + 1);
  const bool head = p.method == "HEAD";
  const bool close = !p.keep_alive() || stopping;
  Reply r;
  auto content = [&](int status, std::string_view type, std::string_view body,
                     std::string_view extra = {}) {
    r.status = status;
    r.bytes = simple_response(status, type, body, r.close, head, extra);
  };
  r.close = close;
  if (p.version != 10 && p.version != 11) {
    r.close = true;
    content(505, "text/plain", "HTTP/1.0 or HTTP/1.1 only\n");
  } else if (p.method != "GET" && p.method != "HEAD") {
    // Never a body to read: answered at once and closed, the body (if any) not waited for.
    r.close = true;
    const bool length_known = p.content_length().has_value() || p.chunked();
    if (p.content_length() && *p.content_length() > options.max_body_bytes)
      content(413, "text/plain", "a request body is not accepted\n");
    else if ((p.method == "POST" || p.method == "PUT") && !length_known)
      content(411, "text/plain", "GET only\n", "Allow: GET, HEAD\r\n");
    else
      content(405, "text/plain", "GET only\n", "Allow: GET, HEAD\r\n");
  } else if (target.empty() || target[0] != '/') {
    r.close = true;
    content(400, "text/plain", "Bad Request\n");
  } else if (path == "/streams") {
    nlohmann::ordered_json streams = nlohmann::ordered_json::array();
    auto item = [&](const std::string& name, bool is_live) {
      streams.push_back(
          {{"name", name}, {"live", is_live}, {"manifest", "/streams/" + name + "/manifest.json"}});
    };
    for (const auto& [n, s] : stored) item(n, false);
    for (const auto& [n, s] : live) item(n, true);
    // Names are safe_name()s, ASCII; `replace` keeps dump() from throwing whatever they are.
    const nlohmann::ordered_json o = {{"streams", std::move(streams)}};
    content(200, "application/json",
            o.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  } else if (path.rfind("/streams/", 0) != 0 && !options.world_root.empty() &&
             path.rfind("/worlds/", 0) == 0) {
    serve_file(p, options.world_root, path.substr(8), false, r);
  } else if (path.rfind("/streams/", 0) != 0 && path.rfind("/worlds/", 0) != 0 &&
             !options.web_root.empty()) {
    // The player at / and at /player/: "/player" and "/player/" are its index, as "/" is.
    std::string rel = path.substr(1);
    if (rel == "player")
      rel.clear();
    else if (rel.rfind("player/", 0) == 0)
      rel.erase(0, 7);
    serve_file(p, options.web_root, std::move(rel), true, r);
  } else {
    // /streams/NAME/WHAT, each part one safe_name() segment; or a block route:
    // /streams/NAME/REP/definition, /streams/NAME/REP/blocks/SEQ.
    std::string name, what;
    std::vector<std::string_view> parts;
    constexpr std::string_view prefix = "/streams/";
    if (path.rfind(prefix, 0) == 0) {
      std::string_view rest = std::string_view(path).substr(prefix.size());
      for (std::size_t i = 0; i < 5; ++i) {
        const std::size_t slash = rest.find('/');
        parts.push_back(rest.substr(0, slash));
        if (slash == std::string_view::npos) break;
        rest.remove_prefix(slash + 1);
        if (i == 4) parts.clear();  // more segments than any route has
      }
      const bool block_route = (parts.size() == 3 && parts[2] == "definition") ||
                               (parts.size() == 4 && parts[2] == "blocks");
      if (parts.size() == 2 || block_route) {
        name = parts[0];
        what = parts[1];
      }
      if (!block_route) parts.clear();
    }
    if (!parts.empty() && !name.empty() && safe_name(name) && safe_name(what) &&
        (stored.count(name) || live.count(name))) {
      block_route(p, query, parts, r);
      if (record) *record = {p.method, path, r.status};
      return r;
    }
    // `extra`: more header lines (a live run's Hanim-Epoch).
    auto stream_head = [&](std::string_view extra = {}) {
      r.status = 200;
      r.chunked = p.version == 11;
      if (!r.chunked) r.close = true;  // HTTP/1.0: the body ends with the connection
      r.bytes =
          "HTTP/1.1 200 OK\r\nContent-Type: application/vnd.hanim.stream\r\n"
          "Cache-Control: no-store\r\n";
      r.bytes += extra;
      if (r.chunked) r.bytes += "Transfer-Encoding: chunked\r\n";
      r.bytes += r.close ? "Connection: close\r\n\r\n" : "\r\n";
    };
    bool done = false;
    if (name.empty() || what.empty()) {
      content(404, "", "");  // no route
      done = true;
    } else if (!safe_name(name) || !safe_name(what)) {
      content(404, "text/plain", "no such stream\n");
      done = true;
    } else if (auto it = stored.find(name); it != stored.end()) {
      const StoredStream& s = *it->second;
      done = true;
      if (what == "manifest.json") {
        Manifest m = stored_manifest(s, options.lead_blocks, "");
        for (Representation& rep : m.representations) {
          rep.definition_url = rep.id + "/definition";
          rep.block_url = rep.id + "/blocks/{seq}";
        }
        content(200, "application/json", manifest_to_json(m));
      } else if (what == "skeleton.bvh" && !s.skeleton_bvh.empty()) {
        content(200, "text/plain", s.skeleton_bvh);
      } else {
        done = false;
        for (std::size_t i = 0; i < s.reps.size() && !done; ++i) {
          if (s.reps[i].info.id != what) continue;
          done = true;
          stream_head();
          if (head) break;
          const StoredRepresentation& rep = s.reps[i];
          const double t = query_number(query, "t", 0, 0, 1e9);
          const double lead = query_number(
              query, "lead", options.lead_blocks * rep.info.block_seconds, 0, options.max_lead_s);
          ++streams_started;
          r.source = std::make_unique<StoredSource>(active, it->second, i, t, lead);
        }
        if (!done) content(404, "text/plain", "no such stream\n");
        done = true;
      }
    } else if (auto lt = live.find(name); lt != live.end()) {
      done = true;
      if (what == "manifest.json") {
        // Names the live edge: cached a second at most (a block is a second long).
        Manifest m = lt->second->manifest(options.lead_blocks);
        const std::string epoch = std::to_string(lt->second->epoch());
        for (Representation& rep : m.representations) {
          // The definition too: a restarted origin may encode other channels under the same
          // name, and a cache keeps a definition for a year.
          rep.definition_url = rep.id + "/definition?epoch=" + epoch;
          rep.block_url = rep.id + "/blocks/{seq}?epoch=" + epoch;
        }
        content(200, "application/json", manifest_to_json(m),
                "Cache-Control: public, max-age=1\r\n");
      } else if (what == "skeleton.bvh") {
        content(200, "text/plain", lt->second->skeleton_bvh());
      } else if (const int rep = lt->second->find(what); rep >= 0) {
        // The run's epoch: a client that resumes names it, and is told when it has changed.
        stream_head("Hanim-Epoch: " + std::to_string(lt->second->epoch()) + "\r\n");
        if (!head) {
          ++streams_started;
          LiveWatch* w = nullptr;
          for (auto& lw : watches)
            if (lw->stream == lt->second && lw->rep == rep) w = lw.get();
          r.source = std::make_unique<LiveSource>(active, lt->second, rep, query, w);
        }
      } else {
        content(404, "text/plain", "no such stream\n");
      }
    }
    if (!done) content(404, "text/plain", "no such stream\n");
  }
  if (record) *record = {p.method, path, r.status};
  return r;
}

void StreamServer::Impl::block_route(const RequestParser& p, std::string_view query,
                                     const std::vector<std::string_view>& parts, Reply& r) {
  const bool head = p.method == "HEAD";
  auto answer = [&](int status, std::string_view body, std::string_view extra) {
    r.status = status;
    r.bytes = simple_response(status, "text/plain", body, r.close, head, extra);
  };
  auto send = [&](char kind, std::span<const std::uint8_t> bytes) {
    immutable_reply(kind, bytes, p.if_none_match, head, r);
  };
  const std::string name(parts[0]), rep_id(parts[1]);
  bool huge = false;
  std::optional<std::uint64_t> seq;
  if (parts.size() == 4) {
    seq = parse_seq(parts[3], huge);
    if (!seq)
      return answer(400, "a block number is a decimal count from 0 (digits only)\n", kNoStore);
  }
  if (auto it = stored.find(name); it != stored.end()) {
    const StoredStream& s = *it->second;
    for (const StoredRepresentation& rep : s.reps) {
      if (rep.info.id != rep_id) continue;
      const auto& packets = rep.index.packets;
      if (!seq) return send('d', std::span(rep.bytes).subspan(packets[0].offset, packets[0].size));
      // Block SEQ decodes after the definition route's packets alone (a client's decoder is
      // fresh per block), so it is preceded by each character's newest definition before it
      // that the route does not give, in the stream's order (FORMAT.md 14: a character defined
      // late, one redefined). Not every re-send: a block's size stays bounded.
      using Def = std::span<const std::uint8_t>;
      const auto at = [&](const PacketRef& q) { return Def(rep.bytes).subspan(q.offset, q.size); };
      std::vector<Def> route(256);
      for (const auto& [c, d] : definition_packets(at(packets[0]))) route[c] = d;
      std::vector<std::pair<std::size_t, Def>> newest(256);  // per character: (order, packet)
      std::size_t order = 0;
      std::uint64_t n = 0;
      for (std::size_t i = 1; i < packets.size(); ++i) {
        const PacketRef& q = packets[i];
        if (q.definition) {
          for (const auto& [c, d] : definition_packets(at(q))) newest[c] = {++order, d};
          continue;
        }
        if (n++ != *seq) continue;
        std::vector<std::pair<std::size_t, Def>> sent;
        for (std::size_t c = 0; c < newest.size(); ++c) {
          const Def d = newest[c].second;
          if (!d.empty() && !std::equal(d.begin(), d.end(), route[c].begin(), route[c].end()))
            sent.push_back(newest[c]);
        }
        if (sent.empty()) return send('b', at(q));
        std::sort(sent.begin(), sent.end(),
                  [](const auto& a, const auto& b) { return a.first < b.first; });
        std::vector<std::uint8_t> out;
        for (const auto& [o, d] : sent) out.insert(out.end(), d.begin(), d.end());
        out.insert(out.end(), at(q).begin(), at(q).end());
        return send('b', out);
      }
      return answer(404,
                    "no block " + std::string(parts[3]) + ": the stream has " + std::to_string(n) +
                        " blocks (0-" + std::to_string(n ? n - 1 : 0) + ")\n",
                    "Cache-Control: public, max-age=3600\r\n");
    }
    return answer(404, "no such stream\n", "");
  }
  const std::shared_ptr<LiveStream>& stream = live.at(name);
  const int rep = stream->find(rep_id);
  if (rep < 0) return answer(404, "no such stream\n", "");
  // Another run of the stream (a restarted server): its numbers name other blocks, its
  // definition may differ. Hanim-Epoch names this run's.
  if (const std::optional<std::string> e = query_param(query, "epoch");
      e && *e != std::to_string(stream->epoch()))
    return answer(
        404,
        "another run of the stream: this one's epoch is " + std::to_string(stream->epoch()) +
            " (fetch the manifest again)\n",
        std::string(kNoStore) + "Hanim-Epoch: " + std::to_string(stream->epoch()) + "\r\n");
  if (!seq) {
    const std::vector<std::uint8_t> def = stream->definition(rep);
    return send('d', def);
  }
  Reply::Pending want;
  want.stream = stream;
  want.rep = rep;
  want.seq = huge ? ~std::uint64_t(0) : *seq;
  want.head = head;
  want.if_none_match = p.if_none_match;
  for (auto& lw : watches)
    if (lw->stream == stream && lw->rep == rep) want.watch = lw.get();
  live_block(want, want.watch != nullptr, false, r);
  if (!r.pending) return;
  // A waiting request holds a slot until it is answered (Connection::block_answered).
  if (++block_waiters > options.max_block_waiters) {
    --block_waiters;
    r.pending.reset();
    answer(503,
           "too many requests wait for blocks (max_block_waiters = " +
               std::to_string(options.max_block_waiters) + ")\n",
           "Retry-After: 1\r\nCache-Control: no-store\r\n");
  }
}

void StreamServer::Impl::live_block(const Reply::Pending& want, bool may_wait, bool timed_out,
                                    Reply& r) {
  r.pending.reset();
  std::vector<std::uint8_t> bytes;
  std::int64_t edge = -1, oldest = -1;
  const LiveStream::BlockStatus st = want.stream->block(want.rep, want.seq, bytes, edge, oldest);
  const std::string edge_field = "Hanim-Live-Edge: " + std::to_string(edge) + "\r\n";
  const std::string seq = want.seq == ~std::uint64_t(0) ? "(huge)" : std::to_string(want.seq);
  auto refuse = [&](int status, const std::string& body, std::string_view extra) {
    r.status = status;
    r.bytes = simple_response(status, "text/plain", body, r.close, want.head,
                              std::string(kNoStore) + edge_field + std::string(extra));
  };
  switch (st) {
    case LiveStream::BlockStatus::Ok:
      return immutable_reply('b', bytes, want.if_none_match, want.head, r);
    case LiveStream::BlockStatus::Gone:
      return refuse(
          410,
          "block " + seq + " is no longer held (the oldest is " + std::to_string(oldest) + ")\n",
          "");
    case LiveStream::BlockStatus::Ended:
      return refuse(404, "the stream ended at block " + std::to_string(edge) + "\n",
                    "Hanim-Stream-Ended: 1\r\n");
    case LiveStream::BlockStatus::NotYet:
      break;
  }
  // Ahead of the edge: waited for within max_block_ahead, else refused at once.
  const std::uint64_t limit = std::uint64_t(edge + 1) + options.max_block_ahead;  // edge -1: none
  if (want.seq >= limit)
    return refuse(404,
                  "block " + seq + " is beyond the live edge (" + std::to_string(edge) +
                      ") + max_block_ahead (" + std::to_string(options.max_block_ahead) + ")\n",
                  "");
  if (timed_out || !may_wait)
    return refuse(503,
                  "block " + seq + " was not produced within " +
                      std::to_string(timed_out ? options.block_wait_ms : 0) + " ms\n",
                  "Retry-After: 1\r\n");
  r.pending = want;
}

void StreamServer::Impl::serve_file(const RequestParser& p, const std::string& root,
                                    std::string rel, bool player, Reply& r) {
  const bool head = p.method == "HEAD";
  detail::StaticFile f;
  const detail::StaticStatus status = detail::open_static(
      root, std::move(rel), detail::accepts_gzip(p.accept_encoding), options.max_file_bytes, f);
  if (status != detail::StaticStatus::Ok) {
    std::string text = "not found\n";
    if (status == detail::StaticStatus::BadPath) {
      r.close = true;
      text = "a control character in the path\n";
    } else if (status == detail::StaticStatus::NoRoot && player) {
      // The folder is named on the server's side only (hanim serve prints it at start).
      text =
          "the web player is not built: run scripts/web.sh, or give hanim serve --web-root DIR\n";
    }
    r.status = status == detail::StaticStatus::BadPath ? 400 : 404;
    r.bytes = simple_response(r.status, "text/plain; charset=utf-8", text, r.close, head);
    return;
  }
  // Whichever variant is sent, the answer depends on Accept-Encoding; no-cache: the names carry
  // no content hash, so a client revalidates each time (a 304 when the tag still matches).
  std::string fields =
      "ETag: " + f.etag + "\r\nCache-Control: no-cache\r\nVary: Accept-Encoding\r\n";
  if (!f.last_modified.empty()) fields += "Last-Modified: " + f.last_modified + "\r\n";
  const std::string connection = r.close ? "Connection: close\r\n" : "";
  if (!p.if_none_match.empty() && detail::etag_matches(p.if_none_match, f.etag)) {
    r.status = 304;
    r.bytes = "HTTP/1.1 304 Not Modified\r\n" + fields + connection + "\r\n";
    return;
  }
  r.status = 200;
  r.bytes = "HTTP/1.1 200 OK\r\nContent-Type: " + std::string(f.type) + "\r\n";
  if (f.gzip) r.bytes += "Content-Encoding: gzip\r\n";
  r.bytes += "Content-Length: " + std::to_string(f.size) + "\r\n" + fields + connection + "\r\n";
  if (head || f.size == 0) return;
  r.chunked = false;
  r.sized = true;
  r.source = std::make_unique<FileSource>(files_active, std::move(f.stream), f.size);
}

void StreamServer::Impl::accept() {
  acceptor->async_accept(asio::make_strand(*io), [this](error_code ec, tcp::socket socket) {
    if (stopping || !acceptor->is_open()) return;
    if (ec) {
      // Out of descriptors (or another passing failure): try again shortly, not in a spin.
      accept_retry->expires_after(std::chrono::milliseconds(50));
      accept_retry->async_wait([this](error_code e) {
        if (!e && !stopping) accept();
      });
      return;
    }
    admit(std::move(socket));
    accept();
  });
}

void StreamServer::Impl::admit(tcp::socket socket) {
  error_code ec;
  const asio::ip::address peer = socket.remote_endpoint(ec).address();
  if (ec) return;  // gone already
  std::shared_ptr<Connection> c;
  std::shared_ptr<Connection> victim;
  {
    std::lock_guard<std::mutex> lock(mu);
    const std::size_t from_peer = per_address.count(peer) ? per_address[peer] : 0;
    bool refuse = from_peer >= options.max_per_address;
    if (!refuse && open >= cap) {
      // Under pressure the longest-idle keep-alive connection makes room; failing that, one
      // that has sent nothing for kFreshGrace since it connected (not one that has only just
      // connected and is about to send its request); none: refused.
      const auto grace = Clock::now() - kFreshGrace;
      for (std::list<Connection*>* l : {&idle, &fresh}) {
        for (auto it = l->begin(); it != l->end() && !victim;) {
          if (l == &fresh && (*it)->idle_since() > grace) break;  // oldest first: none older
          victim = (*it)->weak_from_this().lock();
          if (!victim) {
            ++it;  // being destroyed: its destructor unlists it
            continue;
          }
          victim->unlist_idle();
          it = l->erase(it);
        }
        if (victim) break;
      }
      refuse = !victim;
    }
    if (refuse) {
      if (refusing >= refuse_cap) return;  // the socket closes here: no answer at all
      ++refusing;
      c = std::make_shared<Connection>(*this, std::move(socket), true);
      c->list(all.insert(all.end(), c.get()));
    } else {
      ++open;
      ++per_address[peer];
      c = std::make_shared<Connection>(*this, std::move(socket), false);
      c->list(all.insert(all.end(), c.get()));
    }
  }
  if (victim) victim->close_soon(true);
  c->start();
}

int StreamServer::start(std::string& error) {
  Impl& d = *impl_;
  if (d.started) {
    error = "already started";
    return -1;
  }
  d.stopping = false;
  // Each connection is a descriptor: the cap stays below the process's limit, with room for
  // files and the listening socket.
  rlimit lim{};
  std::size_t fds = SIZE_MAX;
  if (getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    fds = lim.rlim_cur > 64 ? std::size_t(lim.rlim_cur - 64) : 1;
  d.cap = std::max<std::size_t>(1, std::min(d.options.max_connections, fds));
  d.refuse_cap = std::min(kMaxRefusing, fds - std::min(fds, d.cap));
  d.io.emplace();
  d.acceptor.emplace(asio::make_strand(*d.io));  // accept handlers and stop() in order
  d.accept_retry.emplace(d.acceptor->get_executor());
  error_code ec;
  const asio::ip::address address = asio::ip::make_address(d.options.bind, ec);
  if (!ec) {
    const tcp::endpoint ep(address, std::uint16_t(d.options.port));
    d.acceptor->open(ep.protocol(), ec);
    if (!ec) d.acceptor->set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) d.acceptor->bind(ep, ec);
    if (!ec) d.acceptor->listen(int(std::clamp<std::size_t>(d.options.backlog, 16, 65535)), ec);
  }
  if (ec) {
    error = "cannot bind " + d.options.bind + ":" + std::to_string(d.options.port);
    d.acceptor.reset();
    d.accept_retry.reset();
    d.io.reset();
    return -1;
  }
  const int port = d.acceptor->local_endpoint(ec).port();
  d.started = true;
  d.accept();
  const int poll_ms = std::max(1, d.options.live_poll_ms);
  for (auto& [name, stream] : d.live) {
    for (const Representation& rep : stream->manifest(d.options.lead_blocks).representations) {
      auto w = std::make_unique<LiveWatch>();
      w->stream = stream;
      w->rep = stream->find(rep.id);
      if (w->rep < 0) continue;
      w->timer.emplace(asio::make_strand(*d.io));
      LiveWatch* p = w.get();
      asio::post(w->timer->get_executor(), [p, poll_ms] { p->tick(poll_ms); });
      d.watches.push_back(std::move(w));
    }
  }
  std::size_t n = d.options.threads;
  if (n == 0) n = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 4);
  for (std::size_t i = 0; i < n; ++i) d.threads.emplace_back([&d] { d.io->run(); });
  return port;
}

void StreamServer::stop() {
  Impl& d = *impl_;
  d.stopping = true;
  for (auto& [n, s] : d.live) s->stop();
  if (!d.started) return;
  d.started = false;
  // The acceptor and every connection are closed on their own executors; the threads end when
  // nothing is left to run (or, should a close not get through, after two seconds).
  asio::post(d.acceptor->get_executor(), [&d] {
    error_code ec;
    d.acceptor->close(ec);
    d.accept_retry->cancel();
  });
  // Closed again every 100 ms: one admitted while `stopping` was being set is caught too.
  const auto give_up = Clock::now() + std::chrono::seconds(2);
  for (int round = 0;; ++round) {
    std::vector<std::shared_ptr<Impl::Connection>> open;
    {
      std::lock_guard<std::mutex> lock(d.mu);
      if (d.open == 0 && d.refusing == 0) break;
      if (round % 20 == 0)
        for (Impl::Connection* w : d.all)
          if (auto c = w->weak_from_this().lock()) open.push_back(std::move(c));
    }
    for (auto& c : open) c->close_soon(false);
    open.clear();  // outside the lock: the last reference may be this one
    if (round % 20 == 0)
      for (auto& w : d.watches) w->wake_all();
    if (Clock::now() > give_up) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  d.io->stop();
  for (std::thread& t : d.threads) t.join();
  d.threads.clear();
  // The I/O objects go before the io_context they belong to (the handlers still queued are
  // destroyed, not run, with it).
  d.watches.clear();
  d.accept_retry.reset();
  d.acceptor.reset();
  d.io.reset();  // destroys what handlers still held
}

std::string StreamServer::respond(std::string_view request, std::size_t max_response_bytes,
                                  RequestRecord* routed) {
  Impl& d = *impl_;
  RequestReader reader(d.options);
  // Fed as a connection receives bytes: never more than the reader has room for at once.
  RequestReader::State state = RequestReader::State::NeedMore;
  while (state == RequestReader::State::NeedMore && !request.empty()) {
    const std::size_t n = std::min(reader.room(), request.size());
    reader.buffer.append(request.substr(0, n));
    request.remove_prefix(n);
    state = reader.parse();
  }
  if (state == RequestReader::State::NeedMore) state = reader.at_end();
  if (state == RequestReader::State::NeedMore) return {};  // nothing arrived
  Reply r = state == RequestReader::State::Error ? d.error_reply(reader, routed)
                                                 : d.handle(reader, routed);
  std::string out = std::move(r.bytes);
  while (r.source && out.size() < max_response_bytes) {
    const Step s = r.source->next(false);
    if (s.kind == Step::Data) {
      if (r.chunked) out += chunk_header(s.view.size());
      out.append(reinterpret_cast<const char*>(s.view.data()), s.view.size());
      if (r.chunked) out += "\r\n";
    } else {
      // The end, or a live stream with nothing more now.
      if (s.kind == Step::End && r.chunked) out += "0\r\n\r\n";
      break;
    }
  }
  if (out.size() > max_response_bytes) out.resize(max_response_bytes);
  return out;
}

ServerStats StreamServer::stats() const {
  const Impl& d = *impl_;
  return {d.requests, d.streams_started, d.rejected, d.bytes_sent, d.active};
}

}  // namespace hanim::net
