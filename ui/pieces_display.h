// The editor's pieces view (issue #5: "sees it all exploded in the editor"):
// what the process makes of the parts -- mold pieces, mill stock, print
// pieces -- as one drawable mesh in input coordinates, each piece exploded
// along the direction it comes off the cast (mold) or is made along (mill,
// print). The faces that need the user's attention are marked: every face of
// a mold piece that does not come off or is not a valid solid, the faces of a
// print piece that need support, every face of an invalid mill stock. For
// mill, the per-vertex scalar is the depth the ball-end tool cannot reach
// (core/reachability.h): the heat map of unreachable regions. The worker
// builds it (O(size of the pieces)); the viewer only uploads it.
#pragma once

#include "core/pipeline.h"
#include "core/process_summary.h"
#include "render/scene.h"

#include <vector>

namespace parting {

struct PiecesDisplay {
  Process process = Process::Surface;
  TriMesh mesh;                      ///< every piece, input coordinates, one after the other
  std::vector<ScenePart> parts;      ///< per piece (= its part's id): direction, centroid, the part's colour
  std::vector<uint32_t> faceData;    ///< per face of `mesh`: piece index, kFaceViolating where attention is needed
  std::vector<float> vertexScalar;   ///< mill: per vertex of `mesh` the unreachable depth (model units); else empty
  std::vector<uint8_t> pieceProblem; ///< per piece: 1 = stuck, invalid, incomplete or needing support
  std::vector<SummaryLine> summary;  ///< processSummary of the result (what the CLI prints)
};

/// The pieces of result.mold, result.mill or result.print (whichever is set;
/// an empty display for --process surface). Piece i is part i.
PiecesDisplay makePiecesDisplay(const PipelineResult& result);

}  // namespace parting
