// Reading and writing meshes. Formats: OBJ, OFF, PLY, STL (ASCII and binary)
// through OpenMesh's readers, glTF 2.0 (.gltf/.glb) through tinygltf.
// Polygons are fan-triangulated in input order, so "input face i" below
// always means the i-th triangle after fan triangulation.
#pragma once

#include "core/mesh.h"

#include <string>
#include <vector>

namespace parting {

struct LoadOptions {
  bool fixOrientation = true;    ///< reorient inconsistently oriented faces (and inward closed meshes) and warn
  bool dropDegenerate = true;    ///< drop faces with repeated indices or zero area, and warn
};

/// A validated mesh ready for processing, with its relation to the file.
struct LoadedMesh {
  TriMesh mesh;                    ///< triangles with outward, consistent orientation
  std::string path;
  int inputTriangles = 0;          ///< triangle count of the file after fan triangulation
  std::vector<int> inputToFace;    ///< #inputTriangles: index into mesh.F, or -1 if dropped
  std::vector<char> flipped;       ///< #mesh.F: 1 where the face was reoriented relative to the file
  int components = 0;              ///< edge-connected components (each is processed; parts never span two)
  int boundaryEdges = 0;           ///< edges with one face (an open mesh is allowed)
  std::vector<std::string> warnings;  ///< one line each: what was fixed or dropped, and where
};

/// Loads and validates a mesh. Throws InputError("path: problem") for a missing
/// or unreadable file, unknown extension, garbage content, an empty mesh,
/// NaN/inf coordinates, out-of-range indices, non-manifold edges or vertices
/// (with their count and the first positions), or an orientation that cannot
/// be made consistent (non-orientable). Never returns a half-valid mesh.
LoadedMesh loadMesh(const std::string& path, const LoadOptions& options = {});

/// A mesh made in memory (the built-in model, generated test shapes) as if
/// loaded from a file named `name`: every triangle kept in order, nothing
/// flipped, one component. The mesh must already be valid.
LoadedMesh loadedFromMemory(TriMesh mesh, std::string name);

/// Reads a file into a raw triangle soup without validation (fan triangulated,
/// input order). Used by the checker to read part files. Throws InputError.
TriMesh readTriangles(const std::string& path);

/// Writes OBJ with full double precision ("%.17g"), so a reader gets the exact
/// coordinates back. Writes to `path + ".tmp"` and renames when complete.
void writeObj(const std::string& path, const TriMesh& mesh);
/// Writes binary STL (float32, as the format requires), atomically as above.
void writeStl(const std::string& path, const TriMesh& mesh);

/// `mesh` as an STL file stores it: every coordinate rounded to float.
/// Vertices that round to the same point are welded and the faces that
/// collapse with them dropped (for solids from corefinement, whose cuts can
/// leave vertices closer than float spacing), so that a solid checked in
/// memory is the one a reader of the STL file gets.
TriMesh roundedToFloat(const TriMesh& mesh);
/// Writes `text` to `path` atomically (temporary name, then rename).
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace parting
