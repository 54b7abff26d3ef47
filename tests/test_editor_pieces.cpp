// The editor's pieces view (issue #5): makePiecesDisplay marks what needs the
// user's attention (a stuck mold piece, the faces of a print piece that need
// support), carries the mill's unreachable depth as the heat map, and places
// every solid in input coordinates; the worker makes the pieces of its
// labeling on request and makes them again when a process option changes.
#include "app/worker.h"
#include "core/height_field_solid.h"
#include "ui/pieces_display.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace parting {
namespace {

using Clock = std::chrono::steady_clock;

int markedFaces(const PiecesDisplay& d, int piece) {
  int n = 0;
  for (const uint32_t w : d.faceData) n += (w & kPartMask) == uint32_t(piece) && (w & kFaceViolating);
  return n;
}

PipelineResult withParts(Process process, int count) {
  PipelineResult r;
  r.options.process = process;
  for (int i = 0; i < count; ++i) {
    Part p;
    p.direction = Vec3(0, 0, i % 2 ? -1.0 : 1.0);
    r.deformed.parts.push_back(p);
  }
  return r;
}

TEST(PiecesDisplay, AStuckMoldPieceIsMarkedAndTheOthersAreNot) {
  PipelineResult r = withParts(Process::Mold, 2);
  r.mold.emplace();
  for (int i = 0; i < 2; ++i) {
    MoldPiece piece;
    piece.solid = test::makeBox(1, 1, 1);
    for (Vec3& v : piece.solid.V) v.z() += 3.0 * i;
    piece.solidCheck = checkSolid(piece.solid);
    ASSERT_TRUE(piece.solidCheck.ok()) << piece.solidCheck.problem;
    r.mold->pieces.push_back(piece);
  }
  r.mold->removability.order = {0};
  r.mold->removability.stuck = {1};
  r.mold->removability.blocking.push_back(Blocking{1, -1, false, 12, 0, Vec3::Zero()});
  const PiecesDisplay d = makePiecesDisplay(r);
  const int boxFaces = r.mold->pieces[0].solid.numFaces();
  ASSERT_EQ(d.mesh.numFaces(), 2 * boxFaces);
  EXPECT_EQ(markedFaces(d, 0), 0);
  EXPECT_EQ(markedFaces(d, 1), boxFaces) << "every face of the stuck piece";
  EXPECT_EQ(d.pieceProblem, (std::vector<uint8_t>{0, 1}));
  ASSERT_EQ(d.parts.size(), 2u);
  EXPECT_NEAR(d.parts[1].direction.z(), -1.0, 1e-12) << "piece 1 explodes along its part's direction";
  EXPECT_NEAR(d.parts[1].centroid.z(), 3.5, 1e-9) << "mold pieces are already in input coordinates (box 0..1, moved up 3)";
  bool verdict = false;
  for (const SummaryLine& line : d.summary) verdict |= line.problem && line.text.find("do NOT come apart") != std::string::npos;
  EXPECT_TRUE(verdict) << "the summary says the pieces stay, as the CLI does";
}

TEST(PiecesDisplay, PrintFacesThatNeedSupportAreMarkedInInputCoordinates) {
  // An upside-down square pyramid standing on its apex: the four sides face
  // down at 63 degrees from the vertical (n.z = -0.89 < -cos 45), the top does not.
  TriMesh pyramid;
  pyramid.V = {Vec3(0, 0, 0), Vec3(-1, -1, 0.5), Vec3(1, -1, 0.5), Vec3(1, 1, 0.5), Vec3(-1, 1, 0.5)};
  pyramid.F = {{0, 2, 1}, {0, 3, 2}, {0, 4, 3}, {0, 1, 4}, {1, 2, 3}, {1, 3, 4}};
  ASSERT_TRUE(checkSolid(pyramid).ok()) << checkSolid(pyramid).problem;
  PipelineResult r = withParts(Process::Print, 1);
  r.print.emplace();
  r.print->settings.overhangAngle = 45.0;
  PrintPiece piece;
  piece.solid = pyramid;
  piece.solidCheck = checkSolid(pyramid);
  piece.frame.origin = Vec3(5, 0, 0);
  piece.support = printSupport(pyramid, Vec3::UnitZ(), r.print->settings);
  r.print->pieces.push_back(piece);
  const PiecesDisplay d = makePiecesDisplay(r);
  ASSERT_EQ(d.faceData.size(), 6u);
  for (int f = 0; f < 6; ++f) EXPECT_EQ((d.faceData[f] & kFaceViolating) != 0, f < 4) << "face " << f;
  EXPECT_EQ(d.pieceProblem, (std::vector<uint8_t>{1}));
  EXPECT_NEAR(d.mesh.V[0].x(), 5.0, 1e-12) << "the print frame is mapped back into the input";
}

TEST(PiecesDisplay, MillHeatMapIsTheUnreachableDepthOnTheStockTop) {
  TriMesh surface;  // two triangles of a unit square at z = 1
  surface.V = {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 1, 1), Vec3(0, 1, 1)};
  surface.F = {{0, 1, 2}, {0, 2, 3}};
  PipelineResult r = withParts(Process::Mill, 1);
  r.mill.emplace();
  MilledPart m;
  m.surface = surface;
  m.solid = millStock(surface, 0.0);
  m.solidCheck = checkSolid(m.solid);
  ASSERT_TRUE(m.solidCheck.ok()) << m.solidCheck.problem;
  m.reach.faceDepth = {0.0, 0.25};
  r.mill->parts.push_back(m);
  const PiecesDisplay d = makePiecesDisplay(r);
  ASSERT_EQ(d.vertexScalar.size(), m.solid.V.size());
  EXPECT_FLOAT_EQ(d.vertexScalar[1], 0.0f) << "vertex 1 is on face 0 only";
  for (const int v : {0, 2, 3}) EXPECT_FLOAT_EQ(d.vertexScalar[v], 0.25f) << "vertex " << v << " is on face 1";
  for (size_t v = surface.V.size(); v < d.vertexScalar.size(); ++v) EXPECT_EQ(d.vertexScalar[v], 0.0f);
  EXPECT_EQ(markedFaces(d, 0), 0);
}

std::shared_ptr<const Snapshot> waitForPieces(const OptimizationWorker& worker, const PiecesDisplay* other,
                                              double seconds) {
  const auto start = Clock::now();
  while (std::chrono::duration<double>(Clock::now() - start).count() < seconds) {
    const auto snap = worker.latest();
    if (worker.idle() && snap->pieces && snap->pieces.get() != other && !snap->piecesStale) return snap;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return nullptr;
}

TEST(Worker, MakesTheMoldPiecesOfItsLabelingAndRemakesThemForANewWall) {
  LoadedMesh loaded;
  loaded.mesh = test::makeSphere(12, 24);
  loaded.inputTriangles = loaded.mesh.numFaces();
  for (int f = 0; f < loaded.mesh.numFaces(); ++f) loaded.inputToFace.push_back(f);
  loaded.flipped.assign(loaded.mesh.F.size(), 0);
  loaded.components = 1;
  const auto mesh = std::make_shared<const PreparedMesh>(prepareMesh(std::move(loaded)));
  PipelineOptions o;
  o.directions = 60;
  o.restarts = 1;
  o.arapIterations = 2;
  o.process = Process::Mold;
  OptimizationWorker worker(WorkerOptions{false, 0.01});
  worker.setMesh(mesh);
  worker.setOptions(o);
  worker.run();
  worker.makePieces();  // waits for the labeling to converge: running comes first
  const double timeout = 120 * test::kSanitizerSlowdown;
  auto snap = waitForPieces(worker, nullptr, timeout);
  ASSERT_TRUE(snap) << "no pieces; stage " << worker.latest()->stage;
  ASSERT_TRUE(snap->deformed);
  const std::shared_ptr<const PiecesDisplay> kept = snap->pieces;
  const PiecesDisplay& first = *kept;
  EXPECT_EQ(first.process, Process::Mold);
  ASSERT_EQ(first.pieceProblem.size(), snap->deformed->parts.size()) << "a piece per part";
  EXPECT_GE(first.pieceProblem.size(), 2u);
  for (size_t i = 0; i < first.pieceProblem.size(); ++i) EXPECT_EQ(first.pieceProblem[i], 0) << "piece " << i;
  bool comesApart = false;
  for (const SummaryLine& line : first.summary) {
    EXPECT_FALSE(line.problem) << line.text;
    comesApart |= line.text.find("come off in the order") != std::string::npos;
  }
  EXPECT_TRUE(comesApart) << "a sphere's mold comes apart";
  const double firstDiagonal = boundingBoxDiagonal(first.mesh);

  // A thicker wall needs no new labeling; the worker remakes the pieces at once.
  o.mold.wall = 0.6;
  worker.setOptions(o);
  EXPECT_TRUE(worker.latest()->pieces) << "the old pieces stay on screen meanwhile";
  snap = waitForPieces(worker, &first, timeout);
  ASSERT_TRUE(snap) << "pieces were not remade; stage " << worker.latest()->stage;
  EXPECT_GT(boundingBoxDiagonal(snap->pieces->mesh), firstDiagonal) << "a thicker wall makes larger pieces";

  // Hidden pieces are no longer kept up to date: an option change leaves them stale.
  const std::shared_ptr<const PiecesDisplay> second = snap->pieces;
  worker.stopPieces();
  o.mold.wall = 0.3;
  worker.setOptions(o);
  const auto start = Clock::now();
  while (!worker.idle() && std::chrono::duration<double>(Clock::now() - start).count() < timeout)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(worker.idle());
  EXPECT_EQ(worker.latest()->pieces, second);
  EXPECT_TRUE(worker.latest()->piecesStale);
}

}  // namespace
}  // namespace parting
