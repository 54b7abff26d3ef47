// The whole method as named stages (data flows one way):
//   LoadedMesh -> PreparedMesh -> directions -> candidate sets -> labeling -> parts + deformation -> output
// `parting segment` runs them in order (runPipeline); the editor's worker runs
// them one by one and recomputes only the stages downstream of what changed
// (gamma/directions/build volume -> sets; constraints/lambda -> labeling only).
#pragma once

#include "core/alpha_expansion.h"
#include "core/constraints.h"
#include "core/face_sets.h"
#include "core/mesh.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "core/mill.h"
#include "core/mold.h"
#include "core/parts.h"
#include "core/print_piece.h"
#include "core/process.h"
#include "core/progress.h"

#include <optional>
#include <string>
#include <vector>

namespace parting {

/// Every parameter of a run, with the paper's defaults (Sec 8.1). The CLI and
/// the editor's panel edit this same struct.
struct PipelineOptions {
  Process process = Process::Mold;      ///< what the run fabricates (--process): mold pieces, mill outputs, or
                                        ///< the parts only
  LengthUnit units = LengthUnit::Model; ///< unit label written into every output (--units); nothing is scaled
  MillOptions mill;                     ///< --process mill: tool radius, stepover, feed, ... (core/mill.h)
  MoldOptions mold;                     ///< --process mold: wall, spout, pouring direction (core/mold.h)
  PrintOptions print;                   ///< --process print: overhang angle, base tolerance (core/print.h)
  bool requireRemovable = false;        ///< --process mold: when the pieces do not come apart, segment again with
                                        ///< the blocked pieces' labels barred (runPipeline), up to repairRounds times
  double gamma = 0.05;          ///< Sec 4.1: max projected area of an absorbed complement component, unit-cube units
  double lambda = 1000.0;       ///< Eq. 5: cost per label used
  int directions = 600;         ///< Sec 4: uniformly sampled directions (adaptive refinement adds a few more)
  bool refineDirections = true; ///< Sec 4.3: adaptive refinement around maxima of the largest component area
  int restarts = 20;            ///< Sec 5.2: runs with random label orders; the lowest energy wins
  uint64_t seed = 1;            ///< seeds the label orders; same seed and input give the same labels
  int threads = 0;              ///< worker threads; 0 = all cores
  bool shell = false;           ///< enforce the shell constraint (C3, Eq. 4) for multi-piece molds. Off by
                                ///< default: on meshes with jagged silhouettes the candidate sets often admit
                                ///< no interlock-free labeling, and parting then refuses (see README)
  std::optional<Vec3> buildVolume;  ///< (C4) cuboid X, Y, Z in input units; none = unlimited
  int arapIterations = 10;      ///< Sec 6/7: ARAP iterations
  bool deform = true;           ///< run ARAP before remeshing; false = remesh only (Fig. 8's artifacts)
  double maxPartDeviation = 0.02; ///< a part whose deformed surface is farther than this from its input
                                  ///< (sampled Hausdorff, fraction of the bbox diagonal), or which the
                                  ///< remeshing could not fix, gives up its flipped faces and the
                                  ///< segmentation continues (see repairRounds)
  int repairRounds = 3;         ///< at most this many such rounds; 0 = emit the first result as it is
  double smallPartShare = 0.01; ///< parts with at most this share of the surface area are offered to a
                                ///< neighbour and join it where the deformed result passes the checks
                                ///< (absorbSmallParts, --small-parts); 0 = keep every part as segmented
  int runnersUp = 3;            ///< before repairing, deform up to this many next restarts by energy and take
                                ///< the first whose parts need no repair; 0 = always the lowest energy (Sec 5.2)
};

/// The input in the unit cube (Sec 8.1) with everything later stages share.
/// Throws InputError("invalid parameter: --name must be ...") for an absurd
/// value (NaN, negative gamma, zero directions, ...). The CLI, the editor and
/// session files share these limits.
void validatePipelineOptions(const PipelineOptions& options);

struct PreparedMesh {
  LoadedMesh loaded;            ///< as read, input coordinates
  UnitTransform toUnit;         ///< input -> unit cube
  TriMesh unit;                 ///< the mesh in the unit cube
  MeshTopology topology;
  std::vector<Vec3> normals;    ///< unit face normals (unit-cube frame)
  std::vector<double> areas;    ///< face areas (unit-cube units)
};

PreparedMesh prepareMesh(LoadedMesh loaded);

/// Maps constraint masks given per *input* triangle (the file's order, the
/// format of --constraints) to the prepared mesh's faces (degenerate faces
/// dropped). Masks already of the prepared size are returned unchanged.
UserConstraints constraintsForPreparedMesh(const PreparedMesh& mesh, const UserConstraints& perInputTriangle);

/// Per input triangle, the part of the prepared face it maps to; a dropped
/// (zero-area) triangle takes the part of the nearest kept triangle in file
/// order, so labels.txt always has one valid part id per input triangle.
std::vector<int> inputTriangleParts(const PreparedMesh& mesh, const std::vector<int>& facePart);

/// Timings in seconds, one per stage, in the order they ran.
struct StageTimes {
  std::vector<std::pair<std::string, double>> stages;
  void add(const std::string& name, double seconds) { stages.emplace_back(name, seconds); }
};

/// The directions and their labels.
struct Candidates {
  std::vector<Vec3> directions;    ///< sampled (antipodally symmetric), then refined (Sec 4.3); print adds standing ones
  std::vector<CandidateSet> sets;  ///< one per direction and front component, deduplicated (the labels)
};

/// Sec 4, 4.1, 4.3: uniform directions, their candidate sets with gamma
/// relaxation, then the adaptive refinement around the directions whose
/// largest front component is a local maximum, and the refined directions'
/// sets; before build-volume trimming and occlusion. The sets of a sampled
/// direction contain that component, so the refinement's score costs nothing.
/// For --process print: the uniform directions plus standingDirections and
/// Eq. 17's sets (printCandidateSets), no refinement (it scores (C1)
/// components, which print has not). Stage times "candidate sets" and
/// "directions" (the refinement).
Candidates computeFrontSets(const PreparedMesh& mesh, const PipelineOptions& options, const Progress& progress = {},
                            StageTimes* times = nullptr);

/// computeFrontSets, then (Sec 4.2) build-volume trimming and (Sec 5)
/// occlusion marking, except for print ((C2) does not apply): the labels of
/// the segmentation.
Candidates computeCandidates(const PreparedMesh& mesh, const PipelineOptions& options, const Progress& progress = {},
                             StageTimes* times = nullptr);

/// The labeling problem for the given sets and constraints.
SegmentationProblem makeProblem(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                                const UserConstraints& constraints, const PipelineOptions& options);

/// Parts of a labeling after deformation (Sec 6) and remeshing (Sec 6.4);
/// for --process print the labelled faces as they are (no height fields needed).
struct DeformedResult {
  std::vector<Part> parts;          ///< faces index the *input-order* mesh (before remeshing)
  std::vector<int> facePart;        ///< per face of the prepared mesh
  TriMesh deformed;                 ///< remeshed result, INPUT coordinates
  std::vector<int> deformedFacePart;///< per face of `deformed`
  std::vector<Vec3> vertexDisplacement;  ///< per vertex of the prepared mesh: ARAP displacement (input units)
  double arapResidual = 0.0;        ///< Eq. 13 (unit-cube units)
  int violatingBefore = 0, violatingAfterArap = 0, remeshedFaces = 0;
  std::vector<std::string> failures;  ///< constraints that could not be met, with where and why
  std::vector<int> failedParts;     ///< ascending ids of the parts `failures` speaks of
  std::vector<double> partDeviation;///< per part: sampled Hausdorff distance of its emitted surface to its
                                    ///< input faces, fraction of the input's bbox diagonal
  int absorbedParts = 0;            ///< small parts of the labeling that joined a neighbour (absorbSmallParts)
  int absorbedFaces = 0;            ///< their faces
};

DeformedResult deformAndRemesh(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                               const std::vector<int>& labels, const UserConstraints& constraints,
                               const PipelineOptions& options, const Progress& progress = {},
                               StageTimes* times = nullptr);

/// Distinct labels (directions) of the parts of `d`: an absorbed small part may
/// have been its label's only use.
int labelsUsed(const DeformedResult& d);

/// Per face of the prepared mesh, the label of its part in `d` (the
/// labeling it was made from, with absorbed small parts relabelled).
std::vector<int> partLabels(const DeformedResult& d);

/// How far from its input a part that absorbed a small part may end, as a
/// fraction of the bounding-box diagonal, unless its parts were farther before.
inline constexpr double kSmallPartDeviation = 0.005;

/// Small parts joined to a neighbour (core/small_parts.h). `base` is
/// deformAndRemesh's result for `labels`. Each part with at most
/// options.smallPartShare of the surface is offered to a neighbour; the offers
/// are deformed and remeshed together, and an offer is kept only where the
/// part it joins comes out of the remeshing with (C1), (C2) (and C4 with a
/// build volume) holding as `parting check` decides them, edge-connected, and
/// no farther from its input than kSmallPartDeviation or than its own parts
/// were before (never beyond options.maxPartDeviation). A refused part is
/// offered to its next neighbour in the next attempt (three at most, each one
/// deformation of the whole labeling, and a last one when some were refused).
/// Returns `base` when no offer is kept, for --process print (undeformedParts
/// merges there) and with --shell (a joined part's seams would need Eq. 4 afresh).
DeformedResult absorbSmallParts(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                                const std::vector<int>& labels, const UserConstraints& constraints,
                                const PipelineOptions& options, DeformedResult base, const Progress& progress = {},
                                StageTimes* times = nullptr);

/// Everything a full run produces.
struct PipelineResult {
  std::optional<MillResult> mill;   ///< --process mill: per part solid, height map, G-code, reach (runProcessStage)
  std::optional<MoldResult> mold;   ///< --process mold: per part piece, spout, removal analysis (runProcessStage)
  std::optional<PrintResult> print; ///< --process print: per part closed piece and its support (runProcessStage)
  PipelineOptions options;
  std::vector<Vec3> directions;
  std::vector<CandidateSet> sets;
  SegmentResult segmentation;
  DeformedResult deformed;
  StageTimes times;
  bool runnerUp = false;            ///< the lowest-energy restart needed repair and a runner-up that did not was
                                    ///< taken instead (segmentation.bestRestart says which)
  int repairRounds = 0;             ///< rounds that took flipped faces out of failing parts' sets
  int64_t repairedEntries = 0;      ///< set entries taken out by them
  int64_t repairMovedFaces = 0;     ///< faces moved off forbidden seams before the continued searches
  std::string repairNote;           ///< why the repair stopped with parts still to repair, when the search found
                                    ///< no labeling on the reduced sets (empty otherwise)
  int removableRounds = 0;          ///< --require-removable: rounds that barred directions (requireRemovableMold),
                                    ///< also when they failed and the result before them was kept
};

/// Runs every stage on a prepared mesh.
PipelineResult runPipeline(const PreparedMesh& mesh, const UserConstraints& constraints,
                           const PipelineOptions& options, const Progress& progress = {});

/// The process-specific stage after the parts are final (issue #5): for
/// --process mill, fills result.mill (timed as stage "mill"); for --process
/// mold, result.mold (stage "mold"); for --process print, result.print (stage
/// "print"); nothing for --process surface.
/// runPipeline's callers run it before writing; the writer runs it itself
/// when the process's result is missing.
void runProcessStage(const PreparedMesh& mesh, PipelineResult& result, const Progress& progress = {});

/// --require-removable (issue #5): while the mold pieces do not come apart,
/// the directions (labels) of the stuck pieces the cast blocks -- faces not
/// ray-accessible along them (Sec 9.1), which no removal order fixes -- or
/// else of the smallest stuck piece are barred, the search continues from
/// the current labeling, and the parts and the mold are made again; at most
/// options.repairRounds rounds (at least one). Returns why it gave up (and
/// restores the result it was given), or an empty string when the result
/// comes apart (or the run is not a mold run).
std::string requireRemovableMold(const PreparedMesh& mesh, const UserConstraints& constraints, PipelineResult& result,
                                 const Progress& progress = {});

/// Throws InputError unless `dir` is absent, an empty directory, or an earlier
/// parting output (has a parting-result result.json): the only things
/// writeOutputDirectory will replace. Call it before long work to fail early.
void checkOutputDirectoryReplaceable(const std::string& dir);

/// Writes result.json, labels.txt, deformed.obj, part_NN.obj/.stl, scene.glb
/// and the process's files (core/mill_output.h) into `dir`,
/// first into a sibling temporary directory that is renamed when complete.
/// With `writeInputCopy`, also input.obj: the input as processed (for the
/// built-in model, which has no file, so that `parting check` has an input).
void writeOutputDirectory(const std::string& dir, const PreparedMesh& mesh, const PipelineResult& result,
                          bool writeInputCopy = false);

}  // namespace parting
