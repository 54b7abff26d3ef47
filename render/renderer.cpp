#include "render/renderer.h"

#include "render/display_proxy.h"
#include "render/gl_objects.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

namespace parting {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Layers above this size are drawn through their proxy while the camera
/// moves (twice the proxy's target, so a proxy always saves most of the work).
constexpr int kProxyMinFaces = 2 * DisplayProxyOptions{}.targetFaces;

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
      gpu.faceData.upload(layer.faceData.data(), layer.faceData.size() * sizeof(uint32_t));
    } else {  // missing or stale: no parts, no flags
      const std::vector<uint32_t> none(mesh.F.size(), kNoPart);
      gpu.faceData.upload(none.data(), none.size() * sizeof(uint32_t));
    }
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

struct Renderer::Impl {
  explicit Impl(const GlApi& api)
      : gl(api),
        meshProgram(api, "mesh.vert.glsl", "", "mesh.frag.glsl"),
        lineProgram(api, "lines.vert.glsl", "", "lines.frag.glsl"),
        legendProgram(api, "legend.vert.glsl", "", "legend.frag.glsl"),
        original(api), deformed(api), pieces(api),
        partColors(api, GL_RGBA32F), partOffsets(api, GL_RGBA32F),
        batchVao(api), batchPositions(api), batchColors(api), batchNormals(api),
        legendVao(api), legendPositions(api), legendT(api) {}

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
  void drawSurface(const LayerGpu& gpu, const ProxyGpu* proxy, const Scene& scene, const Camera& camera,
                   const Eigen::Matrix4f& vp) {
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
    gl.DrawArrays(GL_TRIANGLES, 0, surface.vertexCount);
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
  GlBufferTexture partColors, partOffsets;
  GlVertexArray batchVao;
  GlBuffer batchPositions, batchColors, batchNormals;
  GlVertexArray legendVao;
  GlBuffer legendPositions, legendT;
  LineBatch lines, solids;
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
  Impl& r = *impl_;
  const GlApi& gl = r.gl;
  const ViewSettings& v = scene.view;
  gl.ClearColor(v.background.x(), v.background.y(), v.background.z(), 1.0f);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);
  gl.Disable(GL_BLEND);
  gl.Disable(GL_SCISSOR_TEST);
  gl.Disable(GL_CULL_FACE);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.Viewport(x, y, width, height);

  const bool usePieces = v.showPieces && scene.pieces.mesh;
  const bool useDeformed = !usePieces && v.showDeformed && scene.deformed.mesh;
  const SceneLayer& layer = usePieces ? scene.pieces : useDeformed ? scene.deformed : scene.original;
  if (!layer.mesh || layer.mesh->F.empty()) return false;
  LayerGpu& gpu = usePieces ? r.pieces : useDeformed ? r.deformed : r.original;
  syncLayer(gpu, layer);
  const std::vector<ScenePart>& parts = usePieces ? scene.pieceParts : useDeformed ? scene.deformedParts : scene.parts;
  r.uploadParts(parts, v.explode, gpu.diagonal);

  const Eigen::Matrix4f vp = camera.projection(static_cast<double>(width) / std::max(height, 1)) * camera.view();
  // A closed surface seen from outside shows only its front faces. Culling
  // the back faces spares llvmpipe half the rasterizing (a 400k-face frame
  // 80 -> 56 ms by a harness on OSMesa). Not in the exploded view, where the
  // parts open up, nor with the eye inside the bounding box.
  const Vec3 eye = camera.eye();
  const bool eyeOutside = (eye.array() < gpu.box[0].array()).any() || (eye.array() > gpu.box[1].array()).any();
  const bool cull = layer.closed && v.explode == 0.0f && eyeOutside;
  if (cull) gl.Enable(GL_CULL_FACE);
  const bool coarse = moving && layer.mesh->numFaces() > kProxyMinFaces;
  r.drawSurface(gpu, coarse ? &syncProxy(gpu, layer, gl) : nullptr, scene, camera, vp);
  gl.Disable(GL_CULL_FACE);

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
  return coarse;
}

}  // namespace parting
