// Block addressing (docs/FORMAT.md "Streaming over HTTP"): every block of a stream is its own
// immutable resource at /streams/NAME/REP/blocks/SEQ, decodable after /streams/NAME/REP/
// definition; a live block not produced yet is waited for within max_block_ahead; and the
// documented answers to numbers beyond the edge, negative, huge, too old, of another run, and to
// too many waiting requests (docs/ERRORS.md). Then the libcurl client following a live stream's
// edge by block URLs, one request per block.
#include <httplib.h>

#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "hanim/codec/decoder.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/client.hpp"
#include "hanim/net/server.hpp"

namespace hanim::net {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kWalk = std::string(HANIM_SOURCE_DIR) + "/samples/walk.bvh";
const std::string kStream =
    std::string(HANIM_SOURCE_DIR) + "/tests/data/codec/golden_v1_paper30.hms";

std::string status(const std::string& response) {
  return response.substr(9, 3);
}
std::string body(const std::string& response) {
  const std::size_t at = response.find("\r\n\r\n");
  return at == std::string::npos ? "" : response.substr(at + 4);
}
bool has_field(const std::string& response, const std::string& field) {
  return response.substr(0, response.find("\r\n\r\n") + 2).find("\r\n" + field + "\r\n") !=
         std::string::npos;
}

// Frames decoded from a definition followed by blocks.
std::size_t decoded_frames(const std::string& definition, const std::string& blocks) {
  codec::Decoder d;
  const std::string all = definition + blocks;
  d.push(std::span(reinterpret_cast<const std::uint8_t*>(all.data()), all.size()));
  d.finish();
  std::size_t frames = 0;
  for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;)
    if (e == codec::DecodeEvent::Block) frames += d.block().frame_count;
  return frames;
}

TEST(ServerBlocks, StoredBlocksAreImmutableAndDecodeAfterTheDefinition) {
  StreamServer server;
  StoredStream s;
  std::string error;
  ASSERT_TRUE(load_stored_stream(kStream, {}, 0, s, error)) << error;
  s.name = "walk";
  const std::uint32_t blocks = s.reps[0].info.blocks;
  ASSERT_GT(blocks, 2u);
  ASSERT_TRUE(server.add(std::move(s)));
  auto get = [&](const std::string& target, const std::string& headers = "") {
    return server.respond("GET " + target + " HTTP/1.1\r\nHost: a\r\n" + headers + "\r\n",
                          1u << 20);
  };
  const auto m = parse_manifest(body(get("/streams/walk/manifest.json")));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->representations[0].definition_url, "hms/definition");
  EXPECT_EQ(m->representations[0].block_url, "hms/blocks/{seq}");

  const std::string def = get("/streams/walk/hms/definition");
  ASSERT_EQ(status(def), "200");
  EXPECT_TRUE(has_field(def, "Cache-Control: public, max-age=31536000, immutable"));
  std::string all;
  std::string etag;
  std::size_t frames = 0;
  for (std::uint32_t k = 0; k < blocks; ++k) {
    const std::string b = get("/streams/walk/hms/blocks/" + std::to_string(k));
    ASSERT_EQ(status(b), "200") << k;
    EXPECT_TRUE(has_field(b, "Content-Type: application/vnd.hanim.stream"));
    EXPECT_TRUE(has_field(b, "Cache-Control: public, max-age=31536000, immutable"));
    const std::size_t at = b.find("\r\nETag: ");
    ASSERT_NE(at, std::string::npos);
    if (k == 1) etag = b.substr(at + 8, b.find("\r\n", at + 2) - at - 8);
    const std::size_t n = decoded_frames(body(def), body(b));  // each block alone
    EXPECT_GT(n, 0u) << k;
    EXPECT_LE(n, 30u) << k;
    frames += n;
    all += body(b);
  }
  EXPECT_EQ(decoded_frames(body(def), all), frames);
  EXPECT_GE(frames, (std::size_t(blocks) - 1) * 30);
  // Revalidation: the same tag is 304 with the same caching fields.
  const std::string again = get("/streams/walk/hms/blocks/1", "If-None-Match: " + etag + "\r\n");
  EXPECT_EQ(status(again), "304");
  EXPECT_TRUE(has_field(again, "ETag: " + etag));
  // Past the end, not a number, negative, huge: answered at once.
  EXPECT_EQ(status(get("/streams/walk/hms/blocks/" + std::to_string(blocks))), "404");
  for (const char* bad : {"-1", "abc", "+1", "1e3", "0x10", ""}) {
    const std::string r = get(std::string("/streams/walk/hms/blocks/") + bad);
    EXPECT_EQ(status(r), "400") << bad;
    EXPECT_TRUE(has_field(r, "Cache-Control: no-store")) << bad;
  }
  EXPECT_EQ(status(get("/streams/walk/hms/blocks/99999999999999999999999999")), "404");
  EXPECT_EQ(status(get("/streams/walk/nope/blocks/0")), "404");
  EXPECT_EQ(status(get("/streams/walk/hms/blocks/0/more")), "404");
  EXPECT_EQ(status(get("/streams/walk/hms/other")), "404");
}

struct LiveServer {
  MotionFile m = load_motion(kWalk);
  Clip clip = resample(m.clip, 30);
  std::shared_ptr<LiveStream> live;
  StreamServer server;
  int port = 0;
  explicit LiveServer(ServerOptions o, std::size_t history = 64)
      : live(std::make_shared<LiveStream>("walk", clip, m.skeleton, live_representations(),
                                          history)),
        server(std::move(o)) {
    EXPECT_TRUE(server.add(live));
    std::string error;
    port = server.start(error);
    EXPECT_GT(port, 0) << error;
  }
  ~LiveServer() { server.stop(); }
  httplib::Result get(const std::string& path) {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(5, 0);
    return c.Get(path);
  }
  std::string epoch() const { return std::to_string(live->epoch()); }
  Representation rep(const std::string& id) {
    auto r = get("/streams/walk/manifest.json");
    EXPECT_TRUE(r);
    if (!r) return {};
    auto m = parse_manifest(r->body);
    EXPECT_TRUE(m);
    if (m)
      for (const Representation& x : m->representations)
        if (x.id == id) return x;
    return {};
  }
};

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// paper6: a 6-frame block every 200 ms.
TEST(ServerBlocks, ALiveBlockAheadIsAnsweredWhenItExists) {
  LiveServer s{ServerOptions{}};
  s.live->start_replay(s.clip);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  auto mr = s.get("/streams/walk/manifest.json");
  ASSERT_TRUE(mr);
  EXPECT_EQ(mr->get_header_value("Cache-Control"), "public, max-age=1");
  const Representation rep = s.rep("paper6");
  ASSERT_GE(rep.live_edge, 0);
  EXPECT_EQ(rep.block_url, "paper6/blocks/{seq}?epoch=" + s.epoch());
  const std::string at = "/streams/walk/paper6/blocks/";
  auto def = s.get("/streams/walk/paper6/definition");
  ASSERT_TRUE(def);
  EXPECT_EQ(def->status, 200);
  // The edge itself is there at once; the next two are waited for, each about a block later.
  const auto t0 = Clock::now();
  auto edge = s.get(at + std::to_string(rep.live_edge) + "?epoch=" + s.epoch());
  ASSERT_TRUE(edge);
  EXPECT_EQ(edge->status, 200);
  EXPECT_LT(seconds_since(t0), 0.15);
  EXPECT_EQ(decoded_frames(def->body, edge->body), 6u);
  auto ahead = s.get(at + std::to_string(rep.live_edge + 2));
  ASSERT_TRUE(ahead);
  EXPECT_EQ(ahead->status, 200);
  EXPECT_EQ(ahead->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
  EXPECT_FALSE(ahead->get_header_value("ETag").empty());
  EXPECT_GT(seconds_since(t0), 0.1);
  EXPECT_LT(seconds_since(t0), 1.0);
  EXPECT_EQ(decoded_frames(def->body, ahead->body), 6u);
  // Beyond the edge + max_block_ahead (3), huge, and of another run: 404 at once, not cached,
  // with the edge named.
  const auto t1 = Clock::now();
  for (const std::string& path :
       {at + std::to_string(rep.live_edge + 100), at + "99999999999999999999", at + "1?epoch=12345",
        at + "18446744073709551615"}) {
    auto r = s.get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->get_header_value("Cache-Control"), "no-store") << path;
  }
  auto neg = s.get(at + "-1");
  ASSERT_TRUE(neg);
  EXPECT_EQ(neg->status, 400);
  EXPECT_LT(seconds_since(t1), 0.5);
  auto beyond = s.get(at + std::to_string(rep.live_edge + 100));
  ASSERT_TRUE(beyond);
  EXPECT_FALSE(beyond->get_header_value("Hanim-Live-Edge").empty());
  // The end: a block past the last is 404 with Hanim-Stream-Ended, at once.
  s.live->stop();
  s.live->finish();
  const Representation last = s.rep("paper6");
  auto ended = s.get(at + std::to_string(last.live_edge + 1));
  ASSERT_TRUE(ended);
  EXPECT_EQ(ended->status, 404);
  EXPECT_EQ(ended->get_header_value("Hanim-Stream-Ended"), "1");
}

// A live long response names its run (Hanim-Epoch). A resume with another run's ?epoch= (the
// client's origin restarted) starts at the live edge, since its ?t= counts in that run's
// frames; one with this run's epoch, or none, waits for ?t=.
TEST(ServerBlocks, ALongResumeOfAnotherRunStartsAtTheLiveEdge) {
  LiveServer s{ServerOptions{}};
  s.live->start_replay(s.clip);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // The response's epoch, and the frames it brought within the client's 1 s read timeout.
  auto frames_of = [&](const std::string& query, std::string& epoch) {
    httplib::Client c("127.0.0.1", s.port);
    c.set_read_timeout(1, 0);
    std::string got;
    c.Get(
        "/streams/walk/paper6" + query,
        [&](const httplib::Response& r) {
          epoch = r.get_header_value("Hanim-Epoch");
          return true;
        },
        [&](const char* d, std::size_t n) {
          got.append(d, n);
          return decoded_frames(got, "") == 0;  // enough: a block came
        });
    return decoded_frames(got, "");
  };
  std::string epoch;
  const auto t0 = Clock::now();
  EXPECT_EQ(frames_of("?t=100&epoch=12345", epoch), 6u);
  EXPECT_LT(seconds_since(t0), 0.9);
  EXPECT_EQ(epoch, s.epoch());
  for (const std::string& q : {"?t=100&epoch=" + s.epoch(), std::string("?t=100")}) {
    epoch.clear();
    EXPECT_EQ(frames_of(q, epoch), 0u) << q;  // frame 3000 is 100 s away
    EXPECT_EQ(epoch, s.epoch()) << q;
  }
}

TEST(ServerBlocks, OldBlocksAreGoneAndWaitsAreBounded) {
  ServerOptions o;
  o.block_wait_ms = 300;
  o.max_block_waiters = 2;
  {
    // Nothing produced: block 0 is waited for 300 ms, then 503 with Retry-After; block 3 is the
    // most that may be waited for (edge -1 + 1 + 3 = 3 is beyond).
    LiveServer s(o);
    const auto t0 = Clock::now();
    auto r = s.get("/streams/walk/paper30/blocks/0");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 503);
    EXPECT_EQ(r->get_header_value("Retry-After"), "1");
    EXPECT_GT(seconds_since(t0), 0.25);
    EXPECT_LT(seconds_since(t0), 2.0);
    auto far = s.get("/streams/walk/paper30/blocks/3");
    ASSERT_TRUE(far);
    EXPECT_EQ(far->status, 404);
    // Two wait; a third is refused at once.
    std::thread a([&] { s.get("/streams/walk/paper30/blocks/1"); });
    std::thread b([&] { s.get("/streams/walk/paper30/blocks/2"); });
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto t1 = Clock::now();
    auto third = s.get("/streams/walk/paper30/blocks/0");
    ASSERT_TRUE(third);
    EXPECT_EQ(third->status, 503);
    EXPECT_NE(third->body.find("max_block_waiters"), std::string::npos) << third->body;
    EXPECT_LT(seconds_since(t1), 0.2);
    a.join();
    b.join();
  }
  // History of 2 blocks: block 0 of paper6 is gone after a second.
  LiveServer s(ServerOptions{}, 2);
  s.live->start_replay(s.clip);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  auto gone = s.get("/streams/walk/paper6/blocks/0");
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, 410);
  EXPECT_EQ(gone->get_header_value("Cache-Control"), "no-store");
}

// hanim play's client on a live manifest: it follows the edge by block URLs (startup within a
// block + 100 ms of the edge, every block in order), one request per block.
TEST(ServerBlocks, TheClientFollowsTheLiveEdgeByBlocks) {
  LiveServer s{ServerOptions{}};
  s.live->start_replay(s.clip);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  ClientOptions o;
  o.url = "http://127.0.0.1:" + std::to_string(s.port) + "/streams/walk/manifest.json";
  o.representation = "paper6";
  StreamClient client(o);
  std::string error;
  ASSERT_TRUE(client.start(error)) << error;
  ASSERT_TRUE(client.wait_started(5000));
  const std::uint64_t requests_before = s.server.stats().requests;
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  Pose p;
  std::vector<std::uint64_t> frames;
  while (client.next_frame(p) == PoseStatus::Ok) frames.push_back(p.frame);
  const ClientStats st = client.stats();
  const std::uint64_t requests = s.server.stats().requests - requests_before;
  client.stop();
  EXPECT_FALSE(st.failed) << st.error;
  EXPECT_GE(st.startup_ms, 0);
  EXPECT_LT(st.startup_ms, 200 + 100) << "paper6's block is 200 ms";
  EXPECT_EQ(st.reconnects, 0u);
  // About 10 blocks in 2 s, each one request (no long response: that would be one in all).
  EXPECT_GE(st.blocks, 9u);
  EXPECT_GE(requests, 8u);
  EXPECT_LE(requests, st.blocks + 1);
  ASSERT_FALSE(frames.empty());
  for (std::size_t i = 1; i < frames.size(); ++i) ASSERT_EQ(frames[i], frames[0] + i);
  // Played from the edge: the first frame is within a block of the newest when it started.
  EXPECT_GE(frames[0] + 6, std::uint64_t(1.2 * 30) - 6);
}

}  // namespace
}  // namespace hanim::net
