#pragma once

// A one-line progress bar on stderr, drawn only when stderr is a terminal (never in logs or
// pipes), at most ten times a second.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "cfverify/common/format.h"

namespace cfverify::cli {

class ProgressBar {
 public:
  ProgressBar() : enabled_(::isatty(STDERR_FILENO) == 1) {}
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  bool enabled() const { return enabled_; }
  // Shows done / total and `what` (e.g. "nodes 3/7, arcs 2/9").
  void Update(int done, int total, const std::string& what) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && done < total && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    total = std::max(1, total);
    const int width = 30, filled = width * std::clamp(done, 0, total) / total;
    std::fprintf(stderr, "\r[%s%s] %s\033[K", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), what.c_str());
    std::fflush(stderr);
    shown_ = true;
  }
  // Ends the bar's line (once something was drawn).
  void Finish() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  bool enabled_ = false;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_;
};

// Verify's progress callback, drawn on `bar` ("nodes 3/7, arcs 2/9").
inline std::function<void(int, int, int, int)> VerifyProgress(ProgressBar& bar) {
  return [&bar](int nodes_done, int nodes_total, int arcs_done, int arcs_total) {
    bar.Update(
        nodes_done + arcs_done, nodes_total + arcs_total,
        StrCat("nodes ", nodes_done, "/", nodes_total, ", arcs ", arcs_done, "/", arcs_total));
  };
}

}  // namespace cfverify::cli
