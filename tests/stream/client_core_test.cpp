// The streaming client's logic alone (stream::ClientCore), fed by an in-memory transport and a
// clock of the test's own: how the bytes are cut does not change the poses, a cut connection
// resumes from the last timestamp with no frame lost or repeated, a damaged block is skipped with
// the curl client's diagnostic, the adaptation follows the link down and up, and pump() does at
// most the work it is given.
#include "hanim/stream/client_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/errors.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/manifest.hpp"

namespace hanim::stream {
namespace {

const std::string kWalk = std::string(HANIM_SOURCE_DIR) + "/samples/walk.bvh";

// samples/walk.bvh at 30 fps (8 s), `times` over.
Clip walk(int times) {
  MotionFile m = load_motion(kWalk);
  EXPECT_TRUE(m.ok);
  Clip one = resample(m.clip, 30), c = one;
  for (int k = 1; k < times; ++k) {
    c.root_translation.insert(c.root_translation.end(), one.root_translation.begin(),
                              one.root_translation.end());
    c.rotations.insert(c.rotations.end(), one.rotations.begin(), one.rotations.end());
    c.translations.insert(c.translations.end(), one.translations.begin(), one.translations.end());
    c.frame_count += one.frame_count;
  }
  return c;
}

struct Encoded {
  std::vector<std::uint8_t> bytes;
  PacketIndex index;
};

Encoded encode(const Clip& clip, const char* mode_name) {
  Encoded e;
  auto mode = codec::mode_from_name(mode_name);
  EXPECT_TRUE(mode);
  if (!mode) return e;
  auto enc = encode_clip(clip, *mode);
  EXPECT_TRUE(enc);
  if (!enc) return e;
  e.bytes = std::move(enc->bytes);
  e.index = index_packets(e.bytes);
  EXPECT_TRUE(e.index.complete);
  return e;
}

std::span<const std::uint8_t> packet(const Encoded& e, std::size_t i) {
  const PacketRef& p = e.index.packets.at(i);
  return std::span(e.bytes).subspan(p.offset, p.size);
}

// What a server sends for a request: the definition, then the blocks from frame `from`.
std::vector<std::uint8_t> body_from(const Encoded& e, std::uint64_t from) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < e.index.packets.size(); ++i) {
    const PacketRef& p = e.index.packets[i];
    if (!p.definition && p.first_frame + p.frame_count <= from) continue;
    const auto b = packet(e, i);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

// The request's resume point (&t=, seconds), 0 without one.
double resume_s(const std::string& url) {
  const std::size_t at = url.find("&t=");
  return at == std::string::npos ? 0 : std::strtod(url.c_str() + at + 3, nullptr);
}

struct FakeTransport final : Transport {
  std::vector<TransportRequest> started;
  std::vector<double> started_at;  // the test's clock when each was started
  std::vector<std::uint64_t> cancelled;
  double* clock = nullptr;
  void start(const TransportRequest& r) override {
    started.push_back(r);
    started_at.push_back(clock ? *clock : 0);
  }
  void cancel(std::uint64_t id) override { cancelled.push_back(id); }
};

void pump_all(ClientCore& core, double now) {
  while (core.pump(now, 8).more) {
  }
}

std::vector<Pose> play_all(ClientCore& core, double now) {
  std::vector<Pose> out;
  pump_all(core, now);
  for (Pose p; core.next_frame(now, p) == PoseStatus::Ok;) out.push_back(p);
  return out;
}

// Frames 0..n-1 in order, each once.
void expect_contiguous(const std::vector<Pose>& poses, std::size_t n) {
  ASSERT_EQ(poses.size(), n);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(poses[i].frame, i);
}

// A client of one representation's URL, started: its first request is `id`, answered 200.
ClientOptions plain() {
  ClientOptions o;
  o.url = "http://h/s";
  return o;
}
struct Started {
  FakeTransport net;
  ClientCore core;
  std::uint64_t id = 0;
  explicit Started(ClientOptions o = plain(), std::uint64_t head_bytes = 0)
      : core(std::move(o), net) {
    std::string error;
    EXPECT_TRUE(core.start(0, {}, error)) << error;
    EXPECT_EQ(net.started.size(), 1u);
    if (net.started.empty()) return;
    EXPECT_EQ(net.started[0].url, "http://h/s?lead=4.000");
    id = net.started[0].id;
    core.on_headers(id, 0, {200, head_bytes, 0, {}});
  }
};

// A stream in chunks of `chunk` bytes, playback interleaved with the arrival.
std::vector<Pose> play_in_chunks(const Encoded& e, std::size_t chunk, ClientStats& stats) {
  Started c(plain(), 120);
  ClientCore& core = c.core;
  const std::uint64_t id = c.id;
  std::vector<Pose> poses;
  double now = 0;
  for (std::size_t at = 0; at < e.bytes.size(); at += chunk) {
    now += 1e-4;
    core.on_bytes(id, now, std::span(e.bytes).subspan(at, std::min(chunk, e.bytes.size() - at)));
    pump_all(core, now);
    for (Pose p; core.next_frame(now, p) == PoseStatus::Ok;) poses.push_back(p);
  }
  core.on_end(id, now, {});
  for (const Pose& p : play_all(core, now)) poses.push_back(p);
  stats = core.stats(now);
  return poses;
}

TEST(ClientCore, OneChunkAndByteByByteGiveTheSamePoses) {
  const Encoded e = encode(walk(1), "raw");
  ASSERT_EQ(e.index.packets.size(), 9u);  // the definition and 8 blocks of 30 frames
  ClientStats whole, bytes;
  const std::vector<Pose> a = play_in_chunks(e, e.bytes.size(), whole);
  const std::vector<Pose> b = play_in_chunks(e, 1, bytes);
  expect_contiguous(a, 240);
  expect_contiguous(b, 240);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values) << "frame " << i;
    EXPECT_EQ(b[i].representation, "stream");
    ASSERT_TRUE(b[i].def);
  }
  for (const ClientStats* s : {&whole, &bytes}) {
    EXPECT_TRUE(s->ended);
    EXPECT_FALSE(s->failed) << s->error;
    EXPECT_EQ(s->blocks, 8u);
    EXPECT_EQ(s->damaged, 0u);
    EXPECT_EQ(s->bytes, e.bytes.size() + 120);  // the body and the head
  }
}

// A stream of two characters (format version 5): the walk in raw, and its first 100 frames in
// the paper's mode. Its definitions are one slice of the index; every frame of the walk plays
// once with both characters while the short clip lasts (its last block holding frame 99 to the
// block's end), then with the walk alone; the walk's values are those of its own stream, and
// how the bytes are cut changes nothing.
TEST(ClientCore, AStreamOfTwoCharactersPlaysBothTogether) {
  const Encoded walk_raw = encode(walk(1), "raw");
  Clip short_clip = walk(1);
  short_clip.frame_count = 100;
  short_clip.root_translation.resize(100);
  short_clip.rotations.resize(100 * short_clip.joint_count());
  if (!short_clip.translations.empty())
    short_clip.translations.resize(100 * short_clip.joint_count());
  const Encoded brief = encode(short_clip, "paper30");
  const auto joined =
      codec::join_streams(std::vector<std::vector<std::uint8_t>>{walk_raw.bytes, brief.bytes});
  ASSERT_TRUE(joined.ok());
  Encoded scene;
  scene.bytes = joined->bytes;
  scene.index = index_packets(scene.bytes);
  ASSERT_TRUE(scene.index.complete);
  ASSERT_EQ(scene.index.packets.size(), 9u);  // both definitions as one slice, 8 data packets
  EXPECT_TRUE(scene.index.packets[0].definition);
  EXPECT_EQ(scene.index.packets[0].size, joined->definition_bytes);
  EXPECT_EQ(scene.index.packets[4].frame_count, 30u);  // frames 90-119: the walk's 30

  ClientStats alone_stats;
  const std::vector<Pose> alone = play_in_chunks(walk_raw, walk_raw.bytes.size(), alone_stats);
  for (const std::size_t chunk : {scene.bytes.size(), std::size_t(1), std::size_t(97)}) {
    SCOPED_TRACE(::testing::Message() << "chunks of " << chunk);
    ClientStats stats;
    const std::vector<Pose> poses = play_in_chunks(scene, chunk, stats);
    expect_contiguous(poses, 240);
    EXPECT_FALSE(stats.failed) << stats.error;
    EXPECT_EQ(stats.blocks, 8u);
    EXPECT_EQ(stats.damaged, 0u);
    for (std::size_t f = 0; f < poses.size(); ++f) {
      const Pose& p = poses[f];
      ASSERT_EQ(p.characters.size(), f < 120 ? 2u : 1u) << "frame " << f;
      EXPECT_EQ(p.characters[0].character, 0);
      EXPECT_EQ(p.characters[0].values, alone[f].values) << "frame " << f;
      EXPECT_EQ(p.values, alone[f].values);
      if (f < 120) {
        EXPECT_EQ(p.characters[1].character, 1);
        ASSERT_TRUE(p.characters[1].def);
        EXPECT_EQ(p.characters[1].values.size(), codec::values_per_frame(*p.characters[1].def));
      }
      if (f >= 99 && f < 120) {
        EXPECT_EQ(p.characters[1].values, poses[99].characters[1].values);
      }
    }
  }
}

// The connection is cut in the middle of the third block: the client waits its back-off, asks
// again from the frame after the last whole block, and the server (as a real one may) starts a
// block early. Every frame plays once, as the uncut stream plays it.
TEST(ClientCore, ACutMidBlockResumesFromTheLastTimestamp) {
  const Encoded e = encode(walk(1), "raw");
  ClientStats ref_stats;
  const std::vector<Pose> ref = play_in_chunks(e, e.bytes.size(), ref_stats);
  ClientOptions o = plain();
  o.backoff_initial_ms = 100;
  Started c(o);
  ClientCore& core = c.core;
  FakeTransport& net = c.net;
  const std::uint64_t first = c.id;
  const PacketRef& third = e.index.packets.at(3);
  core.on_bytes(first, 0.1, std::span(e.bytes).first(third.offset + third.size / 2));
  pump_all(core, 0.1);
  EXPECT_TRUE(core.wants_bytes());
  core.on_end(first, 0.2, {ClientErrorCode::ConnectionCut, "the connection was cut (test)"});
  EXPECT_FALSE(core.live(first));
  ClientStats s = core.stats(0.2);
  EXPECT_EQ(s.blocks, 2u);
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_FALSE(s.ended);
  ASSERT_EQ(net.started.size(), 1u);  // the back-off first: 50-100 ms
  const double wake = core.wake_at();
  EXPECT_GE(wake, 0.2 + 0.05 - 1e-9);
  EXPECT_LE(wake, 0.2 + 0.1 + 1e-9);
  core.pump(wake - 0.01, 8);
  EXPECT_EQ(net.started.size(), 1u);
  core.pump(wake, 8);
  ASSERT_EQ(net.started.size(), 2u);
  const TransportRequest& again = net.started[1];
  EXPECT_EQ(again.url, "http://h/s?lead=4.000&t=2.000000");
  const auto from = std::uint64_t(std::llround(resume_s(again.url) * 30));
  EXPECT_EQ(from, 60u);
  const std::vector<std::uint8_t> rest = body_from(e, from - 30);  // a block early
  core.on_headers(again.id, 0.4, {200, 0, 0, {}});
  core.on_bytes(again.id, 0.4, rest);
  core.on_end(again.id, 0.5, {});
  const std::vector<Pose> got = play_all(core, 0.5);
  expect_contiguous(got, 240);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].values, ref[i].values);
  s = core.stats(0.5);
  EXPECT_TRUE(s.ended);
  EXPECT_FALSE(s.failed) << s.error;
  EXPECT_EQ(s.blocks, 8u);  // the repeated block was not taken twice
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_EQ(s.damaged, 0u);  // the half block cut off by the connection is not damage
}

// A live long response names its run (Hanim-Epoch). The origin restarts: the cut response is
// resumed with ?t= and ?epoch= of the old run, the new run answers from its live edge (its
// block 5) under another epoch, and its first block follows the last one received on the
// client's timeline (restarts 1, its 5 earlier blocks missed). A resume after that is in the new
// run's frames and names the new epoch.
TEST(ClientCore, ALongResponseOfANewRunGoesOnFromTheLastTimestamp) {
  const Encoded e = encode(walk(1), "raw");
  ClientStats ref_stats;
  const std::vector<Pose> ref = play_in_chunks(e, e.bytes.size(), ref_stats);
  FakeTransport net;
  ClientOptions o = plain();
  o.backoff_initial_ms = 100;
  ClientCore core(o, net);
  std::string error;
  ASSERT_TRUE(core.start(0, {}, error)) << error;
  auto head = [](const std::string& epoch) {
    ResponseHead h{200, 0, 0, {}};
    h.epoch = epoch;
    return h;
  };
  auto packets = [&](std::initializer_list<std::size_t> which) {
    std::vector<std::uint8_t> out;
    for (std::size_t i : which) {
      const auto b = packet(e, i);
      out.insert(out.end(), b.begin(), b.end());
    }
    return out;
  };
  const ClientErrorCode cut = ClientErrorCode::ConnectionCut;
  // The first run: the definition and blocks 0-2, then the origin goes away.
  ASSERT_EQ(net.started.size(), 1u);
  core.on_headers(net.started[0].id, 0, head("7"));
  core.on_bytes(net.started[0].id, 0.1, packets({0, 1, 2, 3}));
  core.on_end(net.started[0].id, 0.2, {cut, "cut (test)"});
  pump_all(core, 0.2);
  core.pump(core.wake_at(), 8);
  ASSERT_EQ(net.started.size(), 2u);
  EXPECT_EQ(net.started[1].url, "http://h/s?lead=4.000&t=3.000000&epoch=7");
  // The new run, at its block 5: the definition and block 5, cut again.
  core.on_headers(net.started[1].id, 0.4, head("9"));
  core.on_bytes(net.started[1].id, 0.4, packets({0, 6}));
  core.on_end(net.started[1].id, 0.5, {cut, "cut (test)"});
  pump_all(core, 0.5);
  ClientStats s = core.stats(0.5);
  EXPECT_EQ(s.restarts, 1u);
  EXPECT_EQ(s.missed_blocks, 5u);
  core.pump(core.wake_at(), 8);
  ASSERT_EQ(net.started.size(), 3u);
  EXPECT_EQ(net.started[2].url, "http://h/s?lead=4.000&t=6.000000&epoch=9");
  core.on_headers(net.started[2].id, 1, head("9"));
  core.on_bytes(net.started[2].id, 1, body_from(e, 180));
  core.on_end(net.started[2].id, 1, {});
  // One timeline: blocks 0-2 of the first run, then 5-7 of the second.
  const std::vector<Pose> got = play_all(core, 1);
  expect_contiguous(got, 180);
  for (std::size_t i = 0; i < got.size(); ++i)
    ASSERT_EQ(got[i].values, ref[i < 90 ? i : i + 60].values) << "frame " << i;
  s = core.stats(1);
  EXPECT_TRUE(s.ended);
  EXPECT_FALSE(s.failed) << s.error;
  EXPECT_EQ(s.restarts, 1u);
  EXPECT_EQ(s.missed_blocks, 5u);
  EXPECT_EQ(s.reconnects, 2u);
  EXPECT_EQ(s.blocks, 6u);
}

// One block with a flipped byte: counted as damage with the decoder's code and offset, as
// net::StreamClient words it; its frames are skipped, the rest play.
TEST(ClientCore, ADamagedBlockIsSkippedWithTheClientsDiagnostic) {
  Encoded e = encode(walk(1), "raw");
  const PacketRef& third = e.index.packets.at(3);  // frames 60..89
  e.bytes[third.offset + third.size / 2] ^= 0x55;
  codec::Decoder check;
  check.push(e.bytes);
  std::string want;
  for (codec::DecodeEvent ev; (ev = check.next()) != codec::DecodeEvent::NeedInput;)
    if (ev == codec::DecodeEvent::Error && want.empty())
      want = std::string(codec::code_name(check.error().code)) + " at byte " +
             std::to_string(check.error().offset) + " of the response";
  ASSERT_FALSE(want.empty());
  ClientStats s;
  const std::vector<Pose> got = play_in_chunks(e, 1000, s);
  EXPECT_EQ(s.damaged, 1u);
  EXPECT_EQ(s.damage, want);
  EXPECT_EQ(s.blocks, 7u);
  EXPECT_FALSE(s.failed) << s.error;
  ASSERT_EQ(got.size(), 210u);
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].frame, i < 60 ? i : i + 30);
}

// A simulated server and link: the server sends the lead at once, then each block on its
// schedule (as `hanim serve` paces), the link carries `rate(now)` bytes/s in 1 KiB reads.
struct Simulation {
  double now = 0;
  FakeTransport net;
  std::vector<Encoded> reps;  // by manifest order
  std::vector<std::string> ids;
  ClientCore core;
  explicit Simulation(ClientOptions o) : core(std::move(o), net) { net.clock = &now; }

  template <class Rate>
  void run(double until, Rate rate) {
    std::size_t served = 0;
    while (now < until && !core.ended()) {
      if (served == net.started.size()) {
        now = std::min(until, std::max(now + 0.01, std::min(core.wake_at(), now + 1)));
        core.pump(now, 64);
        continue;
      }
      const TransportRequest req = net.started[served++];
      std::size_t rep = 0;
      while (req.url.find("/" + ids[rep] + ".hms") == std::string::npos) ++rep;
      const Encoded& e = reps[rep];
      const auto from = std::uint64_t(std::llround(resume_s(req.url) * 30));
      const double start = now, lead = 4;
      core.on_headers(req.id, now, {200, 100, 0, {}});
      for (std::size_t i = 0; i < e.index.packets.size() && core.live(req.id); ++i) {
        const PacketRef& p = e.index.packets[i];
        if (!p.definition && p.first_frame + p.frame_count <= from) continue;
        const double due =
            p.definition ? start : start + (double(p.first_frame) - double(from)) / 30 - lead;
        if (due > now) {
          now = due;
          core.pump(now, 64);
        }
        const auto bytes = packet(e, i);
        for (std::size_t at = 0; at < bytes.size() && core.live(req.id); at += 1024) {
          const std::size_t n = std::min<std::size_t>(1024, bytes.size() - at);
          now += double(n) / rate(now);
          core.on_bytes(req.id, now, bytes.subspan(at, n));
          pump_all(core, now);
        }
        if (now >= until) return;
      }
      if (core.live(req.id)) core.on_end(req.id, now, {});
    }
  }
};

// The cheapest first; a fast link moves up to the best; a link slower than its rate moves down
// (and bans it for 10 s); once the ban is over, the fast link moves up again. No frame is lost or
// repeated across the switches.
TEST(ClientCore, AdaptationMovesDownOnASlowLinkAndUpAgain) {
  const Clip clip = walk(5);  // 40 s
  ClientOptions o;
  o.url = "http://h/m/manifest.json";
  o.buffer_blocks = 1000;  // the test plays at the end
  Simulation sim(o);
  sim.reps = {encode(clip, "raw"), encode(clip, "paper30")};
  sim.ids = {"hi", "lo"};
  Manifest m;
  m.name = "walk";
  m.duration_s = 40;
  for (std::size_t i = 0; i < 2; ++i) {
    Representation r;
    r.id = sim.ids[i];
    r.mode = i == 0 ? "raw" : "paper30";
    r.bytes_per_s = double(sim.reps[i].bytes.size()) / 40;
    r.max_error_mm = i == 0 ? 0 : 10;
    r.frame_rate = 30;
    r.url = r.id + ".hms";
    m.representations.push_back(r);
  }
  const double hi_rate = m.representations[0].bytes_per_s;
  ASSERT_GT(hi_rate, 4 * m.representations[1].bytes_per_s);
  std::string error;
  ASSERT_TRUE(sim.core.start(0, manifest_to_json(m), error)) << error;
  ASSERT_EQ(sim.net.started.size(), 1u);
  EXPECT_EQ(sim.net.started[0].url, "http://h/m/lo.hms?lead=4.000");
  // Fast (20x hi) for 10 s, then at 40 % of hi's rate until the client has moved down, then
  // fast again.
  sim.run(60, [&](double t) {
    return t >= 10 && sim.net.started.size() < 3 ? 0.4 * hi_rate : 20 * hi_rate;
  });
  std::vector<std::string> asked;
  for (const TransportRequest& r : sim.net.started)
    asked.push_back(r.url.substr(std::string("http://h/m/").size(), 2));
  ASSERT_GE(asked.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(asked.begin(), asked.begin() + 4),
            (std::vector<std::string>{"lo", "hi", "lo", "hi"}));
  EXPECT_LT(sim.net.started_at[1], 1);                           // up at the first burst's lead
  EXPECT_GT(sim.net.started_at[2], 10);                          // down once the link slowed
  EXPECT_LT(sim.net.started_at[2], 16);                          // two late blocks
  EXPECT_GE(sim.net.started_at[3], sim.net.started_at[2] + 10);  // up after the ban
  const ClientStats s = sim.core.stats(sim.now);
  EXPECT_EQ(s.switches, asked.size() - 1);
  EXPECT_EQ(s.reconnects, 0u);
  EXPECT_TRUE(s.ended);
  EXPECT_FALSE(s.failed) << s.error;
  EXPECT_EQ(s.requested, "hi");
  const std::vector<Pose> got = play_all(sim.core, sim.now);
  expect_contiguous(got, clip.frame_count);
  EXPECT_EQ(got.front().representation, "lo");
  EXPECT_EQ(got.back().representation, "hi");
}

// pump(now, n) decodes at most n packets: a browser decodes a little per animation frame.
TEST(ClientCore, PumpDoesAtMostTheWorkItIsGiven) {
  const Encoded e = encode(walk(1), "raw");
  Started c;
  ClientCore& core = c.core;
  const std::uint64_t id = c.id;
  core.on_bytes(id, 0, e.bytes);
  EXPECT_FALSE(core.wants_bytes());  // over 64 KiB wait undecoded
  PumpResult r = core.pump(0, 0);
  EXPECT_EQ(r.units, 0u);
  EXPECT_TRUE(r.more);
  EXPECT_EQ(core.stats(0).blocks, 0u);
  r = core.pump(0, 1);  // the definition
  EXPECT_EQ(r.units, 1u);
  EXPECT_TRUE(r.more);
  for (std::uint64_t k = 1; k <= 8; ++k) {
    r = core.pump(0, 1);
    EXPECT_EQ(r.units, 1u);
    EXPECT_EQ(core.stats(0).blocks, k);
  }
  r = core.pump(0, 3);  // the end of the input
  EXPECT_EQ(r.units, 1u);
  EXPECT_FALSE(r.more);
  EXPECT_TRUE(core.wants_bytes());
}

// A full jitter buffer holds the decoded block back and stops decoding (wants_bytes false);
// playback makes room.
TEST(ClientCore, AFullBufferHoldsDecodingBack) {
  const Encoded e = encode(walk(1), "raw");
  ClientOptions o = plain();
  o.buffer_blocks = 2;
  Started c(o);
  ClientCore& core = c.core;
  const std::uint64_t id = c.id;
  core.on_bytes(id, 0, e.bytes);
  PumpResult r = core.pump(0, 100);
  EXPECT_TRUE(r.full);
  EXPECT_FALSE(r.more);
  EXPECT_FALSE(core.wants_bytes());
  EXPECT_EQ(core.stats(0).blocks, 2u);
  core.on_end(id, 0, {});
  std::vector<Pose> got;
  for (int guard = 0; guard < 10000 && !core.stats(0).ended; ++guard) {
    core.pump(0, 100);
    for (Pose p; core.next_frame(0, p) == PoseStatus::Ok;) got.push_back(p);
  }
  for (const Pose& p : play_all(core, 0)) got.push_back(p);
  expect_contiguous(got, 240);
}

// A 404 is permanent (no reconnect), a 503 is retried after at least its Retry-After.
TEST(ClientCore, StatusesAreNamedAndOnlyA5xxIsRetried) {
  FakeTransport net;
  ClientOptions o;
  o.url = "http://h/s";
  {
    ClientCore core(o, net);
    std::string error;
    ASSERT_TRUE(core.start(0, {}, error)) << error;
    core.on_headers(net.started.back().id, 0, {404, 0, 0, {}});
    const ClientStats s = core.stats(0);
    EXPECT_TRUE(s.ended && s.failed);
    EXPECT_EQ(s.error_code, ClientErrorCode::HttpStatus);
    EXPECT_EQ(s.error, "http://h/s?lead=4.000: HTTP 404");
    EXPECT_EQ(net.cancelled.back(), net.started.back().id);
  }
  ClientCore core(o, net);
  std::string error;
  ASSERT_TRUE(core.start(0, {}, error)) << error;
  core.on_headers(net.started.back().id, 0, {503, 0, 1.5, {}});
  const ClientStats s = core.stats(0);
  EXPECT_FALSE(s.ended);
  EXPECT_EQ(s.reconnects, 1u);
  EXPECT_GE(core.wake_at(), 1.5);
}

}  // namespace
}  // namespace hanim::stream
