// The triangle mesh every stage of parting works on: an indexed face list with
// double-precision positions. Kept deliberately plain (two vectors) so that
// stages can be tested on hand-made meshes and data flows one way.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <vector>

namespace parting {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Face = std::array<int, 3>;

/// Indexed triangle mesh. Faces are counter-clockwise seen from outside
/// (outward normals), which `loadMesh` establishes for closed input.
struct TriMesh {
  std::vector<Vec3> V;  ///< #V vertex positions
  std::vector<Face> F;  ///< #F triangles, indices into V

  int numVertices() const { return static_cast<int>(V.size()); }
  int numFaces() const { return static_cast<int>(F.size()); }
};

/// Unnormalized normal (b-a)x(c-a) of face f: twice its area times the unit normal.
Vec3 faceAreaVector(const TriMesh& mesh, int f);
/// Unit normal of face f; zero for a degenerate face.
Vec3 faceNormal(const TriMesh& mesh, int f);
/// Area of face f.
double faceArea(const TriMesh& mesh, int f);
/// Unit normals of all faces.
std::vector<Vec3> faceNormals(const TriMesh& mesh);
/// Areas of all faces.
std::vector<double> faceAreas(const TriMesh& mesh);
/// Axis-aligned bounding box corners (min, max); zero box for an empty mesh.
std::array<Vec3, 2> boundingBox(const TriMesh& mesh);
/// Length of the bounding-box diagonal.
double boundingBoxDiagonal(const TriMesh& mesh);
/// Signed enclosed volume (positive for a closed mesh with outward normals).
double signedVolume(const TriMesh& mesh);

/// The same mesh with its vertices sorted by position (lexicographically) and
/// its faces by their vertices, each face starting at its smallest index. An
/// order that depends on the geometry alone: for outputs of CGAL's
/// corefinement and clipping, whose vertex order follows heap addresses.
TriMesh canonicalOrder(const TriMesh& mesh);

/// Uniform scale + translation that maps the mesh into the unit cube (Sec 8.1:
/// gamma is an area in unit-cube units). `toUnit(p) = (p - offset) * scale`.
struct UnitTransform {
  Vec3 offset = Vec3::Zero();  ///< the bounding box minimum of the input
  double scale = 1.0;          ///< 1 / longest bounding-box side

  Vec3 toUnit(const Vec3& p) const { return (p - offset) * scale; }
  Vec3 toInput(const Vec3& p) const { return p / scale + offset; }
};

/// The transform that fits `mesh` into the unit cube by its longest side.
UnitTransform unitCubeTransform(const TriMesh& mesh);
/// Applies `toUnit` (or `toInput` when `inverse`) to every vertex.
TriMesh transformed(const TriMesh& mesh, const UnitTransform& t, bool inverse = false);

/// Deterministic points spread over a mesh by area: systematic sampling along
/// the cumulative area (every face gets its share, large faces several
/// points), each at a pseudo-random interior barycentric position so that
/// rays avoid the mesh's own edges and vertices.
/// `faceOf`, when given, gets the face of each point.
std::vector<Vec3> sampleSurface(const TriMesh& mesh, int count, std::vector<int>* faceOf = nullptr);

}  // namespace parting
