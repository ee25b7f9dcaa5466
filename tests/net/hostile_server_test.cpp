// The client library against hostile servers (issue 13, the client half): raw-socket servers of
// the test (hostile_server.hpp) that send what a hostile or broken server might. Each test
// checks a bound of ClientOptions and the specific message of docs/ERRORS.md "Servers and
// clients that misbehave", with small option values so that each takes a few seconds at most.
// (tests/net/hostile_server_play_test.py runs `hanim play` against such servers with the
// defaults, measuring its time and memory.)
#include "hostile_server.hpp"

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "hanim/net/client.hpp"

namespace hanim::net {
namespace {

using namespace std::chrono_literals;
using test::HostileServer;
using Clock = std::chrono::steady_clock;

struct Outcome {
  std::uint64_t frames = 0;
  ClientStats stats;
  double seconds = 0;
};

// Takes every frame as fast as it comes (as hanim-view's feeder does), for at most max_s.
Outcome drain(ClientOptions o, double max_s = 10) {
  StreamClient client(o);
  std::string error;
  Outcome out;
  const auto begin = Clock::now();
  EXPECT_TRUE(client.start(error)) << error;
  Pose pose;
  while (Clock::now() - begin < std::chrono::duration<double>(max_s)) {
    const PoseStatus s = client.next_frame(pose);
    if (s == PoseStatus::Ended) break;
    if (s == PoseStatus::Ok)
      ++out.frames;
    else
      std::this_thread::sleep_for(2ms);
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - begin).count();
  client.stop();
  out.stats = client.stats();
  return out;
}

ClientOptions quick(const std::string& url) {
  ClientOptions o;
  o.url = url;
  o.lead_s = 1;
  o.max_reconnects = 0;
  o.backoff_initial_ms = 10;
  o.backoff_max_ms = 40;
  return o;
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

class Hostile : public ::testing::Test {
 protected:
  void SetUp() override {
    pk = test::walk_packets();
    ASSERT_EQ(pk.size(), 5u);
  }
  std::string stream(std::size_t blocks) const {
    std::string s = pk[0];
    for (std::size_t i = 1; i <= blocks; ++i) s += pk[i];
    return s;
  }
  std::vector<std::string> pk;
};

// The stream budget: playback ends once max_stream_s of motion has been played, with the
// budget's message; nothing past it is played.
TEST_F(Hostile, FrameBudgetEndsPlayback) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd, test::kHeadClose + stream(4));
  });
  ClientOptions o = quick(srv.url());
  o.max_stream_s = 2;
  const Outcome r = drain(o);
  EXPECT_EQ(r.frames, 60u);
  EXPECT_TRUE(r.stats.failed);
  EXPECT_TRUE(has(r.stats.error, "frame budget reached: 2 s of motion (max_stream_s)"))
      << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::FrameBudget);
}

// ... and in decoded bytes: a frame of walk (18 channels) is 71 floats, 284 bytes.
TEST_F(Hostile, ByteBudgetEndsPlayback) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd, test::kHeadClose + stream(4));
  });
  ClientOptions o = quick(srv.url());
  o.max_stream_bytes = 71 * 4 * 45;  // 45 frames
  const Outcome r = drain(o);
  EXPECT_EQ(r.frames, 45u);
  EXPECT_TRUE(has(r.stats.error, "bytes of decoded frames (max_stream_bytes)")) << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::FrameBudget);
}

// The jitter buffer is bounded in decoded bytes too (a block of walk: 30 x 71 floats, 8,520
// bytes): with room for two, the receiver holds two until playback takes frames.
TEST_F(Hostile, JitterBufferIsBoundedInBytes) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd, test::kHeadClose + stream(4));
  });
  ClientOptions o = quick(srv.url());
  o.buffer_bytes = 2 * 8520;
  StreamClient client(o);
  std::string error;
  ASSERT_TRUE(client.start(error)) << error;
  ASSERT_TRUE(client.wait_started(5000));
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(client.stats().blocks, 2u);
  Pose pose;
  std::uint64_t frames = 0;
  const auto end = Clock::now() + 5s;
  for (PoseStatus st; (st = client.next_frame(pose)) != PoseStatus::Ended && Clock::now() < end;)
    if (st == PoseStatus::Ok) ++frames;
  EXPECT_EQ(frames, 120u);
  EXPECT_EQ(client.stats().blocks, 4u);
}

// A gap within max_gap_s is skipped, and counts in the budget (a recorder holds the frame
// before it over the gap): blocks at 0 s and 30 s, budget 20 s: only the first block plays.
TEST_F(Hostile, SkippedGapsCountInTheBudget) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd, test::kHeadClose + pk[0] + pk[1] + test::at_frame(pk[2], 900));
  });
  ClientOptions o = quick(srv.url());
  o.max_stream_s = 20;
  const Outcome r = drain(o);
  EXPECT_EQ(r.stats.blocks, 2u);  // the block 30 s on is within max_gap_s (60 s): accepted
  EXPECT_EQ(r.frames, 30u);
  EXPECT_TRUE(has(r.stats.error, "frame budget reached")) << r.stats.error;
}

// A block more than max_gap_s past the newest one is damaged: counted, dropped, the stream
// fails with a message naming it; the block before it still plays.
TEST_F(Hostile, BlockFarPastTheNewestIsDamage) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(
        fd, test::kHeadClose + pk[0] + pk[1] + test::at_frame(pk[2], std::uint64_t{1} << 24));
  });
  const Outcome r = drain(quick(srv.url()));
  // Playback ends with the error: the valid block's frames play only until the far one is seen.
  EXPECT_LE(r.frames, 30u);
  EXPECT_LT(r.seconds, 0.9);
  EXPECT_EQ(r.stats.damaged, 1u);
  EXPECT_EQ(r.stats.blocks, 1u);
  EXPECT_TRUE(r.stats.failed);
  EXPECT_TRUE(has(r.stats.error,
                  "block at frame 16777216 is 16777186 frames past the newest "
                  "block (more than max_gap_s = 60 s)"))
      << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::TimelineJump);
}

// With a manifest that declares the duration (4 s), a block that starts more than max_gap_s
// after it is damage, even right after the newest block.
TEST_F(Hostile, BlockPastTheDeclaredDurationIsDamage) {
  Manifest m;
  m.name = "walk";
  m.duration_s = 4;
  Representation rep;
  rep.id = "raw";
  rep.mode = "raw";
  rep.url = "raw";
  rep.frame_rate = 30;
  m.representations.push_back(rep);
  const std::string manifest = manifest_to_json(m);
  HostileServer srv([&](int fd, const std::string& head, HostileServer&) {
    if (has(head, "GET /m/manifest.json")) {
      HostileServer::send_all(
          fd, "HTTP/1.1 200 OK\r\nContent-Length: " + std::to_string(manifest.size()) +
                  "\r\nConnection: close\r\n\r\n" + manifest);
      return;
    }
    HostileServer::send_all(fd, test::kHeadClose + pk[0] + test::at_frame(pk[1], 30 * 70));
  });
  ClientOptions o = quick(srv.url("/m/manifest.json"));
  o.max_gap_s = 60;
  const Outcome r = drain(o);
  EXPECT_EQ(r.frames, 0u);
  EXPECT_EQ(r.stats.damaged, 1u);
  EXPECT_TRUE(has(r.stats.error,
                  "block at frame 2100 starts past the declared 4 s "
                  "(+ max_gap_s = 60 s)"))
      << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::TimelineJump);
}

// Frame rates outside 1-1000 fps are refused at the definition: 1/4294967295 fps would make a
// player wait 136 years a frame. 1000 fps plays.
TEST_F(Hostile, FrameRatesOutsideTheRangeAreRefused) {
  for (const auto& [num, den] :
       {std::pair<std::uint32_t, std::uint32_t>{1, 4294967295u}, {1001, 1}, {1000, 1}}) {
    const std::string def = test::at_rate(pk[0], num, den);
    HostileServer srv([&](int fd, const std::string&, HostileServer&) {
      HostileServer::send_all(fd, test::kHeadClose + def + pk[1]);
    });
    const Outcome r = drain(quick(srv.url()));
    if (num == 1000) {
      EXPECT_FALSE(r.stats.failed) << r.stats.error;
      EXPECT_EQ(r.frames, 30u);
      continue;
    }
    EXPECT_EQ(r.frames, 0u);
    EXPECT_TRUE(has(r.stats.error, "frame rate " + std::to_string(num) + "/" + std::to_string(den)))
        << r.stats.error;
    EXPECT_TRUE(has(r.stats.error, "outside 1-1000 fps: the stream's definition is refused"))
        << r.stats.error;
    EXPECT_EQ(r.stats.error_code, ClientErrorCode::BadFrameRate);
    EXPECT_EQ(srv.requests.load(), 1);  // refused for good: not asked again
  }
}

// The server re-sends the definition and the first two blocks whatever is asked, then hangs
// up in the middle of the chunked body (before the fix: reconnected about 10 times a second,
// for ever). Connections that bring only blocks already received are failures: given up after
// max_reconnects + 1 in a row, within the back-off's bound.
TEST_F(Hostile, RepeatAndHangUpIsGivenUpWithinTheBound) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd, test::kHeadChunked + test::chunk(stream(2)));
  });
  ClientOptions o = quick(srv.url());
  o.max_reconnects = 4;
  o.backoff_initial_ms = 50;
  o.backoff_max_ms = 200;
  const Outcome r = drain(o, 20);
  EXPECT_EQ(srv.requests.load(), 5);
  EXPECT_EQ(r.stats.reconnects, 4u);
  EXPECT_EQ(r.frames, 60u);
  EXPECT_TRUE(has(r.stats.error,
                  "gave up after 5 failed connections in a row (max_reconnects "
                  "= 4); the last: the connection was cut"))
      << r.stats.error;
  EXPECT_TRUE(has(r.stats.error, "(it brought only blocks already received)")) << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::TooManyFailures);
  EXPECT_EQ(r.stats.cause, ClientErrorCode::ConnectionCut);
  // Waits of at most 50 + 100 + 200 + 200 ms, and at least half that (jitter).
  EXPECT_LT(r.seconds, 0.55 + 2);
  EXPECT_GE(r.seconds, 0.275);
}

// A server that brings one new block per connection, then hangs up: progress each time, so
// only the total bound (max_reconnects_total) ends it.
TEST_F(Hostile, ReconnectsHaveABoundedTotal) {
  HostileServer srv([&](int fd, const std::string& head, HostileServer&) {
    // The resume asks ?t= the next second: send that block (the walk over and over).
    const std::size_t t = head.find("&t=");
    const std::uint64_t sec = t == std::string::npos ? 0 : std::stoull(head.substr(t + 3));
    HostileServer::send_all(
        fd, test::kHeadChunked + test::chunk(pk[0] + test::at_frame(pk[1 + sec % 4], 30 * sec)));
  });
  ClientOptions o = quick(srv.url());
  o.max_reconnects = 2;
  o.max_reconnects_total = 5;
  const Outcome r = drain(o, 20);
  EXPECT_EQ(r.stats.reconnects, 5u);
  EXPECT_EQ(srv.requests.load(), 6);
  EXPECT_EQ(r.stats.blocks, 6u);
  EXPECT_TRUE(has(r.stats.error, "gave up after 5 reconnects in all (max_reconnects_total)"))
      << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::TooManyReconnects);
}

// Bytes, but never a whole packet: a trickle, given up after packet_timeout_ms.
TEST_F(Hostile, TrickleIsGivenUp) {
  HostileServer srv([&](int fd, const std::string&, HostileServer& self) {
    HostileServer::send_all(fd, test::kHeadClose);
    for (char c : pk[0]) {
      if (self.wait(100) || !HostileServer::send_all(fd, std::string(1, c))) return;
    }
  });
  ClientOptions o = quick(srv.url());
  o.packet_timeout_ms = 700;
  const Outcome r = drain(o);
  EXPECT_TRUE(has(r.stats.error, "trickle: no complete packet in 0.7 s (")) << r.stats.error;
  EXPECT_TRUE(r.stats.error_code == ClientErrorCode::Trickle ||
              r.stats.cause == ClientErrorCode::Trickle)
      << code_name(r.stats.error_code) << " / " << code_name(r.stats.cause);
  EXPECT_LT(r.seconds, 3);
}

// Accepts and reads the request, never answers.
TEST_F(Hostile, SilentServerIsNamed) {
  HostileServer srv([&](int, const std::string&, HostileServer& self) { self.wait(10000); });
  const Outcome r = drain(quick(srv.url()));
  EXPECT_TRUE(has(r.stats.error, "the server accepted the connection but sent no response in 5 s"))
      << r.stats.error;
  EXPECT_TRUE(r.stats.error_code == ClientErrorCode::Silent ||
              r.stats.cause == ClientErrorCode::Silent)
      << code_name(r.stats.error_code) << " / " << code_name(r.stats.cause);
}

// A header, two blocks, then silence: a stall (no byte for 5 s).
TEST_F(Hostile, StallIsNamed) {
  HostileServer srv([&](int fd, const std::string&, HostileServer& self) {
    HostileServer::send_all(fd, test::kHeadClose + stream(2));
    self.wait(10000);
  });
  const Outcome r = drain(quick(srv.url()));
  EXPECT_EQ(r.frames, 60u);
  EXPECT_LT(r.seconds, 7);
  EXPECT_TRUE(has(r.stats.error, "stalled: no byte for 5 s ("))
      << r.stats.error << " after " << r.seconds << " s";
  EXPECT_TRUE(r.stats.error_code == ClientErrorCode::Stalled ||
              r.stats.cause == ClientErrorCode::Stalled)
      << code_name(r.stats.error_code) << " / " << code_name(r.stats.cause);
}

// Each answer that is not a stream gets its own message, and a permanent one is not retried.
TEST_F(Hostile, StatusRedirectAndGarbageAreNamed) {
  struct Case {
    std::string response, message;
    int requests;
    ClientErrorCode code, cause = ClientErrorCode::None;
  };
  std::string garbage(65536, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = char((i * 2654435761u) >> 13);
  const Case cases[] = {
      {"HTTP/1.1 404 Not Found\r\nContent-Length: 0\r\nConnection: close\r\n\r\n", "HTTP 404", 1,
       ClientErrorCode::HttpStatus},
      {"HTTP/1.1 302 Found\r\nLocation: http://127.0.0.1:9/x\r\nContent-Length: 0\r\n"
       "Connection: close\r\n\r\n",
       "HTTP 302: redirected to http://127.0.0.1:9/x (redirects are not followed)", 1,
       ClientErrorCode::Redirect},
      {std::string(test::kHeadClose) + garbage,
       "not a hanim stream: 65536 bytes with no valid packet (the decoder: skipped-bytes)", 1,
       ClientErrorCode::NotAStream},
      {std::string(test::kHeadClose), "the server's response is empty", 1,
       ClientErrorCode::EmptyResponse},
      {"HTTP/1.1 503 Busy\r\nRetry-After: 1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
       "gave up after 2 failed connections in a row (max_reconnects = 1); the last: HTTP 503", 2,
       ClientErrorCode::TooManyFailures, ClientErrorCode::HttpStatus},
  };
  for (const Case& c : cases) {
    HostileServer srv([&](int fd, const std::string&, HostileServer&) {
      HostileServer::send_all(fd, c.response);
    });
    ClientOptions o = quick(srv.url());
    o.max_reconnects = 1;
    o.backoff_max_ms = 1500;
    const Outcome r = drain(o);
    EXPECT_TRUE(r.stats.failed);
    EXPECT_TRUE(has(r.stats.error, c.message)) << r.stats.error;
    EXPECT_EQ(r.stats.error_code, c.code) << c.message;
    EXPECT_EQ(r.stats.cause, c.cause) << c.message;
    EXPECT_EQ(srv.requests.load(), c.requests) << c.message;
    if (c.requests == 2) {
      EXPECT_GE(r.seconds, 1.0);  // waited out the Retry-After
    }
  }
}

// The manifest is fetched the same way (http_get): a redirect is named, not followed.
TEST_F(Hostile, ManifestRedirectIsNamed) {
  HostileServer srv([&](int fd, const std::string&, HostileServer&) {
    HostileServer::send_all(fd,
                            "HTTP/1.1 301 Moved\r\nLocation: http://127.0.0.1:9/m/manifest.json\r\n"
                            "Content-Length: 0\r\nConnection: close\r\n\r\n");
  });
  StreamClient client(quick(srv.url("/m/manifest.json")));
  std::string error;
  ClientErrorCode code{};
  EXPECT_FALSE(client.start(error, &code));
  EXPECT_EQ(code, ClientErrorCode::Redirect);
  EXPECT_TRUE(has(error,
                  "HTTP 301: redirected to http://127.0.0.1:9/m/manifest.json (redirects "
                  "are not followed)"))
      << error;
  EXPECT_EQ(srv.requests.load(), 1);
}

// Nothing listening: "connection refused"; the reconnect bound says how many attempts.
TEST_F(Hostile, RefusedAndConnectTimeoutAreNamed) {
  int port = 0;
  {
    HostileServer gone(nullptr);
    port = gone.port();
  }
  ClientOptions o = quick("http://127.0.0.1:" + std::to_string(port) + "/s");
  o.max_reconnects = 2;
  Outcome r = drain(o);
  EXPECT_TRUE(has(r.stats.error,
                  "gave up after 3 failed connections in a row (max_reconnects = "
                  "2); the last: connection refused"))
      << r.stats.error;
  EXPECT_EQ(r.stats.error_code, ClientErrorCode::TooManyFailures);
  EXPECT_EQ(r.stats.cause, ClientErrorCode::ConnectionRefused);
  // A listener whose accept queue is full (backlog 0, never accepting, two connections in the
  // queue): further connections wait for a SYN-ACK that does not come.
  HostileServer full(nullptr, 0);
  std::vector<int> fillers;
  for (int i = 0; i < 2; ++i) {
    const int f = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(std::uint16_t(full.port()));
    ::connect(f, reinterpret_cast<sockaddr*>(&a), sizeof a);
    fillers.push_back(f);
  }
  std::this_thread::sleep_for(100ms);
  o = quick(full.url());
  o.connect_timeout_ms = 300;
  r = drain(o);
  for (int f : fillers) ::close(f);
  EXPECT_TRUE(has(r.stats.error, "connect timeout: no connection in 300 ms")) << r.stats.error;
  EXPECT_EQ(r.stats.cause, ClientErrorCode::ConnectTimeout);
}

}  // namespace
}  // namespace hanim::net
