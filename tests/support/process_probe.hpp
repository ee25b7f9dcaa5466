// Another process as the soak (tests/net/soak.cpp) and capacity (tests/bench/capacity.cpp)
// programs measure it: `hanim serve` started as a child, its resident memory and CPU time from
// /proc (Linux), and stopping it. Header-only and without GoogleTest: those are plain programs.
#pragma once

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace hanim::test {

// Resident memory of process `pid` in KiB (VmRSS), or -1.
inline long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// User + system CPU seconds of process `pid` so far, or 0.
inline double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The command name (field 2) is in parentheses and may hold spaces: count from after it.
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return 0;
  std::istringstream f(stat.substr(paren + 2));
  std::string field;
  double total = 0;
  for (int i = 3; f >> field && i <= 15; ++i)  // fields 14 and 15 (1-based): utime, stime
    if (i == 14 || i == 15) total += std::atof(field.c_str());
  return total / double(sysconf(_SC_CLK_TCK));
}

struct ServeProcess {
  pid_t pid = -1;
  int port = -1;    // -1: it did not start (or did not say where it serves)
  int out_fd = -1;  // its standard output after the first line (kept open: it may write more)
};

// Starts `HANIM serve --port 0 ARGS...` and reads the port from its first line ("serving
// http://HOST:PORT/streams"). The caller owns the child: stop_process(pid) when done.
inline ServeProcess start_serve(const std::string& hanim, const std::vector<std::string>& args) {
  ServeProcess s;
  int fds[2];
  if (pipe(fds) != 0) return s;
  s.pid = fork();
  if (s.pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    std::vector<std::string> all = {hanim, "serve", "--port", "0"};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(hanim.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  s.out_fd = fds[0];
  if (s.pid < 0) return s;
  std::string line;
  char c;
  while (read(s.out_fd, &c, 1) == 1 && c != '\n') line += c;
  const std::size_t colon = line.rfind(':');
  if (line.rfind("serving http://", 0) == 0 && colon != std::string::npos)
    s.port = std::atoi(line.c_str() + colon + 1);
  if (s.port <= 0) s.port = -1;
  return s;
}

// SIGTERM to `pid` and waits for it: its exit status, or 128 + the signal that ended it.
inline int stop_process(pid_t pid) {
  if (pid <= 0) return -1;
  kill(pid, SIGTERM);
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace hanim::test
