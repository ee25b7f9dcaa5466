// `hanim play`: receive a stream over HTTP, play it in real time, record it and its statistics.
#include <algorithm>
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
#include "options.hpp"

namespace hanim::cli {

namespace {

// A client error code as its stable name, or null for none.
Json code_json(net::ClientErrorCode code) {
  return code == net::ClientErrorCode::None ? Json(nullptr)
                                            : Json(std::string(net::code_name(code)));
}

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
  CLI::App app{"", "hanim play"};
  setup_app(app,
            "usage: hanim play URL [--out OUT.bvh [--skeleton SOURCE]] [--stats STATS.json]\n"
            "                  [--max-recv-bps N] [--duration S] [--representation ID]",
            "Plays a stream from an HTTP server in real time: URL is a manifest "
            "(.../manifest.json: the\n"
            "representation is chosen, and changed, by measured throughput and decode cost) or "
            "one\n"
            "representation. Playback starts with the first decoded block; a late block holds "
            "the last\n"
            "pose (a stall); a lost connection is retried from the last timestamp.",
            "exit status: 0 played, 1 nothing received, the stream failed or had damaged\n"
            "packets, --duration's time bound was reached, or an output failed (what was\n"
            "received is still written), 2 bad usage");
  app.add_option("URL", options.url, "a manifest or one representation (http:// only)")
      ->type_name("")
      ->required();
  app.add_option("--out", out,
                 "write the frames played as BVH. A stream has no bone lengths: the\n"
                 "skeleton is --skeleton SOURCE (a BVH or world, as for 'hanim\n"
                 "decode'), else the server's skeleton.bvh (listed in the manifest)")
      ->type_name("OUT.bvh");
  app.add_option("--skeleton", skeleton_path, "the skeleton for --out")->type_name("SOURCE");
  app.add_option("--stats", stats_path,
                 "write JSON: url, startup_ms (start to first decoded block), stalls,\n"
                 "stall_ms, switches, reconnects, damaged, damage (the last damaged\n"
                 "packet), bytes (bodies and headers),\n"
                 "blocks, frames, characters (a scene's: how many one frame moved),\n"
                 "restarts and missed_blocks (a live origin restarted),\n"
                 "throughput_bytes_per_s, failed, error, error_code\n"
                 "and error_cause (docs/ERRORS.md's client codes, null when none),\n"
                 "representations (one per block received, in order)")
      ->type_name("STATS.json");
  app.add_option("--max-recv-bps", options.max_recv_bits_per_s,
                 "throttle the receiver to N bits per second (28800: a modem)")
      ->type_name("N")
      ->check(positive_number(1e12));
  app.add_option("--duration", duration,
                 "stop after S seconds of motion played, or at the latest after\n"
                 "S + 5 + S/10 seconds of wall-clock time (startup, stalls and\n"
                 "reconnects included), whatever the server does")
      ->type_name("S")
      ->check(positive_number(1e12));
  app.add_option("--representation", options.representation,
                 "with a manifest: play this representation only")
      ->type_name("ID");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  net::StreamClient client(options);
  std::string error;
  if (!client.start(error)) {
    std::fprintf(stderr, "hanim play: %s\n", error.c_str());
    return 1;
  }
  stream::PoseRecorder recorder({options.max_stream_s, options.max_stream_bytes});
  std::size_t played = 0;
  std::size_t characters = 1;  // the most characters one frame moved (a scene's count)
  // --duration bounds the wall-clock time too: a server that trickles, stalls or never answers
  // cannot hold the run past it.
  using Clock = std::chrono::steady_clock;
  const Clock::time_point begin = Clock::now();
  const Clock::time_point deadline =
      begin + std::chrono::duration_cast<Clock::duration>(
                  std::chrono::duration<double>(duration + 5 + duration / 10));
  const auto out_of_time = [&] { return duration > 0 && Clock::now() >= deadline; };
  bool timed_out = false, recorder_full = false;
  // The first block, the client giving up (its reconnect bound), 30 s, or the deadline.
  bool started = false;
  while (!(started = client.wait_started(50))) {
    if (client.stats().ended || Clock::now() - begin > std::chrono::seconds(30)) break;
    if ((timed_out = out_of_time())) break;
  }
  if (started) {
    // Playback clock: one frame per frame period; a stall does not advance it.
    const double fps = client.frame_rate() > 0 ? client.frame_rate() : 30;
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / fps));
    auto tick = Clock::now();
    net::Pose pose;
    for (;;) {
      if ((timed_out = out_of_time())) break;
      const net::PoseStatus s = client.next_frame(pose);
      if (s == net::PoseStatus::Ended) break;
      if (s == net::PoseStatus::Ok) {
        characters = std::max(characters, pose.characters.size());
        const stream::RecordStatus r = recorder.add(pose);
        if (r == stream::RecordStatus::LimitReached || r == stream::RecordStatus::OutOfMemory) {
          recorder_full = true;
          break;
        }
        if (duration > 0 && ++played >= std::size_t(duration * fps)) break;
        tick += period;
        std::this_thread::sleep_until(std::min(tick, duration > 0 ? deadline : tick));
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        tick = Clock::now();
      }
    }
  }
  const net::ClientStats st = client.stats();
  if (!stats_path.empty()) {
    const Json j = {{"url", options.url},
                    {"startup_ms", st.startup_ms},
                    {"stalls", st.stalls},
                    {"stall_ms", st.stall_ms},
                    {"switches", st.switches},
                    {"reconnects", st.reconnects},
                    {"damaged", st.damaged},
                    {"bytes", st.bytes},
                    {"blocks", st.blocks},
                    {"restarts", st.restarts},
                    {"missed_blocks", st.missed_blocks},
                    {"frames", recorder.frames()},
                    {"characters", characters},
                    {"throughput_bytes_per_s", st.throughput_bytes_per_s},
                    {"failed", st.failed},
                    {"error", st.error},
                    {"error_code", code_json(st.error_code)},
                    {"error_cause", code_json(st.cause)},
                    {"damage", st.damage},
                    {"representations", st.block_representations}};
    if (!write_text(stats_path, json_text(j) + "\n")) {
      std::fprintf(stderr, "hanim play: cannot write %s\n", stats_path.c_str());
      return 1;
    }
  }
  int status = 0;
  if (st.failed) std::fprintf(stderr, "hanim play: %s\n", st.error.c_str());
  if (st.damaged > 0)
    std::fprintf(stderr, "hanim play: %llu damaged packet(s) dropped; the last: %s\n",
                 static_cast<unsigned long long>(st.damaged), st.damage.c_str());
  if (recorder_full)
    std::fprintf(stderr,
                 "hanim play: the recording reached its limit (%zu frames: %g s of motion or %zu "
                 "bytes); stopped\n",
                 recorder.max_frames(), recorder.limits().max_seconds, recorder.limits().max_bytes);
  if (timed_out)
    std::fprintf(stderr,
                 "hanim play: --duration %g: stopped after %.1f s of wall-clock time (the bound: "
                 "%g + 5 + %g s) with %.1f s of motion played\n",
                 duration, std::chrono::duration<double>(Clock::now() - begin).count(), duration,
                 duration / 10,
                 recorder.clip().frame_rate > 0
                     ? double(recorder.frames()) / recorder.clip().frame_rate
                     : 0.0);
  if (st.failed || st.damaged > 0 || recorder_full || timed_out) status = 1;
  if (recorder.frames() == 0) {
    std::fprintf(stderr, "hanim play: nothing received\n");
    return 1;
  }
  std::printf(
      "%s: %zu frames, %llu blocks, %llu bytes, startup %.0f ms, %llu stalls (%.0f ms), "
      "%llu switches, %llu damaged, %zu character(s)\n",
      options.url.c_str(), recorder.frames(), static_cast<unsigned long long>(st.blocks),
      static_cast<unsigned long long>(st.bytes), st.startup_ms,
      static_cast<unsigned long long>(st.stalls), st.stall_ms,
      static_cast<unsigned long long>(st.switches), static_cast<unsigned long long>(st.damaged),
      characters);
  if (out.empty()) return status;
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
  return status;
}

}  // namespace hanim::cli
