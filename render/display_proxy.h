// A coarse stand-in of a large mesh, drawn while the camera moves. On
// llvmpipe (Xvfb, CI, machines without a GPU) a frame costs about as much as
// setting up its triangles: a 400k-face mesh takes ~60-100 ms whatever the
// shading, so orbiting it runs at ~10 Hz. The proxy (vertex clustering on a
// uniform grid, Rossignac and Borrel 1993) keeps ~50k faces, each drawn with
// the per-face word (part, flags) of one original face it came from, so the
// parts keep their colours while the view turns; the full mesh returns in the
// first frame the camera is still. Display only: nothing is computed on it.
#pragma once

#include "core/mesh.h"

#include <vector>

namespace parting {

struct DisplayProxyOptions {
  int targetFaces = 50000;  ///< the proxy keeps at most about this many faces
};

struct DisplayProxy {
  TriMesh mesh;                   ///< clustered positions and the faces that kept three distinct corners
  std::vector<int> sourceFace;    ///< per proxy face: the original face it stands for
  std::vector<int> sourceVertex;  ///< per proxy vertex: an original vertex of its cluster (heat-map values)
};

/// Clusters `mesh`'s vertices on a grid whose cell is chosen so that at most
/// about `targetFaces` faces survive (a few rounds, each O(#F)). A mesh that
/// already has no more faces is returned as it is (sources are the identity).
DisplayProxy makeDisplayProxy(const TriMesh& mesh, const DisplayProxyOptions& options = {});

}  // namespace parting
