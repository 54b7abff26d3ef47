// parting: the command line and the editor's entry point.
//   parting                      editor on the built-in model (headless job without a display)
//   parting segment MESH -o OUT  the whole method, see README "Command line"
//   parting check MESH OUT       independent verification of an output directory
//   parting bench ...            per-stage benchmark against reference implementations
//   parting edit / screenshot    the editor and its headless renderer
#include "app/commands.h"
#ifdef PARTING_WITH_EDITOR
#include "app/editor.h"
#include "app/screenshot.h"
#endif

#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <sstream>

using namespace parting;
using namespace parting::app;

namespace {

// "X,Y,Z" -> Vec3; CLI11 hands us the raw text so that the message can name the option.
std::optional<Vec3> parseTriple(const std::string& text) {
  std::stringstream ss(text);
  Vec3 v;
  char c1 = 0, c2 = 0;
  if (!(ss >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',') return std::nullopt;
  std::string rest;
  if (ss >> rest) return std::nullopt;
  return v;
}

void addPipelineOptions(CLI::App* cmd, PipelineOptions& o, std::string& buildVolume, bool& noShell,
                        bool& noDeform) {
  cmd->add_option("--gamma", o.gamma, "max projected area of absorbed regions, unit-cube units (Sec 4.1)")
      ->capture_default_str();
  cmd->add_option("--lambda", o.lambda, "cost per part direction used (Eq. 5)")->capture_default_str();
  cmd->add_option("--directions", o.directions, "uniformly sampled directions (Sec 4)")->capture_default_str();
  cmd->add_option("--restarts", o.restarts, "alpha-expansion runs with random label orders (Sec 5.2)")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "random seed (same seed, input and threads -> same labels)")->capture_default_str();
  cmd->add_option("--threads", o.threads, "worker threads, 0 = all cores")->capture_default_str();
  cmd->add_flag("--shell", o.shell, "enforce the shell constraint C3 for multi-piece molds (Eq. 4)");
  cmd->add_flag("--no-shell", noShell, "do not enforce C3 (the default)");
  cmd->add_option("--build-volume", buildVolume, "cuboid X,Y,Z in model units (C4)");
  cmd->add_option("--arap-iterations", o.arapIterations, "ARAP iterations (Sec 6)")->capture_default_str();
  cmd->add_flag("--no-deform", noDeform, "skip ARAP; remesh violations directly (Sec 6.4)");
  cmd->add_option("--max-deviation", o.maxPartDeviation,
                  "a part farther than this from its input (fraction of the bbox diagonal) is repaired")
      ->capture_default_str();
  cmd->add_option("--repair-rounds", o.repairRounds, "rounds of that repair, 0 = none")->capture_default_str();
  cmd->add_option("--small-parts", o.smallPartShare,
                  "parts with at most this share of the surface join a neighbour where the result still passes "
                  "the checks, 0 = keep them")
      ->capture_default_str();
  cmd->add_option("--runners-up", o.runnersUp,
                  "before repairing, try this many next-best restarts for one that needs no repair, 0 = none")
      ->capture_default_str();
  cmd->add_flag("--no-refine", [&o](int64_t) { o.refineDirections = false; }, "no adaptive direction refinement");
}

// --process and its parameters (issue #5). Lengths are model units; an
// option not given keeps its default rule (core/mill.h, core/mold.h).
struct ProcessFlags {
  std::string process = "mold", units = "model", pourDirection;
  double toolRadius = 0.0, stepover = 0.0, wall = 0.0, spoutRadius = 0.0, keyRadius = 0.0, ventRadius = 0.0,
         clearance = 0.0, baseTolerance = 0.0;
  bool noSpout = false, noKeys = false, noVents = false;
  CLI::Option *toolRadiusOpt = nullptr, *stepoverOpt = nullptr, *wallOpt = nullptr, *spoutRadiusOpt = nullptr,
              *keyRadiusOpt = nullptr, *ventRadiusOpt = nullptr, *clearanceOpt = nullptr, *baseToleranceOpt = nullptr;
};

void addProcessOptions(CLI::App* cmd, PipelineOptions& o, ProcessFlags& f) {
  cmd->add_option("--process", f.process,
                  "what to fabricate: mold (multi-piece mold), mill (3-axis milling), print (support-free 3D "
                  "printing) or surface (parts only)")
      ->capture_default_str();
  cmd->add_option("--units", f.units, "unit label written into the outputs: model or mm (nothing is scaled)")
      ->capture_default_str();
  f.toolRadiusOpt = cmd->add_option("--tool-radius", f.toolRadius,
                                    "mill: ball-end radius, model units (default 1% of the longest bbox side)");
  f.stepoverOpt = cmd->add_option("--stepover", f.stepover, "mill: raster spacing, model units (default 0.4 x radius)");
  cmd->add_option("--feed", o.mill.feed, "mill: cutting feed, model units per minute")->capture_default_str();
  f.wallOpt = cmd->add_option("--wall", f.wall,
                              "mold: material over each piece's highest cavity point, model units "
                              "(default 5% of the longest bbox side)");
  f.spoutRadiusOpt = cmd->add_option("--spout-radius", f.spoutRadius,
                                     "mold: pour spout radius, model units (default 2% of the longest bbox side)");
  cmd->add_flag("--no-spout", f.noSpout, "mold: cut no pour spout");
  f.keyRadiusOpt = cmd->add_option("--key-radius", f.keyRadius,
                                   "mold: radius of the registration keys' balls, model units (default wall / 4)");
  cmd->add_flag("--no-keys", f.noKeys, "mold: make no registration keys");
  f.ventRadiusOpt = cmd->add_option("--vent-radius", f.ventRadius,
                                    "mold: radius of the vent holes at air pockets, model units (default spout radius / 3)");
  cmd->add_flag("--no-vents", f.noVents, "mold: cut no vents");
  f.clearanceOpt = cmd->add_option("--clearance", f.clearance,
                                   "mold: gap between pieces where they meet, model units (e.g. 0.2 for a printed "
                                   "mold in mm; default 0.01% of the mold's diagonal)");
  cmd->add_option("--pour-direction", f.pourDirection, "mold: X,Y,Z pointing up while pouring (default 0,0,1)");
  cmd->add_option("--overhang-angle", o.print.overhangAngle,
                  "print: degrees past vertical a surface may lean out unsupported (Eq. 17)")
      ->capture_default_str();
  f.baseToleranceOpt = cmd->add_option("--base-tolerance", f.baseTolerance,
                                       "print: faces this close to the plate rest on it, model units "
                                       "(default 0.2% of the longest bbox side)");
  cmd->add_flag("--require-removable", o.requireRemovable,
                "mold: when the pieces do not come apart, segment again without the blocked pieces' directions");
}

int finishProcessOptions(PipelineOptions& o, const ProcessFlags& f) {
  const std::optional<Process> p = parseProcess(f.process);
  if (!p) {
    std::fprintf(stderr, "parting: --process must be mold, mill, print or surface, got '%s'\n", f.process.c_str());
    return kExitBadInput;
  }
  const std::optional<LengthUnit> u = parseUnit(f.units);
  if (!u) {
    std::fprintf(stderr, "parting: --units must be model or mm, got '%s'\n", f.units.c_str());
    return kExitBadInput;
  }
  o.process = *p;
  o.units = *u;
  if (f.toolRadiusOpt->count()) o.mill.toolRadius = f.toolRadius;
  if (f.stepoverOpt->count()) o.mill.stepover = f.stepover;
  if (f.wallOpt->count()) o.mold.wall = f.wall;
  if (f.spoutRadiusOpt->count()) o.mold.spoutRadius = f.spoutRadius;
  if (f.noSpout) o.mold.spout = false;
  if (f.keyRadiusOpt->count()) o.mold.keyRadius = f.keyRadius;
  if (f.noKeys) o.mold.keys = false;
  if (f.ventRadiusOpt->count()) o.mold.ventRadius = f.ventRadius;
  if (f.noVents) o.mold.vents = false;
  if (f.clearanceOpt->count()) o.mold.clearance = f.clearance;
  if (f.baseToleranceOpt->count()) o.print.baseTolerance = f.baseTolerance;
  if (!f.pourDirection.empty()) {
    const std::optional<Vec3> d = parseTriple(f.pourDirection);
    if (!d) {
      std::fprintf(stderr, "parting: --pour-direction expects X,Y,Z (three numbers), got '%s'\n", f.pourDirection.c_str());
      return kExitBadInput;
    }
    o.mold.pourDirection = *d;
  }
  return kExitOk;
}

int finishPipelineOptions(PipelineOptions& o, const std::string& buildVolume, bool noShell, bool noDeform) {
  if (noShell) o.shell = false;
  if (noDeform) o.deform = false;
  if (!buildVolume.empty()) {
    o.buildVolume = parseTriple(buildVolume);
    if (!o.buildVolume) {
      std::fprintf(stderr, "parting: --build-volume expects X,Y,Z (three numbers), got '%s'\n", buildVolume.c_str());
      return kExitBadInput;
    }
  }
  return kExitOk;
}

#ifdef PARTING_WITH_EDITOR
bool hasDisplay() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x && *x) || (w && *w);
}

// "WxH" -> (W, H); false if the text is not two positive integers.
bool parseSize(const std::string& text, int& width, int& height) {
  std::stringstream ss(text);
  char x = 0;
  int w = 0, h = 0;
  if (!(ss >> w >> x >> h) || (x != 'x' && x != 'X') || w <= 0 || h <= 0) return false;
  std::string rest;
  if (ss >> rest) return false;
  width = w;
  height = h;
  return true;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"parting: split free-form shapes into height-field parts for molding and milling"};
  app.require_subcommand(0, 1);

  SegmentArgs seg;
  std::string buildVolume;
  bool noShell = false, noDeform = false;
  CLI::App* segment = app.add_subcommand("segment", "segment a mesh into height-field parts and write OUT");
  segment->add_option("input", seg.input, "mesh file (OBJ, OFF, PLY, STL, glTF/GLB); omit for the built-in model");
  segment->add_option("-o,--output", seg.outDir, "output directory")->capture_default_str();
  segment->add_option("--constraints", seg.constraintsPath, "no-seam / no-deformation masks (JSON, see README)");
  segment->add_option("--dump-mrf", seg.dumpMrfPath, "also write the segmentation problem (text format, see README)");
  segment->add_flag("-q,--quiet", seg.quiet, "no progress output");
  addPipelineOptions(segment, seg.options, buildVolume, noShell, noDeform);
  ProcessFlags processFlags;
  addProcessOptions(segment, seg.options, processFlags);

  CheckArgs chk;
  CLI::App* check = app.add_subcommand("check", "verify an output directory against its input");
  check->add_option("input", chk.input, "the mesh that was segmented")->required();
  check->add_option("out", chk.outDir, "the output directory")->required();
  check->add_flag("--json", chk.json, "print the report as JSON");

  BenchArgs bench;
  std::string benchVolume;
  bool benchNoShell = false, benchNoDeform = false, benchNoRefAlpha = false;
  CLI::App* benchCmd = app.add_subcommand("bench", "per-stage benchmark against reference implementations");
  benchCmd->add_option("input", bench.input, "mesh file; omit for the built-in model");
  benchCmd->add_option("--faces", bench.faces, "subdivide (1-to-4 midpoint) to at least this many faces");
  benchCmd->add_option("--repeats", bench.repeats, "runs per stage (median reported)")->capture_default_str();
  benchCmd->add_option("--reference-sets", bench.referenceSets, "sets the occlusion reference runs on")
      ->capture_default_str();
  benchCmd->add_flag("--no-reference-alpha", benchNoRefAlpha, "skip the (slow) full-cycle alpha-expansion reference");
  bool benchNoWhole = false;
  benchCmd->add_flag("--no-whole", benchNoWhole, "skip the whole-segment run (stages only, e.g. at 400k faces)");
  benchCmd->add_option("--mrf", bench.mrfPath, "solve a problem written by segment --dump-mrf");
  benchCmd->add_option("-o,--output", bench.outDir, "directory for the whole-segment run");
  addPipelineOptions(benchCmd, bench.options, benchVolume, benchNoShell, benchNoDeform);

  std::string defaultOut = "parting-default-out";
  bool defaultQuiet = false;
  CLI::App* demo = app.add_subcommand("demo", "segment the built-in default model (the headless main job)");
  demo->add_option("-o,--output", defaultOut, "output directory")->capture_default_str();
  demo->add_flag("-q,--quiet", defaultQuiet, "no progress output");

  std::string modelOut;
  CLI::App* model = app.add_subcommand("default-model", "write the built-in default model to a file");
  model->add_option("output", modelOut, "OBJ file to write")->required();

#ifdef PARTING_WITH_EDITOR
  EditorArgs editArgs;
  CLI::App* edit = app.add_subcommand("edit", "open the editor on a mesh or a saved session (needs a display)");
  edit->add_option("input", editArgs.input, "mesh or session (.json); omit for the built-in model");
  edit->add_option("--script", editArgs.script, "run scripted UI actions (see README \"Editor\")");
  edit->add_option("--frame-log", editArgs.frameLog, "write frame-time statistics (JSON) at exit");

  ScreenshotArgs shotArgs;
  std::string shotSize;
  CLI::App* shot = app.add_subcommand("screenshot", "render the editor's view of a mesh or session to PNG, headless");
  shot->add_option("input", shotArgs.input, "mesh or session (.json); omit for the built-in model");
  shot->add_option("-o,--output", shotArgs.output, "PNG file to write")->capture_default_str();
  shot->add_option("--size", shotSize, "image size WxH in pixels (default 1280x800)");
  shot->add_option("--view", shotArgs.view, "+x -x +y -y +z -z iso part (default: the session's view, else iso)");
  shot->add_option("--exploded", shotArgs.exploded, "exploded-view amount 0..1 (default: the session's)");
  shot->add_flag("--panel", shotArgs.panel, "draw the editor's panel too");
  shot->add_flag("--pieces", shotArgs.pieces,
                 "show the process's solids (mold pieces, mill stock, print pieces) exploded, as the editor's "
                 "Pieces button makes them (runs the optimization first when the input has no labeling)");
  shot->add_flag("--heat-map", shotArgs.heatMap,
                 "colour by the heat map: the deformation's displacement, or with --pieces --process mill the depth "
                 "the tool cannot reach");
  shot->add_option("--process", shotArgs.process, "mold, mill, print or surface (default: the session's, else mold)");
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error; the usage is one --help away.
    std::fprintf(stderr, "parting: %s (see parting --help)\n", e.what());
    return kExitBadInput;
  }

  if (*segment) {
    if (const int rc = finishPipelineOptions(seg.options, buildVolume, noShell, noDeform)) return rc;
    if (const int rc = finishProcessOptions(seg.options, processFlags)) return rc;
    return runSegment(seg);
  }
  if (*check) return runCheck(chk);
  if (*benchCmd) {
    if (const int rc = finishPipelineOptions(bench.options, benchVolume, benchNoShell, benchNoDeform)) return rc;
    bench.referenceAlpha = !benchNoRefAlpha;
    bench.whole = !benchNoWhole;
    if (bench.repeats < 1 || bench.repeats > 100 || bench.faces < 0 || bench.faces > 50000000 || bench.referenceSets < 0) {
      std::fprintf(stderr, "parting: bench: --repeats must be in [1, 100], --faces and --reference-sets non-negative\n");
      return kExitBadInput;
    }
    return runBench(bench);
  }
  if (*demo) return runDefaultJob(defaultOut, defaultQuiet);
  if (*model) return runWriteDefaultModel(modelOut);

#ifdef PARTING_WITH_EDITOR
  if (*edit) return runEditor(editArgs);
  if (*shot) {
    if (!shotSize.empty() && !parseSize(shotSize, shotArgs.width, shotArgs.height)) {
      std::fprintf(stderr, "parting: --size expects WxH (two positive integers), got '%s'\n", shotSize.c_str());
      return kExitBadInput;
    }
    return runScreenshot(shotArgs);
  }
  // No subcommand: the editor where there is a display, the headless job elsewhere
  // (also when DISPLAY is set but no window opens: runEditor calls the fallback).
  if (!hasDisplay()) {
    std::fprintf(stderr, "parting: no display found; running the headless job on the built-in model instead\n");
    return runDefaultJob(defaultOut, false);
  }
  EditorArgs defaultEditor;
  defaultEditor.noDisplayFallback = [&] { return runDefaultJob(defaultOut, false); };
  return runEditor(defaultEditor);
#else
  std::fprintf(stderr, "parting: this build has no editor; running the headless job on the built-in model\n");
  return runDefaultJob(defaultOut, false);
#endif
}
