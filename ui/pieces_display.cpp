#include "ui/pieces_display.h"

#include <algorithm>

namespace parting {
namespace {

/// Appends `solid` (vertices mapped by `toInput`) as piece `id`; `flagged`
/// per face of the solid (or empty) marks faces, `problem` marks all of them.
template <class ToInput>
void appendPiece(PiecesDisplay& d, int id, const TriMesh& solid, const ToInput& toInput,
                 const std::vector<uint8_t>& flagged, bool problem) {
  const int base = d.mesh.numVertices();
  for (const Vec3& v : solid.V) d.mesh.V.push_back(toInput(v));
  for (size_t f = 0; f < solid.F.size(); ++f) {
    const Face& t = solid.F[f];
    d.mesh.F.push_back({t[0] + base, t[1] + base, t[2] + base});
    const bool mark = problem || (f < flagged.size() && flagged[f]);
    d.faceData.push_back(static_cast<uint32_t>(id) | (mark ? kFaceViolating : 0u));
  }
  if (static_cast<int>(d.pieceProblem.size()) <= id) d.pieceProblem.resize(id + 1, 0);
  d.pieceProblem[id] = problem || std::any_of(flagged.begin(), flagged.end(), [](uint8_t b) { return b != 0; });
}

const auto kIdentity = [](const Vec3& v) { return v; };

void moldPieces(const MoldResult& mold, PiecesDisplay& d) {
  std::vector<uint8_t> stuck(mold.pieces.size(), 0);
  for (int id : mold.removability.stuck) stuck[id] = 1;
  for (size_t id = 0; id < mold.pieces.size(); ++id) {
    const MoldPiece& p = mold.pieces[id];
    const bool problem = stuck[id] || !p.solidCheck.ok() || p.cavityCoverage < kMinCavityCoverage;
    appendPiece(d, static_cast<int>(id), p.solid, kIdentity, {}, problem);
  }
}

void millPieces(const MillResult& mill, PiecesDisplay& d) {
  for (size_t id = 0; id < mill.parts.size(); ++id) {
    const MilledPart& m = mill.parts[id];
    const size_t first = d.mesh.V.size();
    appendPiece(d, static_cast<int>(id), m.solid, [&](const Vec3& v) { return m.frame.toInput(v); }, {},
                !m.solidCheck.ok());
    // millStock keeps the part's vertices and faces first (core/height_field_solid.h),
    // so reach.faceDepth (per face of the part) lands on the stock's top.
    d.vertexScalar.resize(d.mesh.V.size(), 0.0f);
    const size_t surfaceFaces = std::min(m.reach.faceDepth.size(), m.solid.F.size());
    for (size_t f = 0; f < surfaceFaces; ++f) {
      for (const int v : m.solid.F[f]) {
        float& s = d.vertexScalar[first + v];
        s = std::max(s, static_cast<float>(m.reach.faceDepth[f]));
      }
    }
  }
}

void printPieces(const PrintResult& print, PiecesDisplay& d) {
  for (size_t id = 0; id < print.pieces.size(); ++id) {
    const PrintPiece& p = print.pieces[id];
    std::vector<uint8_t> needsSupport;
    printSupport(p.solid, Vec3::UnitZ(), print.settings, &needsSupport);  // the solid stands in its print frame
    appendPiece(d, static_cast<int>(id), p.solid, [&](const Vec3& v) { return p.frame.toInput(v); }, needsSupport,
                !p.solidCheck.ok());
  }
}

}  // namespace

PiecesDisplay makePiecesDisplay(const PipelineResult& result) {
  PiecesDisplay d;
  d.process = result.options.process;
  if (result.mold) moldPieces(*result.mold, d);
  else if (result.mill) millPieces(*result.mill, d);
  else if (result.print) printPieces(*result.print, d);
  std::vector<int> facePiece(d.faceData.size());
  for (size_t f = 0; f < facePiece.size(); ++f) facePiece[f] = static_cast<int>(d.faceData[f] & kPartMask);
  std::vector<Vec3> directions;
  for (const Part& p : result.deformed.parts) directions.push_back(p.direction);
  directions.resize(d.pieceProblem.size(), Vec3::UnitZ());
  d.parts = makeSceneParts(d.mesh, facePiece, directions);
  d.summary = processSummary(result);
  return d;
}

}  // namespace parting
