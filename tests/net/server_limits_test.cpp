// The server's request limits (issue 13) through respond(), the same request reader a
// connection uses, and the pacing of a stored stream whose blocks go backwards over a socket.
// The attacks on a running `hanim serve` are in attack_server.py.
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include <gtest/gtest.h>

#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/server.hpp"
#include "loopback_socket.hpp"

namespace hanim::net {
namespace {

const std::string kStream =
    std::string(HANIM_SOURCE_DIR) + "/tests/data/codec/golden_v1_paper30.hms";

StoredStream walk() {
  StoredStream s;
  std::string error;
  EXPECT_TRUE(load_stored_stream(kStream, {}, 0, s, error)) << error;
  s.name = "walk";
  return s;
}

std::string status(const std::string& response) {
  return response.size() >= 12 ? response.substr(9, 3) : "";
}

class ServerLimits : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(server.add(walk())); }
  StreamServer server;
};

TEST_F(ServerLimits, TooManyHeaderFieldsAre431) {
  std::string many;
  for (int i = 0; i < 65; ++i) many += "X-" + std::to_string(i) + ": a\r\n";
  const std::string req = "GET /streams HTTP/1.1\r\nHost: a\r\n";
  RequestRecord r;
  EXPECT_EQ(status(server.respond(req + many + "\r\n", 1 << 16, &r)), "431");
  // 63 more fields and Host: 64, the limit, is served.
  std::string fine;
  for (int i = 0; i < 63; ++i) fine += "X-" + std::to_string(i) + ": a\r\n";
  EXPECT_EQ(status(server.respond(req + fine + "\r\n", 1 << 16)), "200");
}

TEST_F(ServerLimits, AHeadOverTheByteLimitIs431AndClosed) {
  // Never completed: a head of 1 MB of headers is refused once 8 KiB are held.
  const std::string flood =
      "GET /streams HTTP/1.1\r\nX-Flood: " + std::string(1 << 20, 'a') + "\r\n\r\n";
  const std::string out = server.respond(flood, 1 << 16);
  EXPECT_EQ(status(out), "431");
  EXPECT_NE(out.find("Connection: close"), std::string::npos);
  // Many short lines, each well under the limit, add up to it all the same.
  std::string lines = "GET /streams HTTP/1.1\r\n";
  while (lines.size() < 9000) lines += "X: " + std::string(60, 'b') + "\r\n";
  ServerOptions o;
  o.max_headers = 1000;  // the byte limit alone decides
  StreamServer wide(o);
  ASSERT_TRUE(wide.add(walk()));
  EXPECT_EQ(status(wide.respond(lines + "\r\n", 1 << 16)), "431");
}

TEST_F(ServerLimits, BodiesAreRefusedOnTheirHead) {
  RequestRecord r;
  // No Content-Length: 411 at once (the body is not waited for).
  const std::string post = server.respond("POST /streams HTTP/1.1\r\nHost: a\r\n\r\n", 1 << 16, &r);
  EXPECT_EQ(status(post), "411");
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.status, 411);
  EXPECT_NE(post.find("Connection: close"), std::string::npos);
  // A declared body whose bytes have not come: answered on the head alone.
  EXPECT_EQ(status(server.respond("PUT /streams HTTP/1.1\r\nContent-Length: 100\r\n\r\n", 1 << 16)),
            "405");
  EXPECT_EQ(status(server.respond("POST /streams HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n",
                                  1 << 16)),
            "413");
  EXPECT_EQ(status(server.respond("DELETE /streams HTTP/1.1\r\n\r\n", 1 << 16)), "405");
  // A GET with a small body is read through and answered; a chunked one over the limit is 413.
  EXPECT_EQ(
      status(server.respond("GET /streams HTTP/1.1\r\nContent-Length: 3\r\n\r\nabc", 1 << 16)),
      "200");
  EXPECT_EQ(status(server.respond("GET /streams HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n" +
                                      std::string("2000\r\n") + std::string(0x2000, 'c') +
                                      "\r\n0\r\n\r\n",
                                  1 << 16)),
            "413");
}

TEST_F(ServerLimits, OnlyHttp1) {
  EXPECT_EQ(status(server.respond("GET /streams HTTP/2.0\r\n\r\n", 1 << 16)), "505");
  EXPECT_EQ(status(server.respond("GET /streams HTTP/1.0\r\n\r\n", 1 << 16)), "200");
}

// A raw loopback client: sends `request`, reads until the server's terminating chunk or
// `seconds` pass. Returns what arrived.
std::string fetch(int port, const std::string& request, double seconds) {
  const int fd = test_util::connect_loopback(port);
  std::string got;
  if (fd >= 0 &&
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) == ssize_t(request.size())) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (got.find("\r\n0\r\n\r\n") == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, int(left.count())) <= 0) break;
      char b[4096];
      const ssize_t n = ::recv(fd, b, sizeof b, 0);
      if (n <= 0) break;
      got.append(b, std::size_t(n));
    }
  }
  ::close(fd);
  return got;
}

// Issue 13 item 8c: a stored stream whose blocks go backwards. The pacing took the time
// difference unsigned, and a block before the first one sent wrapped round to ~2^64 frames: at
// 30 fps that overflows the conversion to the clock's duration (undefined behaviour; x86 happens
// to make it "at once"), at a high frame rate it is representable and the block was held for
// 146 years. Now such a block is due at once, and the whole stream arrives.
TEST(ServerPacing, BlocksThatGoBackwardsAreSentAtOnce) {
  for (const double fps : {30.0, 4e9}) {
    StoredStream s = walk();
    StoredRepresentation& r = s.reps.at(0);
    auto& pk = r.index.packets;
    ASSERT_EQ(pk.size(), 4u);  // a definition and 3 blocks
    ASSERT_LT(pk[1].first_frame, pk[3].first_frame);
    std::swap(pk[1], pk[3]);  // the last block first: the others go back in time
    r.info.frame_rate = fps;
    ServerOptions o;
    o.lead_blocks = 0;
    StreamServer server(o);
    ASSERT_TRUE(server.add(std::move(s)));
    std::string error;
    const int port = server.start(error);
    ASSERT_GT(port, 0) << error;
    const auto begin = std::chrono::steady_clock::now();
    const std::string got = fetch(port, "GET /streams/walk/hms HTTP/1.1\r\nHost: a\r\n\r\n", 5);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    EXPECT_NE(got.find("\r\n0\r\n\r\n"), std::string::npos)
        << "the stream did not end, fps " << fps;
    EXPECT_LT(took, 3.0) << "fps " << fps;
    server.stop();
  }
}

// A live response waits for its stream's next block without a timer or a socket operation of
// its own (on the representation's watch). One connection must carry the live stream block
// after block, each soon after it was encoded: the first engine let a waiting connection go (it
// was destroyed while waiting, so every block cost a reconnect, which the client hid).
TEST(ServerLive, OneConnectionCarriesTheLiveStreamBlockAfterBlock) {
  const MotionFile m = load_motion(std::string(HANIM_SOURCE_DIR) + "/samples/walk.bvh");
  ASSERT_TRUE(m.ok);
  const Clip clip = resample(m.clip, 30);
  auto live = std::make_shared<LiveStream>("walk", clip, m.skeleton, live_representations());
  StreamServer server;
  ASSERT_TRUE(server.add(live));
  std::string error;
  const int port = server.start(error);
  ASSERT_GT(port, 0) << error;
  live->start_replay(clip);
  const int fd = test_util::connect_loopback(port);
  ASSERT_GE(fd, 0);
  const std::string req = "GET /streams/walk/paper6 HTTP/1.1\r\nHost: a\r\n\r\n";
  ASSERT_EQ(::send(fd, req.data(), req.size(), MSG_NOSIGNAL), ssize_t(req.size()));
  // paper6: 6-frame blocks, one every 200 ms. In 2 s about 10 arrive, each its own burst.
  const auto begin = std::chrono::steady_clock::now();
  const auto end = begin + std::chrono::seconds(2);
  int bursts = 0;
  bool closed = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, int(left.count())) <= 0) break;
    char b[65536];
    const ssize_t n = ::recv(fd, b, sizeof b, 0);
    if (n <= 0) {
      closed = true;
      break;
    }
    ++bursts;
  }
  ::close(fd);
  server.stop();
  EXPECT_FALSE(closed) << "the server ended the live response after " << bursts << " reads";
  EXPECT_GE(bursts, 6);
}

}  // namespace
}  // namespace hanim::net
