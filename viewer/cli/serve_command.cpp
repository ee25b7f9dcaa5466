// `hanim serve`: stored and live motion streams over HTTP (hanim::net::StreamServer).
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "hanim/hanim/motion_file.hpp"
#include "hanim/net/server.hpp"
#include "options.hpp"
#include "progress.hpp"
#include "scene_world.hpp"

namespace hanim::cli {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}
}  // namespace

int serve_command(int argc, char** argv) {
  net::ServerOptions options;
  options.port = 8080;
  // The checkout this binary was built from: the web player's build and the sample worlds.
  options.web_root = HANIM_SOURCE_DIR "/build-web";
  options.world_root = HANIM_SOURCE_DIR "/samples";
  bool live = false, quiet = false, scene = false;
  double duration = 0;
  std::size_t max_clients = options.max_connections;
  std::size_t max_per_address = options.max_per_address;
  std::string stdin_name, skeleton_path, scene_world;
  std::vector<std::string> inputs;
  CLI::App app{"", "hanim serve"};
  setup_app(app,
            "usage: hanim serve [--bind ADDR] [--port N] [--live | --scene [--world FILE.wrl]]\n"
            "                   [--max-connections N] [--max-per-address N] [--duration S] "
            "[--quiet]\n"
            "                   [--web-root DIR] [--world-root DIR]\n"
            "                   [--stdin NAME --skeleton SKEL.bvh] INPUT...",
            "Serves motion streams over HTTP/1.1. Each INPUT (a BVH or VRML motion, a .hms stream, "
            "or a\n"
            "folder written by 'hanim pack') is a stream named after its file stem. Motion files "
            "are\n"
            "encoded on load as raw, paper30, paper15, keyed-10mm (error-bounded) and keyed-600 "
            "(600\n"
            "B/s). Endpoints: GET /streams, /streams/NAME/manifest.json, "
            "/streams/NAME/skeleton.bvh,\n"
            "/streams/NAME/REP[?t=SECONDS&lead=SECONDS] (a chunked response paced to real time).\n"
            "Files: the web player at / and /player/ (from --web-root), worlds at /worlds/PATH\n"
            "(from --world-root); only regular files inside the folder, of the types served\n"
            "(.html .js .wasm .json .css .png .jpg .gif .svg .wrl .wrz .gz .bvh .hms .data .ttf),\n"
            "FILE.gz instead of FILE with Content-Encoding: gzip when the client accepts it.",
            "Prints 'serving http://ADDR:PORT/streams' once listening, then 'player at\n"
            "http://ADDR:PORT/' (or, on standard error, that the player is not built); runs until\n"
            "SIGINT or SIGTERM.\n"
            "exit status: 0 stopped by a signal, 1 an input did not load or the port is taken, 2 "
            "bad usage");
  app.add_option("INPUT", inputs, "motion files, .hms streams or packed folders")->type_name("");
  app.add_option("--bind", options.bind, "address to listen on (default 127.0.0.1)")
      ->type_name("ADDR");
  app.add_option("--port", options.port, "port (default 8080; 0 picks a free one)")
      ->type_name("N")
      ->check(CLI::Range(0, 65535));
  app.add_flag("--live", live,
               "replay motion inputs in real time, looping, as live captures\n"
               "(representations raw, paper30, paper15, paper6)");
  auto* scene_opt =
      app.add_flag("--scene", scene,
                   "the motion INPUTs are one scene: one stream of several characters (format\n"
                   "version 5), INPUT i as character i, named after the first ('NAME-scene'),\n"
                   "as 'hanim pack INPUT... -o DIR' writes it");
  auto* stdin_opt =
      app.add_option("--stdin", stdin_name,
                     "also a live stream NAME fed from standard input: one frame per\n"
                     "line, whitespace-separated floats: root position x y z, then axis\n"
                     "x y z and angle (radians) per joint of --skeleton in file order;\n"
                     "frames are encoded as they arrive (at the skeleton file's frame rate)")
          ->type_name("NAME")
          ->check(CLI::Validator(
              [](std::string& s) {
                return net::safe_name(s) ? std::string()
                                         : "'" + s + "' is not 1..64 bytes of [A-Za-z0-9_.-]";
              },
              "NAME"));
  auto* skeleton_opt =
      app.add_option("--skeleton", skeleton_path, "the BVH whose joints --stdin frames follow")
          ->type_name("SKEL.bvh");
  stdin_opt->needs(skeleton_opt);
  app.add_option("--max-connections,--max-clients", max_clients,
                 "connections open at once (default 10000, and below the descriptor\n"
                 "limit); over it the longest-idle is closed, or the newcomer gets 503")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1000000}));
  app.add_option("--max-per-address", max_per_address,
                 "connections open at once from one client address (default 64;\n"
                 "more get 503)")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  app.add_option("--max-block-waiters", options.max_block_waiters,
                 "block requests ahead of the live edge waiting at once (default 4096;\n"
                 "more get 503 with Retry-After)")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  app.add_option("--read-timeout", options.read_timeout_s,
                 "seconds a request head may take from its first byte (default 5)")
      ->type_name("S")
      ->check(CLI::Range(1, 3600));
  app.add_option("--idle-timeout", options.idle_timeout_s,
                 "seconds a connection may wait between requests (default 5)")
      ->type_name("S")
      ->check(CLI::Range(1, 3600));
  app.add_option("--max-head-bytes", options.max_head_bytes,
                 "bytes of a request line and headers (default 8192; more get 431)")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{256}, std::size_t{1} << 20));
  app.add_option("--max-headers", options.max_headers,
                 "header fields of a request (default 64; more get 431)")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000}));
  app.add_option("--max-body-bytes", options.max_body_bytes,
                 "bytes of a request body (default 4096; more get 413)")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 20));
  app.add_option("--web-root", options.web_root,
                 "the web player's files, served at / and /player/ (default: build-web/\n"
                 "of the checkout hanim was built from; scripts/web.sh writes it)")
      ->type_name("DIR");
  app.add_option("--world-root", options.world_root,
                 "worlds served at /worlds/PATH (default: samples/ of that checkout)")
      ->type_name("DIR");
  app.add_option("--duration", duration, "cut stored motion to S seconds")
      ->type_name("S")
      ->check(number_in(0, 1e6, false));
  app.add_flag("--quiet", quiet,
               "no progress line (otherwise shown on a terminal when encoding a motion file\n"
               "takes over a second: representation, blocks done, seconds of motion, time left)");
  auto* scene_world_opt =
      app.add_option("--world", scene_world,
                     "with --scene: the world the scene is shown on, checked against it before\n"
                     "serving (the humanoid each character drives must fit its joints: see\n"
                     "'hanim pack --world')")
          ->type_name("FILE.wrl");
  scene_world_opt->needs(scene_opt);
  scene_opt->excludes("--live");
  if (int status = parse_args(app, argc, argv); status >= 0) return status;
  if (inputs.empty() && stdin_name.empty())
    return usage_error(app, "an INPUT or --stdin NAME is needed");
  options.max_connections = std::max<std::size_t>(1, max_clients);
  options.max_per_address = max_per_address;
  // Each connection is a descriptor: the soft limit (often 1024) is raised to the hard one, so
  // that the connection cap, not the descriptor limit, is what refuses.
  if (rlimit lim{}; getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur < lim.rlim_max) {
    lim.rlim_cur = lim.rlim_max;
    setrlimit(RLIMIT_NOFILE, &lim);
  }
  net::StreamServer server(options);
  std::vector<std::shared_ptr<net::LiveStream>> lives;
  if (scene) {
    net::StoredStream s;
    std::string error;
    ProgressLine line(quiet);
    const bool loaded =
        net::load_stored_scene(inputs, net::default_representations(), duration, 0, s, error,
                               [&](const net::StoreProgress& p) { line.update(p, "scene: "); });
    line.finish();
    if (!loaded) {
      std::fprintf(stderr, "hanim serve: error: %s\n", error.c_str());
      return 1;
    }
    if (!scene_world.empty() && !check_scene_world(scene_world, s, inputs.size())) return 1;
    std::fprintf(stderr, "scene of %zu: stream '%s', %zu representations, %.1f s\n", inputs.size(),
                 s.name.c_str(), s.reps.size(), s.duration_s);
    const std::string name = s.name;
    if (!server.add(std::move(s))) {
      std::fprintf(stderr, "hanim serve: stream name '%s' is taken\n", name.c_str());
      return 1;
    }
    inputs.clear();
  }
  for (const std::string& in : inputs) {
    const std::string name = net::stream_name_from_path(in);
    if (live) {
      MotionFile m = load_motion(in);
      if (!m.ok) {
        std::fprintf(stderr, "%s: error: cannot load motion\n", in.c_str());
        return 1;
      }
      Clip clip = resample(m.clip, 30);
      auto s =
          std::make_shared<net::LiveStream>(name, clip, m.skeleton, net::live_representations());
      if (!server.add(s)) {
        std::fprintf(stderr, "hanim serve: stream name '%s' is taken or unusable\n", name.c_str());
        return 1;
      }
      s->start_replay(clip);
      lives.push_back(s);
      std::fprintf(stderr, "%s: live stream '%s'\n", in.c_str(), name.c_str());
      continue;
    }
    net::StoredStream s;
    std::string error;
    ProgressLine line(quiet);  // draws nothing when quiet or off a terminal
    const bool loaded =
        net::load_stored_stream(in, net::default_representations(), duration, s, error,
                                [&](const net::StoreProgress& p) { line.update(p, in + ": "); });
    line.finish();
    if (!loaded) {
      std::fprintf(stderr, "%s: error: %s\n", in.c_str(), error.c_str());
      return 1;
    }
    std::fprintf(stderr, "%s: stream '%s', %zu representations, %.1f s\n", in.c_str(),
                 s.name.c_str(), s.reps.size(), s.duration_s);
    if (!server.add(std::move(s))) {
      std::fprintf(stderr, "hanim serve: stream name '%s' is taken\n", name.c_str());
      return 1;
    }
  }
  std::shared_ptr<net::LiveStream> pushed;
  if (!stdin_name.empty()) {
    MotionFile m = load_motion(skeleton_path);
    if (!m.ok) {
      std::fprintf(stderr, "%s: error: cannot load the skeleton\n", skeleton_path.c_str());
      return 1;
    }
    pushed = std::make_shared<net::LiveStream>(stdin_name, m.clip, m.skeleton,
                                               net::live_representations());
    if (!server.add(pushed)) {
      std::fprintf(stderr, "hanim serve: stream name '%s' is taken\n", stdin_name.c_str());
      return 1;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::string error;
  const int port = server.start(error);
  if (port < 0) {
    std::fprintf(stderr, "hanim serve: %s\n", error.c_str());
    return 1;
  }
  std::printf("serving http://%s:%d/streams\n", options.bind.c_str(), port);
  // Looked at again on every request: a player built while serving is served at once.
  if (struct stat st{}; ::stat(options.web_root.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    std::printf("player at http://%s:%d/\n", options.bind.c_str(), port);
  else
    std::fprintf(stderr,
                 "hanim serve: the web player is not built (no %s): run scripts/web.sh; / "
                 "answers 404 until then\n",
                 options.web_root.c_str());
  std::fflush(stdout);
  if (pushed) {
    // The reader thread is detached: a blocking read of stdin cannot be interrupted portably,
    // and the process ends on the signal anyway.
    std::thread([pushed] {
      std::string line;
      std::vector<float> v;
      std::size_t bad = 0;
      while (std::getline(std::cin, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream in(line);
        v.clear();
        for (float x; in >> x;) v.push_back(x);
        if (!pushed->push_frame(v) && ++bad <= 5)
          std::fprintf(stderr, "hanim serve: stdin: frame skipped (%zu values, need %zu)\n",
                       v.size(), pushed->values_per_frame());
      }
      pushed->finish();
    }).detach();
  }
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  const net::ServerStats st = server.stats();
  std::fprintf(stderr, "hanim serve: %llu requests, %llu streams, %llu refused, %llu bytes sent\n",
               static_cast<unsigned long long>(st.requests),
               static_cast<unsigned long long>(st.streams_started),
               static_cast<unsigned long long>(st.rejected),
               static_cast<unsigned long long>(st.bytes_sent));
  return 0;
}

}  // namespace hanim::cli
