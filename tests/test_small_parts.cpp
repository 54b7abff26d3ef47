// Small parts offered to a neighbour (core/small_parts.h) and kept only where
// the deformed result passes the checks (absorbSmallParts, core/pipeline.h).
#include "core/check.h"
#include "core/pipeline.h"
#include "core/small_parts.h"
#include "tests/support.h"

#include <gtest/gtest.h>

using namespace parting;

namespace {

// A UV sphere labelled by height: 0 = north (z > 0, direction +z), 1 = south
// below the first band under the equator (direction -z), 2 = that band
// (direction -z too, but its own label: a part of 64 faces, ~10% of the area,
// that leans back under +z and faces -z).
struct BandedSphere {
  PreparedMesh mesh = prepareMesh(loadedFromMemory(test::makeSphere(16, 32), "(sphere)"));
  std::vector<CandidateSet> sets;
  std::vector<int> labels;

  BandedSphere() {
    const Vec3 directions[] = {Vec3::UnitZ(), -Vec3::UnitZ(), -Vec3::UnitZ()};
    for (const Vec3& d : directions) sets.push_back(CandidateSet{d, {}, {}, 0.0});
    const TriMesh& m = mesh.loaded.mesh;
    for (int f = 0; f < m.numFaces(); ++f) {
      const double z = (m.V[m.F[f][0]].z() + m.V[m.F[f][1]].z() + m.V[m.F[f][2]].z()) / 3.0;
      labels.push_back(z > 0.0 ? 0 : z > -0.19 ? 2 : 1);
    }
  }
  int bandFaces() const { return static_cast<int>(std::count(labels.begin(), labels.end(), 2)); }
};

struct Parts {
  std::vector<Part> parts;
  std::vector<int> facePart;
};

Parts partsOf(const BandedSphere& s, const std::vector<int>& labels) {
  Parts p;
  p.parts = extractParts(s.mesh.topology, labels, s.sets, &p.facePart);
  return p;
}

int partWithLabel(const Parts& p, int label) {
  for (size_t i = 0; i < p.parts.size(); ++i)
    if (p.parts[i].label == label) return static_cast<int>(i);
  return -1;
}

std::vector<Absorption> propose(const BandedSphere& s, const Parts& p, double share,
                                const std::vector<uint8_t>& fixed = {}, const std::vector<Absorption>& refused = {},
                                const std::vector<int>& skip = {}) {
  return proposeAbsorptions(s.mesh.unit, s.mesh.topology, s.mesh.normals, s.mesh.areas, p.parts, p.facePart, fixed,
                            refused, skip, SmallPartOptions{share});
}

}  // namespace

TEST(SmallParts, TheBandIsOfferedToTheNeighbourItFaces) {
  const BandedSphere s;
  const Parts p = partsOf(s, s.labels);
  ASSERT_EQ(p.parts.size(), 3u);
  const int north = partWithLabel(p, 0), south = partWithLabel(p, 1), band = partWithLabel(p, 2);
  // The band leans back under +z (north) and faces -z (south).
  EXPECT_EQ(propose(s, p, 0.2), (std::vector<Absorption>{{band, south}}));
  // Refused there, it is offered to the other side.
  EXPECT_EQ(propose(s, p, 0.2, {}, {{band, south}}), (std::vector<Absorption>{{band, north}}));
  EXPECT_TRUE(propose(s, p, 0.2, {}, {{band, south}, {band, north}}).empty());
  EXPECT_TRUE(propose(s, p, 0.2, {}, {}, {band}).empty());
  // A no-deformation face keeps its part as it is.
  std::vector<uint8_t> fixed(s.labels.size(), 0);
  fixed[p.parts[band].faces[5]] = 1;
  EXPECT_TRUE(propose(s, p, 0.2, fixed).empty());
  // Parts larger than the share neither give nor, when every neighbour is
  // small, receive: at 5% nothing is offered, at 45% the south half gives too
  // but has only the (small) band as neighbour.
  EXPECT_TRUE(propose(s, p, 0.05).empty());
  EXPECT_EQ(propose(s, p, 0.45), (std::vector<Absorption>{{band, north}}));
  EXPECT_TRUE(propose(s, p, 0.0).empty());
}

TEST(SmallParts, OneOfferPerReceivingPartTheSmallestFirst) {
  BandedSphere s;
  // Two more labels inside the north half: a cap at the pole and a patch on
  // the equator; both can only go to the north part.
  s.sets.push_back(CandidateSet{Vec3::UnitZ(), {}, {}, 0.0});
  s.sets.push_back(CandidateSet{Vec3::UnitZ(), {}, {}, 0.0});
  const TriMesh& m = s.mesh.loaded.mesh;
  std::vector<int> labels = s.labels;
  for (int f = 0; f < m.numFaces(); ++f) {
    const Vec3 c = (m.V[m.F[f][0]] + m.V[m.F[f][1]] + m.V[m.F[f][2]]) / 3.0;
    if (c.z() > 0.97) labels[f] = 3;                                  // the 32 faces at the pole
    else if (labels[f] == 0 && c.z() < 0.4 && c.x() > 0.8) labels[f] = 4;  // a larger patch
  }
  const Parts p = partsOf(s, labels);
  ASSERT_EQ(p.parts.size(), 5u);
  const int north = partWithLabel(p, 0), cap = partWithLabel(p, 3), patch = partWithLabel(p, 4);
  const auto area = [&](int part) {
    double a = 0.0;
    for (const int f : p.parts[part].faces) a += s.mesh.areas[f];
    return a;
  };
  ASSERT_LT(area(cap), area(patch));
  const std::vector<Absorption> offers = propose(s, p, 0.2);
  // The band goes south; of the two small parts in the north only the cap is offered now.
  ASSERT_EQ(offers.size(), 2u);
  EXPECT_EQ(offers[0], (Absorption{cap, north}));
  EXPECT_EQ(offers[1].part, partWithLabel(p, 2));
  // Once the cap is settled, the patch's turn.
  EXPECT_EQ(propose(s, p, 0.2, {}, {}, {cap, partWithLabel(p, 2)}), (std::vector<Absorption>{{patch, north}}));
  const std::vector<int> joined = applyAbsorptions(labels, p.parts, offers);
  for (const int f : p.parts[cap].faces) EXPECT_EQ(joined[f], 0);
  for (const int f : p.parts[patch].faces) EXPECT_EQ(joined[f], 4);
}

TEST(SmallParts, AbsorbedWhereTheResultPassesTheChecks) {
  const BandedSphere s;
  PipelineOptions o;
  o.smallPartShare = 0.2;
  const DeformedResult base = deformAndRemesh(s.mesh, s.sets, s.labels, {}, o);
  ASSERT_EQ(base.parts.size(), 3u);
  const DeformedResult d = absorbSmallParts(s.mesh, s.sets, s.labels, {}, o, base);
  ASSERT_EQ(d.parts.size(), 2u);  // the two-piece mold of ClosedSphereNeedsTwoParts
  EXPECT_EQ(d.absorbedParts, 1);
  EXPECT_EQ(d.absorbedFaces, s.bandFaces());
  for (const Part& part : d.parts) EXPECT_NE(part.label, 2);
  test::expectHeightFields(d);
  EXPECT_EQ(d.violatingBefore, 0);  // the band faces -z: nothing to deform

  // Off, or for --shell: the parts as segmented.
  o.smallPartShare = 0.0;
  EXPECT_EQ(absorbSmallParts(s.mesh, s.sets, s.labels, {}, o, base).parts.size(), 3u);
  o.smallPartShare = 0.2;
  o.shell = true;
  EXPECT_EQ(absorbSmallParts(s.mesh, s.sets, s.labels, {}, o, base).parts.size(), 3u);
}

TEST(SmallParts, RefusedWhereTheJoinedPartWouldMoveTooFar) {
  // At 45% the band can only go north, under whose direction it leans back:
  // the north part would have to fold its rim inward, far beyond the bound.
  const BandedSphere s;
  PipelineOptions o;
  o.smallPartShare = 0.45;
  o.maxPartDeviation = 0.001;
  const DeformedResult base = deformAndRemesh(s.mesh, s.sets, s.labels, {}, o);
  const DeformedResult d = absorbSmallParts(s.mesh, s.sets, s.labels, {}, o, base);
  EXPECT_EQ(d.parts.size(), 3u);
  EXPECT_EQ(d.absorbedParts, 0);
  EXPECT_EQ(d.facePart, base.facePart);
  test::expectHeightFields(d);
}
