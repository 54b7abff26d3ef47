// Progress reporting and cancellation for long stages. A stage receives a
// `const Progress&`, calls `report(stage, fraction)` now and then and
// `checkCancel()` at safe points. Both are cheap and thread-safe to call.
#pragma once

#include "core/errors.h"

#include <atomic>
#include <functional>
#include <string>

namespace parting {

struct Progress {
  /// Called with the stage name and a fraction in [0, 1]; may be empty.
  /// Stages call it from worker threads too, so it must be thread-safe.
  std::function<void(const std::string& stage, double fraction)> onReport;
  /// Raised by the owner (UI, signal handler) to stop the stage; may be null.
  const std::atomic<bool>* cancel = nullptr;

  void report(const std::string& stage, double fraction) const {
    if (onReport) onReport(stage, fraction);
  }
  bool cancelled() const { return cancel && cancel->load(std::memory_order_relaxed); }
  /// Throws Cancelled when the cancel flag is set.
  void checkCancel() const {
    if (cancelled()) throw Cancelled();
  }
};

}  // namespace parting
