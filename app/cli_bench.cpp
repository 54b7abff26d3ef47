// `parting bench`: per-stage wall/CPU time, peak memory and work counts on one
// mesh, each heavy stage also run by a plain reference implementation in the
// same process (bench/), with the ratio and an agreement check printed.
#include "app/cli_progress.h"
#include "app/commands.h"
#include "bench/reference_alpha_expansion.h"
#include "bench/reference_arap.h"
#include "bench/reference_occlusion.h"
#include "bench/subdivide.h"
#include "core/arap_deform.h"
#include "core/check.h"
#include "core/default_model.h"
#include "core/mrf_io.h"
#include "core/occlusion.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace parting::app {

namespace {

double wallNow() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/// Peak resident set (MiB) since the last reset (Linux: VmHWM, reset through clear_refs).
double peakRssMiB() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
    std::getline(in, key);
  }
  return 0.0;
}
void resetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }

struct Row {
  std::string stage;
  double wall = 0, cpu = 0, peak = 0;
  std::string work;
  double reference = -1;  ///< reference wall time (same work), -1 if none
  std::string agreement;
};

/// Runs `body` `repeats` times; the row gets the median wall time and its CPU time.
template <typename F>
Row measure(const std::string& stage, int repeats, F&& body) {
  std::vector<std::pair<double, double>> runs;
  resetPeakRss();
  for (int r = 0; r < repeats; ++r) {
    const double w0 = wallNow(), c0 = cpuNow();
    body();
    runs.emplace_back(wallNow() - w0, cpuNow() - c0);
  }
  std::sort(runs.begin(), runs.end());
  Row row;
  row.stage = stage;
  row.wall = runs[runs.size() / 2].first;
  row.cpu = runs[runs.size() / 2].second;
  row.peak = peakRssMiB();
  return row;
}

double timeOnce(const std::function<void()>& body) {
  const double w0 = wallNow();
  body();
  return wallNow() - w0;
}

void printTable(const std::vector<Row>& rows) {
  std::printf("\n%-34s %10s %10s %10s %12s %8s  %s\n", "stage", "wall s", "cpu s", "peak MiB", "reference s",
              "ref/ours", "work / agreement");
  for (const Row& r : rows) {
    char ref[32] = "-", ratio[32] = "-";
    if (r.reference >= 0) {
      std::snprintf(ref, sizeof ref, "%.3f", r.reference);
      std::snprintf(ratio, sizeof ratio, "%.1fx", r.reference / std::max(1e-9, r.wall));
    }
    std::printf("%-34s %10.3f %10.3f %10.0f %12s %8s  %s%s%s\n", r.stage.c_str(), r.wall, r.cpu, r.peak, ref, ratio,
                r.work.c_str(), r.agreement.empty() ? "" : "; ", r.agreement.c_str());
  }
}

/// The whole command as a user runs it: one restart, output and check
/// included; *passed tells whether it ran and its output passed the check.
Row wholeSegmentRow(const LoadedMesh& loaded, const UserConstraints& constraints, const PipelineOptions& options,
                    const std::string& outDir, bool* passed) {
  const std::string dir = outDir.empty() ? "parting-bench-out" : outDir;
  bool checkOk = false;
  std::string error;
  Row row = measure("whole segment (1 restart)", 1, [&] {
    PipelineOptions whole = options;
    whole.restarts = 1;
    try {
      const PreparedMesh prepared = prepareMesh(loaded);
      const PipelineResult result = runPipeline(prepared, constraints, whole);
      writeOutputDirectory(dir, prepared, result, /*writeInputCopy=*/true);
      checkOk = checkOutputDirectory(dir + "/input.obj", dir).ok;
    } catch (const std::exception& e) {
      error = e.what();  // e.g. infeasible constraints: still print the table measured so far
    }
  });
  row.work = !error.empty() ? "FAILED: " + error : std::string("output + check ") + (checkOk ? "passed" : "FAILED");
  *passed = error.empty() && checkOk;
  return row;
}

}  // namespace

int runBenchMrf(const BenchArgs& args) {
  try {
    MrfProblem problem;
    std::vector<Row> rows;
    rows.push_back(measure("read MRF", 1, [&] { problem = readMrf(args.mrfPath); }));
    size_t entries = 0;
    for (const CandidateSet& l : problem.labels) entries += l.faces.size();
    rows.back().work = std::to_string(problem.numFaces) + " faces, " + std::to_string(problem.labels.size()) +
                       " labels, " + std::to_string(entries) + " entries, " + std::to_string(problem.edges.size()) + " edges";
    SegmentResult seg;
    rows.push_back(measure("alpha-expansion (1 run)", args.repeats, [&] {
      SegmentOptions sopt;
      sopt.restarts = 1;
      sopt.seed = args.options.seed;
      sopt.threads = args.options.threads;
      seg = segmentMrf(problem, sopt);
    }));
    rows.back().work = std::to_string(seg.stats.labelsDominated) + " labels dominated, " +
                       std::to_string(seg.stats.expansionsRun) + " expansions run, " +
                       std::to_string(seg.stats.expansionsSkipped) + " skipped (" +
                       std::to_string(seg.stats.skippedPinBound) + " by the pin bound), " + std::to_string(seg.stats.cycles) +
                       " cycles, E = " + std::to_string(seg.energy.finite()) + " (hard " + std::to_string(seg.energy.hard) + ")";
    printTable(rows);
    return seg.energy.hard == 0 ? kExitOk : kExitFailure;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return kExitBadInput;
  }
}

int runBench(const BenchArgs& args) {
  try {
    validatePipelineOptions(args.options);
    CliProgress cli(true);
    const PipelineOptions& o = args.options;
    std::vector<Row> rows;
    std::vector<std::string> disagreements;  ///< failed agreement checks; any makes the exit code non-zero

    if (!args.mrfPath.empty()) return runBenchMrf(args);

    LoadedMesh loaded;
    rows.push_back(measure("load + validate", 1, [&] {
      if (args.input.empty()) {
        loaded.mesh = makeDefaultModel();
        loaded.inputTriangles = loaded.mesh.numFaces();
        loaded.path = "(built-in default model)";
        for (int i = 0; i < loaded.inputTriangles; ++i) loaded.inputToFace.push_back(i);
      } else {
        loaded = loadMesh(args.input);
      }
      if (args.faces > 0) {
        loaded.mesh = bench::subdivideToAtLeast(loaded.mesh, args.faces);
        loaded.inputTriangles = loaded.mesh.numFaces();
        loaded.inputToFace.resize(loaded.inputTriangles);
        for (int i = 0; i < loaded.inputTriangles; ++i) loaded.inputToFace[i] = i;
      }
    }));
    std::printf("mesh: %s, %d faces, %d vertices; %d directions, gamma %g, lambda %g, threads %d\n",
                loaded.path.c_str(), loaded.mesh.numFaces(), loaded.mesh.numVertices(), o.directions, o.gamma, o.lambda,
                o.threads);
    PreparedMesh mesh;
    rows.push_back(measure("prepare (unit cube, topology)", 1, [&] { mesh = prepareMesh(loaded); }));

    // Directions, refinement and sets in one row: the refinement scores each
    // sampled direction by the sets built for it (computeFrontSets).
    std::vector<CandidateSet> sets;
    size_t directions = 0;
    rows.push_back(measure("directions, refinement, sets", args.repeats, [&] {
      Candidates c = computeFrontSets(mesh, o);
      directions = c.directions.size();
      sets = std::move(c.sets);
    }));
    int64_t entries = 0, flipped = 0;
    for (const CandidateSet& s : sets) {
      entries += s.faces.size();
      for (uint8_t f : s.flags) flipped += (f & kFlipped) != 0;
    }
    rows.back().work = std::to_string(directions) + " directions, " + std::to_string(sets.size()) + " sets, " +
                       std::to_string(entries) + " entries, " + std::to_string(flipped) + " absorbed flipped";

    // Occlusion: ours on all sets; the reference (CGAL box_intersection_d + exact
    // tests, Sec 7) on an evenly spaced sample of sets, and ours on the same sample.
    const std::vector<CandidateSet> unmarked = sets;
    OcclusionStats ostats;
    rows.push_back(measure("occlusion (all sets)", args.repeats, [&] {
      sets = unmarked;
      ostats = OcclusionStats{};
      markOccludedFaces(mesh.unit, mesh.topology, sets, OcclusionOptions{}, {}, &ostats);
    }));
    int64_t occluded = 0;
    for (const CandidateSet& s : sets)
      for (uint8_t f : s.flags) occluded += (f & kOccluded) != 0;
    rows.back().work = std::to_string(occluded) + " occluded entries, " + std::to_string(ostats.setsShortcut) + "/" +
                       std::to_string(sets.size()) + " sets by the boundary shortcut";
    {
      std::vector<CandidateSet> sample;
      const int k = std::min<int>(args.referenceSets, unmarked.size());
      for (int i = 0; i < k; ++i) sample.push_back(unmarked[static_cast<size_t>(i) * unmarked.size() / k]);
      std::vector<CandidateSet> oursSample = sample;
      Row row;
      row.stage = "occlusion (sample of " + std::to_string(k) + ")";
      const double cpu0 = cpuNow();
      row.wall = timeOnce([&] { markOccludedFaces(mesh.unit, mesh.topology, oursSample, OcclusionOptions{}); });
      row.cpu = cpuNow() - cpu0;
      row.peak = peakRssMiB();
      int64_t pairs = 0;
      std::vector<std::vector<uint8_t>> ref;
      row.reference = timeOnce([&] { ref = bench::referenceOccludedEntries(mesh.unit, sample, &pairs); });
      int64_t mismatches = 0;
      for (int s = 0; s < k; ++s)
        for (size_t i = 0; i < sample[s].faces.size(); ++i)
          mismatches += ((oursSample[s].flags[i] & kOccluded) != 0) != (ref[s][i] != 0);
      row.work = std::to_string(pairs) + " reference pairs";
      row.agreement = mismatches == 0 ? "same occluded faces" : "MISMATCH: " + std::to_string(mismatches) + " entries";
      if (mismatches != 0) disagreements.push_back("occlusion differs from the reference");
      rows.push_back(row);
    }

    const UserConstraints constraints = constraintsForPreparedMesh(mesh, {});
    const SegmentationProblem problem = makeProblem(mesh, sets, constraints, o);
    // One run as segment() does it (model preparation included), through the
    // solver so that the reference can start from its exact initial state.
    std::vector<int> seedOrder, seedLabels;
    std::vector<int> oursLabels;
    Energy oursEnergy;
    ExpansionStats oursStats;
    rows.push_back(measure("alpha-expansion (1 run)", args.repeats, [&] {
      AlphaExpansionSolver solver(problem);
      solver.initializeRandom(o.seed);
      seedOrder = solver.labelOrder();
      seedLabels = solver.labels();
      solver.run();
      oursLabels = solver.labels();
      oursEnergy = solver.energy();
      oursStats = solver.stats();
    }));
    {
      Row& row = rows.back();
      row.work = std::to_string(oursStats.labelsDominated) + " labels dominated, " +
                 std::to_string(oursStats.expansionsRun) + " expansions run, " +
                 std::to_string(oursStats.expansionsSkipped) + " skipped (" +
                 std::to_string(oursStats.skippedPinBound) + " by the pin bound), " + std::to_string(oursStats.cycles) +
                 " cycles, E = " + std::to_string(oursEnergy.finite()) + " (hard " + std::to_string(oursEnergy.hard) + ")";
      if (oursEnergy.hard != 0) disagreements.push_back("alpha-expansion left hard terms");
      if (args.referenceAlpha) {
        // Plain full cycles over every label from the same initial labeling
        // and label order: skipping is exact, so the energies agree unless
        // ties between equally good cuts, or expansions of the dominated
        // labels that ours leaves out, led the two runs apart.
        std::vector<int> refLabels;
        Energy refEnergy;
        row.reference = timeOnce([&] { refEnergy = bench::referenceAlphaExpansion(problem, seedOrder, seedLabels, &refLabels); });
        const double rel = (oursEnergy.finite() - refEnergy.finite()) / std::max(1e-12, refEnergy.finite());
        const bool ok = oursEnergy.hard <= refEnergy.hard && rel <= 0.005;
        char buf[160];
        std::snprintf(buf, sizeof buf, "reference E = %.6g (hard %lld), same start; ours %+.3f%% %s", refEnergy.finite(),
                      static_cast<long long>(refEnergy.hard), 100.0 * rel, ok ? "(ok: within 0.5% or better)" : "(WORSE)");
        row.agreement = buf;
        if (!ok) disagreements.push_back("alpha-expansion energy worse than the reference");
      }
    }
    std::vector<int> facePart;
    const std::vector<Part> parts = extractParts(mesh.topology, oursLabels, sets, &facePart);
    std::vector<Vec3> partDirs;
    for (const Part& p : parts) partDirs.push_back(p.direction);
    ArapOptions aopt;
    aopt.iterations = o.arapIterations;
    ArapResult arap;
    rows.push_back(measure("ARAP (" + std::to_string(o.arapIterations) + " it., factorization incl.)", args.repeats, [&] {
      arap = deformParts(mesh.unit, mesh.topology, facePart, partDirs, constraints.noDeform, aopt, {});
    }));
    {
      Row& row = rows.back();
      row.work = std::to_string(parts.size()) + " parts, violating " + std::to_string(arap.violatingBefore) + " -> " +
                 std::to_string(arap.violatingAfter);
      ArapResult ref;
      row.reference = timeOnce([&] { ref = referenceDeformParts(mesh.unit, mesh.topology, facePart, partDirs, constraints.noDeform, aopt, {}); });
      double maxDiff = 0.0;
      for (size_t i = 0; i < ref.V.size(); ++i) maxDiff = std::max(maxDiff, (ref.V[i] - arap.V[i]).norm());
      char buf[96];
      std::snprintf(buf, sizeof buf, "max |V_ours - V_ref| = %.2e %s", maxDiff, maxDiff <= 1e-6 ? "(ok <= 1e-6)" : "(DIFFERS)");
      row.agreement = buf;
      if (!(maxDiff <= 1e-6)) disagreements.push_back("ARAP differs from the reference");
    }

    if (args.whole) {
      bool passed = false;
      rows.push_back(wholeSegmentRow(loaded, constraints, o, args.outDir, &passed));
      if (!passed) disagreements.push_back("the whole run failed or its output failed parting check");
    }

    printTable(rows);
    // CI runs the bench as a smoke test: any disagreement with a reference fails it.
    for (const std::string& d : disagreements) std::fprintf(stderr, "parting: bench: %s\n", d.c_str());
    return disagreements.empty() ? kExitOk : kExitFailure;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: bench: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace parting::app
