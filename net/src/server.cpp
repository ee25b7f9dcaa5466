#include "hanim/net/server.hpp"

#include <httplib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <list>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

namespace hanim::net {

namespace {

using Clock = std::chrono::steady_clock;

// Set on the overflow thread: every request handled there is answered 503 at once.
thread_local bool t_overflow = false;
// respond(): where httplib's logger puts the request it parsed (null on connection threads).
thread_local hanim::net::RequestRecord* t_record = nullptr;

// httplib's ThreadPool queues without bound; this one keeps at most `backlog` accepted
// connections waiting and hands the rest to one overflow thread that refuses them quickly (the
// read timeout bounds how long a silent client can keep it).
class BoundedQueue : public httplib::TaskQueue {
 public:
  BoundedQueue(std::size_t workers, std::size_t backlog, std::atomic<std::uint64_t>& rejected)
      : backlog_(backlog), rejected_(rejected) {
    for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { run(jobs_, false); });
    threads_.emplace_back([this] { run(overflow_, true); });
  }
  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (jobs_.size() < backlog_ + idle_) {
        jobs_.push_back(std::move(fn));
      } else {
        ++rejected_;
        overflow_.push_back(std::move(fn));
      }
    }
    cv_.notify_all();
  }
  void shutdown() override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      done_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

 private:
  void run(std::list<std::function<void()>>& q, bool overflow) {
    t_overflow = overflow;
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock<std::mutex> lock(mu_);
        if (!overflow) ++idle_;
        cv_.wait(lock, [&] { return done_ || !q.empty(); });
        if (!overflow) --idle_;
        if (q.empty()) return;  // done_ and drained
        fn = std::move(q.front());
        q.pop_front();
      }
      fn();
    }
  }
  std::size_t backlog_;
  std::size_t idle_ = 0;
  std::atomic<std::uint64_t>& rejected_;
  std::list<std::function<void()>> jobs_, overflow_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
};

// A connection without a network: reads `in`, collects what is written up to a cap. httplib
// asks whether the connection's socket is still alive before every chunk, so it holds one end of
// a socket pair whose other end stays open and silent.
class MemoryStream : public httplib::Stream {
 public:
  MemoryStream(std::string_view in, std::size_t cap) : in_(in), cap_(cap) {
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, pair_) != 0) pair_[0] = pair_[1] = INVALID_SOCKET;
  }
  ~MemoryStream() override {
    for (int fd : pair_)
      if (fd != INVALID_SOCKET) ::close(fd);
  }
  MemoryStream(const MemoryStream&) = delete;
  MemoryStream& operator=(const MemoryStream&) = delete;
  bool is_readable() const override { return true; }
  bool is_writable() const override { return out.size() < cap_; }
  ssize_t read(char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, in_.size());
    std::copy_n(in_.data(), n, ptr);
    in_.remove_prefix(n);
    return ssize_t(n);
  }
  ssize_t write(const char* ptr, std::size_t size) override {
    const std::size_t n = std::min(size, cap_ - std::min(cap_, out.size()));
    out.append(ptr, n);
    return n == size ? ssize_t(n) : -1;
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 0;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 0;
  }
  socket_t socket() const override { return pair_[0]; }
  socket_t other_end() const { return pair_[1]; }
  std::string out;

 private:
  std::string_view in_;
  std::size_t cap_;
  int pair_[2];
};

// httplib::Server with its one-request entry point opened for StreamServer::respond.
// httplib ends a chunked response as soon as it sees no listening socket (it takes that for a
// shutdown), and a server that never bound has none: the call lends it `listening` meanwhile.
class HttpServer : public httplib::Server {
 public:
  void respond(httplib::Stream& stream, socket_t listening) {
    const socket_t own = svr_sock_.exchange(listening);
    bool closed = false;
    process_request(stream, true, closed, nullptr);
    svr_sock_ = own;
  }
  // httplib listens with a backlog of 5: a burst of clients connecting at once overflows it and
  // waits for TCP's one-second SYN retry. Linux lets a second listen() raise the backlog.
  void widen_backlog(int backlog) {
    if (svr_sock_ != INVALID_SOCKET) ::listen(svr_sock_, backlog);
  }
};

// A query number in [lo, hi], or `fallback` when absent or not a number.
double query_number(const httplib::Request& req, const char* key, double fallback, double lo,
                    double hi) {
  if (!req.has_param(key)) return fallback;
  const std::string v = req.get_param_value(key);
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !std::isfinite(d)) return fallback;
  return std::clamp(d, lo, hi);
}

}  // namespace

struct StreamServer::Impl {
  ServerOptions options;
  std::map<std::string, std::shared_ptr<const StoredStream>> stored;
  std::map<std::string, std::shared_ptr<LiveStream>> live;
  HttpServer http;
  std::thread thread;
  std::atomic<bool> stopping{false};
  bool routed = false;   // routes() ran
  bool unpaced = false;  // respond(): every block is due at once
  std::atomic<std::uint64_t> requests{0}, streams_started{0}, rejected{0}, bytes_sent{0}, active{0};

  void routes();
  void serve_stored(const httplib::Request& req, httplib::Response& res,
                    std::shared_ptr<const StoredStream> s, std::size_t rep);
  void serve_live(const httplib::Request& req, httplib::Response& res,
                  std::shared_ptr<LiveStream> s, int rep);
};

StreamServer::StreamServer(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
}

StreamServer::~StreamServer() {
  stop();
}

bool StreamServer::add(StoredStream stream) {
  if (!safe_name(stream.name) || impl_->stored.count(stream.name) || impl_->live.count(stream.name))
    return false;
  std::string name = stream.name;
  impl_->stored[name] = std::make_shared<const StoredStream>(std::move(stream));
  return true;
}

bool StreamServer::add(std::shared_ptr<LiveStream> stream) {
  if (!stream || !safe_name(stream->name()) || impl_->stored.count(stream->name()) ||
      impl_->live.count(stream->name()))
    return false;
  impl_->live[stream->name()] = std::move(stream);
  return true;
}

void StreamServer::Impl::serve_stored(const httplib::Request& req, httplib::Response& res,
                                      std::shared_ptr<const StoredStream> s, std::size_t rep) {
  const StoredRepresentation& r = s->reps[rep];
  const double fps = r.info.frame_rate > 0 ? r.info.frame_rate : 30;
  const double t = query_number(req, "t", 0, 0, 1e9);
  const double lead =
      query_number(req, "lead", options.lead_blocks * r.info.block_seconds, 0, options.max_lead_s);
  // The first block sent: the one that holds second t.
  std::size_t first = r.index.packets.size();
  for (std::size_t i = 0; i < r.index.packets.size(); ++i) {
    const PacketRef& p = r.index.packets[i];
    if (!p.definition && double(p.first_frame + p.frame_count) > t * fps + 1e-6) {
      first = i;
      break;
    }
  }
  struct State {
    std::size_t next;
    bool definition_sent = false;
    Clock::time_point start;
    std::uint64_t t0 = 0;
  };
  auto st = std::make_shared<State>();
  st->next = first;
  st->start = Clock::now();
  st->t0 = first < r.index.packets.size() ? r.index.packets[first].first_frame : 0;
  ++streams_started;
  ++active;
  res.set_header("Cache-Control", "no-store");
  res.set_chunked_content_provider(
      "application/vnd.hanim.stream",
      [this, s, rep, st, fps, lead](std::size_t, httplib::DataSink& sink) {
        const StoredRepresentation& r = s->reps[rep];
        const auto& packets = r.index.packets;
        auto send = [&](const PacketRef& p) {
          bytes_sent += p.size;
          return sink.write(reinterpret_cast<const char*>(r.bytes.data() + p.offset), p.size);
        };
        if (stopping) return false;
        if (!st->definition_sent) {
          st->definition_sent = true;
          return send(packets[0]);
        }
        while (st->next < packets.size() && packets[st->next].definition) ++st->next;
        if (st->next >= packets.size()) {
          sink.done();
          return true;
        }
        const PacketRef& p = packets[st->next];
        const auto due =
            st->start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                            double(p.first_frame - st->t0) / fps - lead));
        // Unpaced (respond()), the clock is not read at all: the fuzzer's runs must not depend
        // on time.
        if (!unpaced) {
          const auto now = Clock::now();
          if (now < due) {
            // Sleep in short steps so stop() ends the response promptly.
            std::this_thread::sleep_for(
                std::min<Clock::duration>(due - now, std::chrono::milliseconds(100)));
            return true;
          }
        }
        ++st->next;
        return send(p);
      },
      [this](bool) { --active; });
}

void StreamServer::Impl::serve_live(const httplib::Request& req, httplib::Response& res,
                                    std::shared_ptr<LiveStream> s, int rep) {
  struct State {
    std::uint64_t from = ~std::uint64_t(0);
    bool definition_sent = false;
    std::vector<std::uint8_t> definition;
    std::vector<std::vector<std::uint8_t>> packets;
  };
  auto st = std::make_shared<State>();
  if (req.has_param("t"))
    st->from = std::uint64_t(query_number(req, "t", 0, 0, 1e9) * s->frame_rate());
  ++streams_started;
  ++active;
  res.set_header("Cache-Control", "no-store");
  res.set_chunked_content_provider(
      "application/vnd.hanim.stream",
      [this, s, rep, st](std::size_t, httplib::DataSink& sink) {
        if (stopping) return false;
        bool ended = false;
        st->packets.clear();
        st->from = s->read(rep, st->from, st->definition, st->packets, 100, ended);
        if (!st->definition_sent && !st->packets.empty()) {
          st->definition_sent = true;
          bytes_sent += st->definition.size();
          if (!sink.write(reinterpret_cast<const char*>(st->definition.data()),
                          st->definition.size()))
            return false;
        }
        for (const auto& p : st->packets) {
          bytes_sent += p.size();
          if (!sink.write(reinterpret_cast<const char*>(p.data()), p.size())) return false;
        }
        if (ended) sink.done();
        return true;
      },
      [this](bool) { --active; });
}

void StreamServer::Impl::routes() {
  if (routed) return;
  routed = true;
  http.set_payload_max_length(4096);  // GET only: a body is never needed
  http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
    if (t_record) *t_record = {req.method, req.path, res.status};
  });
  http.set_pre_routing_handler([this](const httplib::Request&, httplib::Response& res) {
    ++requests;
    if (!t_overflow) return httplib::Server::HandlerResponse::Unhandled;
    res.status = 503;
    res.set_header("Retry-After", "1");
    res.set_header("Connection", "close");
    res.set_content("busy\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  http.Get("/streams", [this](const httplib::Request&, httplib::Response& res) {
    nlohmann::ordered_json streams = nlohmann::ordered_json::array();
    auto item = [&](const std::string& name, bool is_live) {
      streams.push_back(
          {{"name", name}, {"live", is_live}, {"manifest", "/streams/" + name + "/manifest.json"}});
    };
    for (const auto& [n, s] : stored) item(n, false);
    for (const auto& [n, s] : live) item(n, true);
    // Names are safe_name()s, ASCII; `replace` keeps dump() from throwing whatever they are.
    const nlohmann::ordered_json o = {{"streams", std::move(streams)}};
    res.set_content(o.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n",
                    "application/json");
  });
  http.Get(
      R"(/streams/([^/]+)/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
        const std::string name = req.matches[1], what = req.matches[2];
        auto not_found = [&] {
          res.status = 404;
          res.set_content("no such stream\n", "text/plain");
        };
        if (!safe_name(name) || !safe_name(what)) return not_found();
        if (auto it = stored.find(name); it != stored.end()) {
          const StoredStream& s = *it->second;
          if (what == "manifest.json")
            return res.set_content(manifest_to_json(stored_manifest(s, options.lead_blocks, "")),
                                   "application/json");
          if (what == "skeleton.bvh" && !s.skeleton_bvh.empty())
            return res.set_content(s.skeleton_bvh, "text/plain");
          for (std::size_t i = 0; i < s.reps.size(); ++i)
            if (s.reps[i].info.id == what) return serve_stored(req, res, it->second, i);
          return not_found();
        }
        if (auto it = live.find(name); it != live.end()) {
          if (what == "manifest.json")
            return res.set_content(manifest_to_json(it->second->manifest(options.lead_blocks)),
                                   "application/json");
          if (what == "skeleton.bvh")
            return res.set_content(it->second->skeleton_bvh(), "text/plain");
          const int rep = it->second->find(what);
          if (rep >= 0) return serve_live(req, res, it->second, rep);
        }
        return not_found();
      });
}

int StreamServer::start(std::string& error) {
  Impl& d = *impl_;
  d.routes();
  d.http.set_read_timeout(d.options.read_timeout_s, 0);
  d.http.set_write_timeout(d.options.write_timeout_s, 0);
  d.http.set_keep_alive_max_count(20);
  d.http.set_tcp_nodelay(true);  // packets are small and paced: do not wait to coalesce them
  const std::size_t workers = std::max<std::size_t>(1, d.options.max_connections);
  const std::size_t backlog = d.options.backlog;
  d.http.new_task_queue = [workers, backlog, &d] {
    return new BoundedQueue(workers, backlog, d.rejected);
  };
  int port = d.options.port;
  if (port == 0) {
    port = d.http.bind_to_any_port(d.options.bind);
  } else if (!d.http.bind_to_port(d.options.bind, port)) {
    port = -1;
  }
  if (port < 0) {
    error = "cannot bind " + d.options.bind + ":" + std::to_string(d.options.port);
    return -1;
  }
  d.http.widen_backlog(
      int(std::clamp<std::size_t>(d.options.backlog + d.options.max_connections, 16, 4096)));
  d.thread = std::thread([&d] { d.http.listen_after_bind(); });
  return port;
}

void StreamServer::stop() {
  Impl& d = *impl_;
  d.stopping = true;
  for (auto& [n, s] : d.live) s->stop();
  d.http.stop();
  if (d.thread.joinable()) d.thread.join();
}

std::string StreamServer::respond(std::string_view request, std::size_t max_response_bytes,
                                  RequestRecord* routed) {
  Impl& d = *impl_;
  d.routes();
  d.unpaced = true;
  t_record = routed;
  MemoryStream stream(request, max_response_bytes);
  d.http.respond(stream, stream.other_end());
  t_record = nullptr;
  d.unpaced = false;
  return std::move(stream.out);
}

ServerStats StreamServer::stats() const {
  const Impl& d = *impl_;
  return {d.requests, d.streams_started, d.rejected, d.bytes_sent, d.active};
}

}  // namespace hanim::net
