#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>

#include "core/errors.h"
#include "core/mesh_readers.h"

namespace parting {
namespace {

// glTF 2.0: every triangle primitive of every mesh reachable from the default
// scene, with node transforms applied, then welded by exact position (glTF
// splits vertices at attribute seams; the topology needs them joined).

bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;  // images are irrelevant to the geometry; do not decode them
}

struct GltfContext {
  const tinygltf::Model& model;
  const std::string& path;
  TriMesh& soup;
  long skippedPrimitives = 0;
};

const tinygltf::Accessor& accessor(const GltfContext& g, int index) {
  if (index < 0 || index >= static_cast<int>(g.model.accessors.size()))
    throw InputError(g.path, "glTF accessor index " + std::to_string(index) + " out of range");
  return g.model.accessors[index];
}

// Checked pointer to element i of an accessor, `size` bytes wide.
const unsigned char* accessorElement(const GltfContext& g, const tinygltf::Accessor& a, size_t i, size_t size) {
  if (a.sparse.isSparse) throw InputError(g.path, "sparse glTF accessors are not supported");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(g.model.bufferViews.size()))
    throw InputError(g.path, "glTF accessor without a valid bufferView");
  const tinygltf::BufferView& view = g.model.bufferViews[a.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(g.model.buffers.size()))
    throw InputError(g.path, "glTF bufferView without a valid buffer");
  const std::vector<unsigned char>& data = g.model.buffers[view.buffer].data;
  const int stride = a.ByteStride(view);
  const size_t offset = view.byteOffset + a.byteOffset + i * static_cast<size_t>(std::max(stride, 0));
  if (stride <= 0 || offset + size > data.size() || offset + size > view.byteOffset + view.byteLength)
    throw InputError(g.path, "glTF accessor reaches outside its buffer");
  return data.data() + offset;
}

std::vector<int> readIndices(const GltfContext& g, const tinygltf::Primitive& prim, int vertexCount) {
  std::vector<int> indices;
  if (prim.indices < 0) {
    indices.resize(static_cast<size_t>(vertexCount));
    std::iota(indices.begin(), indices.end(), 0);
    return indices;
  }
  const tinygltf::Accessor& a = accessor(g, prim.indices);
  const int type = a.componentType;
  const size_t size = type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                      : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                      : type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                       : 0;
  if (size == 0 || a.type != TINYGLTF_TYPE_SCALAR) throw InputError(g.path, "glTF indices of an unsupported type");
  indices.resize(a.count);
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = accessorElement(g, a, i, size);
    uint32_t value = 0;
    if (size == 1) value = *p;
    if (size == 2) value = static_cast<uint32_t>(p[0] | p[1] << 8);
    if (size == 4) std::memcpy(&value, p, 4);
    if (value >= static_cast<uint32_t>(vertexCount))
      throw InputError(g.path, "glTF index " + std::to_string(value) + " out of range (primitive has " +
                                   std::to_string(vertexCount) + " vertices)");
    indices[i] = static_cast<int>(value);
  }
  return indices;
}

// Triangles of a primitive as index triples (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN).
void addPrimitiveTriangles(GltfContext& g, int mode, const std::vector<int>& idx, int base, bool mirrored) {
  const auto add = [&](int a, int b, int c) {
    if (mirrored) std::swap(b, c);  // a transform with negative determinant reverses the winding
    g.soup.F.push_back({base + a, base + b, base + c});
  };
  const size_t n = idx.size();
  if (mode == TINYGLTF_MODE_TRIANGLES)
    for (size_t i = 0; i + 2 < n; i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
  if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)
    for (size_t i = 0; i + 2 < n; ++i)
      i % 2 ? add(idx[i], idx[i + 2], idx[i + 1]) : add(idx[i], idx[i + 1], idx[i + 2]);
  if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
    for (size_t i = 1; i + 1 < n; ++i) add(idx[0], idx[i], idx[i + 1]);
}

void addPrimitive(GltfContext& g, const tinygltf::Primitive& prim, const Eigen::Affine3d& transform) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  const auto position = prim.attributes.find("POSITION");
  if ((mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) ||
      position == prim.attributes.end()) {
    ++g.skippedPrimitives;
    return;
  }
  const tinygltf::Accessor& a = accessor(g, position->second);
  if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw InputError(g.path, "glTF POSITION accessor is not float VEC3");
  const int base = g.soup.numVertices();
  for (size_t i = 0; i < a.count; ++i) {
    float xyz[3];
    std::memcpy(xyz, accessorElement(g, a, i, sizeof xyz), sizeof xyz);
    g.soup.V.push_back(transform * Vec3(xyz[0], xyz[1], xyz[2]));
  }
  const std::vector<int> indices = readIndices(g, prim, static_cast<int>(a.count));
  addPrimitiveTriangles(g, mode, indices, base, transform.linear().determinant() < 0.0);
}

Eigen::Affine3d nodeTransform(const tinygltf::Node& node) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.matrix.size() == 16) {
    t.matrix() = Eigen::Map<const Eigen::Matrix4d>(node.matrix.data());  // column-major, as glTF stores it
    return t;
  }
  if (node.translation.size() == 3) t.translate(Vec3(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  if (node.scale.size() == 3) t.scale(Vec3(node.scale[0], node.scale[1], node.scale[2]));
  return t;
}

void addNode(GltfContext& g, int index, const Eigen::Affine3d& parent, size_t depth) {
  if (index < 0 || index >= static_cast<int>(g.model.nodes.size()))
    throw InputError(g.path, "glTF node index out of range");
  if (depth > g.model.nodes.size()) throw InputError(g.path, "glTF node hierarchy contains a cycle");
  const tinygltf::Node& node = g.model.nodes[index];
  const Eigen::Affine3d transform = parent * nodeTransform(node);
  if (node.mesh >= 0) {
    if (node.mesh >= static_cast<int>(g.model.meshes.size())) throw InputError(g.path, "glTF mesh index out of range");
    for (const tinygltf::Primitive& prim : g.model.meshes[node.mesh].primitives) addPrimitive(g, prim, transform);
  }
  for (const int child : node.children) addNode(g, child, transform, depth + 1);
}

// Joins vertices with identical positions; the first occurrence keeps its place in the order.
void weldByPosition(TriMesh& soup) {
  if (soup.V.empty() || !allFinite(soup.V)) return;  // non-finite input is reported by validation
  const std::vector<int> order = positionOrder(soup.V);
  std::vector<int> first(soup.V.size());
  for (size_t i = 0; i < order.size(); ++i)
    first[order[i]] = i > 0 && soup.V[order[i]] == soup.V[order[i - 1]] ? first[order[i - 1]] : order[i];
  std::vector<int> remap(soup.V.size());
  std::vector<Vec3> welded;
  for (size_t v = 0; v < soup.V.size(); ++v) {
    if (first[v] == static_cast<int>(v))
      remap[v] = static_cast<int>(welded.size()), welded.push_back(soup.V[v]);
    else
      remap[v] = remap[first[v]];
  }
  for (Face& t : soup.F)
    for (int& v : t) v = remap[v];
  soup.V = std::move(welded);
}

}  // namespace

TriMesh readGltfSoup(const std::string& path, bool binary, std::vector<std::string>* warnings) {
  const std::string format = binary ? "GLB" : "glTF";
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skipImage, nullptr);
  std::string error, warning;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, path)
                : loader.LoadASCIIFromFile(&model, &error, &warning, path);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!ok) {
    std::replace(error.begin(), error.end(), '\n', ' ');
    throw InputError(path, "cannot parse as " + format + ": " + error);
  }
  TriMesh soup;
  GltfContext g{model, path, soup};
  const int scene = model.defaultScene >= 0 ? model.defaultScene : model.scenes.empty() ? -1 : 0;
  if (scene >= static_cast<int>(model.scenes.size())) throw InputError(path, "glTF default scene out of range");
  if (scene >= 0) {
    for (const int node : model.scenes[scene].nodes) addNode(g, node, Eigen::Affine3d::Identity(), 0);
  } else {
    // No scene to follow: a library of meshes; take them all, untransformed.
    for (const tinygltf::Mesh& mesh : model.meshes)
      for (const tinygltf::Primitive& prim : mesh.primitives) addPrimitive(g, prim, Eigen::Affine3d::Identity());
    if (!model.meshes.empty()) warnings->push_back("glTF file has no scene; read all its meshes untransformed");
  }
  if (g.skippedPrimitives > 0)
    warnings->push_back("ignored " + std::to_string(g.skippedPrimitives) +
                        " glTF primitive(s) that are not triangles or have no positions");
  weldByPosition(soup);
  return soup;
}

}  // namespace parting
