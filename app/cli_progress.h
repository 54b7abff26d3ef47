// Progress on stderr for the CLI ("[ 12.3s] candidate sets  45%"), throttled,
// plus Ctrl-C handling: the first SIGINT raises the cancel flag that every
// stage polls, so a long run stops cleanly without leaving output behind.
#pragma once

#include "core/progress.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace parting::app {

class CliProgress {
 public:
  explicit CliProgress(bool quiet);
  ~CliProgress();
  CliProgress(const CliProgress&) = delete;
  CliProgress& operator=(const CliProgress&) = delete;

  /// The Progress to hand to core stages.
  const Progress& progress() const { return progress_; }
  /// Prints a one-line message (unless quiet), e.g. a warning.
  void message(const std::string& line);
  /// Seconds since construction.
  double elapsed() const;

 private:
  void onReport(const std::string& stage, double fraction);

  bool quiet_;
  Progress progress_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point lastPrint_;
  std::string lastStage_;
  int lastPercent_ = -1;
  std::mutex mutex_;
};

/// The process-wide cancel flag raised by SIGINT/SIGTERM (installed by CliProgress).
const std::atomic<bool>& interruptFlag();

}  // namespace parting::app
