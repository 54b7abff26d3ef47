#include "core/scene_export.h"

#include "core/errors.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>

namespace parting {

namespace {

// Appends bytes to the single buffer, 4-byte aligned, as a new buffer view.
int addView(tinygltf::Model& model, const void* data, size_t bytes, int target) {
  std::vector<unsigned char>& buf = model.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int addMesh(tinygltf::Model& model, const SceneNode& n) {
  std::vector<float> positions;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = Eigen::Vector3f::Constant(-INFINITY);
  for (const Vec3& p : n.mesh.V) {
    const Eigen::Vector3f q = p.cast<float>();
    positions.insert(positions.end(), {q.x(), q.y(), q.z()});
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  std::vector<uint32_t> indices;
  for (const Face& t : n.mesh.F) indices.insert(indices.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});

  tinygltf::Accessor pos;
  pos.bufferView = addView(model, positions.data(), positions.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  pos.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  pos.count = n.mesh.V.size();
  pos.type = TINYGLTF_TYPE_VEC3;
  pos.minValues = {lo.x(), lo.y(), lo.z()};  // required for POSITION
  pos.maxValues = {hi.x(), hi.y(), hi.z()};
  model.accessors.push_back(pos);
  tinygltf::Accessor idx;
  idx.bufferView = addView(model, indices.data(), indices.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  idx.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  idx.count = indices.size();
  idx.type = TINYGLTF_TYPE_SCALAR;
  model.accessors.push_back(idx);

  tinygltf::Material material;
  material.name = n.name;
  material.pbrMetallicRoughness.baseColorFactor = {n.colour[0], n.colour[1], n.colour[2], n.colour[3]};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  material.doubleSided = true;  // parts are open surfaces
  model.materials.push_back(material);

  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = static_cast<int>(model.accessors.size()) - 2;
  prim.indices = static_cast<int>(model.accessors.size()) - 1;
  prim.material = static_cast<int>(model.materials.size()) - 1;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.name = n.name;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  return static_cast<int>(model.meshes.size()) - 1;
}

int addNode(tinygltf::Model& model, const SceneNode& n) {
  tinygltf::Node node;
  node.name = n.name;
  node.mesh = addMesh(model, n);
  Eigen::Matrix4d m = n.transform;
  m.block<3, 1>(0, 3) += n.offset;
  node.matrix.resize(16);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) node.matrix[4 * c + r] = m(r, c);  // glTF matrices are column-major
  model.nodes.push_back(node);
  return static_cast<int>(model.nodes.size()) - 1;
}

}  // namespace

std::array<float, 4> partColour(int id) {
  // Golden-angle hues, moderately saturated (the editor uses its own palette).
  const double h = std::fmod(id * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = 1, g = x; break;
    case 1: r = x, g = 1; break;
    case 2: g = 1, b = x; break;
    case 3: g = x, b = 1; break;
    case 4: r = x, b = 1; break;
    default: r = 1, b = x; break;
  }
  const auto mix = [](double c) { return static_cast<float>(0.25 + 0.65 * c); };
  return {mix(r), mix(g), mix(b), 1.0f};
}

void writeSceneGlb(const std::string& path, const std::vector<SceneGroup>& groups, const std::string& units) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "parting";
  tinygltf::Value::Object extras;
  extras["units"] = tinygltf::Value(units);
  extras["note"] = tinygltf::Value(std::string("lengths are the input's; glTF's nominal unit (metre) is not applied"));
  model.asset.extras = tinygltf::Value(extras);
  model.buffers.resize(1);
  tinygltf::Scene scene;
  scene.name = "parting";
  for (const SceneGroup& g : groups) {
    tinygltf::Node group;
    group.name = g.name;
    group.translation = {g.translation.x(), g.translation.y(), g.translation.z()};
    for (const SceneNode& n : g.nodes)
      if (!n.mesh.F.empty()) group.children.push_back(addNode(model, n));
    model.nodes.push_back(group);
    scene.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  const std::string tmp = path + ".tmp";
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, tmp, /*embedImages=*/true, /*embedBuffers=*/true, /*prettyPrint=*/false,
                                   /*writeBinary=*/true))
    throw InputError(path, "cannot write glTF scene");
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path, "cannot rename into place: " + ec.message());
}

}  // namespace parting
