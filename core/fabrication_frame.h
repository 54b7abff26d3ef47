// The frame a part is made in: Z along its fabrication direction d, X/Y the
// principal axes of its projection (Sec 4.2 rotates parts about d the same
// way), origin at the minimum corner of its bounding box in that frame. The
// part's "frame" and "extent" in result.json and every mill output
// (stock solid, height map, G-code) use this one frame.
#pragma once

#include "core/mesh.h"

#include <nlohmann/json.hpp>

namespace parting {

struct FabricationFrame {
  Vec3 x = Vec3::UnitX();        ///< first axis: direction of the largest variance of the projected vertices
  Vec3 y = Vec3::UnitY();        ///< second axis, z cross x
  Vec3 z = Vec3::UnitZ();        ///< the fabrication direction (unit)
  Vec3 origin = Vec3::Zero();    ///< input coordinates of the frame's origin
  Vec3 extent = Vec3::Zero();    ///< size of the part's bounding box along x, y, z

  /// Input coordinates -> frame coordinates.
  Vec3 toFrame(const Vec3& p) const {
    const Vec3 q = p - origin;
    return {x.dot(q), y.dot(q), z.dot(q)};
  }
  /// Frame coordinates -> input coordinates.
  Vec3 toInput(const Vec3& q) const { return origin + q.x() * x + q.y() * y + q.z() * z; }
  /// The 4x4 matrix of toInput, row-major (for result.json and glTF).
  Eigen::Matrix4d toInputMatrix() const;
};

/// The frame of `part` for direction `d` (need not be unit); the origin is the
/// minimum corner of the part's bounding box in the frame, so every vertex has
/// frame coordinates in [0, extent].
FabricationFrame fabricationFrame(const TriMesh& part, const Vec3& d);

/// {"origin", "x", "y", "z", "to_input": row-major 4x4}, as result.json lists a frame.
nlohmann::json frameToJson(const FabricationFrame& frame);

/// `mesh` with every vertex mapped by toFrame.
TriMesh toFrame(const TriMesh& mesh, const FabricationFrame& frame);

}  // namespace parting
