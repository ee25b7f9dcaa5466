// One progress line on stderr for long work, shared by the commands that encode: drawn only on a
// terminal, only once the work has taken a second, redrawn in place, and ended with a newline.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "hanim/net/catalog.hpp"
#include "hanim/stream/keyed.hpp"

namespace hanim::cli {

class ProgressLine {
 public:
  // Shown when not `quiet` and stderr is a terminal.
  explicit ProgressLine(bool quiet) : on_(!quiet && isatty(2)) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  bool enabled() const { return on_; }

  // "LABEL: B/N blocks, S/T s of motion, E s left", the time left (of this label's stage) from
  // its pace so far.
  void update(const std::string& label, const stream::EncodeProgress& p) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (label != label_) label_ = label, stage_ = now;
    if (now - start_ < std::chrono::seconds(1)) return;
    const double stage_s = std::chrono::duration<double>(now - stage_).count();
    const double left = p.motion_seconds_done > 0
                            ? stage_s * (p.motion_seconds_total / p.motion_seconds_done - 1)
                            : 0;
    std::fprintf(stderr, "\r%s: %zu/%zu blocks, %.0f/%.0f s of motion, %.0f s left   ",
                 label.c_str(), p.blocks_done, p.blocks_total, p.motion_seconds_done,
                 p.motion_seconds_total, left);
    drawn_ = true;
  }

  // A stored stream's representations being encoded (hanim pack, hanim serve): "PREFIXencoding
  // ID (R/N): ..." for the representation R of N.
  void update(const net::StoreProgress& p, const std::string& prefix = {}) {
    update(prefix + "encoding " + p.id + " (" + std::to_string(p.rep + 1) + "/" +
               std::to_string(p.reps) + ")",
           p.blocks);
  }

  void finish() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  bool on_;
  bool drawn_ = false;
  std::string label_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), stage_ = start_;
};

}  // namespace hanim::cli
