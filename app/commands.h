// The parting subcommands. Each takes its parsed arguments and returns the
// process exit code; each catches core's exceptions at its boundary and prints
// one line ("parting: file: problem").
#pragma once

#include "core/pipeline.h"

#include <optional>
#include <string>

namespace parting::app {

/// Exit codes shared by every command.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,      ///< the run finished but a constraint could not be met / check failed
  kExitBadInput = 2,     ///< unreadable input or bad parameters
  kExitCancelled = 130,  ///< interrupted (Ctrl-C)
};

struct SegmentArgs {
  std::string input;             ///< mesh file, or empty for the built-in default model
  std::string outDir = "out";
  PipelineOptions options;
  std::string constraintsPath;   ///< --constraints FILE (optional)
  std::string dumpMrfPath;       ///< --dump-mrf FILE (optional)
  bool quiet = false;
};

struct CheckArgs {
  std::string input;
  std::string outDir;
  bool json = false;
};

struct BenchArgs {
  std::string input;          ///< mesh, or empty for the built-in model
  int faces = 0;              ///< subdivide (midpoint 1-to-4) until at least this many faces; 0 = as is
  int repeats = 3;            ///< runs per stage; the median is reported
  int referenceSets = 24;     ///< sets the occlusion reference runs on (it is the paper's slow method)
  bool referenceAlpha = true; ///< also run the plain full-cycle alpha-expansion reference
  bool whole = true;          ///< also run the whole `segment` (output and check included)
  std::string mrfPath;        ///< solve a problem written by `segment --dump-mrf` instead
  std::string outDir;         ///< where the whole-segment run writes (default parting-bench-out)
  PipelineOptions options;
};

int runSegment(const SegmentArgs& args);
int runBench(const BenchArgs& args);
int runBenchMrf(const BenchArgs& args);
int runCheck(const CheckArgs& args);

/// The main job of the README's first command on a machine without a display:
/// segments the built-in default model into `outDir`.
int runDefaultJob(const std::string& outDir, bool quiet);

/// Writes the built-in default model as OBJ (so it can be checked or edited elsewhere).
int runWriteDefaultModel(const std::string& path);


}  // namespace parting::app
