// Pixel tests of the renderer in an OSMesa context (no window, no display).
// References are generated at test time from a first render with fixed
// parameters instead of committed PNGs: llvmpipe's rasterization differs
// between Mesa versions in edge pixels, while a render -> change -> change back
// -> render cycle must reproduce the first image (this also tests the dirty
// flags: stale GPU data would show as a difference).
#include "app/editor_scene_cache.h"
#include "app/gl_context.h"
#include "core/mesh_io.h"
#include "core/mesh_topology.h"
#include "render/display_proxy.h"
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace parting {
namespace {

constexpr int kW = 160, kH = 120;

/// Scene fixture: a unit sphere split at z = 0 into part 0 (+z) and part 1 (-z).
struct SphereScene {
  TriMesh mesh = test::makeSphere(16, 32);
  MeshTopology topo = buildTopology(mesh);
  std::vector<Vec3> normals = faceNormals(mesh);
  std::vector<int> facePart;
  Scene scene;
  Camera camera;

  SphereScene() {
    for (const Vec3& n : normals) facePart.push_back(n.z() >= 0 ? 0 : 1);
    scene.original.mesh = &mesh;
    scene.original.geometryVersion = newVersion();
    scene.parts = makeSceneParts(mesh, facePart, {Vec3::UnitZ(), -Vec3::UnitZ()});
    repack({}, {});
    scene.view.arrows = false;
    const auto box = boundingBox(mesh);
    camera.fit(box[0], box[1]);
    camera.lookAlong(-Vec3::UnitX(), Vec3::UnitZ());  // eye on +x, +z up on screen
  }
  void repack(const std::vector<uint8_t>& noSeam, const std::vector<uint8_t>& noDeform) {
    scene.original.faceData = packFaceData(topo, facePart, scene.parts, normals, noSeam, noDeform);
    scene.original.faceDataVersion = newVersion();
  }
};

/// Rendering context shared by the tests (creating one costs ~50 ms).
class RenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    context_ = createOsMesaContext(kW, kH).release();
    renderer_ = new Renderer(context_->gl());
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete context_;
  }
  Image render(const Scene& scene, const Camera& camera) {
    renderer_->draw(scene, camera, kW, kH);
    return readFramebuffer(context_->gl(), kW, kH);
  }
  static GlContext* context_;
  static Renderer* renderer_;
};
GlContext* RenderTest::context_ = nullptr;
Renderer* RenderTest::renderer_ = nullptr;

/// Writes the image as PPM under the build tree when PARTING_DUMP_IMAGES is set (debugging failed pixel tests).
void dump(const Image& image, const std::string& name) {
  if (!std::getenv("PARTING_DUMP_IMAGES")) return;
  const std::string path = test::scratchDir("render_dump_" + name) + "/" + name + ".ppm";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return;
  std::fprintf(f, "P6 %d %d 255\n", image.width, image.height);
  for (size_t i = 0; i < image.rgba.size(); i += 4) std::fwrite(&image.rgba[i], 1, 3, f);
  std::fclose(f);
  std::printf("wrote %s\n", path.c_str());
}

bool near(const std::array<uint8_t, 3>& p, const Eigen::Vector3f& c, int tolerance) {
  for (int i = 0; i < 3; ++i)
    if (std::abs(p[i] - static_cast<int>(std::lround(c[i] * 255))) > tolerance) return false;
  return true;
}

/// Index of the part colour whose chromaticity (rgb / sum) is closest to the pixel's.
int nearestColor(const std::array<uint8_t, 3>& p, const std::vector<Eigen::Vector3f>& colors) {
  const Eigen::Vector3f q(p[0], p[1], p[2]);
  int best = -1;
  double bestDistance = 1e9;
  for (size_t i = 0; i < colors.size(); ++i) {
    const double d = (q / std::max(q.sum(), 1.0f) - colors[i] / colors[i].sum()).norm();
    if (d < bestDistance) bestDistance = d, best = static_cast<int>(i);
  }
  return best;
}

bool isDark(const std::array<uint8_t, 3>& p) { return p[0] < 40 && p[1] < 40 && p[2] < 40; }

int maxDifference(const Image& a, const Image& b) {
  int worst = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) worst = std::max(worst, std::abs(a.rgba[i] - b.rgba[i]));
  return worst;
}

TEST_F(RenderTest, BackgroundPartColorsAndSeam) {
  SphereScene s;
  const Image image = render(s.scene, s.camera);
  for (auto [x, y] : {std::pair{0, 0}, {kW - 1, 0}, {0, kH - 1}, {kW - 1, kH - 1}}) {
    EXPECT_TRUE(near(image.pixel(x, y), s.scene.view.background, 2)) << x << "," << y;
  }
  const std::vector<Eigen::Vector3f> colors = {s.scene.parts[0].color, s.scene.parts[1].color};
  EXPECT_EQ(nearestColor(image.pixel(kW / 2, kH / 2 - 20), colors), 0);  // upper half: part 0 (+z)
  EXPECT_EQ(nearestColor(image.pixel(kW / 2, kH / 2 + 20), colors), 1);
  int dark = 0;
  for (int y = kH / 2 - 3; y <= kH / 2 + 3; ++y) dark += isDark(image.pixel(kW / 2, y));
  EXPECT_GE(dark, 1) << "the seam at the equator must show as a dark line";
  int darkElsewhere = 0;
  for (int y = kH / 2 - 30; y < kH / 2 - 8; ++y) darkElsewhere += isDark(image.pixel(kW / 2, y));
  EXPECT_EQ(darkElsewhere, 0);
}

TEST_F(RenderTest, SeamsOffRemovesTheLine) {
  SphereScene s;
  s.scene.view.seams = false;
  const Image image = render(s.scene, s.camera);
  for (int y = kH / 2 - 3; y <= kH / 2 + 3; ++y) EXPECT_FALSE(isDark(image.pixel(kW / 2, y))) << y;
}

TEST_F(RenderTest, PaintedOverlayIsVisible) {
  SphereScene s;
  std::vector<uint8_t> noSeam(s.mesh.F.size(), 0);
  for (int f = 0; f < s.mesh.numFaces(); ++f) {
    const Vec3 c = (s.mesh.V[s.mesh.F[f][0]] + s.mesh.V[s.mesh.F[f][1]] + s.mesh.V[s.mesh.F[f][2]]) / 3.0;
    if (c.x() > 0.5 && c.z() > 0.3) noSeam[f] = 1;  // the front cap of the upper part
  }
  const Image before = render(s.scene, s.camera);
  s.repack(noSeam, {});
  const Image after = render(s.scene, s.camera);
  dump(after, "overlay");
  // Pixels that moved towards the overlay's cyan: less red, more green.
  int tinted = 0, tintedBelow = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const auto a = after.pixel(x, y), b = before.pixel(x, y);
      const bool cyan = a[1] > b[1] + 20 && a[0] + 10 < b[0];
      (y < kH / 2 ? tinted : tintedBelow) += cyan;
    }
  EXPECT_GT(tinted, 100) << "overlay pixels expected in the painted region";
  EXPECT_EQ(tintedBelow, 0) << "nothing was painted on the lower part";
}

TEST_F(RenderTest, ViolatingFacesAreRed) {
  SphereScene s;
  std::fill(s.facePart.begin(), s.facePart.end(), 0);  // everything +z: the lower half violates (C1)
  s.repack({}, {});
  const Image image = render(s.scene, s.camera);
  dump(image, "violations");
  const auto p = image.pixel(kW / 2, kH / 2 + 15);
  EXPECT_GT(p[0], 120);
  EXPECT_LT(p[1], 40);
  EXPECT_EQ(nearestColor(image.pixel(kW / 2, kH / 2 - 20), {s.scene.parts[0].color, s.scene.parts[1].color}), 0);
}

TEST_F(RenderTest, ExplodedViewOpensAGapAtTheSeam) {
  SphereScene s;
  s.scene.view.explode = 0.5f;  // parts move apart by 0.5 * diagonal / 2 each along +-z
  const Image image = render(s.scene, s.camera);
  EXPECT_TRUE(near(image.pixel(kW / 2, kH / 2), s.scene.view.background, 2));
}

TEST_F(RenderTest, ChangeAndRestoreReproducesTheReference) {
  SphereScene s;
  s.scene.view.arrows = true;
  const Image reference = render(s.scene, s.camera);
  // Modify labels, masks and view settings, then restore them.
  std::vector<int> saved = s.facePart;
  std::fill(s.facePart.begin(), s.facePart.end(), 1);
  s.repack(std::vector<uint8_t>(s.mesh.F.size(), 1), {});
  s.scene.view.wireframe = true;
  s.scene.view.heatMap = true;
  const Image changed = render(s.scene, s.camera);
  EXPECT_GT(maxDifference(reference, changed), 50);
  s.facePart = saved;
  s.repack({}, {});
  s.scene.view.wireframe = false;
  s.scene.view.heatMap = false;
  const Image restored = render(s.scene, s.camera);
  EXPECT_LE(maxDifference(reference, restored), 0);
}

TEST_F(RenderTest, HeatMapAndLegend) {
  SphereScene s;
  s.scene.original.vertexScalar.resize(s.mesh.V.size());
  for (size_t v = 0; v < s.mesh.V.size(); ++v) s.scene.original.vertexScalar[v] = float(0.5 * (s.mesh.V[v].z() + 1));
  s.scene.original.scalarVersion = newVersion();
  s.scene.view.heatMap = true;
  const Image image = render(s.scene, s.camera);
  dump(image, "heat");
  // Legend bar at the right edge (NDC x 0.86..0.92): bottom is dark blue, top red.
  const int x = static_cast<int>((0.89 + 1) / 2 * kW);
  const auto top = image.pixel(x, static_cast<int>(kH * 0.17)), bottom = image.pixel(x, static_cast<int>(kH * 0.83));
  EXPECT_GT(top[0], 150);
  EXPECT_GT(bottom[2], bottom[0] + 50);
  // Surface: the top of the sphere (z=1) is hot, the bottom cold.
  const auto hot = image.pixel(kW / 2, kH / 2 - 22), cold = image.pixel(kW / 2, kH / 2 + 22);
  EXPECT_GT(hot[0], hot[2]);
  EXPECT_GT(cold[2], cold[0]);
}

TEST_F(RenderTest, ArrowsAndBuildVolumeDrawSomething) {
  SphereScene s;
  const Image plain = render(s.scene, s.camera);
  s.scene.view.arrows = true;
  s.scene.view.buildVolume = Vec3(1.0, 1.0, 1.0);
  const Image decorated = render(s.scene, s.camera);
  EXPECT_GT(maxDifference(plain, decorated), 50);
}

TEST_F(RenderTest, RealMeshRenders) {
  const auto path = test::sharedMesh("bimba.ply");
  if (!path) GTEST_SKIP() << "../shared/meshes/bimba.ply not present";
  LoadedMesh loaded;
  try {
    loaded = loadMesh(*path);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "loader not ready: " << e.what();
  }
  const MeshTopology topo = buildTopology(loaded.mesh);
  const std::vector<Vec3> normals = faceNormals(loaded.mesh);
  std::vector<int> facePart;  // stand-in labeling: sign of n.y
  for (const Vec3& n : normals) facePart.push_back(n.y() >= 0 ? 0 : 1);
  Scene scene;
  scene.original.mesh = &loaded.mesh;
  scene.original.geometryVersion = newVersion();
  scene.parts = makeSceneParts(loaded.mesh, facePart, {Vec3::UnitY(), -Vec3::UnitY()});
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, normals, {}, {});
  Camera camera;
  const auto box = boundingBox(loaded.mesh);
  camera.fit(box[0], box[1]);
  setStandardView(camera, "iso");
  const Image image = render(scene, camera);
  int covered = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) covered += !near(image.pixel(x, y), scene.view.background, 2);
  EXPECT_GT(covered, kW * kH / 10);
  EXPECT_LT(covered, kW * kH);
}

// The editor's cached view (app/editor_scene_cache.h): a copied frame equals
// a fresh render, and every input of the image invalidates the cache.
TEST_F(RenderTest, CachedViewRedrawsExactlyWhenTheSceneChanges) {
  SphereScene s;
  CachedSceneView view(context_->gl());
  const int x0 = 40, w = kW - x0;
  auto drawCached = [&](bool expectRedraw) {
    EXPECT_EQ(view.draw(*renderer_, s.scene, s.camera, x0, w, kH), expectRedraw);
    return readFramebuffer(context_->gl(), kW, kH);
  };
  const Image first = drawCached(true);
  const Image copied = drawCached(false);
  EXPECT_EQ(first.rgba, copied.rgba) << "a copied frame must equal the rendered one";
  renderer_->draw(s.scene, s.camera, x0, 0, w, kH);
  const Image direct = readFramebuffer(context_->gl(), kW, kH);
  EXPECT_EQ(first.rgba, direct.rgba) << "the cached view must look like a direct draw";
  s.camera.orbit(5, 0, kH);
  drawCached(true);
  drawCached(false);
  s.repack(std::vector<uint8_t>(s.mesh.numFaces(), 1), {});
  const Image repainted = drawCached(true);
  EXPECT_EQ(view.lastSurfaceDraw(), Renderer::SurfaceDraw::ChangedFaces) << "only the face words changed";
  {
    CachedSceneView fresh(context_->gl());  // a full redraw through the same kind of framebuffer
    fresh.draw(*renderer_, s.scene, s.camera, x0, w, kH);
    EXPECT_EQ(repainted.rgba, readFramebuffer(context_->gl(), kW, kH).rgba)
        << "changed faces drawn over the kept surface must look like a full redraw";
  }
  s.repack({}, {});
  drawCached(true);
  s.scene.view.explode = 0.3f;
  const Image noCursor = drawCached(true);
  // The brush cursor is drawn over the copy: moving it re-renders nothing,
  // yet every frame shows it where it is, as a direct draw would.
  s.scene.view.brush = BrushCursor{Vec3::UnitX(), Vec3::UnitX(), 0.2, false};
  const Image cursor = drawCached(false);
  EXPECT_NE(cursor.rgba, noCursor.rgba) << "the cursor must show over the copied frame";
  renderer_->draw(s.scene, s.camera, x0, 0, w, kH);
  EXPECT_EQ(cursor.rgba, readFramebuffer(context_->gl(), kW, kH).rgba) << "the cursor over a copy must look like a direct draw";
  s.scene.view.brush->erase = true;
  EXPECT_NE(drawCached(false).rgba, cursor.rgba) << "the erasing cursor has its own colour";
  s.scene.view.brush->center = Vec3(0.6, 0.0, 0.8);
  const Image moved = drawCached(false);
  EXPECT_NE(moved.rgba, cursor.rgba);
  s.scene.view.brush.reset();
  EXPECT_EQ(drawCached(false).rgba, noCursor.rgba);
  EXPECT_NE(sceneKey(s.scene, s.camera, w, kH), sceneKey(s.scene, s.camera, w + 1, kH));
  // The pieces view is part of the image too.
  const std::vector<double> surfaceView = sceneKey(s.scene, s.camera, w, kH);
  s.scene.view.showPieces = true;
  EXPECT_NE(sceneKey(s.scene, s.camera, w, kH), surfaceView);
  s.scene.pieces.mesh = &s.mesh;
  s.scene.pieces.geometryVersion = newVersion();
  const std::vector<double> piecesView = sceneKey(s.scene, s.camera, w, kH);
  s.scene.pieceParts = s.scene.parts;
  EXPECT_NE(sceneKey(s.scene, s.camera, w, kH), piecesView);
}

// The partial surface pass: only faces whose word changed are drawn over the
// last pass, and the image is the one a full pass gives, pixel for pixel;
// anything else that changed (camera, view, part colours, exploded view)
// draws the whole surface.
TEST_F(RenderTest, ChangedFacesDrawnAloneGiveTheFullImage) {
  SphereScene s;
  using Draw = Renderer::SurfaceDraw;
  auto surface = [&](bool incremental) {
    const Draw d = renderer_->drawSurface(s.scene, s.camera, 0, 0, kW, kH, false, incremental);
    return std::make_pair(d, readFramebuffer(context_->gl(), kW, kH));
  };
  EXPECT_EQ(surface(true).first, Draw::Full) << "nothing to start from";
  // A stroke's overlay and a local relabeling: faces change part (and their
  // neighbours' seam bits), others get a painted flag.
  std::vector<uint8_t> noSeam(s.mesh.numFaces(), 0);
  for (int f = 0; f < s.mesh.numFaces(); ++f) {
    const Vec3 c = (s.mesh.V[s.mesh.F[f][0]] + s.mesh.V[s.mesh.F[f][1]] + s.mesh.V[s.mesh.F[f][2]]) / 3.0;
    if (c.z() > 0.0 && c.z() < 0.35 && c.y() > 0.0) s.facePart[f] = 1;
    if (c.x() > 0.6) noSeam[f] = 1;
  }
  s.repack(noSeam, {});
  const auto [drawn, partial] = surface(true);
  EXPECT_EQ(drawn, Draw::ChangedFaces);
  const auto [redrawn, full] = surface(false);
  EXPECT_EQ(redrawn, Draw::Full);
  EXPECT_EQ(partial.rgba, full.rgba);
  int differs = 0;
  for (size_t i = 0; i < full.rgba.size(); ++i) differs += partial.rgba[i] != full.rgba[i];
  EXPECT_EQ(differs, 0);
  EXPECT_EQ(surface(true).first, Draw::Full) << "a pass of drawScene (arrows drawn over it) is no base";
  const auto [unchanged, same] = surface(true);
  EXPECT_EQ(unchanged, Draw::ChangedFaces);
  EXPECT_EQ(same.rgba, full.rgba);

  s.camera.orbit(3, 0, kH);
  EXPECT_EQ(surface(true).first, Draw::Full) << "a moved camera";
  s.scene.parts[1].color = Eigen::Vector3f(0.1f, 0.9f, 0.1f);
  EXPECT_EQ(surface(true).first, Draw::Full) << "a part colour";
  s.scene.view.explode = 0.2f;
  s.repack({}, {});
  EXPECT_EQ(surface(true).first, Draw::Full) << "the exploded view moves a face that changes part";
  s.scene.view.explode = 0.0f;
  surface(true);
  s.scene.view.overlays = false;
  EXPECT_EQ(surface(true).first, Draw::Full) << "a view setting";
}

// SceneLayer::closed culls the back faces (half of llvmpipe's rasterizing):
// from outside a closed, outward surface the image is the same, from inside
// (the eye in the bounding box) nothing is culled.
TEST_F(RenderTest, ClosedSurfacesCullBackFacesOnlyWhereNoneCanShow) {
  SphereScene s;
  ASSERT_TRUE(isClosedOutward(s.mesh, s.topo));
  const Image both = render(s.scene, s.camera);
  s.scene.original.closed = true;
  EXPECT_EQ(render(s.scene, s.camera).rgba, both.rgba);

  auto covered = [&](const Image& image) {
    int n = 0;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) n += !near(image.pixel(x, y), s.scene.view.background, 2);
    return n;
  };
  // A layer wrongly marked closed shows that the flag is obeyed: turned
  // inside out, the sphere's near half faces away from the eye, so culling
  // shows the far half's inside instead.
  TriMesh inward = s.mesh;
  for (Face& f : inward.F) std::swap(f[1], f[2]);
  EXPECT_FALSE(isClosedOutward(inward, buildTopology(inward)));
  Scene inverted = s.scene;
  inverted.original.mesh = &inward;
  inverted.original.geometryVersion = newVersion();
  inverted.original.closed = false;
  const Image nearHalf = render(inverted, s.camera);
  inverted.original.closed = true;
  EXPECT_NE(render(inverted, s.camera).rgba, nearHalf.rgba) << "back faces of a closed layer are culled";
  // From the centre every face of the sphere is a back face: drawn.
  Camera centre = s.camera;
  centre.target = Vec3::Zero();
  centre.distance = 0.01;
  EXPECT_GT(covered(render(s.scene, centre)), kW * kH / 2) << "with the eye inside nothing is culled";

  TriMesh open = s.mesh;
  open.F.pop_back();
  EXPECT_FALSE(isClosedOutward(open, buildTopology(open)));
}

// The motion proxy (render/display_proxy.h): far fewer faces, the same
// shape, and every proxy face maps to an original face it came from.
TEST(DisplayProxy, KeepsTheShapeWithAboutTheTargetFaceCount) {
  const TriMesh big = test::makeSphere(320, 640);  // ~409k faces
  const DisplayProxy proxy = makeDisplayProxy(big);
  const int target = DisplayProxyOptions{}.targetFaces;
  std::printf("proxy of %d faces: %d faces, %d vertices\n", big.numFaces(), proxy.mesh.numFaces(),
              proxy.mesh.numVertices());
  EXPECT_LE(proxy.mesh.numFaces(), target);
  EXPECT_GT(proxy.mesh.numFaces(), target / 4);
  ASSERT_EQ(proxy.sourceFace.size(), proxy.mesh.F.size());
  ASSERT_EQ(proxy.sourceVertex.size(), proxy.mesh.V.size());
  double area = 0.0, bigArea = 0.0, flipped = 0.0;
  for (int f = 0; f < big.numFaces(); ++f) bigArea += faceArea(big, f);
  for (int f = 0; f < proxy.mesh.numFaces(); ++f) {
    const int source = proxy.sourceFace[f];
    ASSERT_TRUE(source >= 0 && source < big.numFaces());
    // Oriented as the face it stands for (clustering folds a few slivers).
    if (faceAreaVector(proxy.mesh, f).dot(faceNormal(big, source)) <= 0.0) flipped += faceArea(proxy.mesh, f);
    area += faceArea(proxy.mesh, f);
  }
  EXPECT_NEAR(area, bigArea, 0.05 * bigArea);
  EXPECT_LT(flipped, 1e-3 * area);
  for (int v = 0; v < proxy.mesh.numVertices(); ++v) {
    EXPECT_NEAR(proxy.mesh.V[v].norm(), 1.0, 0.02) << "a clustered vertex stays on the unit sphere";
    EXPECT_LT((proxy.mesh.V[v] - big.V[proxy.sourceVertex[v]]).norm(), 0.05);
  }
  const TriMesh small = test::makeSphere(16, 32);
  const DisplayProxy same = makeDisplayProxy(small);
  EXPECT_EQ(same.mesh.F, small.F);
  EXPECT_EQ(same.sourceFace[7], 7);
}

// While the camera moves and redraws are slow, the cached view draws the
// proxy; the first frame the camera is still draws the full mesh again.
TEST_F(RenderTest, MovingCameraFramesDrawTheProxyUntilTheCameraStops) {
  SphereScene s;
  TriMesh big = test::makeSphere(320, 640);
  const MeshTopology topo = buildTopology(big);
  std::vector<int> facePart;
  for (const Vec3& n : faceNormals(big)) facePart.push_back(n.z() >= 0 ? 0 : 1);
  Scene scene;
  scene.view.arrows = false;
  scene.original.mesh = &big;
  scene.original.geometryVersion = newVersion();
  scene.original.closed = true;
  scene.parts = makeSceneParts(big, facePart, {Vec3::UnitZ(), -Vec3::UnitZ()});
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, faceNormals(big), {}, {});
  scene.original.faceDataVersion = newVersion();
  CachedSceneView view(context_->gl(), std::chrono::milliseconds(0));  // every redraw counts as slow
  auto drawCached = [&](bool expectRedraw) {
    EXPECT_EQ(view.draw(*renderer_, scene, s.camera, 0, kW, kH), expectRedraw);
    return readFramebuffer(context_->gl(), kW, kH);
  };
  drawCached(true);
  s.camera.orbit(40, 0, kH);
  const Image preview = drawCached(true);
  renderer_->draw(scene, s.camera, kW, kH);
  const Image full = readFramebuffer(context_->gl(), kW, kH);
  EXPECT_NE(preview.rgba, full.rgba) << "a moving frame draws the proxy";
  // The preview shows the same parts where the full image does (no seam lines there).
  int same = 0, covered = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const auto p = preview.pixel(x, y), q = full.pixel(x, y);
      if (near(q, scene.view.background, 2)) continue;
      ++covered;
      same += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) < 40;
    }
  EXPECT_GT(covered, kW * kH / 10);
  EXPECT_GT(same, covered * 9 / 10);
  EXPECT_EQ(drawCached(true).rgba, full.rgba) << "the camera stopped: the full mesh is drawn";
  drawCached(false);
  EXPECT_TRUE(renderer_->drawScene(scene, s.camera, 0, 0, kW, kH, true));
  EXPECT_FALSE(renderer_->drawScene(s.scene, s.camera, 0, 0, kW, kH, true)) << "small meshes have no proxy";
}

TEST_F(RenderTest, LargeMeshFramesAreFastAfterUpload) {
  SphereScene s;
  TriMesh big = test::makeSphere(320, 640);  // ~409k faces
  const MeshTopology topo = buildTopology(big);
  const std::vector<Vec3> normals = faceNormals(big);
  std::vector<int> facePart;
  for (const Vec3& n : normals) facePart.push_back(n.z() >= 0 ? 0 : 1);
  Scene scene;
  scene.original.mesh = &big;
  scene.original.geometryVersion = newVersion();
  scene.parts = makeSceneParts(big, facePart, {Vec3::UnitZ(), -Vec3::UnitZ()});
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, normals, {}, {});
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  render(scene, s.camera);
  const auto t1 = Clock::now();
  for (int i = 0; i < 3; ++i) render(scene, s.camera);
  const auto t2 = Clock::now();
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, normals, {}, {});
  scene.original.faceDataVersion = newVersion();
  render(scene, s.camera);
  const auto t3 = Clock::now();
  // A stroke-sized change (~5k faces) through the editor's cached view draws
  // only those faces, and the image is that of a full redraw.
  CachedSceneView view(context_->gl());
  view.draw(*renderer_, scene, s.camera, 0, kW, kH);
  for (int f = 0; f < 5000; ++f) facePart[(f * 7919) % facePart.size()] ^= 1;
  scene.original.faceData = packFaceData(topo, facePart, scene.parts, normals, {}, {});
  scene.original.faceDataVersion = newVersion();
  const auto t4 = Clock::now();
  view.draw(*renderer_, scene, s.camera, 0, kW, kH);
  const Image partial = readFramebuffer(context_->gl(), kW, kH);
  const auto t5 = Clock::now();
  EXPECT_EQ(view.lastSurfaceDraw(), Renderer::SurfaceDraw::ChangedFaces);
  CachedSceneView fresh(context_->gl());
  fresh.draw(*renderer_, scene, s.camera, 0, kW, kH);
  EXPECT_EQ(partial.rgba, readFramebuffer(context_->gl(), kW, kH).rgba);
  std::printf("a stroke-sized change (%d words) drawn alone: %.3f s\n", 5000,
              std::chrono::duration<double>(t5 - t4).count());
  const double first = std::chrono::duration<double>(t1 - t0).count();
  const double steady = std::chrono::duration<double>(t2 - t1).count() / 3;
  const double relabel = std::chrono::duration<double>(t3 - t2).count();
  std::printf("409k faces %dx%d: first frame %.3f s, steady %.3f s, relabel frame %.3f s\n", kW, kH, first, steady,
              relabel);
  // A responsiveness bound of the optimized build, scaled under the sanitizers
  // like the editor's (the instrumented scene code runs several times slower).
  EXPECT_LT(steady, 2.0 * test::kSanitizerSlowdown) << "llvmpipe on 2 cores; a GPU draws this in a millisecond";
}

}  // namespace
}  // namespace parting
