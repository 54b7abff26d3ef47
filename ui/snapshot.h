// What the optimization worker publishes after each step: an immutable
// snapshot (shared as std::shared_ptr<const Snapshot>, never modified after
// publication) so the UI thread can read it while the worker continues.
#pragma once

#include "core/alpha_expansion.h"
#include "core/pipeline.h"
#include "render/scene.h"

#include <memory>
#include <string>
#include <vector>

namespace parting {

struct PiecesDisplay;  // ui/pieces_display.h

/// Parts of a labeling as the viewer and the panel show them.
struct DisplayParts {
  std::vector<int> facePart;          ///< per face: part index (-1 = unlabelled)
  std::vector<Vec3> directions;       ///< per part: unit fabrication direction
  std::vector<int> labels;            ///< per part: its label
  std::vector<int> faceCounts;        ///< per part: number of faces
  std::vector<double> areas;          ///< per part: surface area, input units
  std::vector<int> violating;         ///< per part: faces violating (C1) for its direction
};

/// What the viewer needs to draw a deformed result: computed by the worker
/// (building the remeshed mesh's topology is O(F log F), too slow for a frame).
struct DeformedDisplay {
  std::vector<ScenePart> parts;       ///< per part of DeformedResult::parts
  std::vector<uint32_t> faceData;     ///< packed FaceBits per face of the deformed mesh
};

DeformedDisplay makeDeformedDisplay(const DeformedResult& deformed, double minFacing = 0.0);

/// The d.n below which a face is shown as violating: 0 for (C1), or
/// -cos(overhang angle) for --process print (Eq. 17).
double minFacing(const PipelineOptions& options);

/// Parts = edge-connected components of equal labels (core/parts.h's rule),
/// ordered by decreasing face count. `labelDirections[l]` is label l's direction.
DisplayParts computeDisplayParts(const TriMesh& mesh, const MeshTopology& topology, const std::vector<Vec3>& normals,
                                 const std::vector<int>& labels, const std::vector<Vec3>& labelDirections);

/// One line of the message log; warnings may point at faces to frame.
struct LogEntry {
  enum class Level { Info, Warning, Error } level = Level::Info;
  std::string text;
  std::vector<int> faces;  ///< faces the "frame" button shows (empty = none)
  uint64_t sequence = 0;   ///< worker messages: increasing number (0 for UI messages)
};

struct Snapshot {
  uint64_t generation = 0;            ///< increases with every publication
  std::string stage;                  ///< what the worker is doing ("directions", "sets", "expansion", "deform", "idle")
  double progress = 0.0;              ///< fraction of the current stage
  bool running = false;               ///< the expansion loop is active
  bool converged = false;             ///< a full pass changed nothing
  bool setsReady = false;             ///< candidate sets exist for the current options
  int setCount = 0;                   ///< number of candidate sets (labels)
  std::vector<int> labels;            ///< per face label (index into labelDirections); empty = none yet
  std::shared_ptr<const std::vector<Vec3>> labelDirections;  ///< per label direction (shared across snapshots)
  std::shared_ptr<const DisplayParts> parts;                 ///< parts of `labels`; once `deformed` is of
                                                             ///< `labels`, its parts (small parts absorbed)
  Energy energy;                      ///< Eq. 5 of `labels`
  int64_t expansions = 0;             ///< expansion steps since the last (re)start
  std::vector<int> hardViolations;    ///< faces touching an infinite term (infeasible constraints)
  std::shared_ptr<const DeformedResult> deformed;  ///< latest deformation of `labels`, may be null
  std::shared_ptr<const DeformedDisplay> deformedDisplay;  ///< its drawable form (set with `deformed`)
  std::shared_ptr<const PiecesDisplay> pieces;  ///< the process's solids of the latest deformation, may be null
  bool piecesStale = false;           ///< `pieces` predate the latest deformation or option change
  uint64_t constraintsVersion = 0;    ///< version of the constraints `labels` was optimized for
  uint64_t optionsVersion = 0;        ///< version of the parameters it was optimized for (the editor's count)
  std::vector<LogEntry> messages;     ///< the worker's recent messages, newest last (bounded)
  double stageSeconds = 0.0;          ///< wall time of the last finished stage
};

}  // namespace parting
