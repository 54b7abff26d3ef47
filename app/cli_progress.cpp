#include "app/cli_progress.h"

#include <csignal>
#include <cstdio>

namespace parting::app {

namespace {
// A signal handler can only touch a lock-free atomic; this is the one piece of
// process-wide state, owned by the CLI layer (core never sees it directly).
std::atomic<bool> g_interrupted{false};
extern "C" void onSignal(int) { g_interrupted.store(true); }
}  // namespace

const std::atomic<bool>& interruptFlag() { return g_interrupted; }

CliProgress::CliProgress(bool quiet) : quiet_(quiet), start_(std::chrono::steady_clock::now()) {
  lastPrint_ = start_ - std::chrono::seconds(1);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  progress_.cancel = &g_interrupted;
  progress_.onReport = [this](const std::string& stage, double fraction) { onReport(stage, fraction); };
}

CliProgress::~CliProgress() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

double CliProgress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void CliProgress::message(const std::string& line) {
  if (quiet_) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  std::fprintf(stderr, "[%6.1fs] %s\n", elapsed(), line.c_str());
}

void CliProgress::onReport(const std::string& stage, double fraction) {
  if (quiet_) return;
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const int percent = static_cast<int>(100.0 * std::min(1.0, std::max(0.0, fraction)));
  const bool newStage = stage != lastStage_;
  // At most ~4 lines a second, but always the first and last line of a stage.
  if (!newStage && percent != 100 && now - lastPrint_ < std::chrono::milliseconds(250)) return;
  if (!newStage && percent == lastPercent_) return;
  std::fprintf(stderr, "[%6.1fs] %-22s %3d%%\n", elapsed(), stage.c_str(), percent);
  lastStage_ = stage;
  lastPercent_ = percent;
  lastPrint_ = now;
}

}  // namespace parting::app
