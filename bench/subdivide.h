// Midpoint 1-to-4 subdivision: the geometry is unchanged (every new vertex lies
// on an old edge), only the face count grows 4x. Used by the benchmark to reach
// the 400k-face target from the meshes in ../shared (skull 100k -> 400k).
#pragma once

#include "core/mesh.h"

namespace parting::bench {

TriMesh subdivideMidpoint(const TriMesh& mesh);
/// Subdivides until the mesh has at least `faces` faces (no-op if it has).
TriMesh subdivideToAtLeast(TriMesh mesh, int faces);

}  // namespace parting::bench
