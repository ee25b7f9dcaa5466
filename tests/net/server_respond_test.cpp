// The server's request handling without sockets (StreamServer::respond, what the HTTP fuzzer
// drives): what is served, what is refused, and the bounds on requests. Also the manifest
// reader's refusals of what JSON does not allow.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hanim/codec/decoder.hpp"
#include "hanim/codec/scene.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/catalog.hpp"
#include "hanim/net/server.hpp"
#include "hanim/stream/client_core.hpp"
#include "hanim/stream/clip_stream.hpp"

namespace hanim::net {
namespace {

const std::string kStream =
    std::string(HANIM_SOURCE_DIR) + "/tests/data/codec/golden_v1_paper30.hms";

class ServerRespond : public ::testing::Test {
 protected:
  void SetUp() override {
    StoredStream s;
    std::string error;
    ASSERT_TRUE(load_stored_stream(kStream, {}, 0, s, error)) << error;
    s.name = "walk";
    ASSERT_TRUE(server.add(std::move(s)));
  }
  std::string get(const std::string& target, const std::string& headers = "") {
    return server.respond("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n",
                          1u << 20);
  }
  static std::string status(const std::string& response) { return response.substr(9, 3); }
  static std::string body(const std::string& response) {
    const std::size_t at = response.find("\r\n\r\n");
    return at == std::string::npos ? "" : response.substr(at + 4);
  }
  StreamServer server;
};

// The chunked transfer coding undone.
std::string dechunk(const std::string& b) {
  std::string out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t eol = b.find("\r\n", at);
    if (eol == std::string::npos) return out;
    const std::size_t n = std::stoul(b.substr(at, eol - at), nullptr, 16);
    if (n == 0) return out;
    out += b.substr(eol + 2, n);
    at = eol + 2 + n + 2;
  }
}

TEST_F(ServerRespond, ListsManifestAndStreamsTheRepresentation) {
  const std::string list = get("/streams");
  EXPECT_EQ(status(list), "200");
  EXPECT_NE(body(list).find("\"name\":\"walk\""), std::string::npos);

  const std::string m = get("/streams/walk/manifest.json");
  ASSERT_EQ(status(m), "200");
  const auto manifest = parse_manifest(body(m));
  ASSERT_TRUE(manifest);
  ASSERT_EQ(manifest->representations.size(), 1u);
  EXPECT_EQ(manifest->representations[0].id, "hms");

  // The whole stream at once (respond() does not pace): it decodes to the file's 3 blocks.
  const std::string s = get("/streams/walk/hms");
  ASSERT_EQ(status(s), "200");
  EXPECT_NE(s.find("Transfer-Encoding: chunked"), std::string::npos);
  const std::string bytes = dechunk(body(s));
  codec::Decoder d;
  d.push({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  d.finish();
  int blocks = 0;
  for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Block) ++blocks;
    ASSERT_NE(e, codec::DecodeEvent::Error) << "the served bytes are damaged";
  }
  EXPECT_EQ(blocks, 3);

  // ?t=2 starts with the block holding second 2: the definition and one block.
  const std::string late = dechunk(body(get("/streams/walk/hms?t=2")));
  EXPECT_LT(late.size(), bytes.size());
  EXPECT_EQ(late.compare(0, 4, bytes.substr(0, 4)), 0);
}

// A scene of three characters (march, wave, squat; raw) whose character 1 is defined after the
// third data packet, written to `path`; `late` its bytes. With `moves` instead: the definitions
// of characters moves[k] (their first ones taken out) sent after data packet k + 1 (0: none).
void write_late_definition(std::vector<std::uint8_t>& late, std::string& path,
                           const std::vector<std::vector<int>>& moves = {{}, {}, {1}}) {
  std::vector<std::vector<std::uint8_t>> alone;
  for (const char* f : {"march.bvh", "wave.bvh", "squat.bvh"}) {
    MotionFile m = load_motion(std::string(HANIM_SOURCE_DIR) + "/samples/" + f);
    ASSERT_TRUE(m.ok) << f;
    auto enc = stream::encode_clip(m.clip, *codec::mode_from_name("raw"));
    ASSERT_TRUE(enc);
    alone.push_back(enc->bytes);
  }
  auto joined = codec::join_streams(alone);
  ASSERT_TRUE(joined.ok());
  // Its packets, character 1's definition moved after the third data packet.
  const std::vector<std::uint8_t>& b = joined->bytes;
  std::vector<std::vector<std::uint8_t>> packets;
  for (std::size_t at = 0; at + 20 <= b.size();) {
    const std::size_t n = std::size_t(b[at + 8]) | std::size_t(b[at + 9]) << 8 |
                          std::size_t(b[at + 10]) << 16 | std::size_t(b[at + 11]) << 24;
    packets.emplace_back(b.begin() + std::ptrdiff_t(at), b.begin() + std::ptrdiff_t(at + 20 + n));
    at += 20 + n;
  }
  std::vector<std::vector<std::uint8_t>> defs(3);
  for (const auto& p : packets)
    if (p[5] == 1) defs.at(p[20]) = p;
  std::vector<bool> moved(3, false);
  for (const auto& m : moves)
    for (int c : m) moved.at(std::size_t(c)) = true;
  std::size_t data = 0;
  for (const auto& p : packets) {
    if (p[5] == 1 && moved.at(p[20])) continue;
    late.insert(late.end(), p.begin(), p.end());
    if (p[5] != 2 || ++data > moves.size()) continue;
    for (int c : moves[data - 1]) late.insert(late.end(), defs[c].begin(), defs[c].end());
  }
  path = ::testing::TempDir() + "late_definition.hms";
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_TRUE(f);
  ASSERT_EQ(std::fwrite(late.data(), 1, late.size(), f), late.size());
  std::fclose(f);
}

// write_late_definition's stream served by `server` as `name`.
void serve_late(StreamServer& server, const std::string& name, std::vector<std::uint8_t>& late,
                const std::vector<std::vector<int>>& moves = {{}, {}, {1}}) {
  std::string path, error;
  write_late_definition(late, path, moves);
  if (::testing::Test::HasFatalFailure()) return;
  StoredStream s;
  ASSERT_TRUE(load_stored_stream(path, {}, 0, s, error)) << error;
  s.name = name;
  ASSERT_TRUE(server.add(std::move(s)));
}

// Blocks decoded per character, and the errors.
void decode_scene(const std::string& bytes, int (&blocks)[3], int& errors) {
  codec::Decoder d;
  d.push({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  d.finish();
  for (codec::DecodeEvent e; (e = d.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Block) ++blocks[d.block().character % 3];
    if (e == codec::DecodeEvent::Error) ++errors;
  }
}

// A stored stream that sends a definition after some blocks (FORMAT.md 4.3: a scene whose
// character 1 is defined after the third data packet) is served with it where it is, and a
// reader that joins after it (?t=) gets it before its first block: character 1 plays from its
// definition on, as in the file.
TEST(ServerStored, ADefinitionSentMidStreamIsPassedOn) {
  StreamServer server;
  std::vector<std::uint8_t> late;
  serve_late(server, "late", late);
  if (HasFatalFailure()) return;
  const auto served = [&](const std::string& target) {
    const std::string r =
        server.respond("GET " + target + " HTTP/1.1\r\nHost: a\r\n\r\n", 1u << 22);
    const std::size_t at = r.find("\r\n\r\n");
    return dechunk(at == std::string::npos ? "" : r.substr(at + 4));
  };
  const auto decode = decode_scene;
  const std::string whole = served("/streams/late/hms");
  EXPECT_TRUE(whole == std::string(late.begin(), late.end()));  // every packet, where it was
  int blocks[3] = {0, 0, 0}, errors = 0;
  decode(whole, blocks, errors);
  EXPECT_EQ(blocks[0], 4);
  EXPECT_EQ(blocks[1], 1);  // the last block: its three before had no definition
  EXPECT_EQ(blocks[2], 4);
  EXPECT_EQ(errors, 3);  // those three (missing-character-definition)
  // From second 3 (the fourth block): the late definition comes before it.
  int from3[3] = {0, 0, 0}, errors3 = 0;
  decode(served("/streams/late/hms?t=3"), from3, errors3);
  EXPECT_EQ(from3[0], 1);
  EXPECT_EQ(from3[1], 1);
  EXPECT_EQ(errors3, 0);
}

// Block by block (FORMAT.md 14): a client decodes each block after the definition route's packet
// alone, so a block carries the definitions in force at it that the route does not give (the
// scene's other characters, the late one from the fourth block on), each once.
TEST(ServerStored, ABlockCarriesTheDefinitionsInForceAtIt) {
  StreamServer server;
  std::vector<std::uint8_t> late;
  serve_late(server, "late", late);
  if (HasFatalFailure()) return;
  const auto body = [&](const std::string& target) {
    const std::string r =
        server.respond("GET " + target + " HTTP/1.1\r\nHost: a\r\n\r\n", 1u << 22);
    EXPECT_EQ(r.substr(9, 3), "200") << target;
    const std::size_t at = r.find("\r\n\r\n");
    return at == std::string::npos ? "" : r.substr(at + 4);
  };
  const std::string def = body("/streams/late/hms/definition");
  for (int n = 0; n < 4; ++n) {
    int blocks[3] = {0, 0, 0}, errors = 0;
    decode_scene(def + body("/streams/late/hms/blocks/" + std::to_string(n)), blocks, errors);
    EXPECT_EQ(blocks[0], 1) << n;
    EXPECT_EQ(blocks[1], n == 3 ? 1 : 0) << n;  // defined after the third block
    EXPECT_EQ(blocks[2], 1) << n;
    EXPECT_EQ(errors, n == 3 ? 0 : 1) << n;  // missing-character-definition before
  }
  // Characters 1 and 2 defined after the first block (one slice of two packets), 1 sent again
  // after the third: from the second block on each holds both definitions, once each.
  std::vector<std::uint8_t> again;
  serve_late(server, "again", again, {{1, 2}, {}, {1}});
  if (HasFatalFailure()) return;
  const std::string def2 = body("/streams/again/hms/definition");
  for (int n = 0; n < 4; ++n) {
    const std::string b = body("/streams/again/hms/blocks/" + std::to_string(n));
    int blocks[3] = {0, 0, 0}, errors = 0;
    decode_scene(def2 + b, blocks, errors);
    EXPECT_EQ(blocks[0], 1) << n;
    EXPECT_EQ(blocks[1], n ? 1 : 0) << n;
    EXPECT_EQ(blocks[2], n ? 1 : 0) << n;
    EXPECT_EQ(errors, n ? 0 : 2) << n;
    int definitions = 0;  // packets of type 1 in the block's body
    for (std::size_t at = 0; at + 20 <= b.size();) {
      definitions += b[at + 5] == 1;
      at += 20 + (std::size_t(std::uint8_t(b[at + 8])) | std::size_t(std::uint8_t(b[at + 9])) << 8 |
                  std::size_t(std::uint8_t(b[at + 10])) << 16 |
                  std::size_t(std::uint8_t(b[at + 11])) << 24);
    }
    EXPECT_EQ(definitions, n ? 2 : 0) << n;
  }
}

// The client of block URLs (stream::ClientCore, Blocks::Always) on those blocks, answered by
// respond(): it takes the definitions a block brings (re-sendable, FORMAT.md 4.3) and plays the
// scene's character 2 from the first frame and the late character 1 from its definition on.
TEST(ServerStored, AClientOfBlockUrlsPlaysTheLateCharacter) {
  StreamServer server;
  std::vector<std::uint8_t> late;
  serve_late(server, "late", late);
  if (HasFatalFailure()) return;
  std::string error;
  struct Requests final : stream::Transport {
    std::vector<stream::TransportRequest> started;
    void start(const stream::TransportRequest& r) override { started.push_back(r); }
    void cancel(std::uint64_t) override {}
  } net;
  stream::ClientOptions o;
  o.url = "http://a/streams/late/manifest.json";
  o.blocks = stream::ClientOptions::Blocks::Always;
  stream::ClientCore core(o, net);
  const std::string m =
      server.respond("GET /streams/late/manifest.json HTTP/1.1\r\nHost: a\r\n\r\n", 1u << 20);
  ASSERT_TRUE(core.start(0, m.substr(m.find("\r\n\r\n") + 4), error)) << error;
  std::size_t answered = 0, frames = 0;
  std::uint64_t first_of_1 = ~std::uint64_t(0);
  bool all_have_2 = true;
  for (double now = 0; now < 60 && !core.ended(); now += 0.05) {
    while (answered < net.started.size()) {
      const stream::TransportRequest r = net.started[answered++];
      ASSERT_EQ(r.url.rfind("http://a/streams/late/hms/", 0), 0u) << r.url;
      const std::string a =
          server.respond("GET " + r.url.substr(8) + " HTTP/1.1\r\nHost: a\r\n\r\n", 1u << 22);
      const std::string body = a.substr(a.find("\r\n\r\n") + 4);
      core.on_headers(r.id, now, {std::stoi(a.substr(9, 3)), 100, 0, {}});
      core.on_bytes(r.id, now, {reinterpret_cast<const std::uint8_t*>(body.data()), body.size()});
      core.on_end(r.id, now, {});
      while (core.pump(now, 64).more) {
      }
    }
    stream::Pose pose;
    while (core.next_frame(now, pose) == stream::PoseStatus::Ok) {
      ++frames;
      bool has2 = false;
      for (const stream::CharacterPose& c : pose.characters) {
        if (c.character == 1) first_of_1 = std::min(first_of_1, pose.frame);
        has2 = has2 || c.character == 2;
      }
      all_have_2 = all_have_2 && has2;
    }
  }
  EXPECT_GT(frames, 0u);
  EXPECT_TRUE(all_have_2);
  ASSERT_NE(first_of_1, ~std::uint64_t(0)) << "character 1 never played";
  EXPECT_GT(first_of_1, 0u);  // not before its definition
}

TEST_F(ServerRespond, ServesNothingOutsideItsCatalogue) {
  for (const char* t :
       {"/streams/%2e%2e/manifest.json", "/streams/../../etc/passwd", "/streams/walk/..",
        "/streams/walk/%2e%2e%2fwalk", "/etc/passwd", "/streams/nope/manifest.json",
        "/streams/walk/raw", "/streams/walk/", "/streams/walk/skeleton.bvh"})
    EXPECT_EQ(status(get(t)), "404") << t;
  EXPECT_EQ(status(get("/")), "404");
}

TEST_F(ServerRespond, BoundsRequests) {
  // A body over 4 KiB is refused before it is read; a head over 8 KiB is 431 (it was 400 under
  // cpp-httplib, whose limit was per line); garbage is a bad request, and so is a request cut
  // off in its headers. More limits: server_limits_test.cpp.
  const std::string post = server.respond(
      "POST /streams HTTP/1.1\r\nHost: x\r\nContent-Length: 5000\r\n\r\n" + std::string(5000, 'a'),
      1u << 16);
  EXPECT_EQ(status(post), "413");
  EXPECT_EQ(status(get("/streams", "X-Long: " + std::string(9000, 'a') + "\r\n")), "431");
  EXPECT_EQ(status(server.respond("\x01\x02 garbage\r\n\r\n", 1u << 16)), "400");
  EXPECT_EQ(status(server.respond("GET /streams HTTP/1.1\r\nHost:", 1u << 16)), "400");
  // The answer is cut at the cap the caller gives.
  EXPECT_LE(server.respond("GET /streams/walk/hms HTTP/1.1\r\n\r\n", 100).size(), 100u);
}

TEST(ManifestReader, RefusesWhatJsonDoesNotHave) {
  // from_chars reads these; JSON has no such numbers, and no count can hold them.
  for (const char* v : {"nan", "-nan", "inf", "-inf", "infinity", "1e400"})
    EXPECT_FALSE(parse_manifest(std::string("{\"representations\":[{\"url\":\"x\",\"channels\":") +
                                v + "}]}"))
        << v;
  EXPECT_TRUE(parse_manifest("{\"representations\":[{\"url\":\"x\",\"channels\":1e9}]}"));
}

// respond() reports the request as the server's reader parsed it: the HTTP fuzzer's invariant
// ("only the stream's URLs are answered 200") is checked on this record, not on a second reading
// of the request line. The inputs are the two on which such a second reading once disagreed with
// the server's parser (then cpp-httplib).
TEST_F(ServerRespond, ReportsTheRequestAsRouted) {
  RequestRecord r;
  const std::string ok = server.respond(
      "GET /streams/walk/manifest.json?x=1 HTTP/1.1\r\nHost: a\r\n\r\n", 1u << 20, &r);
  EXPECT_EQ(status(ok), "200");
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.path, "/streams/walk/manifest.json");
  EXPECT_EQ(r.status, 200);
  for (const char* request : {"GET ?/streams/walk/hms?t=1 HTTP/1.1\r\n\r\n",
                              "GET ?\t/streams/walk/hms?t=1 HTTP/1.1\r\n\r\n",
                              "GET \t/streams/walk/hms HTTP/1.1\r\n\r\n"}) {
    RequestRecord got;
    const std::string out = server.respond(request, 1u << 20, &got);
    ASSERT_GE(out.size(), 12u) << request;
    if (got.status != 0) {
      EXPECT_EQ(std::to_string(got.status), status(out)) << request;
    }
    if (status(out) == "200") {
      EXPECT_TRUE(got.path == "/streams" || got.path.rfind("/streams/walk/", 0) == 0)
          << request << " routed as " << got.path;
    }
  }
}

}  // namespace
}  // namespace hanim::net
