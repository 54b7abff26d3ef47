// Validation and repair of a triangle soup as it was read from a file. Sec 3
// assumes the input is "a discrete, oriented manifold with or without
// boundary"; this is where that assumption is checked, and established where
// it is safe to do so (dropping degenerate faces, making the orientation
// consistent and outward). Everything else is an InputError.
#pragma once

#include <string>

#include "core/mesh_io.h"

namespace parting {

/// Checks and repairs `soup` (triangles in input order, vertex indices not yet
/// checked) as documented at `loadMesh`. `path` names the file in messages; the
/// result's `path` is set to it. Throws InputError("path: problem") naming the
/// problem, its count and the first location. O(#F log #F).
LoadedMesh validateMesh(const TriMesh& soup, const std::string& path, const LoadOptions& options = {});

/// "(x, y, z)" with 6 significant digits, for messages.
std::string formatPoint(const Vec3& p);

}  // namespace parting
