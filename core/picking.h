// CPU picking for the editor's brush (Sec 5.3: "mark faces with a brush
// tool"): a bounding volume hierarchy over the triangles for ray casts, and a
// flood fill of the faces within the brush radius. No GL, so the brush is
// tested without a window; a ray cast on 400k faces takes microseconds,
// well inside a 60 Hz frame.
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"

#include <cstdint>
#include <optional>
#include <vector>

namespace parting {

/// The closest intersection of a ray with the mesh.
struct RayHit {
  int face = -1;                 ///< face index
  double t = 0.0;                ///< ray parameter: point = origin + t * direction
  Vec3 point = Vec3::Zero();     ///< world position of the hit
  Vec3 barycentric = Vec3::Zero();  ///< weights of the face's three vertices
};

/// Median-split BVH over a mesh's triangles (leaves of up to 4). The mesh
/// must outlive the BVH and not change (rebuild after a new mesh).
class MeshBvh {
 public:
  explicit MeshBvh(const TriMesh& mesh);
  /// Closest hit with t in (0, tMax] from either side of a face; nullopt on a miss
  /// (a normal outcome, not an error). `direction` need not be unit.
  std::optional<RayHit> raycast(const Vec3& origin, const Vec3& direction, double tMax = 1e300) const;
  int nodeCount() const { return static_cast<int>(nodes_.size()); }

 private:
  struct Node {
    Eigen::Vector3d lo, hi;  ///< bounds
    int first = 0;           ///< leaf: first entry of order_; inner: right child (left is this + 1)
    int count = 0;           ///< leaf: number of triangles; 0 for an inner node
  };
  int build(int begin, int end, std::vector<Vec3>& centroids);
  const TriMesh* mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;  ///< triangle indices, leaves reference ranges of it
};

/// Faces within `radius` of a surface point, "geodesic-ish": a flood fill
/// from the hit face through the face graph that only enters faces whose
/// centroid lies in the ball of `radius` and whose path length over centroids
/// stays below kPathSlack * radius. The ball gives a round brush; the path
/// bound keeps it from jumping to a nearby sheet that is only connected far
/// away (a fold, a finger next to a cheek). Reuses its buffers: no allocation
/// per stroke sample after the first.
class BrushFill {
 public:
  BrushFill(const TriMesh& mesh, const MeshTopology& topology);
  /// Path length allowed for a face within the ball, in units of the radius (centroid paths zig-zag).
  static constexpr double kPathSlack = 2.0;
  /// The faces as described above (the seed is always included), in order of path length.
  const std::vector<int>& facesWithin(int seedFace, const Vec3& center, double radius);

 private:
  const MeshTopology* topology_;
  std::vector<Vec3> centroids_;
  std::vector<double> distance_;
  std::vector<uint32_t> stamp_;
  uint32_t currentStamp_ = 0;
  std::vector<std::pair<double, int>> heap_;
  std::vector<int> result_;
};

}  // namespace parting
