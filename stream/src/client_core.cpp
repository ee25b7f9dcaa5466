#include "hanim/stream/client_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <new>
#include <optional>
#include <random>
#include <utility>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/errors.hpp"
#include "hanim/core/diagnostics.hpp"

namespace hanim::stream {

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

constexpr double kInf = std::numeric_limits<double>::infinity();
// A response begun, then no byte for this long, is a stall.
constexpr double kStallS = 5;
// Undecoded input past this makes wants_bytes() false.
constexpr std::size_t kMaxUnread = 64u << 10;
// A definition fetched alone (block addressing) longer than this is not one.
constexpr std::size_t kMaxDefinitionBytes = 1u << 20;

void set_code(Code* out, Code code) {
  if (out) *out = code;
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

// A failure: its code and its one-line message (the code's detail).
struct Why {
  Code code = Code::None;
  std::string text;
};

// "HTTP 302: redirected to X (redirects are not followed)" for a 3xx, else "HTTP 404".
Why status_error(const ResponseHead& head) {
  Why e{Code::HttpStatus, "HTTP " + std::to_string(head.status)};
  if (head.status >= 300 && head.status < 400) {
    e.code = Code::Redirect;
    e.text +=
        head.location.empty() ? std::string(": a redirect") : ": redirected to " + head.location;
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

namespace {

// At namespace scope, not nested in Impl: clang will not default-construct a nested class
// whose member initializers it has not yet parsed (optional::emplace() fails).
struct Buffered {
  std::uint64_t first = 0, count = 0;
  std::shared_ptr<const codec::StreamDefinition> def;
  std::size_t vpf = 0;
  std::vector<float> values;
  std::string rep;
  // A stream of several characters (format version 5): every character's block of the packet
  // (values above then empty). A block shorter than `count` holds its last frame.
  struct Part {
    std::uint8_t character = 0;
    std::shared_ptr<const codec::StreamDefinition> def;
    std::size_t vpf = 0, frames = 0;
    std::vector<float> values;
  };
  std::vector<Part> parts;
  std::size_t bytes() const {
    std::size_t n = values.size();
    for (const Part& p : parts) n += p.values.size();
    return n * sizeof(float);
  }
  std::size_t frame_bytes() const {
    std::size_t n = vpf;
    for (const Part& p : parts) n += p.vpf;
    return n * sizeof(float);
  }
};
// What a request fetches: a representation's long response (the definition, then blocks), or
// with block addressing its definition alone, or one block.
// A live manifest fetched again (a block route's 404: the origin may have restarted) is
// Manifest.
enum class Kind { Long, Definition, Block, Manifest };

// The request being received.
struct Conn {
  Kind kind = Kind::Long;
  std::uint64_t seq = 0;  // Block: its number
  std::vector<std::uint8_t>
      def_body;  // Definition, Manifest: the bytes (at most kMaxDefinitionBytes)
  std::uint64_t id = 0;
  std::string url;
  codec::Decoder decoder;
  std::shared_ptr<const codec::StreamDefinition> def;
  std::size_t rep = 0;
  double start = 0;
  bool have_t0 = false;
  std::uint64_t t0 = 0;  // first block's timestamp
  double lead_s = 0;
  std::uint64_t bytes = 0;
  // What the response brought: valid packets (definitions and blocks), blocks new to the
  // stream, blocks already received, damaged packets (and the last one's code).
  std::uint64_t packets = 0, new_blocks = 0, repeats = 0, damaged = 0;
  codec::ErrorCode last_damage = codec::ErrorCode::Ok;
  double last_packet = 0;  // the last complete packet (or the start): the trickle clock
  bool got_header = false;
  double retry_after_s = 0;  // a Retry-After header's seconds (0: none)
  // The burst: what the server sends at once (lead) measures the link.
  bool burst_done = false;
  // The burst arrived too fast to time (a few hundred bytes in one read, or a reader held up):
  // its estimate is only a lower bound, so the choice may go up one representation, not more.
  bool burst_untimed = false;
  double first_cb = 0, last_cb = 0;
  std::uint64_t first_cb_bytes = 0, callbacks = 0;
  int switch_to = -1;
  bool input = false;            // bytes pushed that next() has not reported NeedInput for
  std::size_t unread = 0;        // bytes pushed since the decoder last needed input
  std::optional<Buffered> held;  // a decoded block waiting for room in the buffer
  // Several characters: each one's definition, and the blocks of the data packet being decoded
  // (a frame plays once every character's block of it came: DecodedBlock::last_in_packet).
  std::vector<std::shared_ptr<const codec::StreamDefinition>> character_defs;
  std::vector<Buffered::Part> scene;
  double scene_decode_s = 0;
  bool ended = false;  // the transport's on_end came: `end` once the input is done
  TransportEnd end;
  // A live long response of another run than the last block's (its Hanim-Epoch differs: the
  // origin restarted): its first block is placed after the last one received.
  bool new_run = false;
  std::string epoch;  // Long: the response's Hanim-Epoch ("": none)
};

}  // namespace

struct ClientCore::Impl {
  ClientOptions options;
  Transport* transport = nullptr;
  std::function<double()> work_clock;
  Manifest manifest;
  bool adaptive = false;
  std::string base;  // URL prefix the representations' urls are relative to
  std::vector<Representation> reps;
  double declared_s = 0;  // the manifest's duration of a stored stream (0: none declared)

  std::deque<Buffered> buffer;
  std::size_t buffered_bytes = 0;  // decoded values in `buffer`
  std::uint64_t received_end = 0;  // frame after the newest block received
  bool have_received = false;
  // The newest block a block request brought (its representation and number; rep -1: none): a
  // short one (a live stream's last, written at its end) ends before the next block's first
  // frame, so the block after it is asked for, not itself again.
  int last_block_rep = -1;
  std::uint64_t last_block_seq = 0;
  std::uint64_t cursor = 0;
  bool playing = false, in_stall = false, have_last = false;
  double stall_start = 0;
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
  std::vector<double> banned_until;
  std::vector<double> ban_s;
  double last_switch = -kInf;
  std::deque<std::pair<double, std::uint64_t>> window;  // (time, total bytes)
  std::uint64_t total_bytes = 0;

  int forced = -1;       // the representation forced now (index into reps; -1: adaptation)
  bool running = false;  // start() succeeded
  bool done = false;     // receiving is over: no request live or to come
  double started = 0;

  // Block addressing (the manifest offers every representation's definition_url and
  // block_url): each block is its own request, the definition fetched once per representation
  // and fed to each block's decoder first. Off: the long response per representation.
  bool blocks = false;
  std::vector<std::vector<std::uint8_t>> defs;  // per rep, once fetched
  // The schedule blocks are judged late against (block addressing): when the first block of
  // the current run was asked for, and its first frame.
  bool run_started = false, run_have_t0 = false;
  double run_start = 0;
  std::uint64_t run_t0 = 0;
  // A live stream's runs (a restarted origin numbers its blocks and frames from 0 again, under
  // a new epoch in its URLs): a block's frames are placed at its frame + frame_offset, so the
  // new run's first block follows the last one received (the timeline goes on).
  std::int64_t frame_offset = 0;
  // The run followed: its epoch, from the block URLs or a long response's Hanim-Epoch (empty:
  // not known). A resumed long response names it (?epoch=), so the server can tell another
  // run's ?t= from its own.
  std::string run_epoch;
  bool need_manifest = false;  // a block route's 404: the manifest is fetched again first
  int resyncs = 0;             // manifests fetched again since the last new block

  // The receive side between requests.
  std::optional<Conn> conn;
  std::uint64_t next_id = 0;
  std::size_t rep = 0;
  double next_at = kInf;  // when the next request starts (a back-off), while none is live
  int failures = 0, backoff_ms = 100;
  std::minstd_rand jitter;

  // The first failure wins: later ones are consequences. Never throws: under memory exhaustion
  // the message may be shortened to "out of memory".
  void fail(Code code, std::string_view why, Code cause = Code::None) noexcept {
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
  // Receiving is over (the server ended the stream, a failure, stop()).
  void finish() noexcept {
    if (conn) {
      if (!conn->ended) transport->cancel(conn->id);
      conn.reset();
    }
    next_at = kInf;
    done = true;
    stats.ended = true;
  }
  // The server sent what no honest stream holds (a timeline jump, a frame rate out of range),
  // or memory ran out: nothing more of it is played, the blocks buffered from it included, so
  // the player ends with the error at once instead of playing on to it.
  void fatal(Code code, const std::string& why) noexcept {
    try {
      fail(code, conn ? conn->url + ": " + why : why);
    } catch (...) {
      fail(code, "out of memory");
    }
    cut_short = true;
    finish();
  }
  void out_of_memory() noexcept {
    fail(Code::OutOfMemory, "out of memory");
    cut_short = true;
    finish();
  }

  int find(const std::string& id) const {
    for (std::size_t i = 0; i < reps.size(); ++i)
      if (reps[i].id == id) return int(i);
    return -1;
  }

  std::string rep_url(std::size_t r, bool resume) const {
    std::string url = adaptive ? base + reps[r].url : options.url;
    char q[96];
    std::snprintf(q, sizeof q, "%clead=%.3f", url.find('?') == std::string::npos ? '?' : '&',
                  options.lead_s);
    url += q;
    if (resume && fps > 0) {
      // In the run's own frames (frame_offset places them on this client's timeline).
      const double run_frame = double(std::int64_t(received_end) - frame_offset);
      std::snprintf(q, sizeof q, "&t=%.6f", std::max(0.0, run_frame) / fps);
      url += q;
      if (!run_epoch.empty()) url += "&epoch=" + run_epoch;
    }
    return url;
  }

  // The epoch a live block URL names ("...?epoch=E"), or "".
  static std::string epoch_of(const std::string& url) {
    const std::size_t k = url.find("epoch=");
    if (k == std::string::npos) return {};
    const std::size_t from = k + 6;
    std::size_t to = from;
    while (to < url.size() && url[to] >= '0' && url[to] <= '9') ++to;
    return url.substr(from, to - from);
  }

  // The number of the block that holds the frame after the newest received (after a switch to
  // longer blocks it overlaps what was received, as the long response's resume does), or the
  // first.
  std::uint64_t next_seq(std::size_t r) const {
    // Nothing yet: a live stream's edge when the manifest was made (a block there already, so
    // playback starts within a block of live), else the first.
    if (!have_received) return manifest.live && reps[r].live_edge >= 0 ? reps[r].live_edge : 0;
    const std::int64_t run_frame = std::int64_t(received_end) - frame_offset;
    const std::uint64_t seq = std::uint64_t(std::max<std::int64_t>(0, run_frame)) /
                              std::max<std::uint32_t>(1, reps[r].frames_per_block);
    if (last_block_rep == int(r) && seq <= last_block_seq) return last_block_seq + 1;
    return seq;
  }

  std::string block_url(std::size_t r, std::uint64_t seq) const {
    std::string t = reps[r].block_url;
    t.replace(t.find("{seq}"), 5, std::to_string(seq));
    return base + t;
  }

  void open_request(double now) {
    next_at = kInf;
    // The newest forced choice: over the one that ended the last response (keys pressed
    // twice), and after a lost connection.
    if (forced >= 0) rep = std::size_t(forced);
    Kind kind = Kind::Long;
    std::uint64_t seq = 0;
    if (blocks && need_manifest) {
      kind = Kind::Manifest;
    } else if (blocks) {
      kind = defs[rep].empty() ? Kind::Definition : Kind::Block;
      seq = next_seq(rep);
      // A stored stream's last block received: the stream is over.
      if (kind == Kind::Block && !manifest.live && seq >= reps[rep].blocks) return finish();
      if (kind == Kind::Block && !run_started) run_started = true, run_start = now;
    }
    Conn& c = conn.emplace();
    c.kind = kind;
    c.seq = seq;
    c.id = ++next_id;
    c.rep = rep;
    c.decoder = codec::Decoder(codec::Limits{1u << 20, std::uint32_t(options.max_block_values)});
    c.lead_s = kind == Kind::Long ? options.lead_s : 0;
    c.start = c.last_packet = now;
    if (kind == Kind::Long)
      c.url = rep_url(rep, have_received);
    else if (kind == Kind::Definition)
      c.url = base + reps[rep].definition_url;
    else if (kind == Kind::Manifest)
      c.url = options.url;
    else
      c.url = block_url(rep, seq);
    if (kind == Kind::Block) {
      // The block decodes after its representation's definition, as in the long response
      // (not counted as received: it came once, with the definition's request).
      c.decoder.push(defs[rep]);
      c.input = true;
    }
    if (adaptive) stats.requested = reps[rep].id;
    transport->start(TransportRequest{c.id, c.url});
  }

  // The server has no block addressing after all (its definition route is missing): the long
  // response from here on.
  void fall_back(double now) {
    Conn c = std::move(*conn);
    conn.reset();
    if (!c.ended) transport->cancel(c.id);
    blocks = false;
    open_request(now);
  }

  // A block request that ended without a transport error, its input decoded.
  void block_over(double now) {
    Conn& c = *conn;
    // No new block (nothing, damage, or one already received: asked again at once it would
    // come again) is a failed request: the back-off, and the count of failures.
    if (c.new_blocks == 0) {
      Why why = c.bytes == 0 ? Why{Code::EmptyResponse, "the server's response is empty"}
                             : Why{Code::NotAStream, "block " + std::to_string(c.seq) + ": " +
                                                         std::to_string(c.bytes) +
                                                         " bytes with no new block"};
      return request_over(now, std::move(why), false);
    }
    // The next block at once (a switch decided on this one takes effect here, its boundary).
    failures = 0;
    resyncs = 0;
    backoff_ms = std::max(1, options.backoff_initial_ms);
    const int to = c.switch_to;
    conn.reset();
    if (to >= 0 && std::size_t(to) != rep) {
      rep = std::size_t(to);
      ++stats.switches;
      last_switch = now;
      run_started = run_have_t0 = false;
    }
    open_request(now);
  }

  // The live request ends for a switch at a block boundary: the next starts at once.
  void switch_now(double now) {
    if (!conn->ended) transport->cancel(conn->id);
    rep = std::size_t(conn->switch_to);
    conn.reset();
    run_started = run_have_t0 = false;
    ++stats.switches;
    last_switch = now;
    failures = 0;
    backoff_ms = std::max(1, options.backoff_initial_ms);
    open_request(now);
  }

  // A forced choice other than this connection's representation: marks the switch.
  bool forced_elsewhere(Conn& c) {
    if (forced < 0 || std::size_t(forced) == c.rep) return false;
    c.switch_to = forced;
    return true;
  }

  // A stalled connection (a response begun, then no byte for 5 s) or a trickle (bytes, but no
  // complete packet within packet_timeout_ms).
  std::optional<Why> trickled(const Conn& c, double now) const {
    if (c.got_header && now - (c.callbacks ? c.last_cb : c.start) >= kStallS)
      return Why{Code::Stalled, "stalled: no byte for 5 s (" + std::to_string(c.bytes) +
                                    " bytes on this connection)"};
    if (options.packet_timeout_ms <= 0 || now - c.last_packet < options.packet_timeout_ms / 1000.0)
      return std::nullopt;
    return Why{Code::Trickle, "trickle: no complete packet in " +
                                  format_s(options.packet_timeout_ms / 1000.0) + " s (" +
                                  std::to_string(c.bytes) + " bytes on this connection)"};
  }

  // The live request is over with `why` (None: the server ended the stream): the stream ends,
  // or the next request waits its back-off.
  void request_over(double now, Why why, bool permanent) {
    Conn c = std::move(*conn);
    conn.reset();
    if (!c.ended) transport->cancel(c.id);
    if (why.code == Code::None) return finish();  // the server ended the stream
    if (permanent) {
      fail(why.code, c.url + ": " + why.text);
      return finish();
    }
    // A connection that brought a new block resets the count of failures before it; one that
    // brought only blocks already received (a server that re-sends and hangs up) or damage
    // does not.
    if (c.new_blocks > 0) {
      failures = 0;
      backoff_ms = std::max(1, options.backoff_initial_ms);
    } else if (c.repeats > 0) {
      why.text += " (it brought only blocks already received)";
    } else if (c.damaged > 0) {
      why.text += " (it brought only damaged packets)";
    }
    if (++failures > options.max_reconnects) {
      fail(Code::TooManyFailures,
           c.url + ": gave up after " + std::to_string(failures) +
               " failed connections in a row (max_reconnects = " +
               std::to_string(options.max_reconnects) + "); the last: " + why.text,
           why.code);
      return finish();
    }
    if (stats.reconnects >= std::uint64_t(std::max(0, options.max_reconnects_total))) {
      fail(Code::TooManyReconnects,
           c.url + ": gave up after " + std::to_string(stats.reconnects) +
               " reconnects in all (max_reconnects_total); the last: " + why.text,
           why.code);
      return finish();
    }
    // Block addressing: the schedule starts again with the next block.
    run_started = run_have_t0 = false;
    // Exponential back-off with jitter (uniform in [b/2, b]), at least a Retry-After.
    const int cap = std::max(1, options.backoff_max_ms);
    int wait_ms = backoff_ms / 2 + int(jitter() % std::uint32_t(backoff_ms / 2 + 1));
    wait_ms = std::max(wait_ms, int(std::min(c.retry_after_s * 1000, double(cap))));
    ++stats.reconnects;
    next_at = now + wait_ms / 1000.0;
    backoff_ms = std::min(backoff_ms * 2, cap);
  }

  // The transport ended the live request and its input is decoded: why it ended.
  void end_of_response(double now) {
    Conn& c = *conn;
    if (c.end.code != Code::None) return request_over(now, {c.end.code, c.end.text}, false);
    if (c.kind == Kind::Manifest) return manifest_again(now);
    if (c.kind == Kind::Definition) {
      if (c.def_body.empty())  // asked again at once it would be empty again: the back-off
        return request_over(now, {Code::EmptyResponse, "the server's response is empty"}, false);
      defs[c.rep] = std::move(c.def_body);
      conn.reset();
      return open_request(now);  // the block, at once
    }
    // The server ended the response: a packet cut short at its end, or a run of bytes that
    // never became one, is damage too (the decoder reports a run when it ends).
    c.decoder.finish();
    for (codec::DecodeEvent e; (e = c.decoder.next()) != codec::DecodeEvent::NeedInput;)
      if (e == codec::DecodeEvent::Error &&
          codec::severity(c.decoder.error().code) == codec::Severity::Error)
        damage(c);
    if (c.kind == Kind::Block) return block_over(now);
    Why why;
    if (c.packets == 0 && c.bytes > 0) {
      why = {Code::NotAStream, "not a hanim stream: " + std::to_string(c.bytes) +
                                   " bytes with no valid packet (the decoder: " +
                                   std::string(codec::code_name(c.last_damage)) + ")"};
    } else if (!have_received) {
      why = c.bytes == 0
                ? Why{Code::EmptyResponse, "the server's response is empty"}
                : Why{Code::EndedBeforeFirstBlock, "the stream ended before its first block (" +
                                                       std::to_string(c.bytes) + " bytes)"};
    }
    request_over(now, std::move(why), true);  // asking again will not change these answers
  }

  // A live block route answered 404 (not the stream's end): this run's numbers may be gone
  // (the origin restarted: another epoch) or the client's edge wrong. The manifest is fetched
  // again, at once the first time; a 404 again after that waits the back-off, and counts.
  void resync(double now, const ResponseHead& head) {
    need_manifest = true;
    if (resyncs++ > 0) return request_over(now, status_error(head), false);
    Conn c = std::move(*conn);
    conn.reset();
    if (!c.ended) transport->cancel(c.id);
    open_request(now);
  }

  // The manifest fetched again: another run (its block or definition URLs differ: another
  // epoch) is followed from its live edge, placed after the last block received; the blocks
  // of the run skipped to reach that edge are counted missed. The same run: the block is asked
  // again after the back-off.
  void manifest_again(double now) {
    Conn& c = *conn;
    const std::string_view json(reinterpret_cast<const char*>(c.def_body.data()),
                                c.def_body.size());
    ManifestError why;
    std::optional<Manifest> m = parse_manifest(json, why);
    if (!m || !m->live)
      return request_over(
          now, {Code::NotAManifest, m ? "the stream is no longer live" : why.message}, false);
    std::vector<Representation> next = reps;
    bool other_run = false;
    for (Representation& r : next) {
      const Representation* n = nullptr;
      for (const Representation& x : m->representations)
        if (x.id == r.id) n = &x;
      if (!n || n->block_url.empty() || n->definition_url.empty() || n->frames_per_block == 0)
        return request_over(now,
                            {Code::NoSuchRepresentation,
                             "the manifest fetched again has no block URLs of '" + r.id + "'"},
                            true);
      if (n->block_url != r.block_url || n->definition_url != r.definition_url ||
          n->frames_per_block != r.frames_per_block)
        other_run = true;
      r = *n;
    }
    need_manifest = false;
    reps = std::move(next);
    manifest = *m;
    manifest.representations = reps;
    if (!other_run)
      return request_over(
          now, {Code::HttpStatus, "HTTP 404 for a block of the run the manifest names"}, false);
    // The new run: definitions again, its edge (or its first block, still to come) next.
    for (auto& d : defs) d.clear();
    run_epoch = epoch_of(reps[rep].block_url);
    const Representation& r = reps[rep];
    const std::uint64_t edge = std::uint64_t(std::max<std::int64_t>(0, r.live_edge));
    frame_offset = std::int64_t(received_end) - std::int64_t(edge * r.frames_per_block);
    last_block_rep = -1;  // numbers of the old run
    stats.missed_blocks += edge;
    ++stats.restarts;
    run_started = run_have_t0 = false;
    failures = 0;
    resyncs = 0;
    backoff_ms = std::max(1, options.backoff_initial_ms);
    conn.reset();
    open_request(now);
  }

  void damage(Conn& c) {
    const codec::StreamError& err = c.decoder.error();
    ++c.damaged;
    c.last_damage = err.code;
    ++stats.damaged;
    stats.damage = std::string(codec::code_name(err.code)) + " at byte " +
                   std::to_string(err.offset) + " of the response";
  }

  bool room_for(const Buffered& x) const {
    const std::size_t bytes = x.bytes();
    return buffer.size() < options.buffer_blocks &&
           (buffer.empty() || buffered_bytes + bytes <= options.buffer_bytes);
  }

  // A decoded block: checked against the timeline, then held until the buffer has room.
  void accept_block(Conn& c, const codec::DecodedBlock& b, double decode_s, bool timed,
                    std::vector<Buffered::Part>* parts = nullptr) {
    if (!c.def || b.frame_count == 0) return;
    const double rate = c.def->rate.fps();
    const double block_s = c.def->frames_per_block / rate;
    if (timed) {
      double& f = decode_fraction[c.rep];
      const double x = decode_s / block_s;
      f = f < 0 ? x : 0.8 * f + 0.2 * x;
    }
    // A live long response of a new run: its first block goes right after the last one
    // received (the timeline goes on); the run's blocks before it are missed.
    if (c.new_run) {
      c.new_run = false;
      frame_offset = std::int64_t(received_end) - std::int64_t(b.first_frame);
      stats.missed_blocks += b.first_frame / std::max<std::uint32_t>(1, c.def->frames_per_block);
      ++stats.restarts;
      last_block_rep = -1;  // numbers of the old run
      for (auto& d : defs) d.clear();
    }
    // The run is this response's once one of its blocks came (a response cut before one leaves
    // the resume in the old run's terms).
    if (!c.epoch.empty()) run_epoch = c.epoch;
    // A block's frames are its run's: placed on the client's timeline.
    const std::uint64_t first = std::uint64_t(std::int64_t(b.first_frame) + frame_offset);
    if (!c.have_t0) c.have_t0 = true, c.t0 = first;
    fps = rate;
    const std::uint64_t end = first + b.frame_count;
    if (have_received && end <= received_end) {
      ++c.repeats;  // a repeat after a resume: not progress
      return;
    }
    // A block far beyond the stream's timeline is damage, not a reason to hold (or record) all
    // the frames up to it. The decoder now expects frames after it, so the rest of this
    // response is lost too, and a server that sends it cannot be trusted with the timeline:
    // the stream fails (what was received before still plays).
    const double margin = options.max_gap_s * rate;
    std::string beyond;
    if (have_received && double(first) > double(received_end) + margin) {
      beyond =
          "block at frame " + std::to_string(first) + " is " +
          std::to_string(first - received_end) +
          " frames past the newest block (more than max_gap_s = " + format_s(options.max_gap_s) +
          " s)";
    } else if (declared_s > 0 && double(first) > (declared_s + options.max_gap_s) * rate) {
      beyond = "block at frame " + std::to_string(first) + " starts past the declared " +
               format_s(declared_s) + " s (+ max_gap_s = " + format_s(options.max_gap_s) + " s)";
    }
    if (!beyond.empty()) {
      ++c.damaged;
      ++stats.damaged;
      stats.damage = beyond;
      return fatal(Code::TimelineJump, beyond + ": the stream's timeline cannot be trusted");
    }
    Buffered& x = c.held.emplace();
    x.first = first;
    x.count = b.frame_count;
    x.def = c.def;
    if (parts) {
      x.parts = std::move(*parts);
    } else {
      x.vpf = b.values_per_frame;
      x.values = b.values;
    }
    x.rep = adaptive ? reps[c.rep].id : std::string("stream");
  }

  // Moves the held block into the jitter buffer when there is room. False when it must wait.
  bool place_held(double now) {
    Conn& c = *conn;
    if (!room_for(*c.held)) return false;
    Buffered x = std::move(*c.held);
    c.held.reset();
    const std::size_t bytes = x.bytes();
    const std::uint64_t end = x.first + x.count;
    // Keep the deque in timestamp order (blocks arrive in order except after a switch overlap).
    auto at = std::upper_bound(buffer.begin(), buffer.end(), x.first,
                               [](std::uint64_t f, const Buffered& y) { return f < y.first; });
    if (stats.block_representations.size() < kMaxListedBlocks)
      stats.block_representations.push_back(x.rep);
    buffer.insert(at, std::move(x));
    buffered_bytes += bytes;
    ++stats.blocks;
    ++c.new_blocks;
    if (c.kind == Kind::Block && end >= received_end) {
      last_block_rep = int(c.rep);
      last_block_seq = c.seq;
    }
    received_end = std::max(received_end, end);
    have_received = true;
    if (stats.startup_ms < 0) stats.startup_ms = (now - started) * 1000;
    c.last_packet = c.last_cb = now;  // after any wait for room in the buffer
    adapt(c, now);
    return true;
  }

  void adapt(Conn& c, double now);
  PumpResult pump(double now, std::size_t max_units);
  PoseStatus next_frame(double now, Pose& out);
};

void ClientCore::Impl::adapt(Conn& c, double now) {
  if (!c.def) return;
  const double rate = c.def->rate.fps();
  const double block_s = c.def->frames_per_block / rate;
  if (c.kind == Kind::Block) {
    // One block per request: the schedule is the run's (since its first block was asked for),
    // with no lead; the link is measured on blocks that were there when asked for (a request
    // answered within half a block: it did not wait at the live edge).
    c.burst_done = true;
    if (!run_have_t0) run_have_t0 = true, run_t0 = c.t0;
    const double took = now - c.start;
    if (took < 0.5 * block_s) {
      const double sample = double(c.bytes) / std::max(took, 0.005);
      const double old = stats.throughput_bytes_per_s;
      stats.throughput_bytes_per_s = old > 0 ? 0.5 * old + 0.5 * sample : sample;
    }
  }
  const bool by_block = c.kind == Kind::Block;
  const std::uint64_t t0 = by_block ? run_t0 : c.t0;
  const double start = by_block ? run_start : c.start;
  const double media_s = double(received_end - t0) / rate;
  // The burst ends with the block that reaches the lead: its arrival spread measures the link
  // (the first read is what the kernel had already buffered, so it is left out when the burst
  // spans several reads).
  if (!c.burst_done && media_s + 1e-9 >= c.lead_s) {
    c.burst_done = true;
    const double span = c.last_cb - c.first_cb;
    double est;
    if (c.callbacks >= 3 && span >= 0.05) {
      est = double(c.bytes - c.first_cb_bytes) / span;
    } else {
      est = double(c.bytes) / std::max(span, 0.005);  // arrived at once: a lower bound
      c.burst_untimed = true;
    }
    stats.throughput_bytes_per_s = est;
  }
  // Late: the block came a whole block after the server's schedule, so the link is the limit;
  // the bytes of the last two seconds are its capacity.
  const double scheduled = double(received_end - t0) / rate - c.lead_s;
  const double late = (now - start) - scheduled;
  if (c.burst_done && late > block_s && window.size() >= 2) {
    const auto& [t0, b0] = window.front();
    const double span = now - t0;
    if (span >= 1) stats.throughput_bytes_per_s = double(total_bytes - b0) / span;
  }
  if (!adaptive || forced_elsewhere(c) || forced >= 0 || reps.size() < 2 || !c.burst_done) return;
  // Candidates: not banned.
  std::vector<Representation> allowed;
  std::vector<double> cost;
  std::vector<std::size_t> index;
  // After an untimed burst: up by one step at most, to the cheapest representation better than
  // this one (its burst, a larger one, times the link again). Steps go by quality, not rate:
  // a dearer representation may be no better.
  double rate_cap = kInf;
  if (c.burst_untimed)
    for (const Representation& r : reps)
      if (r.bytes_per_s > reps[c.rep].bytes_per_s && better(r, reps[c.rep]))
        rate_cap = std::min(rate_cap, r.bytes_per_s);
  for (std::size_t i = 0; i < reps.size(); ++i) {
    if (i != c.rep && now < banned_until[i]) continue;
    if (i != c.rep && reps[i].bytes_per_s > rate_cap) continue;
    allowed.push_back(reps[i]);
    cost.push_back(decode_fraction[i]);
    index.push_back(i);
  }
  const std::size_t pick =
      index[choose_representation(allowed, stats.throughput_bytes_per_s, options.throughput_margin,
                                  cost, options.max_decode_fraction)];
  if (pick == c.rep) return;
  const bool up = better(reps[pick], reps[c.rep]);
  // Hysteresis: settle first; a step after an untimed burst is a probe, not a settled choice.
  if (up && !c.burst_untimed && now - last_switch < 2) return;
  if (!up) {
    // Down: the current one did not fit. Ban it, longer each time, so a steady link settles.
    ban_s[c.rep] = ban_s[c.rep] > 0 ? std::min(ban_s[c.rep] * 2, 120.0) : 10;
    banned_until[c.rep] = now + ban_s[c.rep];
  }
  c.switch_to = int(pick);
}

PumpResult ClientCore::Impl::pump(double now, std::size_t max_units) {
  PumpResult r;
  while (conn) {
    Conn& c = *conn;
    if (c.held) {
      if (!place_held(now)) {
        r.full = true;
        return r;
      }
      if (c.switch_to >= 0) {
        switch_now(now);  // the block boundary: the new request starts after it
        continue;
      }
    }
    if (!c.input) {
      if (c.ended) {
        end_of_response(now);
        continue;
      }
      break;
    }
    if (r.units >= max_units) {
      r.more = true;
      return r;
    }
    ++r.units;
    const bool timed = bool(work_clock);
    const double t = timed ? work_clock() : 0;
    const codec::DecodeEvent e = c.decoder.next();
    if (e == codec::DecodeEvent::NeedInput) {
      c.input = false;
      c.unread = 0;
    } else if (e == codec::DecodeEvent::Definition) {
      const codec::StreamDefinition& def = *c.decoder.definition();
      const double rate = def.rate.fps();
      if (!(rate >= kMinFrameRate && rate <= kMaxFrameRate)) {
        // 1/4294967295 fps would make a player wait 136 years for its next frame.
        fatal(Code::BadFrameRate, "frame rate " + std::to_string(def.rate.numerator) + "/" +
                                      std::to_string(def.rate.denominator) + " (" + format_s(rate) +
                                      " fps) outside " + format_s(kMinFrameRate) + "-" +
                                      format_s(kMaxFrameRate) +
                                      " fps: the stream's definition is refused");
        return r;
      }
      c.def = std::make_shared<const codec::StreamDefinition>(def);
      if (c.decoder.character_count() > 1) {
        c.character_defs.resize(c.decoder.character_count());
        c.character_defs[c.decoder.character()] = c.def;
      }
      ++c.packets;
      c.last_packet = now;
    } else if (e == codec::DecodeEvent::Block && c.decoder.character_count() > 1) {
      // A scene: the packet's blocks gathered, then accepted as one (all characters together).
      const codec::DecodedBlock& b = c.decoder.block();
      c.scene_decode_s += timed ? work_clock() - t : 0;
      Buffered::Part part;
      part.character = b.character;
      if (b.character < c.character_defs.size()) part.def = c.character_defs[b.character];
      part.vpf = b.values_per_frame;
      part.frames = b.frame_count;
      part.values = b.values;
      c.scene.push_back(std::move(part));
      if (b.last_in_packet) {
        ++c.packets;
        codec::DecodedBlock whole;
        whole.first_frame = b.first_frame;
        for (const Buffered::Part& q : c.scene)
          whole.frame_count = std::max(whole.frame_count, q.frames);
        const double spent = c.scene_decode_s;
        c.scene_decode_s = 0;
        std::vector<Buffered::Part> parts = std::move(c.scene);
        c.scene.clear();
        accept_block(c, whole, spent, timed, &parts);
        if (!conn) return r;  // fatal
      }
    } else if (e == codec::DecodeEvent::Block) {
      ++c.packets;
      accept_block(c, c.decoder.block(), timed ? work_clock() - t : 0, timed);
      if (!conn) return r;  // fatal
    } else if (codec::severity(c.decoder.error().code) == codec::Severity::Error) {
      damage(c);
    }
  }
  // The timers: the live request's stall and trickle clocks (not while the core itself holds
  // the bytes back), then a back-off that has passed.
  if (conn && !conn->ended && !conn->held) {
    if (std::optional<Why> why = trickled(*conn, now)) request_over(now, std::move(*why), false);
  }
  if (!conn && !done && now >= next_at) open_request(now);
  return r;
}

PoseStatus ClientCore::Impl::next_frame(double now, Pose& out) {
  if (cut_short) return PoseStatus::Ended;
  if (buffer.empty() && !playing) return stats.ended ? PoseStatus::Ended : PoseStatus::Waiting;
  if (!playing) {
    playing = true;
    cursor = buffer.front().first;
  }
  // Blocks already played are dropped (frees room for the receiver).
  while (!buffer.empty() && buffer.front().first + buffer.front().count <= cursor) {
    buffered_bytes -= buffer.front().bytes();
    buffer.pop_front();
  }
  const Buffered* hit = nullptr;
  for (const Buffered& b : buffer)
    if (b.first <= cursor && cursor < b.first + b.count) hit = &b;
  std::uint64_t skipped = 0;
  if (!hit && !buffer.empty() && buffer.front().first > cursor) {
    // A lost block: skip the gap rather than wait for it (the gap counts in the budget: a
    // recorder holds the frame before it over the gap).
    skipped = buffer.front().first - cursor;
    hit = &buffer.front();
  }
  if (!hit) {
    if (stats.ended) return PoseStatus::Ended;
    if (!in_stall) {
      in_stall = true;
      ++stats.stalls;
      stall_start = now;
    }
    if (have_last) out = last;
    return PoseStatus::Buffering;
  }
  // The stream's budget: the timeline played, gaps included, in seconds and decoded bytes.
  const double rate = hit->def ? hit->def->rate.fps() : 0;
  const double frame_s = rate > 0 ? 1 / rate : 0;
  const double frame_bytes = double(hit->frame_bytes());
  const double next_s = played_s + double(skipped + 1) * frame_s;
  const double next_bytes = played_bytes + double(skipped + 1) * frame_bytes;
  if (next_s > options.max_stream_s + 1e-9 || next_bytes > double(options.max_stream_bytes)) {
    const bool by_time = next_s > options.max_stream_s + 1e-9;
    fail(Code::FrameBudget,
         "frame budget reached: " +
             (by_time ? format_s(options.max_stream_s) + " s of motion (max_stream_s)"
                      : std::to_string(options.max_stream_bytes) +
                            " bytes of decoded frames (max_stream_bytes)") +
             " played");
    cut_short = true;
    finish();  // the receiving ends too
    return PoseStatus::Ended;
  }
  played_s = next_s;
  played_bytes = next_bytes;
  cursor += skipped;
  if (in_stall) {
    in_stall = false;
    stats.stall_ms += (now - stall_start) * 1000;
  }
  const std::size_t f = std::size_t(cursor - hit->first);
  last.frame = cursor;
  const auto before_def = last.def;
  const std::vector<float> before_values = hit->parts.empty() ? std::vector<float>{} : last.values;
  last.def = hit->def;
  last.characters.clear();
  if (hit->parts.empty()) {
    last.values.assign(hit->values.begin() + std::ptrdiff_t(f * hit->vpf),
                       hit->values.begin() + std::ptrdiff_t((f + 1) * hit->vpf));
  } else {
    for (const Buffered::Part& p : hit->parts) {
      const std::size_t g = std::min(f, p.frames - 1);  // an ended clip holds its last frame
      CharacterPose& cp = last.characters.emplace_back();
      cp.character = p.character;
      cp.def = p.def;
      cp.values.assign(p.values.begin() + std::ptrdiff_t(g * p.vpf),
                       p.values.begin() + std::ptrdiff_t((g + 1) * p.vpf));
    }
    // def and values are character 0's (what a player of one humanoid and the recorder take);
    // when its block is missing from this packet, its last frame is held.
    const CharacterPose* first = &last.characters.front();
    for (const CharacterPose& cp : last.characters)
      if (cp.character == 0) first = &cp;
    if (first->character != 0 && before_def) {
      last.def = before_def;
      last.values = before_values;
    } else {
      last.def = first->def;
      last.values = first->values;
    }
  }
  last.representation = hit->rep;
  have_last = true;
  ++cursor;
  out = last;
  return PoseStatus::Ok;
}

ClientCore::ClientCore(ClientOptions options, Transport& transport)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->options.buffer_blocks = std::max<std::size_t>(impl_->options.buffer_blocks, 2);
  impl_->transport = &transport;
}

ClientCore::~ClientCore() = default;

bool ClientCore::names_manifest(std::string_view url) {
  const std::string_view path = url.substr(0, url.find('?'));
  return path.size() >= 13 && path.compare(path.size() - 13, 13, "manifest.json") == 0;
}

void ClientCore::set_work_clock(std::function<double()> clock) {
  impl_->work_clock = std::move(clock);
}

bool ClientCore::start(double now, std::string_view manifest_json, std::string& error,
                       ClientErrorCode* code) {
  set_code(code, Code::None);
  Impl& d = *impl_;
  try {
    const std::string& url = d.options.url;
    d.started = now;
    if (names_manifest(url)) {
      const std::string path = url.substr(0, url.find('?'));
      ManifestError why;
      auto m = parse_manifest(manifest_json, why);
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
    // Block addressing when every representation offers it (docs/FORMAT.md).
    d.blocks = d.adaptive && d.options.blocks != ClientOptions::Blocks::Never &&
               (d.manifest.live || d.options.blocks == ClientOptions::Blocks::Always);
    for (const Representation& r : d.reps)
      if (r.block_url.empty() || r.definition_url.empty() || r.frames_per_block == 0)
        d.blocks = false;
    if (d.manifest.live && !d.reps.empty()) d.run_epoch = Impl::epoch_of(d.reps[0].block_url);
    d.defs.assign(n, {});
    d.decode_fraction.assign(n, -1);
    d.banned_until.assign(n, -kInf);
    d.ban_s.assign(n, 0);
    d.jitter.seed(std::uint32_t(std::uint64_t(now * 1e6)) ^
                  std::uint32_t(reinterpret_cast<std::uintptr_t>(this)));
    d.backoff_ms = std::max(1, d.options.backoff_initial_ms);
    if (d.adaptive)  // the cheapest first
      d.rep = choose_representation(d.reps, 0, d.options.throughput_margin, {}, 1);
    d.running = true;
    d.open_request(now);
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    set_code(code, Code::OutOfMemory);
    return false;
  }
}

void ClientCore::on_headers(std::uint64_t id, double now, const ResponseHead& head) {
  Impl& d = *impl_;
  if (!live(id)) return;
  try {
    Conn& c = *d.conn;
    c.got_header = true;
    c.retry_after_s = head.retry_after_s;
    d.stats.bytes += head.bytes;
    if (head.status >= 300 && c.kind != Kind::Long) {
      // Block addressing: a server without the definition route offers only the long
      // response; a block no longer held (410: this client fell that far behind) is caught up
      // with by the long response, which starts at the oldest block held; a live stream over
      // ends here.
      // A live block's (or, once blocks came, a definition's) 404 that is not the end: the
      // manifest again, which names another run when the origin restarted.
      const bool live_404 =
          head.status == 404 && d.manifest.live && !head.stream_ended &&
          (c.kind == Kind::Block || (c.kind == Kind::Definition && d.have_received));
      if (live_404) return d.resync(now, head);
      if ((c.kind == Kind::Definition && head.status >= 400 && head.status < 500 &&
           head.status != 429) ||
          (c.kind == Kind::Block && head.status == 410))
        return d.fall_back(now);
      if (c.kind == Kind::Block && head.status == 404 && head.stream_ended) return d.finish();
    }
    if (c.kind == Kind::Long && head.status < 300 && !head.epoch.empty()) {
      c.epoch = head.epoch;
      c.new_run = d.have_received && !d.run_epoch.empty() && c.epoch != d.run_epoch;
    }
    if (head.status >= 300) {
      // Asking again does not change a redirect or a 4xx; a 5xx may be temporary.
      const bool permanent = head.status < 500;
      d.request_over(now, status_error(head), permanent);
    }
  } catch (const std::bad_alloc&) {
    d.out_of_memory();
  }
}

void ClientCore::on_bytes(std::uint64_t id, double now, std::span<const std::uint8_t> bytes) {
  Impl& d = *impl_;
  if (!live(id) || bytes.empty()) return;
  try {
    Conn& c = *d.conn;
    d.stats.bytes += bytes.size();
    d.total_bytes += bytes.size();
    d.window.emplace_back(now, d.total_bytes);
    while (d.window.size() > 2 && now - d.window.front().first > 3) d.window.pop_front();
    if (c.callbacks++ == 0) {
      c.first_cb = now;
      c.first_cb_bytes = bytes.size();
    }
    c.last_cb = now;
    c.bytes += bytes.size();
    if (c.kind == Kind::Definition || c.kind == Kind::Manifest) {
      if (c.def_body.size() + bytes.size() > kMaxDefinitionBytes)
        return d.request_over(
            now,
            {Code::NotAStream,
             std::string(c.kind == Kind::Manifest ? "a manifest" : "a definition") + " over " +
                 std::to_string(kMaxDefinitionBytes) + " bytes"},
            true);
      c.def_body.insert(c.def_body.end(), bytes.begin(), bytes.end());
      return;
    }
    c.decoder.push(bytes);
    c.input = true;
    c.unread += bytes.size();
  } catch (const std::bad_alloc&) {
    d.out_of_memory();
  }
}

void ClientCore::on_end(std::uint64_t id, double now, const TransportEnd& end) {
  Impl& d = *impl_;
  if (!live(id)) return;
  try {
    d.conn->ended = true;
    d.conn->end = end;
    d.pump(now, 0);  // nothing left to decode: it ends now
  } catch (const std::bad_alloc&) {
    d.out_of_memory();
  }
}

bool ClientCore::live(std::uint64_t id) const {
  return impl_->conn && impl_->conn->id == id && !impl_->conn->ended;
}

bool ClientCore::wants_bytes() const {
  const Impl& d = *impl_;
  return d.conn && !d.conn->ended && !d.conn->held && d.conn->unread < kMaxUnread;
}

PumpResult ClientCore::pump(double now, std::size_t max_units) {
  try {
    return impl_->pump(now, max_units);
  } catch (const std::bad_alloc&) {
    impl_->out_of_memory();
    return {};
  }
}

double ClientCore::wake_at() const {
  return impl_->conn ? kInf : impl_->next_at;
}

PoseStatus ClientCore::next_frame(double now, Pose& out) {
  try {
    return impl_->next_frame(now, out);
  } catch (const std::bad_alloc&) {
    impl_->out_of_memory();  // plays nothing more
    return PoseStatus::Ended;
  }
}

bool ClientCore::set_representation(double now, const std::string& id, std::string& error,
                                    ClientErrorCode* code) {
  set_code(code, Code::None);
  Impl& d = *impl_;
  try {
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
    // A live response of another representation ends now (a block partly received is
    // dropped); the new request resumes after the last block received.
    if (d.conn && !d.conn->ended && d.forced_elsewhere(*d.conn)) d.switch_now(now);
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory";
    set_code(code, Code::OutOfMemory);
    return false;
  }
}

void ClientCore::fail(ClientErrorCode code, std::string_view why) {
  impl_->fail(code, why);
  impl_->finish();
}

void ClientCore::stop() {
  impl_->finish();
}

ClientStats ClientCore::stats(double now) const {
  const Impl& d = *impl_;
  try {
    ClientStats s = d.stats;
    if (d.forced >= 0) s.forced = d.reps[std::size_t(d.forced)].id;
    if (d.in_stall) s.stall_ms += (now - d.stall_start) * 1000;
    return s;
  } catch (const std::bad_alloc&) {
    ClientStats s;  // the counters without the strings and the list
    s.failed = true;
    s.error_code = Code::OutOfMemory;
    s.error.append("out of memory");  // no allocation (small-string buffer)
    s.ended = d.stats.ended;
    s.blocks = d.stats.blocks;
    s.bytes = d.stats.bytes;
    s.damaged = d.stats.damaged;
    return s;
  }
}

const Manifest& ClientCore::manifest() const {
  return impl_->manifest;
}

double ClientCore::frame_rate() const {
  return impl_->fps;
}

bool ClientCore::received() const {
  return impl_->have_received;
}

bool ClientCore::ended() const {
  return impl_->stats.ended;
}

}  // namespace hanim::stream
