#include "app/worker.h"

#include "core/errors.h"
#include "core/constraint_check.h"
#include "ui/pieces_display.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <functional>

namespace parting {

namespace {
using Clock = std::chrono::steady_clock;

}  // namespace

void SnapshotChannel::publish(std::shared_ptr<const Snapshot> snapshot) {
  std::lock_guard<std::mutex> lock(mutex_);
  latest_ = std::move(snapshot);
  generation_.store(latest_->generation, std::memory_order_release);
}

std::shared_ptr<const Snapshot> SnapshotChannel::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

struct OptimizationWorker::Pending {
  std::optional<std::shared_ptr<const PreparedMesh>> mesh;
  std::optional<PipelineOptions> options;
  uint64_t optionsVersion = 0;
  std::optional<std::pair<UserConstraints, uint64_t>> constraints;
  std::optional<std::pair<std::vector<int>, std::vector<Vec3>>> restore;
  std::optional<std::string> exportDir;
  bool run = false, stop = false, restart = false, deform = false, pieces = false, stopPieces = false, quit = false;
  bool any() const {
    return mesh || options || constraints || restore || exportDir || run || stop || restart || deform || pieces ||
           stopPieces || quit;
  }
};

struct OptimizationWorker::State {
  std::shared_ptr<const PreparedMesh> mesh;
  PipelineOptions options;
  bool haveOptions = false;
  UserConstraints constraints;
  uint64_t constraintsVersion = 0, optionsVersion = 0;
  std::vector<Vec3> directions;
  std::shared_ptr<const std::vector<CandidateSet>> sets;
  std::shared_ptr<const std::vector<Vec3>> setDirections;
  std::unique_ptr<AlphaExpansionSolver> solver;
  std::optional<std::pair<std::vector<int>, std::shared_ptr<const std::vector<Vec3>>>> restore;
  bool needSets = false, running = false, converged = false, needDeform = false, randomStart = true;
  bool deformAsked = false;  ///< the user asked for the deformation (not the one after convergence)
  bool checkFeasibility = false;
  std::optional<std::string> exportDir;
  std::shared_ptr<const DeformedResult> deformed;
  std::shared_ptr<const DeformedDisplay> deformedDisplay;
  std::vector<int> deformedLabels;  ///< the labeling `deformed` was made from
  PipelineOptions deformedWith;     ///< and the options (deformationDiffers)
  std::vector<int> deformedPartLabels;  ///< partLabels(*deformed) when small parts joined, else empty
  bool randomLabeling = false;  ///< the solver's labeling is a random start, not yet through one expansion cycle
  bool needPieces = false;   ///< make the pieces of the current deformation
  bool wantPieces = false;   ///< the user asked for pieces: remake them after every deformation
  bool piecesStale = false;
  std::shared_ptr<const PiecesDisplay> pieces;
  int64_t expansions = 0;
  // Label removal (AlphaExpansionSolver::tryRemoveLabel), one trial per pass
  // of the loop so that an edit is taken between trials and cancels the one
  // running. An expansion drops a label only when all its faces switch to one
  // alpha, so the editor's live search tries removals as the CLI's search
  // does (Sec 5.2's label costs): at convergence, and first after λ rises.
  std::vector<int> removalQueue;     ///< labels still to try, smallest first
  bool removalSettles = false;       ///< the queue was filled at convergence: emptied in vain, the search is settled
  bool removalImproved = false;      ///< a trial of the current queue removed its label
  std::vector<int> removalFailedAt;  ///< a labeling whose every trial failed (not tried again at its convergence)

  /// The labeling problem changed (energy, sets or labeling): trials chosen
  /// or failed before it say nothing about it.
  void forgetRemovals() {
    removalQueue.clear();
    removalFailedAt.clear();
    removalImproved = false;
  }
  std::string stage = "idle";
  double progress = 0.0, stageSeconds = 0.0;
  std::deque<LogEntry> messages;
  uint64_t messageSequence = 0, generation = 0;
  Clock::time_point lastPublish;
  std::mutex publishMutex;  ///< progress callbacks publish from pool threads
  std::shared_ptr<const DisplayParts> shownParts;  ///< parts of the last snapshot, of:
  std::vector<int> shownLabels;                    ///< its labels
  std::shared_ptr<const std::vector<Vec3>> shownDirections;  ///< and its label directions

  void log(LogEntry::Level level, const std::string& text, std::vector<int> faces = {}) {
    messages.push_back({level, text, std::move(faces), ++messageSequence});
    if (messages.size() > 100) messages.pop_front();
  }
  bool hasWork() const {
    // Stopped means stopped: the sets are only (re)computed for a run, a deformation or an export.
    const bool wanted = running || needDeform || exportDir || needPieces;
    return mesh && ((needSets && wanted) || needDeform || exportDir || needPieces || (checkFeasibility && sets) ||
                    (running && sets));
  }
};

OptimizationWorker::OptimizationWorker(const WorkerOptions& options)
    : options_(options), pending_(std::make_unique<Pending>()), state_(std::make_unique<State>()) {
  auto first = std::make_shared<Snapshot>();
  first->stage = "idle";
  channel_.publish(first);
  thread_ = std::thread([this] { loop(); });
}

OptimizationWorker::~OptimizationWorker() {
  post([](Pending& p) { p.quit = true; }, true);
  thread_.join();
}

void OptimizationWorker::post(const std::function<void(Pending&)>& edit, bool cancel) {
  {
    // The flags are raised under the lock: the worker clears them when it
    // takes the pending edits, so a flag can never cancel the edit it came with.
    std::lock_guard<std::mutex> lock(mutex_);
    edit(*pending_);
    if (cancel) cancel_.store(true);
    cancelOnEdit_.store(true);
  }
  wake_.notify_one();
}

void OptimizationWorker::setMesh(std::shared_ptr<const PreparedMesh> mesh) {
  post([&](Pending& p) { p = Pending{}, p.mesh = std::move(mesh); }, true);
}
void OptimizationWorker::setOptions(const PipelineOptions& options, uint64_t version, bool run) {
  post(
      [&](Pending& p) {
        p.options = options;
        p.optionsVersion = version;
        if (run) p.run = true, p.stop = false;
      },
      true);
}
void OptimizationWorker::setConstraints(const UserConstraints& constraints, uint64_t version, bool run) {
  post(
      [&](Pending& p) {
        p.constraints = std::make_pair(constraints, version);
        if (run) p.run = true, p.stop = false;
      },
      false);
}
void OptimizationWorker::restoreLabeling(std::vector<int> labels, std::vector<Vec3> directions) {
  post([&](Pending& p) { p.restore = std::make_pair(std::move(labels), std::move(directions)); }, false);
}
void OptimizationWorker::run() {
  post([](Pending& p) { p.run = true, p.stop = false; }, false);
}
void OptimizationWorker::stop() {
  post([](Pending& p) { p.stop = true, p.run = false; }, true);
}
void OptimizationWorker::restart() {
  post([](Pending& p) { p.restart = true; }, true);
}
void OptimizationWorker::deform() {
  post([](Pending& p) { p.deform = true; }, false);
}
void OptimizationWorker::makePieces() {
  post([](Pending& p) { p.pieces = true, p.stopPieces = false; }, false);
}
void OptimizationWorker::stopPieces() {
  post([](Pending& p) { p.stopPieces = true, p.pieces = false; }, false);
}
void OptimizationWorker::exportTo(const std::string& dir) {
  post([&](Pending& p) { p.exportDir = dir; }, false);
}

bool OptimizationWorker::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !pending_->any() && !busy_.load();
}

namespace {

/// Session labels (into `directions`) -> candidate-set labels: face f gets the
/// set that contains it and has the same direction. Empty if any face fails.
std::vector<int> matchLabels(const std::vector<int>& labels, const std::vector<Vec3>& directions,
                             const std::vector<CandidateSet>& sets) {
  std::vector<int> out(labels.size(), -1);
  for (size_t s = 0; s < sets.size(); ++s) {
    for (int f : sets[s].faces) {
      if (f >= static_cast<int>(labels.size()) || out[f] >= 0) continue;
      const int l = labels[f];
      if (l >= 0 && l < static_cast<int>(directions.size()) &&
          (directions[l] - sets[s].direction).norm() < 1e-9) {
        out[f] = static_cast<int>(s);
      }
    }
  }
  for (int l : out)
    if (l < 0) return {};
  return out;
}

bool setsAffected(const PipelineOptions& a, const PipelineOptions& b) {
  // --process print has its own sets (Eq. 17) and seam cost (Eq. 18); the other processes share the paper's.
  const bool printA = a.process == Process::Print, printB = b.process == Process::Print;
  const bool printChanged = printA != printB || (printA && (a.print.overhangAngle != b.print.overhangAngle ||
                                                            a.print.baseTolerance != b.print.baseTolerance));
  return a.gamma != b.gamma || a.directions != b.directions || a.refineDirections != b.refineDirections ||
         a.buildVolume != b.buildVolume || printChanged;
}

// Options that change the deformation of a labeling (deformAndRemesh, absorbSmallParts) but not the labeling.
bool deformationDiffers(const PipelineOptions& a, const PipelineOptions& b) {
  return a.arapIterations != b.arapIterations || a.deform != b.deform || a.smallPartShare != b.smallPartShare ||
         a.maxPartDeviation != b.maxPartDeviation;
}

}  // namespace

void OptimizationWorker::loop() {
  State& s = *state_;
  auto snapshot = [&](bool force) {
    std::lock_guard<std::mutex> lock(s.publishMutex);
    const auto now = Clock::now();
    if (!force && std::chrono::duration<double>(now - s.lastPublish).count() < options_.publishInterval) return;
    s.lastPublish = now;
    auto snap = std::make_shared<Snapshot>();
    snap->generation = ++s.generation;
    snap->stage = s.stage;
    snap->progress = s.progress;
    snap->running = s.running;
    snap->converged = s.converged;
    snap->setsReady = s.sets != nullptr;
    snap->setCount = s.sets ? static_cast<int>(s.sets->size()) : 0;
    if (s.solver) {
      snap->labels = s.solver->labels();
      snap->labelDirections = s.setDirections;
      snap->energy = s.solver->energy();
      if (s.converged && snap->energy.hard > 0) snap->hardViolations = s.solver->violatingFaces();
    } else if (s.restore) {
      snap->labels = s.restore->first;
      snap->labelDirections = s.restore->second;
    }
    if (s.mesh && !snap->labels.empty() && snap->labelDirections) {
      // The parts cost ~30 ms at 400k faces; many snapshots (an edit taken,
      // a stage, a failed expansion) show the labeling of the last one.
      // Once deformed, the parts are those of the deformation: small parts
      // may have joined a neighbour there (absorbSmallParts), as in export.
      const bool absorbed = !s.deformedPartLabels.empty() && s.deformedLabels == snap->labels;
      const std::vector<int>& labels = absorbed ? s.deformedPartLabels : snap->labels;
      const bool same = s.shownParts && s.shownLabels == labels && s.shownDirections == snap->labelDirections;
      if (!same) {
        s.shownParts = std::make_shared<const DisplayParts>(computeDisplayParts(
            s.mesh->loaded.mesh, s.mesh->topology, s.mesh->normals, labels, *snap->labelDirections));
        s.shownLabels = labels;
        s.shownDirections = snap->labelDirections;
      }
      snap->parts = s.shownParts;
    }
    snap->expansions = s.expansions;
    snap->deformed = s.deformed;
    snap->deformedDisplay = s.deformedDisplay;
    snap->pieces = s.pieces;
    snap->piecesStale = s.piecesStale;
    snap->constraintsVersion = s.constraintsVersion;
    snap->optionsVersion = s.optionsVersion;
    snap->messages.assign(s.messages.begin(), s.messages.end());
    snap->stageSeconds = s.stageSeconds;
    channel_.publish(std::move(snap));
  };
  Progress progress;
  progress.cancel = &cancel_;
  progress.onReport = [&](const std::string& stage, double fraction) {
    {
      std::lock_guard<std::mutex> lock(s.publishMutex);
      s.progress = fraction;
      (void)stage;
    }
    snapshot(false);
  };

  auto applyEdits = [&](Pending& p) {
    // The trials were chosen for the labeling and energy before this edit
    // (options that change neither, such as the mold's, keep them).
    if (p.mesh || p.constraints || p.restore || p.restart) s.forgetRemovals();
    if (p.mesh) {
      s.mesh = *p.mesh;
      s.shownParts.reset();  // parts of another mesh, whatever their labels
      s.sets.reset();
      s.setDirections.reset();
      s.solver.reset();
      s.deformed.reset();
      s.deformedPartLabels.clear();
      s.deformedDisplay.reset();
      s.pieces.reset();
      s.needPieces = s.wantPieces = s.piecesStale = false;
      s.restore.reset();
      s.constraints = {};
      if (s.mesh) s.constraints.resize(s.mesh->loaded.mesh.numFaces());
      s.needSets = s.mesh != nullptr;
      s.running = s.converged = s.needDeform = false;
      s.randomStart = true;
      s.expansions = 0;
    }
    if (p.options) {
      const PipelineOptions before = s.options;
      s.options = *p.options;
      s.optionsVersion = p.optionsVersion;
      if (!s.haveOptions || setsAffected(before, s.options)) {
        if (s.haveOptions && s.sets) s.log(LogEntry::Level::Info, "parameters changed: recomputing the candidate sets");
        s.needSets = s.mesh != nullptr;
        s.solver.reset();
        s.sets.reset();
        s.forgetRemovals();
        s.randomStart = true;
        s.converged = false;  // a snapshot of the new options must not say converged
      } else if (s.solver && before.lambda != s.options.lambda) {
        s.solver->setLambda(s.options.lambda);  // Sec 5.3: continue from the current labeling
        s.converged = false;
        s.forgetRemovals();
        // A dearer label is what a removal saves: try those first (the
        // expansions after them may take seconds on a large mesh, and on
        // their own rarely drop a label).
        if (s.options.lambda > before.lambda) s.removalQueue = s.solver->labelsBySize(), s.removalSettles = false;
      }
      if (s.solver && before.shell != s.options.shell) {  // a different problem: rebuild, keep the labels
        const std::vector<int> labels = s.solver->labels();
        s.solver = std::make_unique<AlphaExpansionSolver>(makeProblem(*s.mesh, *s.sets, s.constraints, s.options));
        s.solver->setLabeling(labels, s.options.seed);
        s.converged = false;
        s.forgetRemovals();
      }
      // The shown deformation is of other ARAP or small-part settings: made
      // again where the worker deforms by itself (settle).
      if (s.deformed && s.converged && options_.autoDeform && deformationDiffers(s.deformedWith, s.options))
        s.needDeform = true;
      s.haveOptions = true;
      if (s.pieces) s.piecesStale = true;
      if (s.wantPieces) s.needPieces = true;  // a wall or tool change needs no new labeling
    }
    if (p.constraints) {
      s.constraints = p.constraints->first;
      s.constraintsVersion = p.constraints->second;
      if (s.solver) s.solver->setConstraints(s.constraints);
      s.converged = false;
      s.checkFeasibility = true;
    }
    if (p.restore) {
      s.restore = std::make_pair(std::move(p.restore->first),
                                 std::make_shared<const std::vector<Vec3>>(std::move(p.restore->second)));
      s.randomStart = false;
    }
    if (p.restart) {
      s.solver.reset();
      s.restore.reset();
      s.randomStart = true;
      s.running = true;
      s.expansions = 0;
    }
    if (p.run) s.running = true;
    if (p.stop) s.running = s.needPieces = false;
    if (p.deform) s.needDeform = s.deformAsked = true;
    if (p.pieces) s.wantPieces = true, s.needPieces = !s.pieces || s.piecesStale;  // current ones are kept
    if (p.stopPieces) s.needPieces = s.wantPieces = false;
    if (p.exportDir) s.exportDir = p.exportDir;
  };

  auto timed = [&](const char* stage, const std::function<void()>& work) {
    s.stage = stage;
    s.progress = 0.0;
    snapshot(true);
    const auto t0 = Clock::now();
    work();
    s.stageSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    s.progress = 1.0;
  };

  auto computeSets = [&] {
    timed("candidate sets", [&] {
      Candidates c = computeCandidates(*s.mesh, s.options, progress);
      s.directions = std::move(c.directions);
      s.sets = std::make_shared<const std::vector<CandidateSet>>(std::move(c.sets));
    });
    auto directions = std::make_shared<std::vector<Vec3>>();
    for (const CandidateSet& c : *s.sets) directions->push_back(c.direction);
    s.setDirections = directions;
    s.needSets = false;
    s.checkFeasibility = true;
    s.log(LogEntry::Level::Info, std::to_string(s.directions.size()) + " directions, " +
                                     std::to_string(s.sets->size()) + " candidate sets (" +
                                     std::to_string(s.stageSeconds).substr(0, 5) + " s)");
  };

  auto createSolver = [&] {
    s.solver = std::make_unique<AlphaExpansionSolver>(
        AlphaExpansionSolver::prepare(makeProblem(*s.mesh, *s.sets, s.constraints, s.options), progress));
    std::vector<int> start;
    if (!s.randomStart && s.restore) start = matchLabels(s.restore->first, *s.restore->second, *s.sets);
    if (!start.empty()) {
      s.solver->setLabeling(start, s.options.seed);
      s.log(LogEntry::Level::Info, "continuing from the session's labeling");
    } else {
      if (s.restore) s.log(LogEntry::Level::Warning, "the session's labeling does not fit the new sets: restarting");
      s.solver->initializeRandom(s.options.seed);
    }
    s.randomLabeling = start.empty();
    s.restore.reset();
    s.converged = false;
  };

  auto settle = [&] {
    s.converged = true;
    s.randomLabeling = false;
    s.running = false;
    s.stage = "converged";
    s.progress = 1.0;
    const Energy e = s.solver->energy();
    if (e.hard > 0) {
      s.log(LogEntry::Level::Warning,
            "infeasible constraints: " + std::to_string(e.hard) + " hard terms remain (faces framed)",
            s.solver->violatingFaces());
    } else if (options_.autoDeform) {
      s.needDeform = true;
    }
  };

  auto step = [&] {
    s.stage = "expansion";
    const ExpansionStep result = s.solver->step();
    ++s.expansions;
    if (s.expansions >= static_cast<int64_t>(s.sets->size())) s.randomLabeling = false;  // a full cycle done
    s.progress = 0.0;
    if (result.converged) {
      // Label removal among hard terms could only trade one for another: not tried.
      const bool tryRemovals = s.solver->energy().hard == 0 && s.solver->labels() != s.removalFailedAt;
      s.removalQueue = tryRemovals ? s.solver->labelsBySize() : std::vector<int>{};
      s.removalSettles = true;
      s.removalImproved = false;
      if (s.removalQueue.size() < 2) s.removalQueue.clear(), settle();
      else s.stage = "label removal";
    }
    snapshot(result.converged || result.improved);
  };

  // One trial from the queue. As in removeLabels, the pass goes on after a
  // removal (a later label may go too; an emptied one fails at once); when
  // one succeeded, the expansions go on from the new labeling afterwards and
  // the next convergence tries again.
  auto removalStep = [&] {
    s.stage = "label removal";
    Progress trialProgress = progress;
    trialProgress.cancel = &cancelOnEdit_;  // any edit stops the trial; it restores the labeling
    const int label = s.removalQueue.front();
    bool removed = false;
    try {
      removed = s.solver->tryRemoveLabel(label, trialProgress);
    } catch (const Cancelled&) {
      return;  // the labeling is as it was; the edit decides whether the trial still counts
    }
    s.removalQueue.erase(s.removalQueue.begin());
    if (removed) {
      s.removalImproved = true;
      s.converged = false;
      s.log(LogEntry::Level::Info, "label removal: a part's faces went to its neighbours (lower energy)");
    }
    if (s.removalQueue.empty() && !s.removalImproved) {
      s.removalFailedAt = s.solver->labels();
      if (s.removalSettles) settle();
    }
    snapshot(true);
  };

  // A reopened session has a labeling but no solver until something needs one.
  auto ensureSolver = [&] {
    if (!s.solver && s.sets && s.restore) createSolver();
    return s.solver != nullptr;
  };

  auto deformNow = [&](const Progress& stageProgress) {
    if (!ensureSolver()) {
      s.needDeform = false;
      return;
    }
    std::vector<int> labels = s.solver->labels();
    timed("deform", [&] {
      s.deformed = std::make_shared<const DeformedResult>(absorbSmallParts(
          *s.mesh, *s.sets, labels, s.constraints, s.options,
          deformAndRemesh(*s.mesh, *s.sets, labels, s.constraints, s.options, stageProgress), stageProgress));
    });
    s.deformedLabels = std::move(labels);
    s.deformedWith = s.options;
    s.deformedPartLabels = s.deformed->absorbedParts > 0 ? partLabels(*s.deformed) : std::vector<int>{};
    s.deformedDisplay = std::make_shared<const DeformedDisplay>(makeDeformedDisplay(*s.deformed, minFacing(s.options)));
    s.needDeform = s.deformAsked = false;
    s.stage = s.converged ? "converged" : "idle";
    s.log(LogEntry::Level::Info, "deformed: " + std::to_string(s.deformed->violatingBefore) + " -> " +
                                     std::to_string(s.deformed->violatingAfterArap) + " faces violate (C1), " +
                                     std::to_string(s.deformed->remeshedFaces) + " remeshed");
    if (s.deformed->absorbedParts > 0)
      s.log(LogEntry::Level::Info, std::to_string(s.deformed->absorbedParts) + " small parts (" +
                                       std::to_string(s.deformed->absorbedFaces) + " faces) joined a neighbour");
    for (const std::string& f : s.deformed->failures) s.log(LogEntry::Level::Warning, f);
    if (s.pieces) s.piecesStale = true;
    if (s.wantPieces) s.needPieces = true;
  };

  // The current labeling and its deformation as runPipeline would return them,
  // with the process stage run (issue #5): what export writes and the pieces view shows.
  auto processResult = [&](const Progress& stageProgress) {
    if (!s.deformed || s.deformedLabels != s.solver->labels() || deformationDiffers(s.deformedWith, s.options))
      deformNow(stageProgress);
    PipelineResult result;
    result.options = s.options;
    result.directions = s.directions;
    result.sets = *s.sets;
    result.segmentation.labels = s.solver->labels();
    result.segmentation.energy = s.solver->energy();
    result.segmentation.stats = s.solver->stats();
    result.deformed = *s.deformed;
    runProcessStage(*s.mesh, result, stageProgress);
    return result;
  };

  auto publishPieces = [&](const PipelineResult& result) {
    s.pieces = std::make_shared<const PiecesDisplay>(makePiecesDisplay(result));
    s.piecesStale = false;
    for (const SummaryLine& line : s.pieces->summary) {
      if (line.problem) s.log(LogEntry::Level::Warning, line.text);
    }
    if (!s.pieces->summary.empty()) s.log(LogEntry::Level::Info, s.pieces->summary.back().text);
  };

  auto exportNow = [&] {
    const std::string dir = *s.exportDir;
    s.exportDir.reset();
    if (!ensureSolver()) {
      s.log(LogEntry::Level::Error, "export: nothing to export yet (run the optimization first)");
      return;
    }
    const PipelineResult result = processResult(progress);
    timed("export", [&] { writeOutputDirectory(dir, *s.mesh, result, s.mesh->loaded.path.empty()); });
    if (result.options.process != Process::Surface) publishPieces(result);
    s.needPieces = false;
    s.stage = "idle";
    s.log(LogEntry::Level::Info, "exported to " + dir);
  };

  auto piecesNow = [&] {
    s.needPieces = false;
    if (s.options.process == Process::Surface) {
      s.log(LogEntry::Level::Info, "pieces: the surface process makes no solids; choose mold, mill or print");
      s.wantPieces = false;
      s.pieces.reset();
      return;
    }
    if (!ensureSolver()) {
      s.log(LogEntry::Level::Error, "pieces: nothing to make yet (run the optimization first)");
      return;
    }
    if (s.randomLabeling) {
      // Thousands of one-face parts would take minutes to mold and show nothing useful.
      s.log(LogEntry::Level::Error, "pieces: the labeling is a random start (a session's labeling that does not fit "
                                    "the candidate sets restarts); run the optimization first");
      return;
    }
    // Any edit cancels this stage (the deformation it may need included), so painting never waits for it.
    Progress stageProgress = progress;
    stageProgress.cancel = &cancelOnEdit_;
    std::optional<PipelineResult> result;
    timed("pieces", [&] { result = processResult(stageProgress); });
    publishPieces(*result);
    s.needPieces = false;  // a deformation made on the way asks for pieces: these are they
    s.stage = s.converged ? "converged" : "idle";
  };

  while (true) {
    Pending edits;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return pending_->any() || s.hasWork(); });
      edits = std::move(*pending_);
      *pending_ = Pending{};
      cancel_.store(false);
      cancelOnEdit_.store(false);
      busy_.store(true);
    }
    if (edits.quit) break;
    try {
      applyEdits(edits);
      if (edits.any()) snapshot(true);
      if (!s.mesh) {
      } else if (s.needSets && (s.running || s.needDeform || s.exportDir || s.needPieces)) {
        computeSets();
      } else if (s.needSets) {
        s.stage = "stopped";
      } else if (s.checkFeasibility && s.sets && !(s.running && s.solver && s.solver->settling())) {
        // After the moves an edit queued: they answer a stroke, this only warns.
        s.checkFeasibility = false;
        for (const ConstraintIssue& issue : checkConstraintFeasibility(s.mesh->topology, *s.sets, s.constraints)) {
          s.log(LogEntry::Level::Warning, "infeasible: " + issue.message, issue.faces);
        }
      } else if (s.running) {
        if (!s.solver) createSolver();
        if (!s.removalQueue.empty()) removalStep();
        else step();
      } else if (s.needDeform) {
        // A stroke made while the settled labeling deforms is answered at once:
        // the deformation of the old labeling is dropped and runs again when
        // the new one settles.
        Progress deformProgress = progress;
        deformProgress.cancel = &cancelOnEdit_;
        try {
          deformNow(deformProgress);
        } catch (const Cancelled&) {
          // The convergence of the edited problem asks again (not if hard
          // terms remain, nor after a stop); a deformation the user asked for
          // runs again as soon as nothing else is to be done.
          s.stage = "cancelled";
          s.needDeform = s.deformAsked;
          s.log(LogEntry::Level::Info, "deformation stopped by an edit: it runs again when the labeling settles");
        }
      } else if (s.exportDir) {
        exportNow();
      } else if (s.needPieces) {
        piecesNow();
      }
    } catch (const Cancelled&) {
      s.stage = "cancelled";
      s.needPieces = s.wantPieces;  // a cancelled pieces stage runs again after the edit that cancelled it
    } catch (const std::exception& e) {
      s.log(LogEntry::Level::Error, e.what());
      s.running = s.needDeform = s.needSets = s.needPieces = false;
      s.exportDir.reset();
      s.stage = "error";
    }
    snapshot(!s.running);
    busy_.store(false);
  }
}

}  // namespace parting
