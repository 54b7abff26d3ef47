// The per-format readers behind loadMesh and readTriangles. Each returns the
// file's triangle soup: positions and fan-triangulated faces in input order,
// vertex indices not yet checked, plus warnings about records it skipped.
// Parse errors are InputError("path: problem").
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace parting {

/// OBJ, parsed here in doubles ("v" and "f" records; others are ignored).
TriMesh readObjSoup(const std::string& path, std::vector<std::string>* warnings);
/// OFF: ASCII parsed here in doubles; binary OFF is handed to OpenMesh.
TriMesh readOffSoup(const std::string& path, std::vector<std::string>* warnings);
/// PLY, STL and binary OFF through OpenMesh's readers into a soup importer.
/// STL vertices are merged by position (OpenMesh does that), degenerate STL
/// triangles that OpenMesh skips are put back so input face ids stay right.
TriMesh readOpenMeshSoup(const std::string& path, std::vector<std::string>* warnings);
/// glTF 2.0 (`binary` = .glb): triangle primitives reachable from the default
/// scene, node transforms applied, vertices welded by exact position.
TriMesh readGltfSoup(const std::string& path, bool binary, std::vector<std::string>* warnings);

// Helpers shared by the readers.

/// The whole file as bytes (InputError if it cannot be read).
std::string readWholeFile(const std::string& path);
/// Appends polygon idx[0..n) fan-triangulated in input order: (v0, vi, vi+1).
void addPolygon(TriMesh& soup, const int* idx, size_t n);
/// Adds "ignored n face records with fewer than 3 vertices" when n > 0.
void warnShortPolygons(long n, std::vector<std::string>* warnings);
/// Vertex ids sorted lexicographically by position (ties by id); positions must be finite.
std::vector<int> positionOrder(const std::vector<Vec3>& V);
/// True when no coordinate is NaN or infinite.
bool allFinite(const std::vector<Vec3>& V);

}  // namespace parting
