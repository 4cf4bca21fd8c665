#pragma once
// A text progress bar on stderr for the Monte Carlo runs, drawn only when stderr is a terminal
// (so logs and CI output stay clean), and only on rank 0 of an MPI run (ranks.h). Tick() may be
// called from any thread.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <mutex>
#include <string>

#include "lincov/sampling/ranks.h"

namespace lincov {

class ProgressBar {
 public:
  static constexpr int kWidth = 40;     ///< characters of the bar
  static constexpr int kUpdates = 100;  ///< redraws over a run

  /// label: e.g. "entry Monte Carlo"; total: number of Tick() calls expected.
  ProgressBar(std::string label, bool enabled, int total)
      : label_(std::move(label)),
        enabled_(enabled && total > 0 && isatty(fileno(stderr)) == 1 && ranks::IsRoot()),
        total_(total) {}

  void Tick() {
    if (!enabled_) return;
    const int done = ++done_;
    const int step = std::max(1, total_ / kUpdates);
    if (done % step != 0 && done != total_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const int filled = static_cast<int>(static_cast<long>(kWidth) * done / total_);
    std::fprintf(stderr, "\r%s [%s%s] %3d%% (%d/%d)", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, ' ').c_str(),
                 static_cast<int>(100L * done / total_), done, total_);
    if (done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

  /// Ends the line if the run stopped early (cancelled).
  void Finish() {
    if (enabled_ && done_ != total_) std::fprintf(stderr, "\n");
  }

 private:
  std::string label_;
  bool enabled_;
  int total_;
  std::atomic<int> done_{0};
  std::mutex mutex_;
};

}  // namespace lincov
