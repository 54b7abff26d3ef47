#include "core/process_summary.h"

#include "core/print_output.h"
#include "core/print_plate.h"

#include <cstdarg>
#include <cstdio>

namespace parting {
namespace {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  const int size = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string out(size > 0 ? size : 0, '\0');
  if (size > 0) std::vsnprintf(out.data(), out.size() + 1, fmt, again);
  va_end(again);
  return out;
}

std::string idList(const std::vector<int>& ids) {
  std::string s;
  for (size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
  return s;
}

void millSummary(const MillResult& mill, LengthUnit units, std::vector<SummaryLine>& out) {
  const MillSettings& s = mill.settings;
  out.push_back({format("mill: ball radius %.4g, stepover %.4g, feed %.4g, tolerance %.3g (%s)", s.toolRadius,
                        s.stepover, s.feed, s.tolerance, unitName(units))});
  for (size_t id = 0; id < mill.parts.size(); ++id) {
    const MilledPart& m = mill.parts[id];
    const bool ok = m.solidCheck.ok();
    out.push_back({format("mill_%02zu: stock %.4g x %.4g x %.4g, %zu tool points, unreachable %.4g of %.4g (%.2f%%)%s",
                          id, m.stockMax.x(), m.stockMax.y(), m.stockMax.z(), m.toolpath.size(),
                          m.reach.unreachableArea, m.reach.area,
                          m.reach.area > 0 ? 100.0 * m.reach.unreachableArea / m.reach.area : 0.0,
                          ok ? "" : (", SOLID CHECK FAILED: " + m.solidCheck.problem).c_str()),
                   !ok});
  }
}

void moldSummary(const MoldResult& mold, LengthUnit units, std::vector<SummaryLine>& out) {
  const MoldSettings& s = mold.settings;
  out.push_back({format("mold: wall %.4g, spout radius %.4g, %s, clearance %s (%s)", s.wall, s.spoutRadius,
                        s.keys ? format("key radius %.4g", s.keyRadius).c_str() : "no keys",
                        s.clearance > 0.0 ? format("%.4g", s.clearance).c_str() : "default", unitName(units))});
  std::vector<int> bumps(mold.pieces.size(), 0), sockets(mold.pieces.size(), 0);
  for (const MoldKey& k : mold.keys) ++bumps[k.bump], ++sockets[k.socket];
  for (size_t id = 0; id < mold.pieces.size(); ++id) {
    const MoldPiece& p = mold.pieces[id];
    bool problem = false;
    std::string notes = p.spout ? ", pour spout" : "";
    if (!p.vents.empty()) notes += format(", %zu vent%s", p.vents.size(), p.vents.size() == 1 ? "" : "s");
    if (bumps[id] || sockets[id]) notes += format(", keys: %d bump%s, %d socket%s", bumps[id], bumps[id] == 1 ? "" : "s",
                                                  sockets[id], sockets[id] == 1 ? "" : "s");
    if (!p.spoutProblem.empty()) notes += ", NO SPOUT: " + p.spoutProblem, problem = true;
    if (!p.solidCheck.ok()) notes += ", SOLID CHECK FAILED: " + p.solidCheck.problem, problem = true;
    if (p.cavityCoverage < kMinCavityCoverage) {
      notes += ", INCOMPLETE: molds only " + std::to_string(static_cast<int>(100.0 * p.cavityCoverage)) +
               "% of part " + std::to_string(id) + " (carved away for an earlier piece's path)";
      problem = true;
    }
    if (!p.carveProblem.empty()) notes += ", " + p.carveProblem, problem = true;
    if (!p.clearanceProblem.empty()) notes += ", LESS CLEARANCE: " + p.clearanceProblem, problem = true;
    out.push_back({format("mold_%02zu: %d faces, volume %.4g%s", id, p.solid.numFaces(), p.solidCheck.volume,
                          notes.c_str()),
                   problem});
  }
  if (s.vents) {
    int vents = 0;
    for (const MoldPiece& p : mold.pieces) vents += static_cast<int>(p.vents.size());
    out.push_back({format("mold: %d vent%s at air pockets (radius %.4g)", vents, vents == 1 ? "" : "s", s.ventRadius)});
    for (const UnventedPocket& u : mold.unvented)
      out.push_back({format("mold:   air pocket at (%.4g, %.4g, %.4g) has NO VENT: %s", u.at.x(), u.at.y(), u.at.z(),
                            u.why.c_str()),
                     true});
  }
  if (s.keys) {
    std::string keys = format("mold: %zu registration key%s", mold.keys.size(), mold.keys.size() == 1 ? "" : "s");
    if (mold.keysLeftOut > 0) keys += format(", %d left out (a solid or cavity check failed)", mold.keysLeftOut);
    if (!mold.keysProblem.empty()) keys += "; " + mold.keysProblem;
    out.push_back({keys});
  }
  const RemovabilityResult& r = mold.removability;
  if (r.removable) {
    out.push_back({"mold: the pieces come off in the order " + idList(r.order)});
    return;
  }
  out.push_back({"mold: the pieces do NOT come apart: " + idList(r.stuck) + (r.stuck.size() == 1 ? " stays" : " stay"),
                 true});
  for (const std::string& line : r.explain()) out.push_back({"mold:   " + line, true});
}

void printSummary(const PrintResult& print, LengthUnit units, std::vector<SummaryLine>& out) {
  out.push_back({format("print: overhang %.4g degrees, base tolerance %.4g (%s)", print.settings.overhangAngle,
                        print.settings.baseTolerance, unitName(units))});
  for (size_t id = 0; id < print.pieces.size(); ++id) {
    const PrintPiece& p = print.pieces[id];
    const SupportReport& s = p.support;
    std::string notes = ", stands on its " + p.standsOn;
    if (!s.supportFree())
      notes += format(", NEEDS SUPPORT under %d faces (area %.4g) and %d islands", s.supportFaces, s.supportArea,
                      s.islands);
    if (p.overhangFaces > 0) notes += ", " + std::to_string(p.overhangFaces) + " faces of small parts merged in overhang";
    if (!p.problem.empty()) notes += ", " + p.problem;
    if (!p.solidCheck.ok()) notes += ", SOLID CHECK FAILED: " + p.solidCheck.problem;
    out.push_back({format("print_%02zu: %d faces, %.4g x %.4g x %.4g, %d caps (flat within %.3g)%s", id,
                          p.solid.numFaces(), p.frame.extent.x(), p.frame.extent.y(), p.frame.extent.z(), p.caps,
                          p.capFlatness, notes.c_str()),
                   !s.supportFree() || !p.solidCheck.ok()});
  }
  if (print.supportFree()) out.push_back({"print: every piece prints without support"});
  else out.push_back({"print: some pieces need support (see above)", true});
  const PlateLayout plate = printPlate(print);  // as writePrintFiles lays them out
  out.push_back({format("print: %s holds all %zu pieces on one plate, %.4g x %.4g (%s)", kPlateFile,
                        print.pieces.size(), plate.width, plate.depth, unitName(units))});
}

}  // namespace

std::vector<SummaryLine> processSummary(const PipelineResult& result) {
  std::vector<SummaryLine> out;
  const LengthUnit units = result.options.units;
  if (result.mill) millSummary(*result.mill, units, out);
  if (result.mold) moldSummary(*result.mold, units, out);
  if (result.print) printSummary(*result.print, units, out);
  return out;
}

}  // namespace parting
