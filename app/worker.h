// The editor's live optimization (Sec 5.3: after a constraint change "either
// a new run of the alpha-expansion algorithm is performed or additional alpha
// expansion iterations, based on the current labeling"). One joinable worker
// thread runs preprocessing (directions, candidate sets) and alpha-expansion
// one bounded step() at a time, publishing an immutable Snapshot after each
// step. The UI posts edits; the worker picks the cheapest way to honour them:
//   constraints, lambda, shell -> continue from the current labeling;
//   gamma, directions, build volume -> recompute the sets, then restart;
//   labeling settled, or on request -> deformAndRemesh.
// The worker never touches GL, GLFW or ImGui.
#pragma once

#include "core/pipeline.h"
#include "ui/snapshot.h"

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace parting {

/// The outbox: the latest snapshot and its generation, behind one mutex.
class SnapshotChannel {
 public:
  void publish(std::shared_ptr<const Snapshot> snapshot);
  std::shared_ptr<const Snapshot> latest() const;
  uint64_t generation() const { return generation_.load(std::memory_order_acquire); }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const Snapshot> latest_;
  std::atomic<uint64_t> generation_{0};
};

struct WorkerOptions {
  bool autoDeform = true;          ///< deform + remesh when the labeling converges
  double publishInterval = 0.03;   ///< seconds between snapshots while stepping (converged/stage ends always publish)
};

class OptimizationWorker {
 public:
  explicit OptimizationWorker(const WorkerOptions& options = {});
  /// Stops the current stage (cancel flag) and joins the thread.
  ~OptimizationWorker();
  OptimizationWorker(const OptimizationWorker&) = delete;
  OptimizationWorker& operator=(const OptimizationWorker&) = delete;

  // Edits (thread-safe, return at once; the latest of each kind wins).
  void setMesh(std::shared_ptr<const PreparedMesh> mesh);
  /// New parameters, with the caller's version of them (echoed in the
  /// snapshots); `run` as for setConstraints.
  void setOptions(const PipelineOptions& options, uint64_t version = 0, bool run = false);
  /// New painted constraints; `run` also continues the optimization from the
  /// current labeling, in the same edit (the worker never acts on the
  /// constraints alone first: a 400k-face feasibility check would go first).
  void setConstraints(const UserConstraints& constraints, uint64_t version, bool run = false);
  /// A labeling to start from once the sets exist (a reopened session):
  /// per-face labels into `directions`, matched to sets by direction.
  void restoreLabeling(std::vector<int> labels, std::vector<Vec3> directions);
  void run();      ///< start or continue expansions
  void stop();     ///< pause (cancels a running stage within one bounded step)
  void restart();  ///< new random labeling (seed from the options), then run
  void deform();   ///< deform + remesh the current labeling
  /// Makes the process's solids (mold pieces, mill stock, print pieces) of
  /// the current deformation (deforming first if needed) into
  /// Snapshot::pieces, and makes them again after every later deformation.
  /// Any other edit cancels a pieces stage that is running; it restarts after.
  void makePieces();
  /// Stops keeping the pieces up to date (the view no longer shows them); the last ones stay in the snapshot.
  void stopPieces();
  /// Writes the CLI's output directory (core/pipeline.h writeOutputDirectory) for the current labeling.
  void exportTo(const std::string& dir);

  std::shared_ptr<const Snapshot> latest() const { return channel_.latest(); }
  uint64_t generation() const { return channel_.generation(); }
  /// True when no stage is running and no edit is pending (for scripts and tests).
  bool idle() const;

 private:
  struct Pending;
  struct State;
  void loop();
  void post(const std::function<void(Pending&)>& edit, bool cancel);

  WorkerOptions options_;
  SnapshotChannel channel_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::unique_ptr<Pending> pending_;
  std::atomic<bool> cancel_{false};
  /// Set by every edit: the deformation after convergence and making pieces
  /// (seconds each at 400k faces) never delay one; they run again after it.
  std::atomic<bool> cancelOnEdit_{false};
  std::atomic<bool> busy_{false};
  std::unique_ptr<State> state_;  ///< touched only by the worker thread
  std::thread thread_;
};

}  // namespace parting
