#include "core/pipeline.h"

#include "core/arap_deform.h"
#include "core/build_volume.h"
#include "core/check.h"
#include "core/constraint_check.h"
#include "core/directions.h"
#include "core/height_field_remesh.h"
#include "core/occlusion.h"
#include "core/set_repair.h"
#include "core/small_parts.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <tbb/parallel_for.h>

namespace parting {

namespace {

class StageTimer {
 public:
  StageTimer(StageTimes* times, std::string name) : times_(times), name_(std::move(name)) {}
  ~StageTimer() {
    if (times_) times_->add(name_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }

 private:
  StageTimes* times_;
  std::string name_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

std::string describeFaces(const PreparedMesh& mesh, const std::vector<int>& faces) {
  std::ostringstream out;
  out << faces.size() << " faces";
  if (!faces.empty()) {
    const Face& t = mesh.loaded.mesh.F[faces.front()];
    const Vec3 c = (mesh.loaded.mesh.V[t[0]] + mesh.loaded.mesh.V[t[1]] + mesh.loaded.mesh.V[t[2]]) / 3.0;
    out << ", first face " << faces.front() << " at (" << c.x() << ", " << c.y() << ", " << c.z() << ")";
  }
  return out.str();
}

// Faces whose vertices the deformation must not move: the user's
// no-deformation faces, and with the shell constraint every face on a seam.
// Eq. 4 was decided on the seam faces' tangents (Eq. 2); fixing only the seam
// vertices (Sec 6) would still let the third vertex turn the tangent. Seam
// faces are never flipped (Eq. 7 forbids seams on them), so freezing them
// costs the deformation nothing it needed.
std::vector<uint8_t> frozenFaces(const MeshTopology& topo, const std::vector<int>& facePart,
                                 const UserConstraints& constraints, bool shell) {
  std::vector<uint8_t> frozen(facePart.size(), 0);
  for (size_t f = 0; f < facePart.size(); ++f) frozen[f] = f < constraints.noDeform.size() && constraints.noDeform[f];
  if (!shell) return frozen;
  for (int e = 0; e < topo.numEdges(); ++e) {
    const auto& ef = topo.edgeFaces[e];
    if (ef[1] >= 0 && facePart[ef[0]] != facePart[ef[1]]) frozen[ef[0]] = frozen[ef[1]] = 1;
  }
  return frozen;
}

// The faces of each part of a mesh with a per-face part, as separate meshes,
// each laid out as extractPartMesh lays it out (faces in mesh order, vertices
// in order of first use, each once), in O(#F + #V) for all parts together.
std::vector<TriMesh> splitByPart(const TriMesh& m, const std::vector<int>& facePart, int numParts) {
  // Faces grouped by part (counting sort, mesh order kept within a part), so
  // one part's vertex indices are all assigned before the next part's.
  std::vector<int> start(numParts + 1, 0);
  for (const int p : facePart) ++start[p + 1];
  for (int p = 0; p < numParts; ++p) start[p + 1] += start[p];
  std::vector<int> order(facePart.size()), fill(start.begin(), start.end() - 1);
  for (int f = 0; f < m.numFaces(); ++f) order[fill[facePart[f]]++] = f;
  std::vector<TriMesh> parts(numParts);
  std::vector<int> index(m.V.size(), -1), owner(m.V.size(), -1);
  for (int p = 0; p < numParts; ++p) {
    TriMesh& part = parts[p];
    for (int i = start[p]; i < start[p + 1]; ++i) {
      const int f = order[i];
      Face t;
      for (int k = 0; k < 3; ++k) {
        const int v = m.F[f][k];
        if (owner[v] != p) owner[v] = p, index[v] = part.numVertices(), part.V.push_back(m.V[v]);
        t[k] = index[v];
      }
      part.F.push_back(t);
    }
  }
  return parts;
}

// --process print (Sec 8.5): no (C2), so nothing to deform or remesh; the
// parts are the input's faces as labelled.
// Parts too small to print are merged into a neighbour first (mergeSmallParts).
DeformedResult undeformedParts(const PreparedMesh& mesh, DeformedResult out) {
  mergeSmallParts(mesh.unit, mesh.topology, mesh.areas, out.parts, out.facePart);
  out.deformed = mesh.loaded.mesh;
  out.deformedFacePart = out.facePart;
  out.vertexDisplacement.assign(mesh.unit.V.size(), Vec3::Zero());
  out.partDeviation.assign(out.parts.size(), 0.0);
  return out;
}

// Parts that failed to become height fields, or did so only far from their input.
std::vector<int> partsToRepair(const DeformedResult& d, double maxDeviation) {
  std::vector<int> bad = d.failedParts;
  for (size_t p = 0; p < d.partDeviation.size(); ++p)
    if (d.partDeviation[p] > maxDeviation) bad.push_back(static_cast<int>(p));
  std::sort(bad.begin(), bad.end());
  bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
  return bad;
}

}  // namespace

void validatePipelineOptions(const PipelineOptions& o) {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw InputError(std::string("invalid parameter: ") + what);
  };
  require(std::isfinite(o.gamma) && o.gamma >= 0.0 && o.gamma <= 1.0, "--gamma must be in [0, 1] (unit-cube area)");
  require(std::isfinite(o.lambda) && o.lambda >= 0.0 && o.lambda <= 1e9, "--lambda must be in [0, 1e9]");
  require(o.directions >= 3 && o.directions <= 20000, "--directions must be in [3, 20000]");
  require(o.restarts >= 1 && o.restarts <= 1000, "--restarts must be in [1, 1000]");
  require(o.threads >= 0 && o.threads <= 256, "--threads must be in [0, 256]");
  require(o.arapIterations >= 0 && o.arapIterations <= 1000, "--arap-iterations must be in [0, 1000]");
  require(std::isfinite(o.maxPartDeviation) && o.maxPartDeviation > 0.0,
          "--max-deviation must be a positive fraction of the bounding-box diagonal");
  require(o.repairRounds >= 0 && o.repairRounds <= 100, "--repair-rounds must be in [0, 100]");
  require(o.runnersUp >= 0 && o.runnersUp <= 1000, "--runners-up must be in [0, 1000]");
  require(std::isfinite(o.smallPartShare) && o.smallPartShare >= 0.0 && o.smallPartShare <= 1.0,
          "--small-parts must be a share of the surface area in [0, 1]");
  if (o.buildVolume)
    for (int i = 0; i < 3; ++i)
      require(std::isfinite((*o.buildVolume)[i]) && (*o.buildVolume)[i] > 0.0,
              "--build-volume needs three positive sizes X,Y,Z");
  validateMillOptions(o.mill);
  validateMoldOptions(o.mold);
  validatePrintOptions(o.print);
}

PreparedMesh prepareMesh(LoadedMesh loaded) {
  PreparedMesh p;
  p.toUnit = unitCubeTransform(loaded.mesh);
  p.unit = transformed(loaded.mesh, p.toUnit);
  p.topology = buildTopology(p.unit);
  p.normals = faceNormals(p.unit);
  p.areas = faceAreas(p.unit);
  p.loaded = std::move(loaded);
  return p;
}

UserConstraints constraintsForPreparedMesh(const PreparedMesh& mesh, const UserConstraints& in) {
  const int nf = mesh.unit.numFaces();
  if (in.empty()) {
    UserConstraints out;
    out.resize(nf);
    return out;
  }
  if (static_cast<int>(in.noSeam.size()) == nf && mesh.loaded.inputTriangles == nf) return in;
  UserConstraints out;
  out.resize(nf);
  for (int i = 0; i < mesh.loaded.inputTriangles && i < static_cast<int>(in.noSeam.size()); ++i) {
    const int f = mesh.loaded.inputToFace[i];
    if (f < 0) continue;
    out.noSeam[f] = in.noSeam[i];
    out.noDeform[f] = in.noDeform[i];
  }
  return out;
}

std::vector<int> inputTriangleParts(const PreparedMesh& mesh, const std::vector<int>& facePart) {
  const int n = mesh.loaded.inputTriangles;
  std::vector<int> parts(n, -1);
  for (int i = 0; i < n; ++i)
    if (mesh.loaded.inputToFace[i] >= 0) parts[i] = facePart[mesh.loaded.inputToFace[i]];
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (parts[i] >= 0)
      last = parts[i];
    else
      parts[i] = last;
  }
  int next = 0;
  for (int i = n - 1; i >= 0; --i) {
    if (parts[i] >= 0)
      next = parts[i];
    else
      parts[i] = next;
  }
  return parts;
}

namespace {

// The share [offset, offset + share) of a stage's progress.
Progress progressShare(const Progress& progress, double offset, double share) {
  Progress part = progress;
  if (progress.onReport)
    part.onReport = [&progress, offset, share](const std::string& stage, double fraction) {
      progress.report(stage, offset + share * fraction);
    };
  return part;
}

// `c` holds the sampled directions.
Candidates printFrontSets(const PreparedMesh& mesh, const PipelineOptions& options, const Progress& progress,
                          StageTimes* times, Candidates c) {
  {
    const StageTimer timer(times, "directions");
    // Sec 8.5: also stand on every large flat region.
    const std::vector<Vec3> standing = standingDirections(mesh.normals, mesh.areas);
    c.directions.insert(c.directions.end(), standing.begin(), standing.end());
  }
  const StageTimer timer(times, "candidate sets");
  // Sec 8.5, Eq. 17. The plate tolerance in model units, scaled into the unit cube.
  const auto box = boundingBox(mesh.loaded.mesh);
  const PrintSettings ps = resolvePrintOptions(options.print, (box[1] - box[0]).maxCoeff());
  c.sets = printCandidateSets(mesh.unit, mesh.normals, mesh.areas, c.directions, ps.overhangAngle,
                              ps.baseTolerance * mesh.toUnit.scale, progress);
  return c;
}

}  // namespace

Candidates computeFrontSets(const PreparedMesh& mesh, const PipelineOptions& options, const Progress& progress,
                            StageTimes* times) {
  Candidates c;
  {
    const StageTimer timer(times, "directions");
    c.directions = sampleSymmetricDirections(options.directions);
  }
  if (options.process == Process::Print) return printFrontSets(mesh, options, progress, times, std::move(c));
  FaceSetOptions fopt;
  fopt.gamma = options.gamma;
  CandidateSetBuilder builder(mesh.unit, mesh.topology, fopt);
  std::vector<double> score;
  {
    const StageTimer timer(times, "candidate sets");
    score = builder.add(c.directions, progressShare(progress, 0.0, options.refineDirections ? 0.85 : 1.0));
  }
  if (options.refineDirections) {
    std::vector<Vec3> added;
    {
      // Sec 4.3, scored by the largest front component each sampled direction's sets found.
      const StageTimer timer(times, "directions");
      DirectionOptions dopt;
      dopt.count = options.directions;
      const std::vector<Vec3> refined = refineDirections(c.directions, score, dopt);
      added.assign(refined.begin() + c.directions.size(), refined.end());
      // Keep the sampling antipodally symmetric (see sampleSymmetricDirections).
      for (size_t i = 0, n = added.size(); i < n; ++i) added.push_back(-added[i]);
    }
    const StageTimer timer(times, "candidate sets");
    builder.add(added, progressShare(progress, 0.85, 0.15));
    c.directions.insert(c.directions.end(), added.begin(), added.end());
    progress.report("candidate sets", 1.0);  // also when the refinement added nothing
  }
  const StageTimer timer(times, "candidate sets");
  c.sets = builder.finish();
  return c;
}

Candidates computeCandidates(const PreparedMesh& mesh, const PipelineOptions& options, const Progress& progress,
                             StageTimes* times) {
  Candidates c = computeFrontSets(mesh, options, progress, times);
  if (options.buildVolume) {
    const StageTimer timer(times, "build volume");
    progress.report("build volume", 0.0);
    BuildVolumeOptions bopt;
    bopt.size = *options.buildVolume * mesh.toUnit.scale;  // model units -> unit cube
    c.sets = trimToBuildVolume(mesh.unit, mesh.topology, std::move(c.sets), bopt);
    progress.report("build volume", 1.0);
  }
  if (options.process != Process::Print) {
    const StageTimer timer(times, "occlusion");
    markOccludedFaces(mesh.unit, mesh.topology, c.sets, OcclusionOptions{}, progress);
  }
  return c;
}

SegmentationProblem makeProblem(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                                const UserConstraints& constraints, const PipelineOptions& options) {
  SegmentationProblem problem;
  problem.mesh = &mesh.unit;
  problem.topology = &mesh.topology;
  problem.sets = &sets;
  problem.constraints = constraints;
  problem.lambda = options.lambda;
  const bool print = options.process == Process::Print;
  problem.shell = options.shell && !print;  // Sec 8.5: printed layer by layer, (C3) does not apply
  problem.seamCost = print ? SeamCost::Planar : SeamCost::Length;  // Eq. 18 favours flat bases
  return problem;
}

DeformedResult deformAndRemesh(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                               const std::vector<int>& labels, const UserConstraints& constraints,
                               const PipelineOptions& options, const Progress& progress, StageTimes* times) {
  DeformedResult out;
  out.parts = extractParts(mesh.topology, labels, sets, &out.facePart);
  if (options.process == Process::Print) return undeformedParts(mesh, std::move(out));
  std::vector<Vec3> directions;
  for (const Part& p : out.parts) directions.push_back(p.direction);
  const int numParts = static_cast<int>(out.parts.size());
  const auto violations = [&](const std::vector<Vec3>& V) {
    int count = 0;
    for (int f = 0; f < mesh.unit.numFaces(); ++f) {
      const Face& t = mesh.unit.F[f];
      count += violatesC1(directions[out.facePart[f]].normalized(), (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]));
    }
    return count;
  };
  const auto remesh = [&](const std::vector<Vec3>& V) {
    return remeshHeightField(TriMesh{V, mesh.unit.F}, mesh.topology, out.facePart, directions, RemeshOptions{});
  };
  const auto splitParts = [&](const TriMesh& m, const std::vector<int>& facePart) {
    return splitByPart(m, facePart, numParts);
  };

  std::vector<Vec3> V = mesh.unit.V;
  RemeshResult remeshed;
  bool haveRemesh = false;
  {
    const StageTimer timer(times, "deformation");
    progress.report("deformation", 0.0);
    if (options.deform && options.arapIterations > 0) {
      ArapOptions aopt;
      aopt.iterations = options.arapIterations;
      const std::vector<uint8_t> frozen = frozenFaces(mesh.topology, out.facePart, constraints, options.shell);
      ArapResult arap = deformParts(mesh.unit, mesh.topology, out.facePart, directions, frozen, aopt, progress);
      out.violatingBefore = arap.violatingBefore;
      V = std::move(arap.V);
      std::vector<double> residual = std::move(arap.partResidual);
      // Sec 6.3-6.4: the target correction (ArapOptions::correction) leaves
      // fewer faces to remesh but bends some parts more; the plain rule of the
      // paper bends less and remeshes more; and where the deformation is tied
      // down (--shell freezes the seam faces) remeshing the undeformed part can
      // be closer still (Fig. 8 is the usual case, not a law). None wins on
      // every part (nefertiti: 1.35% / 0.78% of the diagonal for the first
      // two; spot --shell: 3.4% deformed, 3.3% remeshed only), and parts are
      // independent (fixed boundaries, Sec 6), so each part takes the
      // candidate whose remeshed surface is closest to its input (sampled
      // symmetric Hausdorff distance, as in the checker).
      if (arap.violatingAfter > 0) {
        ArapOptions plain = aopt;
        plain.correction = 0.0;
        ArapResult alt = deformParts(mesh.unit, mesh.topology, out.facePart, directions, frozen, plain, progress);
        const std::vector<const std::vector<Vec3>*> candidates = {&V, &alt.V, &mesh.unit.V};
        const std::vector<const std::vector<double>*> candidateResidual = {&residual, &alt.partResidual, nullptr};
        std::vector<RemeshResult> results;
        std::vector<std::vector<TriMesh>> candidateParts;
        for (const auto* c : candidates) {
          results.push_back(remesh(*c));
          candidateParts.push_back(splitParts(results.back().mesh, results.back().facePart));
        }
        const std::vector<TriMesh> input = splitParts(mesh.unit, out.facePart);
        std::vector<int> choice(numParts, 0);
        for (int p = 0; p < numParts; ++p) {
          progress.checkCancel();
          if (residual[p] == 0.0 && alt.partResidual[p] == 0.0) continue;  // not deformed by either: all equal
          double best = std::numeric_limits<double>::infinity();
          for (size_t c = 0; c < candidates.size(); ++c) {
            const double h = hausdorffDistance(candidateParts[c][p], input[p], 5000);
            if (h < best) best = h, choice[p] = static_cast<int>(c);
          }
        }
        std::vector<Vec3> chosen = V;
        for (int f = 0; f < mesh.unit.numFaces(); ++f)
          if (choice[out.facePart[f]] != 0)
            for (const int v : mesh.unit.F[f]) chosen[v] = (*candidates[choice[out.facePart[f]]])[v];  // fixed vertices are equal in all
        for (int p = 0; p < numParts; ++p)
          residual[p] = candidateResidual[choice[p]] ? (*candidateResidual[choice[p]])[p] : 0.0;
        V = std::move(chosen);
        const int first = choice.empty() ? 0 : choice[0];
        if (std::all_of(choice.begin(), choice.end(), [&](int c) { return c == first; }))
          remeshed = std::move(results[first]), haveRemesh = true;
      }
      for (const double r : residual) out.arapResidual += r;
      out.violatingAfterArap = violations(V);
    } else {
      for (int f = 0; f < mesh.unit.numFaces(); ++f)
        out.violatingBefore += directions[out.facePart[f]].dot(faceAreaVector(mesh.unit, f)) < 0.0;
      out.violatingAfterArap = out.violatingBefore;
    }
    progress.report("deformation", 1.0);
  }
  out.vertexDisplacement.resize(V.size());
  for (size_t i = 0; i < V.size(); ++i) out.vertexDisplacement[i] = (V[i] - mesh.unit.V[i]) / mesh.toUnit.scale;

  {
    const StageTimer timer(times, "remeshing");
    progress.report("remeshing", 0.0);
    if (!haveRemesh) remeshed = remesh(V);
    out.remeshedFaces = remeshed.removedFaces;
    out.failures = std::move(remeshed.failures);
    out.failedParts = std::move(remeshed.failedParts);
    out.deformed = transformed(remeshed.mesh, mesh.toUnit, /*inverse=*/true);
    out.deformedFacePart = std::move(remeshed.facePart);
    progress.report("remeshing", 1.0);
  }
  {
    // The same measure as the checker's deviation, per part and with fewer samples.
    const std::vector<TriMesh> emitted = splitParts(out.deformed, out.deformedFacePart);
    const std::vector<TriMesh> input = splitParts(mesh.loaded.mesh, out.facePart);
    const double diagonal = boundingBoxDiagonal(mesh.loaded.mesh);
    out.partDeviation.assign(numParts, 0.0);
    tbb::parallel_for(0, numParts, [&](int p) {
      out.partDeviation[p] = diagonal > 0.0 ? hausdorffDistance(emitted[p], input[p], 5000) / diagonal : 0.0;
    });
  }
  return out;
}

int labelsUsed(const DeformedResult& d) {
  std::vector<int> labels;
  for (const Part& p : d.parts) labels.push_back(p.label);
  std::sort(labels.begin(), labels.end());
  return static_cast<int>(std::unique(labels.begin(), labels.end()) - labels.begin());
}

std::vector<int> partLabels(const DeformedResult& d) {
  std::vector<int> labels(d.facePart.size());
  for (size_t f = 0; f < labels.size(); ++f) labels[f] = d.parts[d.facePart[f]].label;
  return labels;
}

namespace {

// Whether part `np` of `d`, which holds absorbed faces, is kept
// (absorbSmallParts): the checker's per-part tests on the emitted surface,
// and a deviation bound that absorbing cannot loosen beyond
// kSmallPartDeviation.
bool absorbingPartPasses(const PreparedMesh& mesh, const DeformedResult& base, const DeformedResult& d,
                         const TriMesh& part, const std::vector<int>& labels, int np, const PipelineOptions& options,
                         double diagonal) {
  if (std::binary_search(d.failedParts.begin(), d.failedParts.end(), np)) return false;
  double before = 0.0;
  for (const int f : d.parts[np].faces) before = std::max(before, base.partDeviation[base.facePart[f]]);
  const double bound = std::min(options.maxPartDeviation, std::max(kSmallPartDeviation, before));
  if (d.partDeviation[np] > bound) return false;
  // The sampled distance can miss a few moved faces in a large part; their
  // vertices' displacement bounds how far they went.
  for (const int f : d.parts[np].faces) {
    if (labels[f] == d.parts[np].label) continue;
    for (const int v : mesh.unit.F[f])
      if (d.vertexDisplacement[v].norm() > bound * diagonal) return false;
  }
  const Vec3& dir = d.parts[np].direction;
  if (!checkC1(part, dir).ok || !checkC2(part, dir).ok || !checkConnected(part).ok) return false;
  return !options.buildVolume || checkC4(part, dir, *options.buildVolume).ok;
}

}  // namespace

DeformedResult absorbSmallParts(const PreparedMesh& mesh, const std::vector<CandidateSet>& sets,
                                const std::vector<int>& labels, const UserConstraints& constraints,
                                const PipelineOptions& options, DeformedResult base, const Progress& progress,
                                StageTimes* times) {
  if (options.process == Process::Print || options.shell || !(options.smallPartShare > 0.0)) return base;
  const StageTimer timer(times, "small parts");
  const SmallPartOptions sopt{options.smallPartShare};
  const double diagonal = boundingBoxDiagonal(mesh.loaded.mesh);
  // The offered parts' faces, joined, deformed and judged; the parts that hold them.
  const auto judge = [&](const std::vector<Absorption>& offers, DeformedResult& d) {
    d = deformAndRemesh(mesh, sets, applyAbsorptions(labels, base.parts, offers), constraints, options, progress);
    // The emitted parts as part_NN.obj has them.
    const std::vector<TriMesh> emitted = splitByPart(d.deformed, d.deformedFacePart, static_cast<int>(d.parts.size()));
    std::vector<int> verdict(d.parts.size(), -1);  // -1 not judged yet
    std::vector<char> ok(offers.size());
    for (size_t i = 0; i < offers.size(); ++i) {
      const int np = d.facePart[base.parts[offers[i].part].faces.front()];
      if (verdict[np] < 0) verdict[np] = absorbingPartPasses(mesh, base, d, emitted[np], labels, np, options, diagonal);
      ok[i] = verdict[np];
    }
    return ok;
  };
  std::vector<Absorption> kept, refused;
  DeformedResult result;
  bool resultIsKept = false;  // `result` is the deformation of exactly `kept`
  // Each attempt deforms the whole labeling once; one offer per receiving
  // part per attempt (proposeAbsorptions). An attempt that keeps nothing
  // ends them: what is left are the larger parts at folds (horse, fertility:
  // the third attempt kept none or one).
  constexpr int kAttempts = 3;
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    std::vector<int> skip;
    for (const Absorption& a : kept) skip.push_back(a.part);
    const std::vector<Absorption> offers = proposeAbsorptions(mesh.unit, mesh.topology, mesh.normals, mesh.areas,
                                                              base.parts, base.facePart, constraints.noDeform,
                                                              refused, skip, sopt);
    if (offers.empty()) break;
    progress.report("small parts", double(attempt) / kAttempts);
    std::vector<Absorption> all = kept;
    all.insert(all.end(), offers.begin(), offers.end());
    const std::vector<char> ok = judge(all, result);
    bool allKept = true, anyKept = false;
    for (size_t i = kept.size(); i < all.size(); ++i) {
      (ok[i] ? kept : refused).push_back(all[i]);
      allKept = allKept && ok[i];
      anyKept = anyKept || ok[i];
    }
    resultIsKept = allKept;
    if (!anyKept) break;
  }
  if (kept.empty()) return base;
  if (!resultIsKept) {
    // Parts are deformed independently with their boundaries fixed (Sec 6),
    // so the kept offers pass again without the refused ones; checked anyway.
    const std::vector<char> ok = judge(kept, result);
    if (std::find(ok.begin(), ok.end(), 0) != ok.end()) return base;
  }
  result.absorbedParts = static_cast<int>(kept.size());
  for (const Absorption& a : kept) result.absorbedFaces += static_cast<int>(base.parts[a.part].faces.size());
  return result;
}

namespace {

// The search continued on reduced candidate sets from the current labeling
// (faces that lost their label's entry relabelled first); a fresh search if
// that start keeps hard terms. On success the sets, labeling and parts of `r`
// are replaced and true returned; false (and `r` untouched but for
// `*hardLeft`, the hard terms of the best labeling found) when no labeling
// without hard terms was found.
bool resegment(const PreparedMesh& mesh, const UserConstraints& constraints, const PipelineOptions& options,
               std::vector<CandidateSet> sets, int round, const char* stage, const Progress& progress,
               PipelineResult& r, int64_t* hardLeft = nullptr) {
  SegmentResult next;
  int64_t moved = 0;
  {
    const StageTimer timer(&r.times, stage);
    const SegmentationProblem problem = makeProblem(mesh, sets, constraints, options);
    // One model (adjacency, blocks, dominated labels) for the continued and the fresh search.
    const auto model = AlphaExpansionSolver::prepare(problem, progress);
    AlphaExpansionSolver solver(model);
    solver.setLabeling(relabelRemoved(mesh.topology, sets, r.segmentation.labels), options.seed + round);
    // The relabelled faces put flagged neighbours on seams (skull, 600
    // directions: 424-1,747 hard terms), a start the continued search could
    // not leave (8-29 left after 2,000-3,600 expansions, then a fresh search
    // each round). Moving those faces to seam-free labels first clears them.
    moved = solver.moveOffForbiddenSeams();
    // Worth continuing only while cheaper than the fresh search below, for
    // the hard terms moving cannot clear (C3). Small repairs finish well
    // inside the budget (spot: 84-475 expansions).
    const int64_t budget = std::max<int64_t>(1024, 2 * r.segmentation.stats.expansionsRun);
    solver.run(progress, budget);
    const bool stuck = solver.energy().hard > 0 && solver.stats().expansionsRun >= budget;
    if (!stuck) solver.removeLabels(progress, std::max<int64_t>(256, solver.stats().expansionsRun));
    next = {solver.labels(), solver.energy(), 0, solver.stats()};
    if (next.energy.hard > 0) {  // stuck from this start: search afresh on the smaller sets
      SegmentOptions sopt;
      sopt.restarts = options.restarts;
      sopt.seed = options.seed + round + 1;
      sopt.threads = options.threads;
      next = segment(model, sopt, progress);
    }
  }
  if (hardLeft) *hardLeft = next.energy.hard;
  if (next.energy.hard > 0) return false;  // keep the emitted-able result we have
  r.sets = std::move(sets);
  r.segmentation = std::move(next);
  r.repairMovedFaces += moved;
  r.deformed = deformAndRemesh(mesh, r.sets, r.segmentation.labels, constraints, options, progress, &r.times);
  return true;
}

// The labels to bar when the mold does not come apart: those of the stuck
// pieces the cast blocks (the cause no order can fix), else that of the
// smallest stuck piece.
std::vector<int> labelsToBar(const PipelineResult& r) {
  const RemovabilityResult& rem = r.mold->removability;
  std::vector<int> labels;
  for (const Blocking& b : rem.blocking)
    if (b.by < 0 && std::find(rem.stuck.begin(), rem.stuck.end(), b.piece) != rem.stuck.end())
      labels.push_back(r.deformed.parts[b.piece].label);
  if (labels.empty() && !rem.stuck.empty()) {
    int smallest = rem.stuck[0];
    for (const int p : rem.stuck)
      if (r.deformed.parts[p].faces.size() < r.deformed.parts[smallest].faces.size()) smallest = p;
    labels.push_back(r.deformed.parts[smallest].label);
  }
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  return labels;
}

// Returns why it stopped with parts still failing where the reason is not in
// their own failures (the search found no labeling), else "".
std::string repairFailingParts(const PreparedMesh& mesh, const UserConstraints& constraints,
                               const PipelineOptions& options, const Progress& progress, PipelineResult& r) {
  // Sec 6.4's remeshing is the paper's last resort; it fails where a flipped
  // region absorbed by the gamma-relaxation (Sec 4.1) reaches the part
  // boundary or folds under the part, and ARAP fixes deep folds (d.n near -1)
  // only by moving the surface far. Those parts give their flipped faces to
  // labels under which they face forward: more parts where the shape needs
  // them, instead of a smaller gamma or a d.n cut-off that adds parts on
  // every mesh. The search continues from the current labeling.
  std::vector<char> takenBefore;  // faces an earlier round took (removeFlippedEntries)
  for (int round = 0; round < options.repairRounds; ++round) {
    const std::vector<int> bad = partsToRepair(r.deformed, options.maxPartDeviation);
    if (bad.empty()) return "";
    std::vector<CandidateSet> sets = r.sets;
    const int64_t removed =
        removeFlippedEntries(sets, r.deformed.parts, r.deformed.facePart, bad, mesh.areas, takenBefore);
    if (removed == 0) return "";
    progress.report("repair", double(round + 1) / options.repairRounds);
    int64_t hardLeft = 0;
    if (!resegment(mesh, constraints, options, std::move(sets), round, "segmentation (repair)", progress, r,
                   &hardLeft)) {
      // Said, not only left to the check: the failing parts stay as they are.
      return "repair round " + std::to_string(round + 1) +
             ": without the failing parts' flipped faces in their sets, no labeling without forbidden seams was "
             "found (" + std::to_string(hardLeft) +
             " hard terms left), so those parts are emitted as they are; try more --directions or a smaller --gamma";
    }
    r.repairRounds = round + 1;
    r.repairedEntries += removed;
  }
  return "";
}

// Sec 5.2 keeps the restart of lowest energy. When its parts need the repair
// (a fold the deformation cannot remove, or a part too far from its input),
// the next restarts by energy (distinct labelings, at most options.runnersUp) are
// deformed too, and the first whose parts all come out as height fields near
// their input is taken instead. The repair gives the failing part's faces to
// other labels, which can cost many parts and much time (bimba, 20 restarts:
// 18 parts after a repair round, 7 from a runner-up), though not always (the
// built-in model with a tight bound: 6 repaired, 8 from the runner-up).
// Takes the model and the restarts by value: they are freed before the repair.
void preferRunnerUp(const PreparedMesh& mesh, const UserConstraints& constraints, const PipelineOptions& options,
                    const std::shared_ptr<const AlphaExpansionSolver::Model> model,
                    const std::vector<SegmentResult> restarts, const SegmentOptions& sopt, const Progress& progress,
                    PipelineResult& r) {
  if (options.repairRounds == 0 || partsToRepair(r.deformed, options.maxPartDeviation).empty()) return;
  int tried = 0;
  for (size_t k = 1; k < restarts.size() && tried < options.runnersUp; ++k) {
    if (restarts[k].energy.hard > 0) return;  // sorted by energy: the rest have hard terms too
    const auto same = [&](const SegmentResult& earlier) { return earlier.labels == restarts[k].labels; };
    if (std::any_of(restarts.begin(), restarts.begin() + k, same)) continue;
    ++tried;
    SegmentResult finished;
    {
      const StageTimer timer(&r.times, "segmentation (runners-up)");
      finished = finishRestart(model, restarts[k], sopt, progress);
    }
    DeformedResult deformed = deformAndRemesh(mesh, r.sets, finished.labels, constraints, options, progress, &r.times);
    if (!partsToRepair(deformed, options.maxPartDeviation).empty()) continue;
    r.segmentation = std::move(finished);
    r.deformed = std::move(deformed);
    r.runnerUp = true;
    return;
  }
}

}  // namespace

PipelineResult runPipeline(const PreparedMesh& mesh, const UserConstraints& constraints,
                           const PipelineOptions& options, const Progress& progress) {
  PipelineResult r;
  r.options = options;
  {
    Candidates c = computeCandidates(mesh, options, progress, &r.times);
    r.directions = std::move(c.directions);
    r.sets = std::move(c.sets);
  }
  // Sec 5.3: check the user's constraints against the sets before searching,
  // so an impossible painted region is named as such, not as leftover hard terms.
  if (!constraints.empty()) {
    const std::vector<ConstraintIssue> issues = checkConstraintFeasibility(mesh.topology, r.sets, constraints);
    if (!issues.empty()) {
      std::string message = "the painted constraints cannot be met: " + issues.front().message;
      if (issues.size() > 1) message += " (and " + std::to_string(issues.size() - 1) + " more problems)";
      std::vector<int> faces;
      for (const ConstraintIssue& issue : issues) faces.insert(faces.end(), issue.faces.begin(), issue.faces.end());
      throw InfeasibleError(message, faces);
    }
  }
  SegmentOptions sopt;
  sopt.restarts = options.restarts;
  sopt.seed = options.seed;
  sopt.threads = options.threads;
  std::shared_ptr<const AlphaExpansionSolver::Model> model;
  std::vector<SegmentResult> restarts;
  {
    const StageTimer timer(&r.times, "segmentation");
    model = AlphaExpansionSolver::prepare(makeProblem(mesh, r.sets, constraints, options), progress);
    restarts = segmentRestarts(model, sopt, progress);
    r.segmentation = finishRestart(model, restarts.front(), sopt, progress);
  }
  if (r.segmentation.energy.hard > 0) {
    // Notes: a labeling with a hard term left is never emitted.
    AlphaExpansionSolver probe(model);
    probe.setLabeling(r.segmentation.labels, options.seed);
    const std::vector<int> faces = probe.violatingFaces();
    const std::string count = std::to_string(r.segmentation.energy.hard);
    if (options.shell) {
      // With C3 the pairwise term has infinite entries that block expansion
      // moves, so the search can also get stuck on seams through flipped or
      // occluded faces; say how many terms are interlocking seams proper.
      SegmentationProblem withoutShell = makeProblem(mesh, r.sets, constraints, options);
      withoutShell.shell = false;
      const int64_t interlocking = r.segmentation.energy.hard - evaluateEnergy(withoutShell, r.segmentation.labels).hard;
      throw InfeasibleError("the shell constraint (C3) cannot be met: the best labeling found still has " + count +
                                " hard terms, " + std::to_string(interlocking) + " of them interlocking seam edges (" +
                                describeFaces(mesh, faces) + "); run without --shell, or with more --directions",
                            faces);
    }
    if (constraints.empty() && !options.buildVolume)
      // Nothing the user asked for: the sets themselves admit no labeling
      // (faces flipped or occluded in every set that holds them, Eq. 7).
      throw InfeasibleError("the search found no labeling without forbidden seams in the candidate sets: " + count +
                                " hard terms remain (" + describeFaces(mesh, faces) +
                                "), at faces flipped or occluded in the sets that reach them (Eq. 7; typically a "
                                "thin fold or a knife edge); try more --directions or a smaller --gamma",
                            faces);
    throw InfeasibleError("the constraints cannot all be met: " + count + " hard terms remain (" +
                              describeFaces(mesh, faces) +
                              "); relax the no-seam / no-deformation regions or the build volume",
                          faces);
  }
  r.deformed = deformAndRemesh(mesh, r.sets, r.segmentation.labels, constraints, options, progress, &r.times);
  preferRunnerUp(mesh, constraints, options, std::move(model), std::move(restarts), sopt, progress, r);
  const std::string stuck = repairFailingParts(mesh, constraints, options, progress, r);
  r.deformed = absorbSmallParts(mesh, r.sets, r.segmentation.labels, constraints, options, std::move(r.deformed),
                                progress, &r.times);
  r.repairNote = stuck;
  return r;
}

std::string requireRemovableMold(const PreparedMesh& mesh, const UserConstraints& constraints, PipelineResult& r,
                                 const Progress& progress) {
  if (r.options.process != Process::Mold || !r.mold || r.mold->removability.removable) return "";
  // A round that ends without a removable mold is not kept: the result before
  // the rounds passed its checks, a later one need not (parts it had to give
  // up may deviate more).
  PipelineResult original = r;
  const int rounds = std::max(1, r.options.repairRounds);
  for (int round = 0; round < rounds && !r.mold->removability.removable; ++round) {
    const std::vector<int> barred = labelsToBar(r);
    if (barred.empty()) break;
    std::vector<CandidateSet> sets = r.sets;
    for (const int label : barred) {
      sets[label].faces.clear();
      sets[label].flags.clear();
      sets[label].area = 0.0;
    }
    progress.report("removable", double(round + 1) / rounds);
    if (!resegment(mesh, constraints, r.options, std::move(sets), 100 + round, "segmentation (removable)", progress,
                   r)) {
      const std::string why = "no segmentation without the directions of the blocked pieces (label " +
                              std::to_string(barred[0]) + (barred.size() > 1 ? ", ..." : "") +
                              ") meets the hard constraints";
      r = std::move(original);
      return why;
    }
    const std::string stuck = repairFailingParts(mesh, constraints, r.options, progress, r);
    r.deformed = absorbSmallParts(mesh, r.sets, r.segmentation.labels, constraints, r.options,
                                  std::move(r.deformed), progress, &r.times);
    r.repairNote = stuck;
    r.removableRounds = round + 1;
    r.mold.reset();
    runProcessStage(mesh, r, progress);
  }
  if (r.mold->removability.removable) return "";
  const std::string why = "the pieces still do not come apart after " + std::to_string(r.removableRounds) +
                          " rounds of barring directions; the result before them is kept";
  const StageTimes times = r.times;  // the time and the rounds spent trying still count
  const int tried = r.removableRounds;
  r = std::move(original);
  r.times = times;
  r.removableRounds = tried;
  return why;
}

}  // namespace parting
