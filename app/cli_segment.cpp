#include "app/cli_progress.h"
#include "app/commands.h"
#include "core/check.h"
#include "core/default_model.h"
#include "core/mrf_io.h"
#include "core/process_summary.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace parting::app {

namespace {

LoadedMesh defaultModel() { return loadedFromMemory(makeDefaultModel(), "(built-in default model)"); }

void printSummary(const PipelineResult& result, const CheckReport& report, const std::string& outDir) {
  const DeformedResult& d = result.deformed;
  const Energy& e = result.segmentation.energy;
  std::fprintf(stderr, "parting: %zu parts along %d directions; seam length %.4g, energy %.6g (unit cube)\n",
               d.parts.size(), labelsUsed(d), e.seam, e.finite());
  if (d.absorbedParts > 0)
    std::fprintf(stderr, "parting: %d small part%s (%d faces) joined a neighbour after deformation (--small-parts)\n",
                 d.absorbedParts, d.absorbedParts == 1 ? "" : "s", d.absorbedFaces);
  if (result.options.process != Process::Print)
    std::fprintf(stderr, "parting: C1 violations %d before ARAP, %d after; %d faces remeshed; Hausdorff %.3g%% of the diagonal\n",
                 d.violatingBefore, d.violatingAfterArap, d.remeshedFaces, 100.0 * report.hausdorff);
  for (const SummaryLine& line : processSummary(result)) std::fprintf(stderr, "parting: %s\n", line.text.c_str());
  std::fprintf(stderr, "parting: check %s -> %s\n", report.ok ? "passed" : "FAILED", outDir.c_str());
}

/// One line when parts stay farther from their input than --max-deviation:
/// the repair (Sec 6.4 fallback, "How the search finds valid parts") gives
/// up after --repair-rounds, and the output is still written and checked
/// (the check's own bound is 5%), so the user must hear it here.
std::string deviationWarning(const PipelineResult& result) {
  const DeformedResult& d = result.deformed;
  const double bound = result.options.maxPartDeviation;
  int over = 0, worst = -1;
  for (size_t p = 0; p < d.partDeviation.size(); ++p) {
    if (!(d.partDeviation[p] > bound)) continue;
    ++over;
    if (worst < 0 || d.partDeviation[p] > d.partDeviation[worst]) worst = static_cast<int>(p);
  }
  if (over == 0) return "";
  char line[256];
  std::snprintf(line, sizeof line,
                "warning: %d part%s farther from the input than --max-deviation %.3g%% after %d repair round%s "
                "(worst: part %02d, %.3g%% of the diagonal); see result.json parts[].hausdorff",
                over, over == 1 ? " is" : "s are", 100.0 * bound, result.repairRounds, result.repairRounds == 1 ? "" : "s",
                worst, 100.0 * d.partDeviation[worst]);
  return line;
}

}  // namespace

int runSegment(const SegmentArgs& args) {
  CliProgress cli(args.quiet);
  try {
    validatePipelineOptions(args.options);
    checkOutputDirectoryReplaceable(args.outDir);
    LoadedMesh loaded = args.input.empty() ? defaultModel() : loadMesh(args.input);
    for (const std::string& w : loaded.warnings) cli.message("warning: " + w);
    const PreparedMesh mesh = prepareMesh(std::move(loaded));
    UserConstraints constraints;
    if (!args.constraintsPath.empty()) constraints = loadConstraints(args.constraintsPath, mesh.loaded.inputTriangles);
    constraints = constraintsForPreparedMesh(mesh, constraints);

    if (!args.dumpMrfPath.empty()) {
      const Candidates candidates = computeCandidates(mesh, args.options, cli.progress());
      writeMrf(args.dumpMrfPath, makeProblem(mesh, candidates.sets, constraints, args.options));
      cli.message("wrote segmentation problem to " + args.dumpMrfPath);
    }

    PipelineResult result = runPipeline(mesh, constraints, args.options, cli.progress());
    runProcessStage(mesh, result, cli.progress());
    const std::string notRemovable =
        args.options.requireRemovable ? requireRemovableMold(mesh, constraints, result, cli.progress()) : "";
    // The built-in model has no file: its copy in the output is what gets checked.
    writeOutputDirectory(args.outDir, mesh, result, /*writeInputCopy=*/args.input.empty());
    const std::string checkedInput = args.input.empty() ? args.outDir + "/input.obj" : args.input;
    const CheckReport report = checkOutputDirectory(checkedInput, args.outDir, CheckOptions{}, cli.progress());
    if (!args.quiet) printSummary(result, report, args.outDir);
    if (const std::string w = deviationWarning(result); !w.empty()) std::fprintf(stderr, "parting: %s\n", w.c_str());
    if (!result.repairNote.empty()) std::fprintf(stderr, "parting: %s\n", result.repairNote.c_str());
    for (const std::string& f : result.deformed.failures) std::fprintf(stderr, "parting: constraint not met: %s\n", f.c_str());
    if (!report.ok) {
      std::fprintf(stderr, "%s", report.toTable().c_str());
      std::fprintf(stderr, "parting: %s: the output does not pass `parting check`\n", args.outDir.c_str());
      return kExitFailure;
    }
    if (args.options.requireRemovable && result.mold && !result.mold->removability.removable) {
      std::fprintf(stderr, "parting: %s: the mold pieces do not come apart (--require-removable): %s; see "
                           "result.json mold.removability\n", args.outDir.c_str(), notRemovable.c_str());
      return kExitFailure;
    }
    return result.deformed.failures.empty() ? kExitOk : kExitFailure;
  } catch (const Cancelled&) {
    std::fprintf(stderr, "parting: cancelled; no output written\n");
    return kExitCancelled;
  } catch (const InputError& e) {
    std::fprintf(stderr, "parting: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parting: %s: %s\n", args.input.empty() ? "default model" : args.input.c_str(), e.what());
    return kExitFailure;
  }
}

int runDefaultJob(const std::string& outDir, bool quiet) {
  SegmentArgs args;
  args.outDir = outDir;
  args.quiet = quiet;
  args.options.restarts = 4;
  return runSegment(args);
}

}  // namespace parting::app
