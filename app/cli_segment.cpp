#include "app/cli_progress.h"
#include "app/commands.h"
#include "core/check.h"
#include "core/default_model.h"
#include "core/mrf_io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

namespace parting::app {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw InputError("invalid parameter: " + what);
}

LoadedMesh defaultModel() {
  LoadedMesh loaded;
  loaded.mesh = makeDefaultModel();
  loaded.path = "(built-in default model)";
  loaded.inputTriangles = loaded.mesh.numFaces();
  loaded.inputToFace.resize(loaded.inputTriangles);
  for (int i = 0; i < loaded.inputTriangles; ++i) loaded.inputToFace[i] = i;
  loaded.flipped.assign(loaded.inputTriangles, 0);
  loaded.components = 1;
  return loaded;
}

void printSummary(const PipelineResult& result, const CheckReport& report, const std::string& outDir) {
  const DeformedResult& d = result.deformed;
  const Energy& e = result.segmentation.energy;
  const std::set<int> labels(result.segmentation.labels.begin(), result.segmentation.labels.end());
  std::fprintf(stderr, "parting: %zu parts along %zu directions; seam length %.4g, energy %.6g (unit cube)\n",
               d.parts.size(), labels.size(), e.seam, e.finite());
  std::fprintf(stderr, "parting: C1 violations %d before ARAP, %d after; %d faces remeshed; Hausdorff %.3g%% of the diagonal\n",
               d.violatingBefore, d.violatingAfterArap, d.remeshedFaces, 100.0 * report.hausdorff);
  std::fprintf(stderr, "parting: check %s -> %s\n", report.ok ? "passed" : "FAILED", outDir.c_str());
}

}  // namespace

void validateOptions(const PipelineOptions& o) {
  require(std::isfinite(o.gamma) && o.gamma >= 0.0 && o.gamma <= 1.0, "--gamma must be in [0, 1] (unit-cube area)");
  require(std::isfinite(o.lambda) && o.lambda >= 0.0 && o.lambda <= 1e9, "--lambda must be in [0, 1e9]");
  require(o.directions >= 3 && o.directions <= 20000, "--directions must be in [3, 20000]");
  require(o.restarts >= 1 && o.restarts <= 1000, "--restarts must be in [1, 1000]");
  require(o.threads >= 0 && o.threads <= 256, "--threads must be in [0, 256]");
  require(o.arapIterations >= 0 && o.arapIterations <= 1000, "--arap-iterations must be in [0, 1000]");
  if (o.buildVolume)
    for (int i = 0; i < 3; ++i)
      require(std::isfinite((*o.buildVolume)[i]) && (*o.buildVolume)[i] > 0.0,
              "--build-volume needs three positive sizes X,Y,Z");
}

int runSegment(const SegmentArgs& args) {
  CliProgress cli(args.quiet);
  try {
    validateOptions(args.options);
    checkOutputDirectoryReplaceable(args.outDir);
    LoadedMesh loaded = args.input.empty() ? defaultModel() : loadMesh(args.input);
    for (const std::string& w : loaded.warnings) cli.message("warning: " + w);
    const PreparedMesh mesh = prepareMesh(std::move(loaded));
    UserConstraints constraints;
    if (!args.constraintsPath.empty()) constraints = loadConstraints(args.constraintsPath, mesh.loaded.inputTriangles);
    constraints = constraintsForPreparedMesh(mesh, constraints);

    if (!args.dumpMrfPath.empty()) {
      const std::vector<Vec3> dirs = computeDirections(mesh, args.options, cli.progress());
      const std::vector<CandidateSet> sets = computeCandidateSets(mesh, dirs, args.options, cli.progress());
      writeMrf(args.dumpMrfPath, makeProblem(mesh, sets, constraints, args.options));
      cli.message("wrote segmentation problem to " + args.dumpMrfPath);
    }

    const PipelineResult result = runPipeline(mesh, constraints, args.options, cli.progress());
    // The built-in model has no file: its copy in the output is what gets checked.
    writeOutputDirectory(args.outDir, mesh, result, /*writeInputCopy=*/args.input.empty());
    const std::string checkedInput = args.input.empty() ? args.outDir + "/input.obj" : args.input;
    const CheckReport report = checkOutputDirectory(checkedInput, args.outDir, CheckOptions{}, cli.progress());
    if (!args.quiet) printSummary(result, report, args.outDir);
    for (const std::string& f : result.deformed.failures) std::fprintf(stderr, "parting: constraint not met: %s\n", f.c_str());
    if (!report.ok) {
      std::fprintf(stderr, "%s", report.toTable().c_str());
      std::fprintf(stderr, "parting: %s: the output does not pass `parting check`\n", args.outDir.c_str());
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
