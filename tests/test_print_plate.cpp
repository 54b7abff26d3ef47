// print.3mf (core/print_plate.h, core/three_mf.h): the plate layout, the 3MF
// round trip through lib3mf, and `parting check` catching a plate that does not
// carry the checked pieces.
#include "core/check.h"
#include "core/errors.h"
#include "core/pipeline.h"
#include "core/print_output.h"
#include "core/print_plate.h"
#include "core/three_mf.h"
#include "tests/support.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

using namespace parting;

namespace {

TriMesh translated(TriMesh m, const Vec3& by) {
  for (Vec3& v : m.V) v += by;
  return m;
}

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const CheckItem* globalItem(const CheckReport& report, const std::string& name) {
  for (const CheckItem& item : report.global)
    if (item.name == name) return &item;
  return nullptr;
}

}  // namespace

TEST(PrintPlate, PiecesLieApartInARoughlySquareLayout) {
  // Nine cubes and a long bar, their print frames scattered (the layout must
  // not assume a frame origin).
  std::vector<TriMesh> pieces;
  for (int i = 0; i < 9; ++i) pieces.push_back(translated(test::makeBox(1, 1, 1), Vec3(-3.0 * i, 7.0 * i, 0.0)));
  pieces.push_back(translated(test::makeBox(4, 0.5, 0.5), Vec3(100, -50, 0)));
  std::vector<const TriMesh*> pointers;
  for (const TriMesh& p : pieces) pointers.push_back(&p);
  const PlateLayout layout = layoutPlate(pointers);
  ASSERT_EQ(layout.offsets.size(), pieces.size());
  EXPECT_NEAR(layout.gap, 0.05 * 4.0, 1e-12);  // 5% of the longest side
  std::vector<std::array<Vec3, 2>> boxes;
  for (size_t i = 0; i < pieces.size(); ++i) {
    EXPECT_EQ(layout.offsets[i].z(), 0.0) << "pieces keep resting on z = 0";
    boxes.push_back(boundingBox(translated(pieces[i], layout.offsets[i])));
    EXPECT_GE(boxes.back()[0].x(), -1e-12);
    EXPECT_GE(boxes.back()[0].y(), -1e-12);
    EXPECT_LE(boxes.back()[1].x(), layout.width + 1e-12);
    EXPECT_LE(boxes.back()[1].y(), layout.depth + 1e-12);
  }
  for (size_t i = 0; i < boxes.size(); ++i)
    for (size_t j = i + 1; j < boxes.size(); ++j) {
      // Apart by at least the gap along x or along y.
      const double dx = std::max(boxes[j][0].x() - boxes[i][1].x(), boxes[i][0].x() - boxes[j][1].x());
      const double dy = std::max(boxes[j][0].y() - boxes[i][1].y(), boxes[i][0].y() - boxes[j][1].y());
      EXPECT_GE(std::max(dx, dy), layout.gap - 1e-9) << "pieces " << i << " and " << j;
    }
  // 9 + 2 units of footprint: a plate near 4 x 4, not a row of 14.
  EXPECT_LT(layout.width, 6.0);
  EXPECT_LT(layout.depth, 6.0);
}

TEST(ThreeMf, RoundTripKeepsNamesPlacementAndGeometryAndTheBytes) {
  ThreeMfModel model;
  model.metadata = {{"Application", "parting tests"}};
  model.items.push_back({"part 00", test::makeSphere(6, 12, 2.0), Vec3(10.0, 0.0, 0.0)});
  model.items.push_back({"part 01 <&\"'>", test::makeBox(1.0, 2.0, 3.0), Vec3(0.0, 20.5, 0.25)});
  // Millimetre-sized coordinates of a model in metres: six fixed decimals
  // (lib3mf's own writer) would merge its vertices.
  model.items.push_back({"tiny", test::makeSphere(8, 16, 0.003), Vec3(1e-4, 0.0, 0.0)});
  const std::string dir = test::scratchDir("three_mf_round_trip");
  writeThreeMf(dir + "/a.3mf", model);
  writeThreeMf(dir + "/b.3mf", model);
  EXPECT_EQ(fileBytes(dir + "/a.3mf"), fileBytes(dir + "/b.3mf")) << "the same model gives the same bytes";

  const ThreeMfModel read = readThreeMf(dir + "/a.3mf");
  EXPECT_EQ(read.unit, "millimeter");
  ASSERT_EQ(read.items.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const ThreeMfItem& want = model.items[i];
    const ThreeMfItem& got = read.items[i];
    EXPECT_EQ(got.name, want.name);
    EXPECT_EQ(got.offset, want.offset.cast<float>().cast<double>());
    ASSERT_EQ(got.mesh.numFaces(), want.mesh.numFaces());
    ASSERT_EQ(got.mesh.numVertices(), want.mesh.numVertices());
    EXPECT_EQ(got.mesh.F, want.mesh.F);
    for (int v = 0; v < want.mesh.numVertices(); ++v)
      EXPECT_EQ(got.mesh.V[v], want.mesh.V[v].cast<float>().cast<double>()) << "every float comes back exactly";
  }

  model.unit = "furlong";
  EXPECT_THROW(writeThreeMf(dir + "/c.3mf", model), InputError);
}

TEST(ThreeMf, MissingAndGarbageFilesAreOneLineErrorsNamingThePath) {
  const std::string dir = test::scratchDir("three_mf_bad");
  std::ofstream(dir + "/garbage.3mf") << "this is not a zip archive\n";
  for (const std::string name : {"missing.3mf", "garbage.3mf"}) {
    try {
      readThreeMf(dir + "/" + name);
      ADD_FAILURE() << name << " was read";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

TEST(PrintPlate, CheckPassesTheWrittenPlateAndCatchesOneThatDiffers) {
  PipelineOptions o;
  o.process = Process::Print;
  o.directions = 60;
  o.restarts = 1;
  const PreparedMesh prepared = prepareMesh(loadedFromMemory(test::makeSphere(12, 24), "(generated)"));
  PipelineResult result = runPipeline(prepared, {}, o);
  runProcessStage(prepared, result);
  const std::string dir = test::scratchDir("print_plate_check") + "/out";
  writeOutputDirectory(dir, prepared, result, /*writeInputCopy=*/true);
  const std::string input = dir + "/input.obj", plate = dir + "/" + kPlateFile;

  const CheckReport report = checkOutputDirectory(input, dir);
  EXPECT_TRUE(report.ok) << report.toTable();
  const CheckItem* item = globalItem(report, "plate");
  ASSERT_NE(item, nullptr);
  EXPECT_TRUE(item->ok) << item->detail;

  // Tampered plates are made from the pieces themselves (a file read back
  // and written again would round twice).
  ASSERT_TRUE(result.print);
  const std::vector<const TriMesh*> solids = printSolids(*result.print);
  ASSERT_GE(solids.size(), 2u) << "a sphere prints as two pieces";
  const PlateLayout layout = printPlate(*result.print);
  ThreeMfModel written;
  for (size_t i = 0; i < solids.size(); ++i)
    written.items.push_back({plateObjectName(static_cast<int>(i)), *solids[i], layout.offsets[i]});
  EXPECT_EQ(readThreeMf(plate).items.size(), solids.size());
  auto checkWith = [&](const ThreeMfModel& model) {
    writeThreeMf(plate, model);
    const CheckReport r = checkOutputDirectory(input, dir);
    const CheckItem* p = globalItem(r, "plate");
    EXPECT_FALSE(r.ok);
    return p && !p->ok ? p->detail : std::string("(plate passed)");
  };
  ThreeMfModel overlapping = written;
  // Piece 1's footprint starts where piece 0's does.
  const Vec3 from = boundingBox(written.items[1].mesh)[0], to = boundingBox(written.items[0].mesh)[0];
  overlapping.items[1].offset = written.items[0].offset + Vec3(to.x() - from.x(), to.y() - from.y(), 0.0);
  EXPECT_NE(checkWith(overlapping).find("overlap"), std::string::npos);

  ThreeMfModel missing = written;
  missing.items.pop_back();
  EXPECT_NE(checkWith(missing).find("build items"), std::string::npos);

  ThreeMfModel moved = written;
  moved.items[0].mesh.V[0] += Vec3(0.0, 0.0, 1e-3);
  EXPECT_NE(checkWith(moved).find("differs"), std::string::npos);

  ThreeMfModel lifted = written;
  lifted.items[0].offset.z() += 0.5;
  EXPECT_NE(checkWith(lifted).find("does not rest"), std::string::npos);

  writeThreeMf(plate, written);
  EXPECT_TRUE(checkOutputDirectory(input, dir).ok) << "the same pieces and places pass again";
}
