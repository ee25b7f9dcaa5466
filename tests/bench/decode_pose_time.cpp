// hanim_decode_pose_time: decoding cost per pose of real stream files, the same source built
// natively (tests/bench) and by emscripten (viewer/web, run under node), so that
// scripts/bench_web.sh can put wasm beside native in one run (issue 16: <= 2x native).
//
//   hanim_decode_pose_time [--rounds R] [--min-ms M] [--quat] FILE.hms...
//
// For each file: the whole stream is pushed into one codec::Decoder and every block decoded,
// again and again until at least M ms have passed (a round); R rounds; prints one JSON line per
// file with the median and the spread of ns per decoded pose and a hash of the decoded floats
// (the same from two builds that decode the same floats). --quat asks for quaternion output
// (the decode target's figure; also a fixed amount of work for callgrind counts). Timing is
// std::chrono::steady_clock (performance.now() under node), not Google Benchmark, which Debian
// builds for the host only.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hanim/codec/decoder.hpp"

namespace {

namespace codec = hanim::codec;
using Clock = std::chrono::steady_clock;

// One pass: every block of `stream`; returns the poses decoded (0 if it is not a clean stream).
// With `hash`, also a hash of every decoded float's bits (FNV-1a over 32-bit words) (the same
// floats from two builds of the decoder give the same hash).
std::size_t decode_all(codec::Decoder& decoder, const std::vector<std::uint8_t>& stream,
                       std::uint64_t* hash = nullptr) {
  decoder.reset();
  decoder.push(stream);
  std::size_t poses = 0;
  for (codec::DecodeEvent e; (e = decoder.next()) != codec::DecodeEvent::NeedInput;) {
    if (e == codec::DecodeEvent::Block) {
      poses += decoder.block().frame_count;
      if (hash)
        for (const float v : decoder.block().values) {
          std::uint32_t b;
          std::memcpy(&b, &v, sizeof b);
          *hash = (*hash ^ b) * 1099511628211u;
        }
    }
    if (e == codec::DecodeEvent::Error) return 0;
  }
  return poses;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 7;
  double min_ms = 200;
  bool quat = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::puts(
          "usage: hanim_decode_pose_time [--rounds R] [--min-ms M] [--quat] FILE.hms...\n"
          "Decodes each stream file whole, repeatedly, and prints one JSON line per file:\n"
          "median, min and max ns per decoded pose over R rounds (default 7) of at least M ms\n"
          "(default 200). --quat: quaternion output (default axis/angle).");
      return 0;
    }
    if (a == "--rounds" && i + 1 < argc) {
      rounds = std::atoi(argv[++i]);
      continue;
    }
    if (a == "--quat") {
      quat = true;
      continue;
    }
    if (a == "--min-ms" && i + 1 < argc) {
      min_ms = std::atof(argv[++i]);
      continue;
    }
    files.push_back(a);
  }
  if (files.empty() || rounds < 1 || min_ms <= 0) {
    std::fputs("hanim_decode_pose_time: give at least one FILE.hms (--help)\n", stderr);
    return 2;
  }
  int rc = 0;
  for (const std::string& path : files) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> stream{std::istreambuf_iterator<char>(in), {}};
    codec::Decoder decoder;
    if (quat) decoder.set_rotation_output(codec::RotationOutput::Quaternion);
    std::uint64_t hash = 14695981039346656037u;
    const std::size_t per_pass = stream.empty() ? 0 : decode_all(decoder, stream, &hash);
    if (per_pass == 0) {
      std::fprintf(stderr, "hanim_decode_pose_time: %s: not a readable, undamaged stream\n",
                   path.c_str());
      rc = 1;
      continue;
    }
    std::vector<double> ns_per_pose;
    for (int r = 0; r < rounds; ++r) {
      std::size_t poses = 0;
      const auto start = Clock::now();
      double elapsed_ms = 0;
      do {
        poses += decode_all(decoder, stream);
        elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      } while (elapsed_ms < min_ms);
      ns_per_pose.push_back(elapsed_ms * 1e6 / double(poses));
    }
    std::sort(ns_per_pose.begin(), ns_per_pose.end());
    std::printf(
        "{\"file\": \"%s\", \"bytes\": %zu, \"poses\": %zu, \"rounds\": %d, "
        "\"ns_per_pose_median\": %.1f, \"ns_per_pose_min\": %.1f, \"ns_per_pose_max\": %.1f, "
        "\"floats_hash\": \"%016llx\"}\n",
        path.c_str(), stream.size(), per_pass, rounds, ns_per_pose[ns_per_pose.size() / 2],
        ns_per_pose.front(), ns_per_pose.back(), static_cast<unsigned long long>(hash));
  }
  return rc;
}
