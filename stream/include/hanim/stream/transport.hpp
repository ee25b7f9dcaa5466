// What the streaming client's logic (client_core.hpp) needs of a network: start an HTTP GET,
// drop one, and report what came back. Push-driven, so it fits both a blocking libcurl worker
// thread (net::StreamClient) and a browser's fetch() with a ReadableStream, where a request is
// started asynchronously and each chunk is handed to the logic as it arrives on the main thread.
// The transport calls ClientCore::on_headers / on_bytes / on_end with the request's id; the core
// ignores reports about a request that is no longer its current one, so a late chunk of a
// cancelled fetch is harmless. No sockets, threads or clocks here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace hanim::stream {

// Why a client call or a stream failed: a closed set, each code with a stable name and a fixed
// text (the table in src/client_core.cpp; docs/ERRORS.md lists them). Append only; the numeric
// values are stable. The message beside a code (ClientStats::error, start()'s `error`) adds the
// URL and the specifics (status, byte counts, limits). The transport's own failures
// (ConnectionRefused ... Transfer, Silent) are reported through TransportEnd.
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
  Transfer,               // another transport failure (libcurl's text, or the browser's)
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
  Internal,               // the transport could not start a request or a thread, or another fault
};

// The code's stable identifier, e.g. "connection-refused" ("unknown" for a value not in the set).
[[nodiscard]] std::string_view code_name(ClientErrorCode code);
// The code's fixed text, e.g. "connection refused".
[[nodiscard]] std::string_view message_text(ClientErrorCode code);

// One GET the client wants. The URL is the manifest's base joined with the representation's
// url, with the query the server reads (?lead=..., &t=... to resume after the last block).
struct TransportRequest {
  std::uint64_t id = 0;  // the client's serial: every report about this request carries it
  std::string url;
};

// The response's head, once it is complete (status line and header fields).
struct ResponseHead {
  int status = 0;
  std::uint64_t bytes = 0;   // the head's bytes as received (counted in ClientStats::bytes)
  double retry_after_s = 0;  // a Retry-After in seconds (0: none)
  std::string location;      // a 3xx's Location, as the transport resolved it (empty: none)
  // A block route's 404 said the live stream is over ("Hanim-Stream-Ended: 1"); a transport
  // that cannot read fields leaves it false (the core then fails with that 404 instead).
  bool stream_ended = false;
  // A live long response's run ("Hanim-Epoch: E"; empty: none, or a transport that cannot read
  // fields, whose client then cannot tell an origin's restart from a stall).
  std::string epoch = {};
};

// How a request ended, as the transport saw it.
struct TransportEnd {
  ClientErrorCode code = ClientErrorCode::None;  // None: the server ended the response
  std::string text;  // the specific phrase, e.g. "connection refused" (the core adds the URL)
};

// Implemented by the network side; called by ClientCore only. Neither call may call back into
// the core (report later, from the transport's own event: a chunk, a callback, a thread) nor
// throw. The core has at most one request live: it cancels the old one before it starts another,
// or starts one after the old one's on_end.
class Transport {
 public:
  virtual ~Transport() = default;
  // Starts fetching `request.url`; returns at once (a blocking transport queues it for its
  // thread). The answer arrives as on_headers, then on_bytes (any number, any sizes), then
  // on_end, each with request.id.
  virtual void start(const TransportRequest& request) = 0;
  // The core no longer wants request `id` (a switch, a stall it saw, an error status, stop):
  // stop it when you can. Reports about it after this are ignored.
  virtual void cancel(std::uint64_t id) = 0;
};

}  // namespace hanim::stream
