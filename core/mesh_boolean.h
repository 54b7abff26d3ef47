// Boolean operations on closed triangle meshes through CGAL's corefinement
// (Polygon Mesh Processing) on exact constructions, so the result is a valid
// solid before its points are rounded to doubles; and the small solids the
// mold cuts and adds with them (spout holes, registration keys).
#pragma once

#include "core/mesh.h"

#include <optional>
#include <string>

namespace parting {

/// Index of the first face whose corners are collinear (exact predicate; a
/// zero-length edge included), -1 when there is none. CGAL 5.5's
/// corefinement can crash on such faces (it does not throw): where a chain of
/// cuts could produce them, check before the next one.
int firstDegenerateFace(const TriMesh& m);

/// a minus b; nullopt, and `problem` says why, when CGAL finds no valid result or throws.
std::optional<TriMesh> meshDifference(const TriMesh& a, const TriMesh& b, std::string* problem);

/// a united with b; nullopt and `problem` as above.
std::optional<TriMesh> meshUnion(const TriMesh& a, const TriMesh& b, std::string* problem);

/// Collapses the edges shorter than `tolerance`, shortest first, unless a
/// collapse would turn a face over. Corefinement cuts near existing vertices
/// leave such edges; rounded to float (STL) they become zero-area faces.
TriMesh collapseShortEdges(const TriMesh& m, double tolerance);

/// A closed prism of `segments` sides around the vertical axis through (x, y),
/// from z0 up to z1, outward faces.
TriMesh cylinder(double x, double y, double radius, double z0, double z1, int segments = 32);

/// A closed, outward sphere of `radius` around `center`: an icosahedron
/// subdivided `subdivisions` times (20 * 4^s faces), vertices on the sphere.
TriMesh icosphere(const Vec3& center, double radius, int subdivisions = 2);

}  // namespace parting
