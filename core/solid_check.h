// Is a triangle mesh a solid a machine (or a slicer, or a mold maker) can
// use? Closed, edge- and vertex-manifold, consistently and outwardly
// oriented, free of degenerate faces and of self-intersections, with positive
// volume. Used on every emitted solid (mill stock now; molds and print pieces
// later) at write time and again by `parting check` on the written files.
#pragma once

#include "core/check.h"
#include "core/mesh.h"

#include <nlohmann/json.hpp>

#include <string>

namespace parting {

struct SolidReport {
  bool closed = false;             ///< every edge has exactly two faces
  bool edgeManifold = false;       ///< no edge has more than two faces
  bool vertexManifold = false;     ///< the faces around every vertex form one fan
  bool consistentlyOriented = false;  ///< each edge is traversed once in each direction
  bool noDegenerateFaces = false;  ///< no face with zero area (exact collinearity test)
  bool noSelfIntersections = false;  ///< CGAL PMP does_self_intersect (exact predicates) finds none
  bool outward = false;            ///< every connected component encloses positive signed volume
  double volume = 0.0;             ///< signed volume (positive for an outward closed solid)
  std::string problem;             ///< the first failure, one line with where; empty when ok

  bool ok() const {
    return closed && edgeManifold && vertexManifold && consistentlyOriented && noDegenerateFaces &&
           noSelfIntersections && outward && volume > 0.0;
  }
  nlohmann::json toJson() const;
};

/// Checks `mesh` as a solid. The self-intersection test runs only when the
/// mesh is a closed, oriented 2-manifold (CGAL needs a valid face graph).
SolidReport checkSolid(const TriMesh& mesh);

/// The "solid" item of `parting check` for a solid written to `path` (STL or
/// OBJ): fails when the file is missing, unreadable or not a valid solid.
CheckItem checkSolidFile(const std::string& path);

}  // namespace parting
