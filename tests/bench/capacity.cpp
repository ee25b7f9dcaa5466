// How many concurrent streaming clients one `hanim serve` process keeps on time: N connections
// to one live representation (the walk replayed as a capture), all read by one epoll loop here
// (so the measuring side stays light), each with its own stream decoder. A client is on time
// when every block after its first is decoded no later than its presentation time plus a
// slack (the client's jitter buffer), taking the first block's arrival as the clock origin.
//
// Two ways to read (--mode):
//   long    one long live response per client (/streams/walk/REP), as before;
//   blocks  block URLs (docs/FORMAT.md section 14): each client reads the live manifest, the
//           definition, then /blocks/SEQ from the live edge on, one request after the other on
//           one keep-alive connection (a block not produced yet is a waiting request).
// and where (--via):
//   origin  `hanim serve` directly;
//   nginx   an nginx (Debian's nginx-light) started with --nginx-conf (deploy/nginx/
//           hanim-cache.conf) on loopback in front of it, as tests/net/live_nginx_test.sh starts
//           it; its log of upstream requests gives the origin's requests per block.
//
// Reports the share on time, the p99 lateness of a block behind the live edge (a block's
// arrival at a client after its first arrival at any client: the edge as the audience sees
// it), the server's (and nginx's) CPU and memory per client, and this process's own CPU.
//
// usage: hanim_capacity --hanim PATH --walk WALK.bvh [--clients N] [--seconds S]
//                       [--rep paper30] [--slack-ms 500] [--mode long|blocks]
//                       [--via origin|nginx] [--nginx-conf FILE] [--nginx-workers 1]
// Environment, for a diagnosis of nginx: HANIM_CAPACITY_KEEP=1 keeps nginx's folder (its logs:
// upstream.log has each upstream request's URI with its query, Range, connection and worker),
// HANIM_CAPACITY_NGINX=PATH runs another nginx binary (an instrumented build),
// HANIM_CAPACITY_NGINX_DEBUG=1 sets its error log to debug (slow: it changes the timing).
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hanim/codec/decoder.hpp"
#include "hanim/stream/manifest.hpp"
#include "process_probe.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using hanim::test::cpu_seconds;
using hanim::test::rss_kib;

enum class Phase { Manifest, Definition, Block };

// One connection. Long mode: the response headers, then the chunked body into a decoder.
// Blocks mode: one response after another (Content-Length or chunked), each handled whole.
struct Conn {
  int fd = -1;
  std::string pending;  // bytes not yet parsed
  bool headers_done = false, failed = false;
  std::size_t chunk_left = 0;  // data bytes left in the current chunk
  int crlf_left = 0;           // CRLF after a chunk's data
  hanim::codec::Decoder decoder;
  bool started = false;
  Clock::time_point origin;
  std::uint64_t first_frame = 0;
  double fps = 30;
  std::uint32_t frames_per_block = 30;
  std::uint64_t blocks = 0, late = 0;
  std::uint64_t blocks_in_window = 0;  // after the ramp
  double worst_ms = -1e9;              // most behind its presentation time (negative: ahead)
  // Blocks mode.
  Phase phase = Phase::Manifest;
  int status = 0;
  bool chunked = false, body_done = false;
  std::size_t content_left = 0;
  std::string body;
  std::string block_url;  // the manifest's, {seq} in it
  std::uint64_t seq = 0;
  int retries = 0;
  std::string error;
};

struct Run {
  double slack_s = 0.5;
  bool in_window = false;
  // Per block (first frame): its first arrival at any client, and every arrival (seconds since
  // the run's start; 0: none yet): the lateness behind the edge.
  std::map<std::uint64_t, std::pair<double, std::vector<double>>> arrivals;
  Clock::time_point t0 = Clock::now();
};

void on_block(Run& run, Conn& c, std::uint64_t frame) {
  const auto now = Clock::now();
  const double t = std::chrono::duration<double>(now - run.t0).count();
  auto& [first, all] = run.arrivals[frame];
  if (first == 0 || t < first) first = t;
  // A client's first block is its start, not lateness; the ramp's arrivals are left out too.
  if (c.started && run.in_window) all.push_back(t);
  if (run.in_window) ++c.blocks_in_window;
  if (!c.started) {
    c.started = true;
    c.origin = now;
    c.first_frame = frame;
    return;
  }
  ++c.blocks;
  const double due = double(frame - c.first_frame) / c.fps;
  const double behind = std::chrono::duration<double>(now - c.origin).count() - due;
  c.worst_ms = std::max(c.worst_ms, behind * 1000);
  if (behind > run.slack_s) ++c.late;
}

void decode(Run& run, Conn& c, const std::string& bytes) {
  c.decoder.push({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
  for (hanim::codec::DecodeEvent e;
       (e = c.decoder.next()) != hanim::codec::DecodeEvent::NeedInput;) {
    if (e == hanim::codec::DecodeEvent::Definition) {
      c.fps = c.decoder.definition()->rate.fps();
      c.frames_per_block = c.decoder.definition()->frames_per_block;
    }
    if (e == hanim::codec::DecodeEvent::Block) on_block(run, c, c.decoder.block().first_frame);
  }
}

// Long mode: the response head, then chunks of one endless body.
void feed_long(Run& run, Conn& c, const char* data, std::size_t n) {
  c.pending.append(data, n);
  std::size_t at = 0;
  std::string body;
  if (!c.headers_done) {
    const std::size_t end = c.pending.find("\r\n\r\n");
    if (end == std::string::npos) return;
    if (c.pending.compare(0, 12, "HTTP/1.1 200") != 0) c.failed = true;
    c.headers_done = true;
    at = end + 4;
  }
  while (at < c.pending.size()) {
    if (c.crlf_left > 0) {
      const std::size_t k = std::min<std::size_t>(std::size_t(c.crlf_left), c.pending.size() - at);
      at += k;
      c.crlf_left -= int(k);
      continue;
    }
    if (c.chunk_left > 0) {
      const std::size_t k = std::min(c.chunk_left, c.pending.size() - at);
      body.append(c.pending, at, k);
      at += k;
      c.chunk_left -= k;
      if (c.chunk_left == 0) c.crlf_left = 2;
      continue;
    }
    const std::size_t eol = c.pending.find("\r\n", at);
    if (eol == std::string::npos) break;
    c.chunk_left = std::strtoul(c.pending.c_str() + at, nullptr, 16);
    at = eol + 2;
    if (c.chunk_left == 0) c.failed = true;  // the live stream ended: not expected here
  }
  c.pending.erase(0, at);
  if (!body.empty()) decode(run, c, body);
}

// Blocks mode: parses one response (head, then a Content-Length or chunked body) from
// c.pending; true when c.body holds a whole one (c.status set).
bool parse_response(Conn& c) {
  if (!c.headers_done) {
    const std::size_t end = c.pending.find("\r\n\r\n");
    if (end == std::string::npos) return false;
    const std::string head = c.pending.substr(0, end + 2);
    c.status = c.pending.compare(0, 9, "HTTP/1.1 ") == 0 ? std::atoi(c.pending.c_str() + 9) : 0;
    std::string lower = head;
    for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    c.chunked = lower.find("\r\ntransfer-encoding: chunked") != std::string::npos;
    c.content_left = 0;
    if (const std::size_t k = lower.find("\r\ncontent-length:"); k != std::string::npos)
      c.content_left = std::strtoul(lower.c_str() + k + 17, nullptr, 10);
    c.headers_done = true;
    c.body.clear();
    c.chunk_left = 0;
    c.crlf_left = 0;
    c.pending.erase(0, end + 4);
  }
  if (!c.chunked) {
    const std::size_t k = std::min(c.content_left, c.pending.size());
    c.body.append(c.pending, 0, k);
    c.pending.erase(0, k);
    c.content_left -= k;
    if (c.content_left > 0) return false;
    c.headers_done = false;
    return true;
  }
  std::size_t at = 0;
  while (at < c.pending.size()) {
    if (c.crlf_left > 0) {
      const std::size_t k = std::min<std::size_t>(std::size_t(c.crlf_left), c.pending.size() - at);
      at += k;
      c.crlf_left -= int(k);
      if (c.crlf_left == 0 && c.body_done) {
        c.pending.erase(0, at);
        c.headers_done = c.body_done = false;
        return true;
      }
      continue;
    }
    if (c.chunk_left > 0) {
      const std::size_t k = std::min(c.chunk_left, c.pending.size() - at);
      c.body.append(c.pending, at, k);
      at += k;
      c.chunk_left -= k;
      if (c.chunk_left == 0) c.crlf_left = 2;
      continue;
    }
    const std::size_t eol = c.pending.find("\r\n", at);
    if (eol == std::string::npos) break;
    c.chunk_left = std::strtoul(c.pending.c_str() + at, nullptr, 16);
    at = eol + 2;
    if (c.chunk_left == 0) c.body_done = true, c.crlf_left = 2;  // no trailers from these servers
  }
  c.pending.erase(0, at);
  return false;
}

bool send_get(Conn& c, const std::string& path) {
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  return send(c.fd, req.data(), req.size(), MSG_NOSIGNAL) == ssize_t(req.size());
}

std::string block_path(const Conn& c, const std::string& base) {
  std::string t = c.block_url;
  t.replace(t.find("{seq}"), 5, std::to_string(c.seq));
  return base + t;
}

// Blocks mode: the next step after a whole response.
void on_response(Run& run, Conn& c, const std::string& base, const std::string& rep) {
  if (c.phase == Phase::Manifest) {
    const auto m = hanim::stream::parse_manifest(c.body);
    const hanim::stream::Representation* r = nullptr;
    if (m)
      for (const auto& x : m->representations)
        if (x.id == rep) r = &x;
    if (c.status != 200 || !r || r->block_url.empty()) {
      c.failed = true;
      c.error = "manifest: HTTP " + std::to_string(c.status);
      return;
    }
    if (r->live_edge < 0 && ++c.retries < 50) {  // no block yet (a manifest cached before one)
      send_get(c, base + "manifest.json");
      return;
    }
    c.block_url = r->block_url;
    c.seq = std::uint64_t(std::max<std::int64_t>(0, r->live_edge));
    c.phase = Phase::Definition;
    send_get(c, base + r->definition_url);
    return;
  }
  if (c.phase == Phase::Definition) {
    if (c.status != 200) {
      c.failed = true;
      c.error = "definition: HTTP " + std::to_string(c.status);
      return;
    }
    decode(run, c, c.body);
    c.phase = Phase::Block;
    send_get(c, block_path(c, base));
    return;
  }
  if (c.status == 503 && ++c.retries < 20) {  // not produced within the wait: ask again
    send_get(c, block_path(c, base));
    return;
  }
  if (c.status != 200) {
    c.failed = true;
    c.error = "block " + std::to_string(c.seq) + ": HTTP " + std::to_string(c.status);
    return;
  }
  decode(run, c, c.body);
  ++c.seq;
  send_get(c, block_path(c, base));
}

// The pids of `pid`'s children (nginx's workers).
std::vector<pid_t> children(pid_t pid) {
  std::vector<pid_t> out;
  std::ifstream in("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  for (pid_t p; in >> p;) out.push_back(p);
  return out;
}

// Seconds the threads of `pid` have waited on a run queue for a CPU so far (schedstat's second
// field, summed over its tasks): how much a busy machine delays the process beyond its own CPU.
double run_wait_seconds(pid_t pid) {
  double total = 0;
  std::error_code ec;
  for (const auto& t :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream in(t.path() / "schedstat");
    unsigned long long run = 0, wait = 0;
    if (in >> run >> wait) total += double(wait) / 1e9;
  }
  return total;
}

double self_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  int port = -1;
  if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      getsockname(s, reinterpret_cast<sockaddr*>(&a), &n) == 0)
    port = ntohs(a.sin_port);
  close(s);
  return port;
}

bool wait_http(int port, int tries) {
  for (int i = 0; i < tries; ++i) {
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    close(s);
    if (ok) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// nginx in front of the origin: the deployed file with its origin, listen port and cache folder
// rewritten (as live_nginx_test.sh does), inside an http {} that logs upstream requests only.
struct Nginx {
  pid_t pid = -1;
  int port = -1;
  std::string dir;
};

Nginx start_nginx(const std::string& conf, int origin_port, int clients, int workers) {
  Nginx n;
  char tmpl[] = "/tmp/hanim-capacity-XXXXXX";
  if (!mkdtemp(tmpl)) return n;
  n.dir = tmpl;
  // nginx's workers may run as another user (nobody, when this runs as root): they must enter it.
  std::filesystem::permissions(n.dir, std::filesystem::perms(0755));
  std::ifstream in(conf);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t k = text.find(from);
    if (k == std::string::npos) return false;
    text.replace(k, from.size(), to);
    return true;
  };
  n.port = free_port();
  if (!replace("server 127.0.0.1:8000;", "server 127.0.0.1:" + std::to_string(origin_port) + ";") ||
      !replace("listen 8080;", "listen 127.0.0.1:" + std::to_string(n.port) + " backlog=4096;") ||
      !replace("/var/cache/nginx/hanim", n.dir + "/cache")) {
    std::fprintf(stderr, "hanim_capacity: %s: the origin, listen or cache setting moved\n",
                 conf.c_str());
    n.port = -1;
    return n;
  }
  std::ofstream(n.dir + "/hanim-cache.conf") << text;
  const std::string d = n.dir;
  std::ofstream(n.dir + "/nginx.conf")
      << "daemon off;\npid " << d << "/nginx.pid;\nerror_log " << d << "/error.log "
      << (std::getenv("HANIM_CAPACITY_NGINX_DEBUG") ? "debug" : "info") << ";\n"
      << "worker_processes " << workers << ";\nworker_rlimit_nofile " << 2 * clients + 1024
      << ";\nevents { worker_connections " << 2 * clients + 512 << "; }\n"
      << "http {\n  map $upstream_addr $upstream_used { \"\" 0; default 1; }\n"
      // The first three fields are count_upstream's; the rest tell apart why a request went
      // upstream (another key, a Range, a connection's retry, the worker).
      << "  log_format up '$uri $status $upstream_addr $upstream_cache_status $msec "
         "$request_time $upstream_response_time $request_uri \"$http_range\" "
         "\"$http_if_none_match\" $connection $connection_requests $pid';\n"
      << "  access_log " << d << "/upstream.log up if=$upstream_used;\n"
      << "  client_body_temp_path " << d << "/body;\n  proxy_temp_path " << d << "/proxy;\n"
      << "  fastcgi_temp_path " << d << "/fastcgi;\n  uwsgi_temp_path " << d << "/uwsgi;\n"
      << "  scgi_temp_path " << d << "/scgi;\n  include " << d << "/hanim-cache.conf;\n}\n";
  std::filesystem::create_directories(n.dir + "/cache");
  std::filesystem::create_directories(n.dir + "/logs");
  n.pid = fork();
  if (n.pid == 0) {
    const std::string conf_path = d + "/nginx.conf";
    // HANIM_CAPACITY_NGINX: another nginx binary (an instrumented build, for a diagnosis).
    const char* bin = std::getenv("HANIM_CAPACITY_NGINX");
    execl(bin ? bin : "/usr/sbin/nginx", "nginx", "-p", d.c_str(), "-c", conf_path.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  if (!wait_http(n.port, 100)) n.port = -1;
  return n;
}

// From nginx's log of upstream requests: per block URL of `rep`, the requests sent to the
// origin; max and mean over the blocks, and how many blocks.
struct UpstreamCount {
  int blocks = 0, max = 0, other = 0;
  double mean = 0;
};
UpstreamCount count_upstream(const std::string& log, const std::string& rep) {
  UpstreamCount u;
  std::map<std::string, int> per;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::string uri, status, addr;
    if (!(f >> uri >> status >> addr)) continue;
    const int n = int(std::count(addr.begin(), addr.end(), ',')) + 1;  // retries: each address
    if (uri.find("/" + rep + "/blocks/") != std::string::npos)
      per[uri] += n;
    else
      u.other += n;
  }
  int total = 0;
  for (const auto& [uri, n] : per) u.max = std::max(u.max, n), total += n;
  u.blocks = int(per.size());
  u.mean = per.empty() ? 0 : double(total) / double(per.size());
  return u;
}

}  // namespace

int main(int argc, char** argv) {
  std::string hanim, walk, rep = "paper30", mode = "long", via = "origin",
                           nginx_conf = "deploy/nginx/hanim-cache.conf";
  int clients = 1000, nginx_workers = 1;
  double seconds = 30, slack_ms = 500;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: hanim_capacity --hanim PATH --walk WALK.bvh [--clients N] [--seconds S]\n"
          "                      [--rep paper30] [--slack-ms 500] [--mode long|blocks]\n"
          "                      [--via origin|nginx] [--nginx-conf FILE] [--nginx-workers 1]\n"
          "N clients of one live representation of `hanim serve` (directly or through nginx),\n"
          "read by one epoll loop, each decoding; prints the share on time, the lateness behind\n"
          "the live edge, the servers' CPU and memory per client.\n");
      return 0;
    }
    if (a == "--hanim")
      hanim = value();
    else if (a == "--walk")
      walk = value();
    else if (a == "--clients")
      clients = std::atoi(value().c_str());
    else if (a == "--seconds")
      seconds = std::atof(value().c_str());
    else if (a == "--rep")
      rep = value();
    else if (a == "--slack-ms")
      slack_ms = std::atof(value().c_str());
    else if (a == "--mode")
      mode = value();
    else if (a == "--via")
      via = value();
    else if (a == "--nginx-conf")
      nginx_conf = value();
    else if (a == "--nginx-workers")
      nginx_workers = std::atoi(value().c_str());
    else {
      std::fprintf(stderr, "hanim_capacity: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const bool by_blocks = mode == "blocks", through_nginx = via == "nginx";
  if (hanim.empty() || walk.empty() || clients <= 0 || (mode != "long" && !by_blocks) ||
      (via != "origin" && !through_nginx)) {
    std::fprintf(stderr, "hanim_capacity: --hanim and --walk are required (see --help)\n");
    return 2;
  }
  signal(SIGPIPE, SIG_IGN);
  // A descriptor per client here, and as many again in nginx: the soft limit up to the hard one.
  rlimit fds{};
  getrlimit(RLIMIT_NOFILE, &fds);
  fds.rlim_cur = fds.rlim_max;
  setrlimit(RLIMIT_NOFILE, &fds);
  if (fds.rlim_cur < rlim_t(clients) + 64)
    std::fprintf(stderr, "hanim_capacity: only %llu descriptors for %d clients\n",
                 static_cast<unsigned long long>(fds.rlim_cur), clients);

  // The server, with room for every client.
  const hanim::test::ServeProcess server = hanim::test::start_serve(
      hanim, {"--max-clients", std::to_string(clients + 16), "--max-block-waiters",
              std::to_string(clients + 16), "--live", walk});
  const pid_t pid = server.pid;
  if (server.port < 0) {
    hanim::test::stop_process(pid);
    std::fprintf(stderr, "hanim_capacity: hanim serve did not start\n");
    return 1;
  }
  Nginx nginx;
  if (through_nginx) {
    nginx = start_nginx(nginx_conf, server.port, clients, nginx_workers);
    if (nginx.port < 0) {
      if (nginx.pid > 0) hanim::test::stop_process(nginx.pid);
      hanim::test::stop_process(pid);
      std::fprintf(stderr, "hanim_capacity: nginx did not start (%s)\n", nginx.dir.c_str());
      return 1;
    }
  }
  const int port = through_nginx ? nginx.port : server.port;
  // A block first (the manifest names the edge once there is one).
  std::this_thread::sleep_for(std::chrono::milliseconds(by_blocks ? 1500 : 500));
  const long rss_before = rss_kib(pid);
  auto nginx_pids = [&] {
    std::vector<pid_t> p;
    if (nginx.pid > 0) {
      p.push_back(nginx.pid);
      for (pid_t c : children(nginx.pid)) p.push_back(c);
    }
    return p;
  };
  auto nginx_rss = [&] {
    long k = 0;
    for (pid_t p : nginx_pids()) k += std::max(0L, rss_kib(p));
    return k;
  };
  auto nginx_cpu = [&] {
    double s = 0;
    for (pid_t p : nginx_pids()) s += cpu_seconds(p);
    return s;
  };
  const long nginx_rss_before = nginx_rss();

  const int ep = epoll_create1(0);
  std::vector<std::unique_ptr<Conn>> conns;
  const std::string base = "/streams/walk/";
  const std::string long_request = "GET " + base + rep + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  int connect_failures = 0;
  Run run;
  run.slack_s = slack_ms / 1000;
  std::vector<epoll_event> events(512);
  static char buf[65536];
  auto serve_events = [&](int timeout_ms) {
    const int n = epoll_wait(ep, events.data(), int(events.size()), timeout_ms);
    for (int k = 0; k < n; ++k) {
      Conn& c = *static_cast<Conn*>(events[std::size_t(k)].data.ptr);
      if (events[std::size_t(k)].events & EPOLLOUT) {  // connected (or failed to)
        int err = 0;
        socklen_t len = sizeof err;
        getsockopt(c.fd, SOL_SOCKET, SO_ERROR, &err, &len);
        epoll_event ev{};
        ev.events = EPOLLIN;
        ev.data.ptr = &c;
        epoll_ctl(ep, EPOLL_CTL_MOD, c.fd, &ev);
        const bool sent =
            err == 0 && (by_blocks ? send_get(c, base + "manifest.json")
                                   : send(c.fd, long_request.data(), long_request.size(),
                                          MSG_NOSIGNAL) == ssize_t(long_request.size()));
        if (!sent) {
          ++connect_failures;
          c.failed = true;
          c.error = "connect: " + std::string(std::strerror(err ? err : errno));
          epoll_ctl(ep, EPOLL_CTL_DEL, c.fd, nullptr);
        }
        continue;
      }
      for (;;) {
        const ssize_t got = recv(c.fd, buf, sizeof buf, 0);
        if (got > 0) {
          if (!by_blocks) {
            feed_long(run, c, buf, std::size_t(got));
            continue;
          }
          c.pending.append(buf, std::size_t(got));
          while (!c.failed && parse_response(c)) on_response(run, c, base, rep);
          continue;
        }
        if (got == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) {
          if (!c.failed && c.error.empty()) c.error = got == 0 ? "closed" : std::strerror(errno);
          c.failed = true;
          epoll_ctl(ep, EPOLL_CTL_DEL, c.fd, nullptr);
        }
        break;
      }
    }
  };

  // Connect in steps of 50 every 50 ms (a ramp, as real audiences arrive), serving the clients
  // already connected meanwhile (a block client's next request waits on its last answer).
  const auto ramp_start = Clock::now();
  for (int i = 0; i < clients; ++i) {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    // From 127.0.0.2, .3, ...: 50 clients per source address, below the server's per-address
    // cap (64), as an audience arrives from many addresses.
    sockaddr_in from{};
    from.sin_family = AF_INET;
    from.sin_addr.s_addr = htonl(INADDR_LOOPBACK + 1 + std::uint32_t(i / 50));
    if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
        (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno != EINPROGRESS)) {
      if (connect_failures++ == 0)
        std::fprintf(stderr, "hanim_capacity: client %d: %s\n", i, std::strerror(errno));
      if (fd >= 0) close(fd);
      continue;
    }
    auto c = std::make_unique<Conn>();
    c->fd = fd;
    epoll_event ev{};
    ev.events = EPOLLOUT;
    ev.data.ptr = c.get();
    epoll_ctl(ep, EPOLL_CTL_ADD, fd, &ev);
    conns.push_back(std::move(c));
    if (i % 50 == 49) {
      const auto until = ramp_start + std::chrono::milliseconds(50 * (i / 50 + 1));
      while (Clock::now() < until)
        serve_events(int(std::max<std::int64_t>(
            0, std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count() +
                   1)));
    }
  }
  const double ramp_s = std::chrono::duration<double>(Clock::now() - ramp_start).count();
  // The measured window: after the ramp, `seconds` long.
  run.in_window = true;
  auto nginx_wait = [&] {
    double s = 0;
    for (pid_t p : nginx_pids()) s += run_wait_seconds(p);
    return s;
  };
  const double cpu0 = cpu_seconds(pid), nginx_cpu0 = nginx_cpu(), self0 = self_cpu_seconds();
  const double wait0 = run_wait_seconds(pid), nginx_wait0 = nginx_wait(),
               self_wait0 = run_wait_seconds(getpid());
  const auto begin = Clock::now();
  long rss_peak = rss_before, nginx_rss_peak = nginx_rss_before;
  auto last_sample = begin;
  while (std::chrono::duration<double>(Clock::now() - begin).count() < seconds) {
    serve_events(100);
    if (Clock::now() - last_sample > std::chrono::seconds(1)) {
      rss_peak = std::max(rss_peak, rss_kib(pid));
      if (through_nginx) nginx_rss_peak = std::max(nginx_rss_peak, nginx_rss());
      last_sample = Clock::now();
    }
  }
  const double cpu = cpu_seconds(pid) - cpu0;
  const double ncpu = through_nginx ? nginx_cpu() - nginx_cpu0 : 0;
  const double self_cpu = self_cpu_seconds() - self0;
  const double wait = run_wait_seconds(pid) - wait0,
               nwait = through_nginx ? nginx_wait() - nginx_wait0 : 0,
               self_wait = run_wait_seconds(getpid()) - self_wait0;
  const long rss_loaded = rss_kib(pid), nginx_rss_loaded = through_nginx ? nginx_rss() : 0;
  double load1 = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load1) != 1) load1 = 0;
    std::fclose(f);
  }
  for (auto& c : conns) close(c->fd);
  UpstreamCount up;
  if (through_nginx) {
    hanim::test::stop_process(nginx.pid);  // flushes the log
    up = count_upstream(nginx.dir + "/upstream.log", rep);
  }
  hanim::test::stop_process(pid);

  int on_time = 0, failed = 0, short_of_blocks = 0;
  std::uint64_t late = 0, blocks = 0;
  std::vector<double> worst;
  std::string first_error;
  for (const auto& c : conns) {
    if (c->failed) {
      ++failed;
      if (first_error.empty()) first_error = c->error;
    }
    late += c->late;
    blocks += c->blocks;
    worst.push_back(c->worst_ms);
    // The blocks due in the window (less two: the window's ends cut a block each).
    const double block_s = c->frames_per_block / c->fps;
    const bool enough = double(c->blocks_in_window) >= seconds / block_s - 2;
    if (!enough) ++short_of_blocks;
    if (!c->failed && c->late == 0 && enough) ++on_time;
  }
  std::sort(worst.begin(), worst.end());
  const double worst_median = worst.empty() ? 0 : worst[worst.size() / 2];
  const double worst_max = worst.empty() ? 0 : worst.back();
  // Lateness behind the edge: each arrival in the window after the block's first arrival at
  // any client.
  std::vector<double> behind;
  for (const auto& [frame, a] : run.arrivals)
    for (double t : a.second) behind.push_back((t - a.first) * 1000);
  std::sort(behind.begin(), behind.end());
  auto pct = [&](double p) {
    return behind.empty()
               ? 0.0
               : behind[std::min(behind.size() - 1, std::size_t(p * double(behind.size())))];
  };
  std::string via_fields;
  if (through_nginx) {
    char t[512];
    std::snprintf(
        t, sizeof t,
        ",\"nginx_workers\":%d,\"nginx_cpu_percent\":%.1f,\"nginx_rss_kib\":{\"idle\":%ld,"
        "\"loaded\":%ld,\"peak\":%ld},\"nginx_kib_per_client\":%.1f,"
        "\"origin_requests_per_block\":{\"blocks\":%d,\"max\":%d,\"mean\":%.2f},"
        "\"origin_other_requests\":%d,\"nginx_run_wait_percent\":%.1f",
        nginx_workers, 100 * ncpu / seconds, nginx_rss_before, nginx_rss_loaded, nginx_rss_peak,
        conns.empty() ? 0.0 : double(nginx_rss_loaded - nginx_rss_before) / double(conns.size()),
        up.blocks, up.max, up.mean, up.other, 100 * nwait / seconds);
    via_fields = t;
  }
  std::printf(
      "{\"clients\":%d,\"mode\":\"%s\",\"via\":\"%s\",\"connected\":%zu,\"connect_failures\":%d,"
      "\"representation\":\"%s\",\"ramp_s\":%.1f,\"seconds\":%.0f,\"on_time\":%d,\"failed\":%d,"
      "\"first_error\":\"%s\",\"short_of_blocks\":%d,\"blocks\":%llu,"
      "\"late_blocks\":%llu,\"slack_ms\":%.0f,\"worst_behind_ms\":{\"median\":%.1f,\"max\":%.1f},"
      "\"behind_edge_ms\":{\"p50\":%.1f,\"p99\":%.1f,\"max\":%.1f},"
      "\"server_cpu_percent\":%.1f,\"server_rss_kib\":{\"idle\":%ld,\"loaded\":%ld,\"peak\":%ld},"
      "\"server_kib_per_client\":%.1f,\"server_run_wait_percent\":%.1f%s,"
      "\"bench_cpu_percent\":%.1f,\"bench_run_wait_percent\":%.1f,\"load_1min\":%.2f}\n",
      clients, mode.c_str(), via.c_str(), conns.size(), connect_failures, rep.c_str(), ramp_s,
      seconds, on_time, failed, first_error.c_str(), short_of_blocks,
      static_cast<unsigned long long>(blocks), static_cast<unsigned long long>(late), slack_ms,
      worst_median, worst_max, pct(0.5), pct(0.99), behind.empty() ? 0.0 : behind.back(),
      100 * cpu / seconds, rss_before, rss_loaded, rss_peak,
      conns.empty() ? 0.0 : double(rss_loaded - rss_before) / double(conns.size()),
      100 * wait / seconds, via_fields.c_str(), 100 * self_cpu / seconds, 100 * self_wait / seconds,
      load1);
  // HANIM_CAPACITY_KEEP=1 keeps nginx's folder (its logs) and names it.
  if (through_nginx && !std::getenv("HANIM_CAPACITY_KEEP")) std::filesystem::remove_all(nginx.dir);
  if (through_nginx && std::getenv("HANIM_CAPACITY_KEEP"))
    std::fprintf(stderr, "hanim_capacity: nginx's folder: %s\n", nginx.dir.c_str());
  return on_time == clients ? 0 : 1;
}
