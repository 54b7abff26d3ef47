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

LoadedMesh defaultModel() { return loadedFromMemory(makeDefaultModel(), "(built-in default model)"); }

std::string idList(const std::vector<int>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
  return s;
}

void printMoldSummary(const MoldResult& mold, LengthUnit units) {
  std::fprintf(stderr, "parting: mold: wall %.4g, spout radius %.4g (%s)\n", mold.settings.wall,
               mold.settings.spoutRadius, unitName(units));
  for (size_t id = 0; id < mold.pieces.size(); ++id) {
    const MoldPiece& p = mold.pieces[id];
    std::string notes = p.spout ? ", pour spout" : "";
    if (!p.spoutProblem.empty()) notes += ", NO SPOUT: " + p.spoutProblem;
    if (!p.solidCheck.ok()) notes += ", SOLID CHECK FAILED: " + p.solidCheck.problem;
    if (p.cavityCoverage < kMinCavityCoverage)
      notes += ", INCOMPLETE: molds only " + std::to_string(static_cast<int>(100.0 * p.cavityCoverage)) +
               "% of part " + std::to_string(id) + " (carved away for an earlier piece's path)";
    if (!p.carveProblem.empty()) notes += ", " + p.carveProblem;
    std::fprintf(stderr, "parting: mold_%02zu: %d faces, volume %.4g%s\n", id, p.solid.numFaces(), p.solidCheck.volume,
                 notes.c_str());
  }
  const RemovabilityResult& r = mold.removability;
  if (r.removable) {
    std::fprintf(stderr, "parting: mold: the pieces come off in the order %s\n", idList(r.order).c_str());
    return;
  }
  std::fprintf(stderr, "parting: mold: the pieces do NOT come apart: %s stay%s\n", idList(r.stuck).c_str(),
               r.stuck.size() == 1 ? "s" : "");
  for (const std::string& line : r.explain()) std::fprintf(stderr, "parting: mold:   %s\n", line.c_str());
}

void printPrintSummary(const PrintResult& print, LengthUnit units) {
  std::fprintf(stderr, "parting: print: overhang %.4g degrees, base tolerance %.4g (%s)\n", print.settings.overhangAngle,
               print.settings.baseTolerance, unitName(units));
  for (size_t id = 0; id < print.pieces.size(); ++id) {
    const PrintPiece& p = print.pieces[id];
    const SupportReport& s = p.support;
    std::string notes = ", stands on its " + p.standsOn;
    if (!s.supportFree())
      notes += ", NEEDS SUPPORT under " + std::to_string(s.supportFaces) + " faces (area " +
               std::to_string(s.supportArea) + ") and " + std::to_string(s.islands) + " islands";
    if (p.overhangFaces > 0)
      notes += ", " + std::to_string(p.overhangFaces) + " faces of small parts merged in overhang";
    if (!p.problem.empty()) notes += ", " + p.problem;
    if (!p.solidCheck.ok()) notes += ", SOLID CHECK FAILED: " + p.solidCheck.problem;
    std::fprintf(stderr, "parting: print_%02zu: %d faces, %.4g x %.4g x %.4g, %d caps (flat within %.3g)%s\n", id,
                 p.solid.numFaces(), p.frame.extent.x(), p.frame.extent.y(), p.frame.extent.z(), p.caps,
                 p.capFlatness, notes.c_str());
  }
  std::fprintf(stderr, print.supportFree() ? "parting: print: every piece prints without support\n"
                                           : "parting: print: some pieces need support (see above)\n");
}

void printSummary(const PipelineResult& result, const CheckReport& report, const std::string& outDir) {
  const DeformedResult& d = result.deformed;
  const Energy& e = result.segmentation.energy;
  const std::set<int> labels(result.segmentation.labels.begin(), result.segmentation.labels.end());
  std::fprintf(stderr, "parting: %zu parts along %zu directions; seam length %.4g, energy %.6g (unit cube)\n",
               d.parts.size(), labels.size(), e.seam, e.finite());
  if (result.options.process != Process::Print)
    std::fprintf(stderr, "parting: C1 violations %d before ARAP, %d after; %d faces remeshed; Hausdorff %.3g%% of the diagonal\n",
                 d.violatingBefore, d.violatingAfterArap, d.remeshedFaces, 100.0 * report.hausdorff);
  if (result.mill) {
    const MillSettings& s = result.mill->settings;
    std::fprintf(stderr, "parting: mill: ball radius %.4g, stepover %.4g, feed %.4g, tolerance %.3g (%s)\n",
                 s.toolRadius, s.stepover, s.feed, s.tolerance, unitName(result.options.units));
    for (size_t id = 0; id < result.mill->parts.size(); ++id) {
      const MilledPart& m = result.mill->parts[id];
      std::fprintf(stderr, "parting: mill_%02zu: stock %.4g x %.4g x %.4g, %zu tool points, unreachable %.4g of %.4g (%.2f%%)%s\n",
                   id, m.stockMax.x(), m.stockMax.y(), m.stockMax.z(), m.toolpath.size(), m.reach.unreachableArea,
                   m.reach.area, m.reach.area > 0 ? 100.0 * m.reach.unreachableArea / m.reach.area : 0.0,
                   m.solidCheck.ok() ? "" : (", SOLID CHECK FAILED: " + m.solidCheck.problem).c_str());
    }
  }
  if (result.mold) printMoldSummary(*result.mold, result.options.units);
  if (result.print) printPrintSummary(*result.print, result.options.units);
  std::fprintf(stderr, "parting: check %s -> %s\n", report.ok ? "passed" : "FAILED", outDir.c_str());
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
      const std::vector<Vec3> dirs = computeDirections(mesh, args.options, cli.progress());
      const std::vector<CandidateSet> sets = computeCandidateSets(mesh, dirs, args.options, cli.progress());
      writeMrf(args.dumpMrfPath, makeProblem(mesh, sets, constraints, args.options));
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
