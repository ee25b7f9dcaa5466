// Live latency: from a frame entering the server (LiveStream::push_frame, fed in real time by the
// replay thread) to that pose leaving the client's decoder (StreamClient::next_frame, polled
// every millisecond), over real HTTP on loopback, for each live representation. The first frame
// of a block waits for the whole block to be captured, so its latency is about one block
// duration plus the transfer and decoding; the target is block length + under 100 ms.
// The server, the live stream and the client share one process, so both ends read the same
// steady clock.
//
// usage: hanim_live_latency WALK.bvh [--seconds S] [--reps raw,paper30,paper6]
// Prints one JSON object per representation, then a Markdown table.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/client.hpp"
#include "hanim/net/server.hpp"

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::size_t(q * double(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::printf(
        "usage: hanim_live_latency WALK.bvh [--seconds S] [--reps raw,paper30,paper6]\n"
        "Measures, per live representation, the time from a frame entering the server to the\n"
        "pose leaving the client's decoder (loopback HTTP, one process, one clock).\n");
    return argc < 2 ? 2 : 0;
  }
  double seconds = 10;
  std::string reps_arg = "paper30,paper15,paper6";
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seconds")
      seconds = std::atof(argv[i + 1]);
    else if (a == "--reps")
      reps_arg = argv[i + 1];
  }
  hanim::MotionFile m = hanim::load_motion(argv[1]);
  if (!m.ok) {
    std::fprintf(stderr, "hanim_live_latency: cannot load %s\n", argv[1]);
    return 1;
  }
  const hanim::Clip clip = hanim::resample(m.clip, 30);
  auto live = std::make_shared<hanim::net::LiveStream>("walk", clip, m.skeleton,
                                                       hanim::net::live_representations());
  hanim::net::StreamServer server;
  if (!server.add(live)) return 1;
  std::string error;
  const int port = server.start(error);
  if (port < 0) {
    std::fprintf(stderr, "hanim_live_latency: %s\n", error.c_str());
    return 1;
  }
  live->start_replay(clip);

  std::vector<std::string> reps;
  std::stringstream rs(reps_arg);
  for (std::string r; std::getline(rs, r, ',');) reps.push_back(r);
  std::string table =
      "| representation | block | blocks measured | first frame of a block: median ms | max ms "
      "| after the block's last frame entered: median ms | max ms |\n|---|---|---|---|---|---|---|\n";
  for (const std::string& rep : reps) {
    const int index = live->find(rep);
    if (index < 0) {
      std::fprintf(stderr, "hanim_live_latency: no representation %s\n", rep.c_str());
      return 2;
    }
    hanim::net::ClientOptions o;
    o.url = "http://127.0.0.1:" + std::to_string(port) + "/streams/walk/" + rep;
    hanim::net::StreamClient client(o);
    if (!client.start(error)) {
      std::fprintf(stderr, "hanim_live_latency: %s\n", error.c_str());
      return 1;
    }
    std::vector<double> first_ms;  // per block: entered -> first frame out of the decoder
    std::uint32_t frames_per_block = 0;
    double fps = 30;
    const auto begin = std::chrono::steady_clock::now();
    hanim::net::Pose pose;
    bool skipped_first = false;
    while (std::chrono::steady_clock::now() - begin < std::chrono::duration<double>(seconds)) {
      const hanim::net::PoseStatus s = client.next_frame(pose);
      if (s == hanim::net::PoseStatus::Ended) break;
      if (s != hanim::net::PoseStatus::Ok) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      frames_per_block = pose.def->frames_per_block;
      fps = pose.def->rate.fps();
      if (frames_per_block == 0 || pose.frame % frames_per_block != 0) continue;
      // The block the client joined on was captured before it connected: not a latency.
      if (!skipped_first) {
        skipped_first = true;
        continue;
      }
      const std::int64_t entered = live->entered_ns(index, pose.frame);
      if (entered > 0) first_ms.push_back(double(now_ns() - entered) / 1e6);
    }
    client.stop();
    const double block_ms = 1000.0 * frames_per_block / fps;
    // A block is complete when its last frame enters, (F - 1) / fps after its first: what is
    // left is the server's encoding, HTTP, the client's receiving and decoding.
    std::vector<double> over;
    for (double v : first_ms) over.push_back(v - 1000.0 * (frames_per_block - 1) / fps);
    std::printf(
        "{\"representation\":\"%s\",\"frames_per_block\":%u,\"block_ms\":%.1f,\"blocks\":%zu,"
        "\"latency_ms\":{\"median\":%.1f,\"max\":%.1f},\"after_last_frame_ms\":{\"median\":%.1f,"
        "\"max\":%.1f}}\n",
        rep.c_str(), frames_per_block, block_ms, first_ms.size(), quantile(first_ms, 0.5),
        quantile(first_ms, 1), quantile(over, 0.5), quantile(over, 1));
    char row[256];
    std::snprintf(row, sizeof row,
                  "| %s | %u frames (%.0f ms) | %zu | %.1f | %.1f | %.1f | %.1f |\n", rep.c_str(),
                  frames_per_block, block_ms, first_ms.size(), quantile(first_ms, 0.5),
                  quantile(first_ms, 1), quantile(over, 0.5), quantile(over, 1));
    table += row;
  }
  live->stop();
  server.stop();
  std::fputs(table.c_str(), stdout);
  return 0;
}
