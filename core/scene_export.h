// scene.glb: the result as one glTF 2.0 binary scene (tinygltf) that opens in
// any viewer: every part as a named, coloured node moved out along its own
// fabrication direction (an exploded view), and, when present, the process's
// solids (mill stock) as a second group beside it, each solid placed from its
// own frame into input coordinates and exploded the same way. Normals are
// left out on purpose: glTF viewers must then shade flat (spec 3.7.2.1),
// which shows the facets as they are. The unit is recorded in
// asset.extras.units (glTF itself says metres; parting does not rescale).
#pragma once

#include "core/mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace parting {

struct SceneNode {
  std::string name;                               ///< node and mesh name, e.g. "part_00"
  TriMesh mesh;                                   ///< in the node's own coordinates
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  ///< node -> scene (before the explode offset)
  Vec3 offset = Vec3::Zero();                     ///< exploded-view translation, scene coordinates
  std::array<float, 4> colour{0.8f, 0.8f, 0.8f, 1.0f};  ///< base colour, linear RGBA
};

struct SceneGroup {
  std::string name;             ///< e.g. "parts", "mill"
  Vec3 translation = Vec3::Zero();
  std::vector<SceneNode> nodes;
};

/// The colour of part `id` (the same hues for a part and its solid).
std::array<float, 4> partColour(int id);

/// Writes `groups` as a binary glTF file; asset.extras = {"units": units,
/// "generator": "parting"}. Throws InputError when the file cannot be written.
void writeSceneGlb(const std::string& path, const std::vector<SceneGroup>& groups, const std::string& units);

}  // namespace parting
