// The editor without a window: script parsing, shortcuts, undo/redo of
// strokes and parameters, the brush on the state, the worker's live
// re-optimization after a stroke; and the real editor under Xvfb running a
// scripted session (this test re-runs itself under `xvfb-run -a`).
#include "app/editor.h"
#include "app/editor_script.h"
#include "app/session_io.h"
#include "app/worker.h"
#include "core/errors.h"
#include "core/session.h"
#include "ui/brush_tool.h"
#include "core/constraint_check.h"
#include "core/default_model.h"
#include "ui/panel.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <set>
#include <thread>

namespace parting {
namespace {

using Clock = std::chrono::steady_clock;

std::shared_ptr<const PreparedMesh> prepared(TriMesh mesh) {
  LoadedMesh loaded;
  loaded.mesh = std::move(mesh);
  loaded.inputTriangles = loaded.mesh.numFaces();
  for (int f = 0; f < loaded.mesh.numFaces(); ++f) loaded.inputToFace.push_back(f);
  loaded.flipped.assign(loaded.mesh.F.size(), 0);
  loaded.components = 1;
  return std::make_shared<const PreparedMesh>(prepareMesh(std::move(loaded)));
}

std::shared_ptr<const PreparedMesh> preparedSphere(int rings = 16, int segments = 32) {
  return prepared(test::makeSphere(rings, segments));
}

/// True when no edge of a face with mask[f] separates two labels.
bool noSeamThrough(const MeshTopology& topo, const std::vector<int>& labels, const std::vector<uint8_t>& mask) {
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto [f, g] = topo.edgeFaces[e];
    if (g >= 0 && (mask[f] || mask[g]) && labels[f] != labels[g]) return false;
  }
  return true;
}

bool hasSeamThrough(const MeshTopology& topo, const std::vector<int>& labels, const std::vector<uint8_t>& mask) {
  return !noSeamThrough(topo, labels, mask);
}

TEST(EditorScript, ParsesAndRejectsUnknownCommands) {
  const std::string dir = test::scratchDir("editor_script");
  std::ofstream(dir + "/ok.txt") << "# comment\nset lambda 100\nbrush no-seam\norbit 90 0.5\nwait 0.1\nquit\n";
  EXPECT_NO_THROW(EditorScript::load(dir + "/ok.txt"));
  std::ofstream(dir + "/bad.txt") << "set lambda 100\nfly away\n";
  try {
    EditorScript::load(dir + "/bad.txt");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EditorScript::load(dir + "/missing.txt"), InputError);
}

TEST(EditorState, ShortcutsAndOptionUndo) {
  EditorState s;
  setMesh(s, preparedSphere(), "");
  EXPECT_TRUE(applyShortcut(s, 'W', false, false));
  EXPECT_TRUE(s.view.wireframe);
  EXPECT_TRUE(applyShortcut(s, 'B', false, false));
  EXPECT_EQ(s.brush.mode, BrushMode::NoSeam);
  EXPECT_TRUE(applyShortcut(s, '3', false, false));
  EXPECT_EQ(s.requests.standardView, "+y");
  EXPECT_FALSE(applyShortcut(s, 'Q', false, false));
  const PipelineOptions before = s.options;
  s.options.lambda = 5.0;
  commitOptionsChange(s, before, "lambda");
  EXPECT_TRUE(s.requests.optionsChanged);
  applyShortcut(s, 'Z', true, false);
  EXPECT_EQ(s.options.lambda, before.lambda);
  applyShortcut(s, 'Y', true, false);
  EXPECT_EQ(s.options.lambda, 5.0);
}

// The view re-renders only when what it shows changed: a snapshot with the
// same labeling (a new energy, a new stage) keeps the face data's version.
TEST(SceneSync, NewFaceDataOnlyWhenTheShownLabelingOrMasksChange) {
  EditorState s;
  setMesh(s, preparedSphere(16, 32), "");
  const int n = s.mesh->loaded.mesh.numFaces();
  auto snapshotWith = [&](int splitFace, uint64_t generation) {
    auto parts = std::make_shared<DisplayParts>();
    for (int f = 0; f < n; ++f) parts->facePart.push_back(f < splitFace ? 0 : 1);
    parts->directions = {Vec3::UnitZ(), -Vec3::UnitZ()};
    auto snap = std::make_shared<Snapshot>();
    snap->generation = generation;
    snap->parts = parts;
    return snap;
  };
  SceneSync sync;
  Scene scene;
  s.snapshot = snapshotWith(n / 2, 1);
  sync.update(s, scene);
  ASSERT_EQ(static_cast<int>(scene.original.faceData.size()), n);
  EXPECT_TRUE(scene.original.closed) << "the sphere is closed and faces out";
  const uint64_t first = scene.original.faceDataVersion;
  s.snapshot = snapshotWith(n / 2, 2);  // same labels, new objects
  sync.update(s, scene);
  EXPECT_EQ(scene.original.faceDataVersion, first);
  s.snapshot = snapshotWith(n / 2 + 7, 3);
  sync.update(s, scene);
  EXPECT_NE(scene.original.faceDataVersion, first);
  EXPECT_EQ(scene.original.faceData[n / 2] & kPartMask, 0u);
  const uint64_t second = scene.original.faceDataVersion;
  s.constraints.noSeam.assign(n, 0);
  s.constraints.noSeam[3] = 1;
  s.constraintsVersion = newVersion();
  sync.update(s, scene);
  EXPECT_NE(scene.original.faceDataVersion, second);
  EXPECT_TRUE(scene.original.faceData[3] & kFaceNoSeam);
}

TEST(BrushTool, PaintEraseUndoRedo) {
  EditorState s;
  setMesh(s, preparedSphere(32, 64), "");
  BrushTool brush;
  brush.attach(s);
  s.brush.mode = BrushMode::NoSeam;
  s.brush.radius = 0.3;
  const Ray ray{Vec3(3, 0, 0), Vec3(-1, 0, 0)};
  brush.begin(s, false);
  EXPECT_TRUE(brush.paint(s, ray));
  brush.end(s);
  const std::vector<uint8_t> painted = s.constraints.noSeam;
  const int count = static_cast<int>(std::count(painted.begin(), painted.end(), 1));
  EXPECT_GT(count, 10);
  EXPECT_TRUE(s.requests.constraintsChanged);
  // Erasing part of it, then undoing twice, restores the empty mask; redo repaints.
  s.brush.radius = 0.1;
  brush.begin(s, true);
  brush.paint(s, ray);
  brush.end(s);
  EXPECT_LT(std::count(s.constraints.noSeam.begin(), s.constraints.noSeam.end(), 1), count);
  undoEdit(s);
  EXPECT_EQ(s.constraints.noSeam, painted);
  undoEdit(s);
  EXPECT_EQ(std::count(s.constraints.noSeam.begin(), s.constraints.noSeam.end(), 1), 0);
  redoEdit(s);
  EXPECT_EQ(s.constraints.noSeam, painted);
  // A miss paints nothing.
  brush.begin(s, false);
  EXPECT_FALSE(brush.paint(s, Ray{Vec3(3, 3, 3), Vec3(1, 0, 0)}));
  brush.end(s);
  EXPECT_EQ(s.undo.position(), 1u);
}

TEST(ConstraintCheck, FlagsRegionsNoSetContains) {
  const auto mesh = preparedSphere();
  std::vector<CandidateSet> sets(2);
  sets[0].direction = Vec3::UnitZ();
  sets[1].direction = -Vec3::UnitZ();
  for (int f = 0; f < mesh->unit.numFaces(); ++f) {
    CandidateSet& set = mesh->normals[f].z() >= 0 ? sets[0] : sets[1];
    set.faces.push_back(f);
    set.flags.push_back(0);
  }
  UserConstraints c;
  c.resize(mesh->unit.numFaces());
  c.noSeam[sets[0].faces[0]] = 1;  // a cap face: its region stays inside the upper set
  EXPECT_TRUE(checkConstraintFeasibility(mesh->topology, sets, c).empty());
  for (int f = 0; f < mesh->unit.numFaces(); ++f) c.noSeam[f] = std::abs(mesh->normals[f].z()) < 0.2;  // the equator band
  const auto issues = checkConstraintFeasibility(mesh->topology, sets, c);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_FALSE(issues[0].faces.empty());
  EXPECT_NE(issues[0].message.find("no-seam region"), std::string::npos);
}

/// Waits until the idle worker's snapshot says converged and `matches` (or times out).
std::shared_ptr<const Snapshot> waitConvergedWhere(const OptimizationWorker& worker,
                                                   const std::function<bool(const Snapshot&)>& matches,
                                                   double timeout) {
  const auto start = Clock::now();
  while (std::chrono::duration<double>(Clock::now() - start).count() < timeout) {
    auto snap = worker.latest();
    if (snap->converged && matches(*snap) && worker.idle()) return snap;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return nullptr;
}

/// Waits until the worker converged for constraint version `version` (or times out).
std::shared_ptr<const Snapshot> waitConverged(const OptimizationWorker& worker, uint64_t version, double timeout) {
  return waitConvergedWhere(worker, [&](const Snapshot& s) { return s.constraintsVersion == version; }, timeout);
}

PipelineOptions fastOptions() {
  PipelineOptions o;
  o.directions = 60;
  o.restarts = 1;
  o.arapIterations = 2;
  return o;
}

TEST(Worker, StrokeAcrossASeamIsHonouredIncrementally) {
  const auto mesh = preparedSphere(24, 48);
  OptimizationWorker worker(WorkerOptions{false, 0.01});
  worker.setMesh(mesh);
  worker.setOptions(fastOptions());
  UserConstraints c;
  c.resize(mesh->unit.numFaces());
  worker.setConstraints(c, 1);
  worker.run();
  auto snap = waitConverged(worker, 1, 120);
  ASSERT_TRUE(snap) << "no convergence; stage " << worker.latest()->stage;
  ASSERT_EQ(snap->energy.hard, 0);
  const std::vector<int> first = snap->labels;
  ASSERT_TRUE(snap->parts);
  ASSERT_GE(snap->parts->faceCounts.size(), 2u) << "a sphere needs at least two height fields";
  // Paint a brush disc centred on a seam edge.
  int seamFace = -1;
  for (int e = 0; e < mesh->topology.numEdges() && seamFace < 0; ++e) {
    const auto [f, g] = mesh->topology.edgeFaces[e];
    if (g >= 0 && first[f] != first[g]) seamFace = f;
  }
  ASSERT_GE(seamFace, 0);
  BrushFill fill(mesh->unit, mesh->topology);
  const Face& t = mesh->unit.F[seamFace];
  const Vec3 center = (mesh->unit.V[t[0]] + mesh->unit.V[t[1]] + mesh->unit.V[t[2]]) / 3.0;
  for (int f : fill.facesWithin(seamFace, center, 0.06)) c.noSeam[f] = 1;
  ASSERT_TRUE(hasSeamThrough(mesh->topology, first, c.noSeam));
  worker.setConstraints(c, 2);
  worker.run();
  snap = waitConverged(worker, 2, 120);
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->energy.hard, 0);
  EXPECT_TRUE(noSeamThrough(mesh->topology, snap->labels, c.noSeam));
  // Export writes the CLI's output directory for the current labeling.
  const std::string out = test::scratchDir("worker_export") + "/out";
  worker.exportTo(out);
  const auto exportStart = Clock::now();
  while (!worker.idle() && std::chrono::duration<double>(Clock::now() - exportStart).count() < 120)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_TRUE(std::ifstream(out + "/result.json").good()) << worker.latest()->stage;
  EXPECT_TRUE(std::ifstream(out + "/labels.txt").good());
  ASSERT_TRUE(worker.latest()->deformed) << "export deforms first";
  // Stop is honoured quickly even while the worker is busy recomputing sets.
  PipelineOptions o = fastOptions();
  o.gamma = 0.02;
  o.directions = 2000;  // long enough to be interrupted
  worker.setOptions(o);
  worker.run();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_FALSE(worker.idle()) << "the worker should still be recomputing the sets";
  const auto t0 = Clock::now();
  worker.stop();
  while (!worker.idle()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const double stopSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("worker stopped in %.1f ms\n", stopSeconds * 1e3);
  EXPECT_LT(stopSeconds, 0.1 * test::kSanitizerSlowdown) << "the UI must be able to stop the worker within 100 ms";
}

/// Waits until the worker converged for options version `version` (or times out).
std::shared_ptr<const Snapshot> waitConvergedOptions(const OptimizationWorker& worker, uint64_t version,
                                                     double timeout) {
  return waitConvergedWhere(worker, [&](const Snapshot& s) { return s.optionsVersion == version; }, timeout);
}

int partsOf(const std::vector<int>& labels) {
  return static_cast<int>(std::set<int>(labels.begin(), labels.end()).size());
}

// Raising lambda in the editor merges parts as the CLI's search would: the
// worker tries label removal (which no single expansion makes) after the
// change and at convergence, so its settled labeling is one that removeLabels
// (the CLI's last step) cannot improve.
TEST(Worker, RaisingLambdaRemovesLabelsLikeTheCommandLine) {
  const auto path = test::sharedMesh("spot.ply");
  if (!path) GTEST_SKIP() << "../shared/meshes/spot.ply not found";
  const auto mesh = std::make_shared<const PreparedMesh>(prepareMesh(loadMesh(*path)));
  OptimizationWorker worker(WorkerOptions{false, 0.01});
  worker.setMesh(mesh);
  PipelineOptions o = fastOptions();
  o.lambda = 0.0;
  worker.setOptions(o, 1, true);
  auto snap = waitConvergedOptions(worker, 1, 300);
  ASSERT_TRUE(snap) << "no convergence; stage " << worker.latest()->stage;
  const int cheapParts = partsOf(snap->labels);
  const uint64_t seen = snap->messages.empty() ? 0 : snap->messages.back().sequence;
  o.lambda = 1000.0;
  worker.setOptions(o, 2, true);
  snap = waitConvergedOptions(worker, 2, 300);
  ASSERT_TRUE(snap) << "no convergence; stage " << worker.latest()->stage;
  ASSERT_EQ(snap->energy.hard, 0);
  const int dearParts = partsOf(snap->labels);
  int removalMessages = 0;
  for (const LogEntry& m : snap->messages)
    removalMessages += m.sequence > seen && m.text.find("label removal") != std::string::npos;
  std::printf("labels used: %d at lambda 0, %d at lambda 1000 (%d removals after the change)\n", cheapParts,
              dearParts, removalMessages);
  EXPECT_LT(dearParts, cheapParts);
  EXPECT_GT(removalMessages, 0) << "the expansions alone merged every part: the test shows nothing";
  // The same problem, solved on from the worker's labeling: no label goes.
  const std::vector<CandidateSet> sets = computeCandidates(*mesh, o).sets;
  UserConstraints none;
  none.resize(mesh->unit.numFaces());
  AlphaExpansionSolver solver(makeProblem(*mesh, sets, none, o));
  solver.setLabeling(snap->labels, o.seed);
  const Energy settled = solver.energy();
  EXPECT_EQ(solver.removeLabels(), 0);
  EXPECT_NEAR(solver.energy().finite(), settled.finite(), 1e-9 * settled.finite());
}

// A stroke made while the settled labeling deforms stops the deformation
// (the stroke is answered at once); the deformation runs again, for the new
// labeling, once that settles.
TEST(Worker, AStrokeStopsTheDeformationWhichRunsAgainAfterIt) {
  const auto mesh = prepared(makeDefaultModel());  // its parts violate (C1) before ARAP
  OptimizationWorker worker;  // deforms by itself after convergence
  worker.setMesh(mesh);
  PipelineOptions o = fastOptions();
  o.arapIterations = 100;  // a deformation long enough to be caught running
  worker.setOptions(o);
  UserConstraints c;
  c.resize(mesh->unit.numFaces());
  worker.setConstraints(c, 1);
  worker.run();
  const auto start = Clock::now();
  std::shared_ptr<const Snapshot> snap;
  while (std::chrono::duration<double>(Clock::now() - start).count() < 120) {
    snap = worker.latest();
    if (snap->stage == "deform") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(snap->stage, "deform") << "the converged labeling should be deforming";
  ASSERT_FALSE(snap->labels.empty());
  // Paint across a seam, as in the test above.
  int seamFace = -1;
  for (int e = 0; e < mesh->topology.numEdges() && seamFace < 0; ++e) {
    const auto [f, g] = mesh->topology.edgeFaces[e];
    if (g >= 0 && snap->labels[f] != snap->labels[g]) seamFace = f;
  }
  ASSERT_GE(seamFace, 0);
  BrushFill fill(mesh->unit, mesh->topology);
  const Face& t = mesh->unit.F[seamFace];
  const Vec3 center = (mesh->unit.V[t[0]] + mesh->unit.V[t[1]] + mesh->unit.V[t[2]]) / 3.0;
  for (int f : fill.facesWithin(seamFace, center, 0.06)) c.noSeam[f] = 1;
  worker.setConstraints(c, 2);
  worker.run();
  snap = waitConverged(worker, 2, 120);
  ASSERT_TRUE(snap);
  EXPECT_TRUE(noSeamThrough(mesh->topology, snap->labels, c.noSeam));
  bool stopped = false;
  for (const LogEntry& e : snap->messages) stopped |= e.text.find("deformation stopped by an edit") == 0;
  EXPECT_TRUE(stopped) << "the running deformation should have been stopped by the stroke";
  ASSERT_TRUE(snap->deformed) << "the new labeling is deformed once it settles";
  ASSERT_TRUE(snap->parts);
  EXPECT_EQ(snap->deformed->facePart, snap->parts->facePart) << "the deformation is of the new labeling";
}

// ARAP iterations or the small-part share change the deformation, not the
// labeling: a settled labeling is deformed again with them, as export would.
TEST(Worker, NewDeformationSettingsDeformTheSettledLabelingAgain) {
  const auto mesh = prepared(makeDefaultModel());
  OptimizationWorker worker;  // deforms by itself after convergence
  worker.setMesh(mesh);
  PipelineOptions o = fastOptions();
  o.smallPartShare = 0.0;
  worker.setOptions(o, 1);
  worker.run();
  auto snap = waitConvergedWhere(worker, [](const Snapshot& s) { return s.deformed != nullptr; }, 120);
  ASSERT_TRUE(snap);
  const auto first = snap->deformed;
  const std::vector<int> labels = snap->labels;
  EXPECT_EQ(first->absorbedParts, 0);
  o.smallPartShare = 0.01;
  o.arapIterations = 3;
  worker.setOptions(o, 2);
  snap = waitConvergedWhere(
      worker, [&](const Snapshot& s) { return s.optionsVersion == 2 && s.deformed && s.deformed != first; }, 120);
  ASSERT_TRUE(snap) << "the settled labeling should be deformed again";
  EXPECT_EQ(snap->labels, labels);
  ASSERT_TRUE(snap->parts);
  EXPECT_EQ(snap->deformed->facePart, snap->parts->facePart);
}

// A stroke that cannot be met, made while the settled labeling deforms:
// the deformation stops and does not run for the infeasible labeling.
TEST(Worker, AnInfeasibleStrokeStopsTheDeformationForGood) {
  const auto mesh = prepared(makeDefaultModel());
  OptimizationWorker worker;
  worker.setMesh(mesh);
  PipelineOptions o = fastOptions();
  o.arapIterations = 100;
  worker.setOptions(o);
  UserConstraints c;
  c.resize(mesh->unit.numFaces());
  worker.setConstraints(c, 1, true);
  const auto start = Clock::now();
  while (worker.latest()->stage != "deform" && std::chrono::duration<double>(Clock::now() - start).count() < 120)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_EQ(worker.latest()->stage, "deform");
  c.noSeam.assign(c.noSeam.size(), 1);  // no seam anywhere: no candidate set holds the whole torus
  worker.setConstraints(c, 2, true);
  const auto snap = waitConverged(worker, 2, 120);
  ASSERT_TRUE(snap);
  EXPECT_GT(snap->energy.hard, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_FALSE(worker.latest()->deformed) << "the infeasible labeling must not be deformed";
  EXPECT_TRUE(worker.idle());
}

// ---- the real editor under Xvfb --------------------------------------------

/// Runs this test binary again under xvfb-run with a filter, returns its exit code.
int rerunUnderXvfb(const std::string& filter) {
  const char* self = "/proc/self/exe";
  char path[4096] = {};
  const ssize_t n = readlink(self, path, sizeof path - 1);
  if (n <= 0) return -1;
  const std::string command = "PARTING_UNDER_XVFB=1 xvfb-run -a -s '-screen 0 1280x1024x24' '" + std::string(path) +
                              "' --gtest_filter=" + filter + " 2>&1";
  int code = -1;
  for (int attempt = 0; attempt < 3; ++attempt) {  // xvfb-run -a races with other servers starting
    std::string output;
    code = test::runCommand(command, &output);
    std::printf("%s\n", output.c_str());
    if (output.find("no display available") == std::string::npos) break;
  }
  return code;
}

TEST(EditorXvfb, ScriptedStrokeAcrossASeam) {
  if (!std::getenv("PARTING_UNDER_XVFB")) {
    if (test::runCommand("command -v xvfb-run >/dev/null") != 0) GTEST_SKIP() << "xvfb-run not installed";
    EXPECT_EQ(rerunUnderXvfb("EditorXvfb.ScriptedStrokeAcrossASeam"), 0);
    return;
  }
  const std::string dir = test::scratchDir("editor_xvfb");
  test::writeMeshFile(dir + "/sphere.obj", test::makeSphere(48, 96));  // 9k faces: preprocessing takes a while
  std::ofstream(dir + "/script.txt") << "# documented in app/editor_script.h\n"
                                        "load "
                                     << dir << "/sphere.obj\n"
                                        "set directions 200\n"
                                        "set lambda 100\n"
                                        "wait_converged 120\n"
                                        "save "
                                     << dir << "/before.json\n"
                                        "orbit 40 0.3\n"
                                        "brush no-seam\n"
                                        "radius 0.03\n"
                                        "stroke_across_seam 5\n"
                                        "wait 0.5\n"
                                        "wait_converged 120\n"
                                        "save "
                                     << dir << "/after.json\n"
                                        "quit\n";
  EditorArgs args;
  args.script = dir + "/script.txt";
  args.frameLog = dir + "/frames.json";
  args.width = 720;  // small: llvmpipe rasterizes every pixel on the CPU
  args.height = 450;
  ASSERT_EQ(runEditor(args), 0);
  const Session before = loadSession(dir + "/before.json");
  const Session after = loadSession(dir + "/after.json");
  const auto mesh = loadPreparedMesh(dir + "/sphere.obj");
  ASSERT_FALSE(after.labels.empty());
  ASSERT_EQ(after.options.lambda, 100.0);
  const std::vector<uint8_t>& painted = after.constraints.noSeam;
  ASSERT_GT(std::count(painted.begin(), painted.end(), 1), 0) << "the stroke painted nothing";
  EXPECT_TRUE(hasSeamThrough(mesh->topology, before.labels, painted)) << "the stroke must cross a seam";
  EXPECT_TRUE(noSeamThrough(mesh->topology, after.labels, painted)) << "re-optimization must honour the stroke";
  nlohmann::json frames;
  std::ifstream(dir + "/frames.json") >> frames;
  std::printf("editor frames: %s\n", frames.dump().c_str());
  EXPECT_GT(frames["frames"].get<int>(), 10);
  EXPECT_GT(frames["orbit_frames"].get<int>(), 2) << "the orbit turns the camera over several frames";
  EXPECT_EQ(frames["edit_converged_ms"].size(), 1u) << "one stroke";
  EXPECT_GE(frames["parameter_converged_ms"].size(), 1u) << "the parameter edits converged";
  // The UI thread's own work (CPU time) stays far below a frame budget while
  // the worker runs. Wall times (without GL, and whole frames including
  // llvmpipe's rasterization) are asserted only when the machine is not
  // oversubscribed: with a load average of several jobs per core, any
  // thread's wall time stretches no matter what it does.
  EXPECT_LT(frames["cpu_p99_ms"].get<double>(), 50.0 * test::kSanitizerSlowdown);
  double load = 0.0;
  std::ifstream("/proc/loadavg") >> load;
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  if (load <= 2.0 * cores) {
    EXPECT_LT(frames["ui_p99_ms"].get<double>(), 50.0 * test::kSanitizerSlowdown) << "the UI thread must stay responsive while the worker runs";
  } else {
    std::printf("load average %.1f on %.0f cores: wall-time bound not asserted\n", load, cores);
  }
  EXPECT_LT(frames["p99_ms"].get<double>(), 2000.0) << "a stalled UI";
}

}  // namespace
}  // namespace parting
