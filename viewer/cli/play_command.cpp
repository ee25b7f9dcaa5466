// `hanim play`: receive a stream over HTTP, play it in real time, record it and its statistics.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>
#include <thread>

#include "commands.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/client.hpp"
#include "hanim/stream/clip_stream.hpp"
#include "hanim/stream/recorder.hpp"
#include "json.hpp"

namespace hanim::cli {

namespace {
constexpr const char* kPlayUsage =
    "usage: hanim play URL [--out OUT.bvh [--skeleton SOURCE]] [--stats STATS.json]\n"
    "                  [--max-recv-bps N] [--duration S] [--representation ID]\n"
    "\n"
    "Plays a stream from an HTTP server in real time: URL is a manifest (.../manifest.json: the\n"
    "representation is chosen, and changed, by measured throughput and decode cost) or one\n"
    "representation. Playback starts with the first decoded block; a late block holds the last\n"
    "pose (a stall); a lost connection is retried from the last timestamp.\n"
    "\n"
    "  --out OUT.bvh       write the frames played as BVH. A stream has no bone lengths: the\n"
    "                      skeleton is --skeleton SOURCE (a BVH or world, as for 'hanim decode'),\n"
    "                      else the server's skeleton.bvh (listed in the manifest)\n"
    "  --stats STATS.json  startup_ms (start to first decoded block), stalls, stall_ms,\n"
    "                      switches, reconnects, damaged, bytes (bodies and headers), blocks,\n"
    "                      frames, representations (one per block received, in order)\n"
    "  --max-recv-bps N    throttle the receiver to N bits per second (28800: a modem)\n"
    "  --duration S        stop after S seconds of motion played\n"
    "  --representation ID with a manifest: play this representation only\n"
    "\n"
    "exit status: 0 played, 1 nothing received or an output failed, 2 bad usage\n";

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return bool(f);
}
}  // namespace

int play_command(int argc, char** argv) {
  net::ClientOptions options;
  std::string out, skeleton_path, stats_path;
  double duration = 0;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kPlayUsage, stdout);
      return 0;
    }
    if (a == "--out" || a == "--skeleton" || a == "--stats" || a == "--max-recv-bps" ||
        a == "--duration" || a == "--representation") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "hanim play: %s needs a value\n", argv[i]);
        return 2;
      }
      const char* v = argv[++i];
      if (a == "--out") out = v;
      if (a == "--skeleton") skeleton_path = v;
      if (a == "--stats") stats_path = v;
      if (a == "--representation") options.representation = v;
      if (a == "--max-recv-bps" || a == "--duration") {
        char* end = nullptr;
        const double d = std::strtod(v, &end);
        if (*end || !(d > 0) || d > 1e12) {
          std::fprintf(stderr, "hanim play: %s needs a positive number\n", argv[i - 1]);
          return 2;
        }
        (a == "--duration" ? duration : options.max_recv_bits_per_s) = d;
      }
      continue;
    }
    if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "hanim play: unknown option '%s'\n\n%s", argv[i], kPlayUsage);
      return 2;
    }
    if (!options.url.empty()) {
      std::fprintf(stderr, "hanim play: one URL only\n");
      return 2;
    }
    options.url = argv[i];
  }
  if (options.url.empty()) {
    std::fputs(kPlayUsage, stderr);
    return 2;
  }
  net::StreamClient client(options);
  std::string error;
  if (!client.start(error)) {
    std::fprintf(stderr, "hanim play: %s\n", error.c_str());
    return 1;
  }
  stream::PoseRecorder recorder;
  std::size_t played = 0;
  if (client.wait_started(30000)) {
    // Playback clock: one frame per frame period; a stall does not advance it.
    const double fps = client.frame_rate() > 0 ? client.frame_rate() : 30;
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / fps));
    auto tick = std::chrono::steady_clock::now();
    net::Pose pose;
    for (;;) {
      const net::PoseStatus s = client.next_frame(pose);
      if (s == net::PoseStatus::Ended) break;
      if (s == net::PoseStatus::Ok) {
        recorder.add(pose);
        if (duration > 0 && ++played >= std::size_t(duration * fps)) break;
        tick += period;
        std::this_thread::sleep_until(tick);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        tick = std::chrono::steady_clock::now();
      }
    }
  }
  client.stop();
  const net::ClientStats st = client.stats();
  if (!stats_path.empty()) {
    JsonWriter w;
    w.begin_object().key("url").value(options.url);
    w.key("startup_ms").value(st.startup_ms).key("stalls").value(std::uint64_t(st.stalls));
    w.key("stall_ms").value(st.stall_ms).key("switches").value(std::uint64_t(st.switches));
    w.key("reconnects").value(std::uint64_t(st.reconnects));
    w.key("damaged").value(std::uint64_t(st.damaged));
    w.key("bytes").value(std::uint64_t(st.bytes)).key("blocks").value(std::uint64_t(st.blocks));
    w.key("frames").value(std::uint64_t(recorder.frames()));
    w.key("throughput_bytes_per_s").value(st.throughput_bytes_per_s);
    w.key("failed").value(st.failed).key("error").value(st.error);
    w.key("representations").begin_array();
    for (const std::string& r : st.block_representations) w.value(r);
    w.end_array().end_object();
    if (!write_text(stats_path, w.str() + "\n")) {
      std::fprintf(stderr, "hanim play: cannot write %s\n", stats_path.c_str());
      return 1;
    }
  }
  if (st.failed) std::fprintf(stderr, "hanim play: %s\n", st.error.c_str());
  if (recorder.frames() == 0) {
    std::fprintf(stderr, "hanim play: nothing received\n");
    return 1;
  }
  std::printf(
      "%s: %zu frames, %llu blocks, %llu bytes, startup %.0f ms, %llu stalls (%.0f ms), "
      "%llu switches, %llu damaged\n",
      options.url.c_str(), recorder.frames(), static_cast<unsigned long long>(st.blocks),
      static_cast<unsigned long long>(st.bytes), st.startup_ms,
      static_cast<unsigned long long>(st.stalls), st.stall_ms,
      static_cast<unsigned long long>(st.switches), static_cast<unsigned long long>(st.damaged));
  if (out.empty()) return 0;
  BvhSkeleton skeleton;
  if (!skeleton_path.empty()) {
    MotionFile src = load_motion(skeleton_path);
    if (!src.ok) {
      std::fprintf(stderr, "%s: error: cannot load the skeleton\n", skeleton_path.c_str());
      return 1;
    }
    skeleton = src.skeleton;
  } else {
    // The server's skeleton: next to the manifest (or the representation URL).
    const std::string path = options.url.substr(0, options.url.find('?'));
    const net::Manifest m = client.manifest();
    const std::string name = m.skeleton_url.empty() ? "skeleton.bvh" : m.skeleton_url;
    std::string text;
    if (!net::http_get(path.substr(0, path.rfind('/') + 1) + name, text, error)) {
      std::fprintf(stderr, "hanim play: no skeleton (%s); give --skeleton\n", error.c_str());
      return 1;
    }
    BvhReadResult r = read_bvh(text, "skeleton.bvh");
    if (!r.ok) {
      std::fprintf(stderr, "hanim play: the server's skeleton.bvh does not read\n");
      return 1;
    }
    skeleton = r.document.skeleton;
  }
  Clip on;
  if (!stream::clip_on_skeleton(recorder.clip(), skeleton, on, recorder.position_joint(),
                                recorder.translated_joints())) {
    std::fprintf(stderr, "hanim play: the stream's joints do not match the skeleton\n");
    return 1;
  }
  BvhDocument doc;
  std::vector<Diagnostic> ds;
  if (!clip_to_bvh(on, skeleton, doc, ds)) {
    for (const Diagnostic& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
    return 1;
  }
  if (!write_text(out, write_bvh(doc))) {
    std::fprintf(stderr, "hanim play: cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace hanim::cli
