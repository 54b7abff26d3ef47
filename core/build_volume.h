// The build-volume constraint (C4, Sec 3.2) and its enforcement by trimming
// candidate sets (Sec 4.2). A part is fabricated with its direction d along
// the machine's Z axis and may be rotated freely about d, so "fits" means:
// some rotation about d brings its extents along (X, Y, d) within the cuboid.
#pragma once

#include "core/face_sets.h"
#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <limits>
#include <vector>

namespace parting {

struct BuildVolumeOptions {
  Vec3 size = Vec3::Constant(std::numeric_limits<double>::infinity());  ///< cuboid (X, Y, Z), Z along d; unit-cube units; infinite = no limit
  double voxel = 0.02;      ///< Sec 4.2: voxel edge of the area grid (unit-cube units), coarsened to at most maxCells per axis
  int maxCells = 32;        ///< upper bound on voxels along one axis of a set's box: a grid is at most 32^3 cells, so
                            ///< hundreds of large sets trim in well under a second
  double tolerance = 1e-9;  ///< relative slack on the extents, as in the checker's C4 (round-off of the frame)
};

/// A rotation about d at which points fit a cuboid, or the reason they don't.
struct BuildVolumePlacement {
  bool fits = false;           ///< some rotation about d gives extents <= size * (1 + tol)
  double angle = 0.0;          ///< rotation (radians) of the X axis from makeFrame(d).u towards .v, valid when fits
  Vec3 extent = Vec3::Zero();  ///< extents along (X, Y, d) at `angle` (at angle 0 when nothing fits)
};

/// Decides (C4) exactly up to round-off. The height along d must fit size.z;
/// in the plane, the widths of the 2D convex hull along X(theta) and
/// Y(theta) are sinusoids between the angles where a caliper's contact vertex
/// changes (rotating calipers over the hull), so each piece is solved in closed
/// form. Orientations with a hull edge flush to a side are not enough (a long
/// thin stick fits only diagonally). Rotating by 90 degrees swaps X and Y, so
/// both assignments of the sides are covered. `d` need not be unit.
BuildVolumePlacement placeInBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& size,
                                        double tol = 1e-9);

/// True when `points` fit the cuboid `size` with Z along d for some rotation about d.
bool fitsBuildVolume(const std::vector<Vec3>& points, const Vec3& d, const Vec3& size, double tol = 1e-9);

/// The distinct vertex positions of the given faces (sorted by vertex index).
std::vector<Vec3> faceSetVertices(const TriMesh& mesh, const std::vector<int>& faces);

/// Sec 4.2: every set that does not fit the build volume is trimmed. In the
/// set's frame (Z along d, X/Y along the principal axes of its projection; both
/// assignments of the cuboid's X/Y sides are tried) the set's box is voxelized,
/// the face areas are binned by centroid, and the cuboid position with the
/// largest enclosed area is found with 3D prefix sums (O(1) per position).
/// Faces whose three vertices all lie in that cuboid stay; each edge-connected
/// component of them becomes a set. The faces that left are split into
/// components and trimmed again the same way, so every face of an input set
/// stays in some output set (the labeling keeps its coverage). Every output
/// set fits the volume, hence so does every part cut from it: (C4) holds by
/// construction. Flags and directions are kept; areas are recomputed. Sets
/// that fit are passed through unchanged, in order. A face that alone does
/// not fit the volume in its set's direction is dropped from that set.
/// Throws InputError if a grid would exceed 2^24 cells (volume far too small).
std::vector<CandidateSet> trimToBuildVolume(const TriMesh& mesh, const MeshTopology& topo,
                                            std::vector<CandidateSet> sets, const BuildVolumeOptions& options = {},
                                            const Progress& progress = {});

}  // namespace parting
