#include "render/renderer.h"

#include "render/display_proxy.h"
#include "render/gl_objects.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace parting {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Layers above this size are drawn through their proxy while the camera
/// moves (twice the proxy's target, so a proxy always saves most of the work).
constexpr int kProxyMinFaces = 2 * DisplayProxyOptions{}.targetFaces;
/// More changed faces than this redraw the whole surface (a stroke changes
/// a few thousand; a new labeling may change most).
constexpr size_t kMaxChangedFaces = 50000;

/// Vertex arrays of one drawable triangle set: three unshared vertices per
/// face, in face order (see shaders/mesh.vert.glsl).
struct SurfaceGpu {
  explicit SurfaceGpu(const GlApi& gl) : vao(gl), positions(gl), normals(gl), scalars(gl) {}
  GlVertexArray vao;
  GlBuffer positions, normals, scalars;
  int vertexCount = 0;  ///< 3 * #F
};

/// The motion proxy of a large layer (render/display_proxy.h) on the GPU.
struct ProxyGpu {
  explicit ProxyGpu(const GlApi& gl) : surface(gl), sourceFace(gl, GL_R32I) {}
  SurfaceGpu surface;
  GlBufferTexture sourceFace;  ///< per proxy face: the original face whose word it shows
  DisplayProxy shape;          ///< kept for the heat-map values (proxy vertex -> original vertex)
  uint64_t scalarVersion = ~0ull;
};

/// GPU copy of one SceneLayer, with the versions it was built from.
struct LayerGpu {
  explicit LayerGpu(const GlApi& gl) : full(gl), faceData(gl, GL_R32UI) {}
  SurfaceGpu full;
  std::unique_ptr<ProxyGpu> proxy;  ///< built on the first moving frame, dropped with the geometry
  GlBufferTexture faceData;
  std::vector<uint32_t> uploadedWords;  ///< CPU copy of faceData (the partial pass diffs it)
  const TriMesh* mesh = nullptr;
  uint64_t geometryVersion = ~0ull, faceDataVersion = ~0ull, scalarVersion = ~0ull;
  double diagonal = 1.0;
  std::array<Vec3, 2> box{Vec3::Zero(), Vec3::Zero()};  ///< bounding box of the positions
  float scalarMax = 0.0f;
};

/// Small per-frame geometry (arrows, box, cursor): positions, colours, normals.
struct LineBatch {
  std::vector<float> positions, colors, normals;
  void add(const Vec3& p, const Eigen::Vector3f& c, const Vec3& n = Vec3::UnitZ()) {
    for (int i = 0; i < 3; ++i) {
      positions.push_back(static_cast<float>(p[i]));
      colors.push_back(c[i]);
      normals.push_back(static_cast<float>(n[i]));
    }
  }
  int count() const { return static_cast<int>(positions.size() / 3); }
  void clear() { positions.clear(), colors.clear(), normals.clear(); }
};

std::vector<float> vertexNormals(const TriMesh& mesh) {
  std::vector<Vec3> acc(mesh.V.size(), Vec3::Zero());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Vec3 a = faceAreaVector(mesh, f);  // area weighting
    for (int k = 0; k < 3; ++k) acc[mesh.F[f][k]] += a;
  }
  std::vector<float> out(acc.size() * 3);
  for (size_t v = 0; v < acc.size(); ++v) {
    const Vec3 n = acc[v].norm() > 0 ? Vec3(acc[v].normalized()) : Vec3::UnitZ();
    for (int i = 0; i < 3; ++i) out[3 * v + i] = static_cast<float>(n[i]);
  }
  return out;
}

/// Unshared vertices, three per face in face order (see shaders/mesh.vert.glsl).
void uploadGeometry(SurfaceGpu& gpu, const TriMesh& mesh) {
  const std::vector<float> vertexNormal = vertexNormals(mesh);
  std::vector<float> positions(mesh.F.size() * 9), normals(mesh.F.size() * 9);
  for (size_t f = 0; f < mesh.F.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F[f][k];
      for (int i = 0; i < 3; ++i) {
        positions[9 * f + 3 * k + i] = static_cast<float>(mesh.V[v][i]);
        normals[9 * f + 3 * k + i] = vertexNormal[3 * v + i];
      }
    }
  gpu.positions.upload(GL_ARRAY_BUFFER, positions.data(), positions.size() * sizeof(float));
  gpu.normals.upload(GL_ARRAY_BUFFER, normals.data(), normals.size() * sizeof(float));
  gpu.vao.floatAttribute(0, gpu.positions, 3);
  gpu.vao.floatAttribute(1, gpu.normals, 3);
  gpu.vertexCount = static_cast<int>(3 * mesh.F.size());
}

/// Per-corner heat-map values: `value(v)` of each face's vertices. Returns their maximum.
template <class Value>
float uploadScalars(SurfaceGpu& gpu, const TriMesh& mesh, const Value& value) {
  std::vector<float> scalars(3 * mesh.F.size(), 0.0f);
  float top = 0.0f;
  for (size_t f = 0; f < mesh.F.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      scalars[3 * f + k] = value(static_cast<size_t>(mesh.F[f][k]));
      top = std::max(top, scalars[3 * f + k]);
    }
  gpu.scalars.upload(GL_ARRAY_BUFFER, scalars.data(), scalars.size() * sizeof(float));
  gpu.vao.floatAttribute(2, gpu.scalars, 1);
  return top;
}

/// The layer's vertex scalar of original vertex v (0 where it has none).
float layerScalar(const SceneLayer& layer, size_t v) {
  return v < layer.vertexScalar.size() ? layer.vertexScalar[v] : 0.0f;
}

void syncLayer(LayerGpu& gpu, const SceneLayer& layer) {
  const TriMesh& mesh = *layer.mesh;
  const bool newMesh = gpu.mesh != layer.mesh || gpu.geometryVersion != layer.geometryVersion;
  if (newMesh) {
    uploadGeometry(gpu.full, mesh);
    gpu.proxy.reset();
    gpu.diagonal = std::max(boundingBoxDiagonal(mesh), 1e-12);
    gpu.box = boundingBox(mesh);
    gpu.mesh = layer.mesh;
    gpu.geometryVersion = layer.geometryVersion;
  }
  if (newMesh || gpu.faceDataVersion != layer.faceDataVersion) {
    if (layer.faceData.size() == mesh.F.size()) {
      gpu.uploadedWords = layer.faceData;
    } else {  // missing or stale: no parts, no flags
      gpu.uploadedWords.assign(mesh.F.size(), kNoPart);
    }
    gpu.faceData.upload(gpu.uploadedWords.data(), gpu.uploadedWords.size() * sizeof(uint32_t));
    gpu.faceDataVersion = layer.faceDataVersion;
  }
  if (newMesh || gpu.scalarVersion != layer.scalarVersion) {
    gpu.scalarMax = uploadScalars(gpu.full, mesh, [&](size_t v) { return layerScalar(layer, v); });
    gpu.scalarVersion = layer.scalarVersion;
  }
}

/// The proxy of a synced layer, built on first use; its face words are the
/// layer's (read through sourceFace), its heat-map values follow the layer's.
const ProxyGpu& syncProxy(LayerGpu& gpu, const SceneLayer& layer, const GlApi& gl) {
  if (!gpu.proxy) {
    gpu.proxy = std::make_unique<ProxyGpu>(gl);
    gpu.proxy->shape = makeDisplayProxy(*layer.mesh);
    const DisplayProxy& shape = gpu.proxy->shape;
    uploadGeometry(gpu.proxy->surface, shape.mesh);
    gpu.proxy->sourceFace.upload(shape.sourceFace.data(), shape.sourceFace.size() * sizeof(int));
  }
  ProxyGpu& p = *gpu.proxy;
  if (p.scalarVersion != layer.scalarVersion) {
    uploadScalars(p.surface, p.shape.mesh, [&](size_t v) { return layerScalar(layer, p.shape.sourceVertex[v]); });
    p.scalarVersion = layer.scalarVersion;
  }
  return p;
}

Eigen::Matrix3d tangentFrame(const Vec3& n) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  Eigen::Matrix3d m;
  m.col(2) = n.normalized();
  m.col(0) = m.col(2).cross(a).normalized();
  m.col(1) = m.col(2).cross(m.col(0));
  return m;
}

/// A solid arrow (cylinder + cone, 16 sides) as triangles.
void addArrow(LineBatch& tris, const Vec3& origin, const Vec3& d, double length, const Eigen::Vector3f& color) {
  const Eigen::Matrix3d frame = tangentFrame(d);
  const Vec3 u = frame.col(0), v = frame.col(1), w = frame.col(2);
  const double shaft = 0.72 * length, r = 0.025 * length, headR = 0.07 * length;
  const Vec3 tip = origin + w * length, neck = origin + w * shaft;
  constexpr int kSides = 16;
  for (int i = 0; i < kSides; ++i) {
    const double a0 = 2 * kPi * i / kSides, a1 = 2 * kPi * (i + 1) / kSides;
    const Vec3 e0 = std::cos(a0) * u + std::sin(a0) * v, e1 = std::cos(a1) * u + std::sin(a1) * v;
    const Vec3 p0 = origin + r * e0, p1 = origin + r * e1, q0 = neck + r * e0, q1 = neck + r * e1;
    tris.add(p0, color, e0), tris.add(p1, color, e1), tris.add(q1, color, e1);
    tris.add(p0, color, e0), tris.add(q1, color, e1), tris.add(q0, color, e0);
    const Vec3 h0 = neck + headR * e0, h1 = neck + headR * e1;
    tris.add(h0, color, e0 + 0.4 * w), tris.add(h1, color, e1 + 0.4 * w), tris.add(tip, color, w);
    tris.add(h0, color, -w), tris.add(neck, color, -w), tris.add(h1, color, -w);
  }
}

void addBox(LineBatch& lines, const Vec3& lo, const Vec3& size, const Eigen::Vector3f& color) {
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Vec3 p = lo;
      if (corner & 1) p[a] += size[a];
      if (corner & 2) p[b] += size[b];
      Vec3 q = p;
      q[axis] += size[axis];
      lines.add(p, color), lines.add(q, color);
    }
  }
}

void addCircle(LineBatch& lines, const BrushCursor& brush) {
  const Eigen::Matrix3d frame = tangentFrame(brush.normal);
  const Eigen::Vector3f color = brush.erase ? Eigen::Vector3f(1.0f, 0.3f, 0.2f) : Eigen::Vector3f(1.0f, 1.0f, 0.3f);
  const Vec3 c = brush.center;
  constexpr int kSegments = 48;
  for (int i = 0; i < kSegments; ++i) {
    const double a0 = 2 * kPi * i / kSegments, a1 = 2 * kPi * (i + 1) / kSegments;
    lines.add(c + brush.radius * (std::cos(a0) * frame.col(0) + std::sin(a0) * frame.col(1)), color);
    lines.add(c + brush.radius * (std::cos(a1) * frame.col(0) + std::sin(a1) * frame.col(1)), color);
  }
}

}  // namespace

Vec3 explodeOffset(const ScenePart& part, float explode, double diagonal) {
  return part.direction * (static_cast<double>(explode) * 0.5 * diagonal);
}

namespace {

/// The layer drawn for the scene's view settings (pieces, deformed or
/// original), its parts and its GPU copy.
struct ActiveLayer {
  const SceneLayer& layer;
  const std::vector<ScenePart>& parts;
  LayerGpu& gpu;
};

}  // namespace

struct Renderer::Impl {
  explicit Impl(const GlApi& api)
      : gl(api),
        meshProgram(api, "mesh.vert.glsl", "", "mesh.frag.glsl"),
        lineProgram(api, "lines.vert.glsl", "", "lines.frag.glsl"),
        legendProgram(api, "legend.vert.glsl", "", "legend.frag.glsl"),
        original(api), deformed(api), pieces(api),
        partColors(api, GL_RGBA32F), partOffsets(api, GL_RGBA32F),
        batchVao(api), batchPositions(api), batchColors(api), batchNormals(api),
        legendVao(api), legendPositions(api), legendT(api), changedIndexBuffer(api) {}

  void uploadParts(const std::vector<ScenePart>& parts, float explode, double diagonal) {
    std::vector<float> colors(4 * std::max<size_t>(parts.size(), 1), 0.0f), offsets(colors.size(), 0.0f);
    for (size_t p = 0; p < parts.size(); ++p) {
      const Vec3 o = explodeOffset(parts[p], explode, diagonal);
      for (int i = 0; i < 3; ++i) {
        colors[4 * p + i] = parts[p].color[i];
        offsets[4 * p + i] = static_cast<float>(o[i]);
      }
    }
    partColors.upload(colors.data(), colors.size() * sizeof(float));
    partOffsets.upload(offsets.data(), offsets.size() * sizeof(float));
  }

  /// The layer's surface, or its motion proxy when `proxy` is set (seams and
  /// wireframe are off there: the proxy's edges are not the mesh's).
  void drawSurface(const LayerGpu& gpu, const ProxyGpu* proxy, const std::vector<int>* faces, const Scene& scene,
                   const Camera& camera, const Eigen::Matrix4f& vp) {
    const ViewSettings& v = scene.view;
    meshProgram.use();
    meshProgram.set("uViewProjection", vp);
    meshProgram.set("uEye", Eigen::Vector3f(camera.eye().cast<float>()));
    meshProgram.set("uFlat", v.flatShading ? 1 : 0);
    meshProgram.set("uWireframe", v.wireframe && !proxy ? 1 : 0);
    meshProgram.set("uSeams", v.seams && !proxy ? 1 : 0);
    meshProgram.set("uProxy", proxy ? 1 : 0);
    meshProgram.set("uOverlays", v.overlays ? 1 : 0);
    meshProgram.set("uViolations", v.violations && !v.heatMap ? 1 : 0);
    meshProgram.set("uHeatMap", v.heatMap ? 1 : 0);
    meshProgram.set("uHeatMax", v.heatMax > 0 ? v.heatMax : gpu.scalarMax);
    meshProgram.set("uSelectedPart", v.selectedPart);
    gpu.faceData.bind(0);
    partColors.bind(1);
    partOffsets.bind(2);
    if (proxy) proxy->sourceFace.bind(3);
    meshProgram.set("uFaceData", 0);
    meshProgram.set("uPartColor", 1);
    meshProgram.set("uPartOffset", 2);
    meshProgram.set("uSourceFace", 3);  // its own unit even when unused: samplers of two types may not share one
    const SurfaceGpu& surface = proxy ? proxy->surface : gpu.full;
    surface.vao.bind();
    if (!faces) {
      gl.DrawArrays(GL_TRIANGLES, 0, surface.vertexCount);
      return;
    }
    // Face f's corners are vertices 3f..3f+2; gl_VertexID is the index, so
    // the shader reads the same face word as in the full pass.
    std::vector<uint32_t>& indices = changedIndices;
    indices.clear();
    for (int f : *faces) indices.insert(indices.end(), {3u * f, 3u * f + 1, 3u * f + 2});
    changedIndexBuffer.upload(GL_ELEMENT_ARRAY_BUFFER, indices.data(), indices.size() * sizeof(uint32_t),
                              GL_STREAM_DRAW);
    gl.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(indices.size()), GL_UNSIGNED_INT, nullptr);
  }

  void drawBatch(const LineBatch& batch, GLenum mode, bool lit, const Camera& camera, const Eigen::Matrix4f& vp) {
    if (batch.count() == 0) return;
    batchPositions.upload(GL_ARRAY_BUFFER, batch.positions.data(), batch.positions.size() * sizeof(float),
                          GL_DYNAMIC_DRAW);
    batchColors.upload(GL_ARRAY_BUFFER, batch.colors.data(), batch.colors.size() * sizeof(float), GL_DYNAMIC_DRAW);
    batchNormals.upload(GL_ARRAY_BUFFER, batch.normals.data(), batch.normals.size() * sizeof(float),
                        GL_DYNAMIC_DRAW);
    batchVao.floatAttribute(0, batchPositions, 3);
    batchVao.floatAttribute(1, batchColors, 3);
    batchVao.floatAttribute(2, batchNormals, 3);
    lineProgram.use();
    lineProgram.set("uViewProjection", vp);
    lineProgram.set("uEye", Eigen::Vector3f(camera.eye().cast<float>()));
    lineProgram.set("uLit", lit ? 1 : 0);
    batchVao.bind();
    gl.DrawArrays(mode, 0, batch.count());
  }

  void drawLegend() {
    // A vertical bar at the right edge; values are labelled by the panel.
    const float x0 = 0.86f, x1 = 0.92f, y0 = -0.7f, y1 = 0.7f;
    const float positions[] = {x0, y0, x1, y0, x0, y1, x1, y1};
    const float t[] = {0, 0, 1, 1};
    legendPositions.upload(GL_ARRAY_BUFFER, positions, sizeof positions, GL_DYNAMIC_DRAW);
    legendT.upload(GL_ARRAY_BUFFER, t, sizeof t, GL_DYNAMIC_DRAW);
    legendVao.floatAttribute(0, legendPositions, 2);
    legendVao.floatAttribute(1, legendT, 1);
    legendProgram.use();
    gl.Disable(GL_DEPTH_TEST);
    legendVao.bind();
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    gl.Enable(GL_DEPTH_TEST);
  }

  const GlApi& gl;
  GlProgram meshProgram, lineProgram, legendProgram;
  LayerGpu original, deformed, pieces;

  ActiveLayer active(const Scene& scene) {
    const ViewSettings& v = scene.view;
    if (v.showPieces && scene.pieces.mesh) return {scene.pieces, scene.pieceParts, pieces};
    if (v.showDeformed && scene.deformed.mesh) return {scene.deformed, scene.deformedParts, deformed};
    return {scene.original, scene.parts, original};
  }
  GlBufferTexture partColors, partOffsets;
  GlVertexArray batchVao;
  GlBuffer batchPositions, batchColors, batchNormals;
  GlVertexArray legendVao;
  GlBuffer legendPositions, legendT;
  LineBatch lines, solids;
  /// What the framebuffer holds after the last drawSurface that drew the
  /// full mesh (or changed faces over it): the base of the next partial pass.
  struct LastSurface {
    bool valid = false;
    std::vector<double> key;      ///< surfaceKey of that pass
    std::vector<uint32_t> words;  ///< the per-face words it showed

    /// True if only per-face words differ from this pass (same key), and at
    /// most kMaxChangedFaces of them; `changed` gets those faces.
    bool changedFaces(const std::vector<double>& now, const std::vector<uint32_t>& nowWords,
                      std::vector<int>& changed) const {
      changed.clear();
      if (!valid || key != now || words.size() != nowWords.size()) return false;
      for (size_t f = 0; f < words.size(); ++f) {
        if (words[f] == nowWords[f]) continue;
        if (changed.size() == kMaxChangedFaces) return false;
        changed.push_back(static_cast<int>(f));
      }
      return true;
    }
  } lastSurface;
  std::vector<int> changedFaces;
  std::vector<uint32_t> changedIndices;
  GlBuffer changedIndexBuffer;
};

Renderer::Renderer(const GlApi& gl) : impl_(std::make_unique<Impl>(gl)) {}
Renderer::~Renderer() = default;

void Renderer::draw(const Scene& scene, const Camera& camera, int x, int y, int width, int height) {
  drawScene(scene, camera, x, y, width, height);
  if (scene.view.brush) drawCursor(*scene.view.brush, camera, x, y, width, height);
}

void Renderer::drawCursor(const BrushCursor& brush, const Camera& camera, int x, int y, int width, int height) {
  Impl& r = *impl_;
  const GlApi& gl = r.gl;
  gl.Viewport(x, y, width, height);
  gl.Disable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_SCISSOR_TEST);
  r.lines.clear();
  addCircle(r.lines, brush);
  const Eigen::Matrix4f vp = camera.projection(static_cast<double>(width) / std::max(height, 1)) * camera.view();
  r.drawBatch(r.lines, GL_LINES, false, camera, vp);
  gl.Enable(GL_DEPTH_TEST);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

bool Renderer::drawScene(const Scene& scene, const Camera& camera, int x, int y, int width, int height, bool moving) {
  const SurfaceDraw drawn = drawSurface(scene, camera, x, y, width, height, moving, false);
  drawDecorations(scene, camera, x, y, width, height);
  return drawn == SurfaceDraw::Proxy;
}

namespace {

/// Everything but the per-face words that the surface pass's pixels depend
/// on: equal keys and equal words give equal images.
std::vector<double> surfaceKey(const Scene& scene, const SceneLayer& layer, const std::vector<ScenePart>& parts,
                               const Eigen::Matrix4f& vp, const Vec3& eye, const std::array<int, 4>& viewport,
                               GLint framebuffer) {
  const ViewSettings& v = scene.view;
  std::vector<double> k = {double(reinterpret_cast<uintptr_t>(&layer)), double(reinterpret_cast<uintptr_t>(layer.mesh)),
                           double(layer.geometryVersion), double(layer.scalarVersion), double(layer.closed),
                           double(framebuffer), double(viewport[0]), double(viewport[1]), double(viewport[2]),
                           double(viewport[3]), eye.x(), eye.y(), eye.z(), double(v.flatShading), double(v.wireframe),
                           double(v.seams), double(v.overlays), double(v.violations), double(v.heatMap), v.heatMax,
                           v.explode, double(v.selectedPart), v.background.x(), v.background.y(), v.background.z()};
  for (int i = 0; i < 16; ++i) k.push_back(vp.data()[i]);
  for (const ScenePart& p : parts) k.insert(k.end(), {p.color.x(), p.color.y(), p.color.z()});
  return k;
}

}  // namespace

Renderer::SurfaceDraw Renderer::drawSurface(const Scene& scene, const Camera& camera, int x, int y, int width,
                                            int height, bool moving, bool incremental) {
  Impl& r = *impl_;
  const GlApi& gl = r.gl;
  const ViewSettings& v = scene.view;
  const auto [layer, parts, gpu] = r.active(scene);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_SCISSOR_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.Viewport(x, y, width, height);
  const bool empty = !layer.mesh || layer.mesh->F.empty();
  if (!empty) {
    syncLayer(gpu, layer);
    r.uploadParts(parts, v.explode, gpu.diagonal);
  }
  const Eigen::Matrix4f vp = camera.projection(static_cast<double>(width) / std::max(height, 1)) * camera.view();
  const Vec3 eye = camera.eye();
  GLint framebuffer = 0;
  gl.GetIntegerv(GL_FRAMEBUFFER_BINDING, &framebuffer);
  std::vector<double> key = surfaceKey(scene, layer, parts, vp, eye, {x, y, width, height}, framebuffer);
  const bool coarse = !empty && moving && layer.mesh->numFaces() > kProxyMinFaces;

  // Only the faces whose word changed (a stroke's overlay, a local move's
  // labels) are drawn over the image left by the last full pass: same
  // vertices, same program, so each lands on the depth it had and wins the
  // GL_LEQUAL test exactly where it is visible. Not with the exploded view
  // (a face changing part moves) and not for large changes.
  const std::vector<uint32_t>& words = gpu.uploadedWords;
  std::vector<int>& changed = r.changedFaces;
  const bool partial = incremental && !coarse && !empty && v.explode == 0.0f &&
                       r.lastSurface.changedFaces(key, words, changed);
  if (!partial) {
    gl.ClearColor(v.background.x(), v.background.y(), v.background.z(), 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  r.lastSurface.valid = false;
  if (empty) return SurfaceDraw::Full;
  if (partial && changed.empty()) {
    r.lastSurface.valid = true;
    return SurfaceDraw::ChangedFaces;
  }
  // A closed surface seen from outside shows only its front faces. Culling
  // the back faces spares llvmpipe half the rasterizing (a 400k-face frame
  // 80 -> 56 ms by a harness on OSMesa). Not in the exploded view, where the
  // parts open up, nor with the eye inside the bounding box.
  const bool eyeOutside = (eye.array() < gpu.box[0].array()).any() || (eye.array() > gpu.box[1].array()).any();
  const bool cull = layer.closed && v.explode == 0.0f && eyeOutside;
  if (cull) gl.Enable(GL_CULL_FACE);
  gl.DepthFunc(partial ? GL_LEQUAL : GL_LESS);
  r.drawSurface(gpu, coarse ? &syncProxy(gpu, layer, gl) : nullptr, partial ? &changed : nullptr, scene, camera, vp);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  gl.BindVertexArray(0);
  gl.UseProgram(0);
  if (!coarse && incremental) {  // drawScene goes on to draw arrows into the same framebuffer: no base
    r.lastSurface.valid = true;
    r.lastSurface.key = std::move(key);
    r.lastSurface.words = words;
  }
  return coarse ? SurfaceDraw::Proxy : partial ? SurfaceDraw::ChangedFaces : SurfaceDraw::Full;
}

void Renderer::drawDecorations(const Scene& scene, const Camera& camera, int x, int y, int width, int height) {
  Impl& r = *impl_;
  const GlApi& gl = r.gl;
  const ViewSettings& v = scene.view;
  const auto [layer, parts, gpu] = r.active(scene);
  if (!layer.mesh || layer.mesh->F.empty()) return;
  gl.Viewport(x, y, width, height);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  const Eigen::Matrix4f vp = camera.projection(static_cast<double>(width) / std::max(height, 1)) * camera.view();
  r.solids.clear();
  r.lines.clear();
  if (v.arrows) {
    // Parts come largest first. A random start labeling has thousands of tiny
    // parts; their arrows would hide the model and cost a frame on llvmpipe.
    constexpr size_t kMaxArrows = 64;
    for (size_t p = 0; p < std::min(parts.size(), kMaxArrows); ++p) {
      const Vec3 origin = parts[p].anchor + explodeOffset(parts[p], v.explode, gpu.diagonal);
      const Eigen::Vector3f c = static_cast<int>(p) == v.selectedPart ? Eigen::Vector3f(1, 1, 1) : parts[p].color;
      addArrow(r.solids, origin, parts[p].direction, 0.18 * gpu.diagonal, c);
    }
  }
  if (v.buildVolume) addBox(r.lines, gpu.box[0], *v.buildVolume, Eigen::Vector3f(0.9f, 0.9f, 0.9f));
  r.drawBatch(r.solids, GL_TRIANGLES, true, camera, vp);
  r.drawBatch(r.lines, GL_LINES, false, camera, vp);
  if (v.heatMap) r.drawLegend();
  gl.BindVertexArray(0);
  gl.UseProgram(0);
}

}  // namespace parting
