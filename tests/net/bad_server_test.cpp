// The client against servers that misbehave (plain httplib servers of the test, not ours): one
// that stops sending in the middle of a stream, one that sends nothing but garbage before a
// valid packet. What the user sees: a stall, then the stream resumes where it stopped; garbage
// is skipped and counted, and whatever valid packet follows still plays.
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "hanim/net/catalog.hpp"
#include "hanim/net/client.hpp"

namespace hanim::net {
namespace {

using namespace std::chrono_literals;

const std::string kWalk = std::string(HANIM_SOURCE_DIR) + "/samples/walk.bvh";

// The packets of the walk's raw representation, 4 s: a definition and 4 blocks.
std::vector<std::string> walk_packets() {
  StoredStream s;
  std::string error;
  EXPECT_TRUE(load_stored_stream(kWalk, {{"raw", "raw", 0, 0}}, 4, s, error)) << error;
  std::vector<std::string> out;
  for (const PacketRef& p : s.reps.at(0).index.packets)
    out.emplace_back(reinterpret_cast<const char*>(s.reps[0].bytes.data() + p.offset), p.size);
  return out;
}

struct Outcome {
  std::uint64_t frames = 0, first = 0, last = 0;
  bool in_order = true;
  ClientStats stats;
};

// Plays `url` at 30 fps for at most `max_s`.
Outcome play(const std::string& url, double max_s, int max_reconnects) {
  ClientOptions o;
  o.url = url;
  o.lead_s = 1;
  o.max_reconnects = max_reconnects;
  o.backoff_initial_ms = 50;
  StreamClient client(o);
  std::string error;
  Outcome out;
  EXPECT_TRUE(client.start(error)) << error;
  const auto begin = std::chrono::steady_clock::now();
  Pose pose;
  while (std::chrono::steady_clock::now() - begin < std::chrono::duration<double>(max_s)) {
    const PoseStatus s = client.next_frame(pose);
    if (s == PoseStatus::Ended) break;
    if (s == PoseStatus::Ok) {
      if (out.frames && pose.frame != out.last + 1) out.in_order = false;
      if (!out.frames) out.first = pose.frame;
      out.last = pose.frame;
      ++out.frames;
    }
    std::this_thread::sleep_for(33ms);
  }
  client.stop();
  out.stats = client.stats();
  return out;
}

// The server sends the definition and 2 blocks, then nothing (the connection stays open): the
// client holds the last pose (a stall), gives the connection up after 5 s without a byte, asks
// again from the last timestamp, and plays the other 2 blocks; no frame is lost or repeated.
TEST(BadServer, StallingServerIsLeftAndTheStreamResumes) {
  const std::vector<std::string> pk = walk_packets();
  ASSERT_EQ(pk.size(), 5u);
  std::atomic<bool> stopping{false};
  std::atomic<int> requests{0}, resumed_at{-1};
  httplib::Server fake;
  fake.Get("/walk", [&](const httplib::Request& req, httplib::Response& res) {
    ++requests;
    const bool resume = req.has_param("t");
    const int from = resume ? int(std::stod(req.get_param_value("t")) + 0.5) : 0;
    if (resume) resumed_at = from;
    res.set_chunked_content_provider(
        "application/vnd.hanim.stream",
        [&, resume, from, sent = 0](std::size_t, httplib::DataSink& sink) mutable {
          if (!resume) {
            if (sent < 3) {
              const std::string& p = pk[std::size_t(sent++)];
              return sink.write(p.data(), p.size());
            }
            // Stalls: nothing more, until the client hangs up or the test ends.
            std::this_thread::sleep_for(100ms);
            return !stopping.load();
          }
          if (sent == 0) return ++sent, sink.write(pk[0].data(), pk[0].size());
          const std::size_t block = std::size_t(from + sent++ - 1);  // packet 1 + k: second k
          if (block >= 4) return sink.done(), true;
          return sink.write(pk[block + 1].data(), pk[block + 1].size());
        });
  });
  const int port = fake.bind_to_any_port("127.0.0.1");
  std::thread t([&] { fake.listen_after_bind(); });
  const Outcome o = play("http://127.0.0.1:" + std::to_string(port) + "/walk", 20, 3);
  stopping = true;
  fake.stop();
  t.join();
  EXPECT_FALSE(o.stats.failed) << o.stats.error;
  EXPECT_GE(o.stats.stalls, 1u);      // the pose was held while the server said nothing
  EXPECT_GE(o.stats.reconnects, 1u);  // the silent connection was given up
  EXPECT_EQ(requests.load(), 2);
  EXPECT_EQ(resumed_at.load(), 2);  // asked again from where it stopped
  EXPECT_TRUE(o.in_order);
  EXPECT_EQ(o.first, 0u);
  EXPECT_EQ(o.frames, 120u);  // every frame once
}

// The server sends 2 MiB of random bytes, then a valid definition and block: the garbage is
// skipped (counted as damage, never buffered whole: the decoder keeps at most one packet's
// worth) and the valid block still plays.
TEST(BadServer, GarbageIsSkippedAndWhatFollowsPlays) {
  const std::vector<std::string> pk = walk_packets();
  ASSERT_EQ(pk.size(), 5u);
  std::string garbage(2u << 20, '\0');
  std::mt19937 rng(7);
  for (char& c : garbage) c = char(rng());
  httplib::Server fake;
  fake.Get("/junk", [&](const httplib::Request&, httplib::Response& res) {
    res.set_content(garbage + pk[0] + pk[1], "application/octet-stream");
  });
  const int port = fake.bind_to_any_port("127.0.0.1");
  std::thread t([&] { fake.listen_after_bind(); });
  const Outcome o = play("http://127.0.0.1:" + std::to_string(port) + "/junk", 10, 0);
  fake.stop();
  t.join();
  EXPECT_GE(o.stats.damaged, 1u);
  EXPECT_EQ(o.stats.blocks, 1u);
  EXPECT_EQ(o.frames, 30u);
  EXPECT_TRUE(o.in_order);
}

}  // namespace
}  // namespace hanim::net
