#include "core/mold_check.h"

#include "core/mesh_io.h"
#include "core/mold.h"
#include "core/solid_check.h"

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace parting {

namespace {

CheckItem failed(const std::string& name, const std::string& detail) { return {name, false, detail, 1}; }

std::string joined(const std::vector<int>& ids) {
  std::ostringstream out;
  for (size_t i = 0; i < ids.size(); ++i) out << (i ? ", " : "") << ids[i];
  return out.str();
}

}  // namespace

CheckItem checkMoldPiece(const nlohmann::json& entry, const std::string& dir) {
  const nlohmann::json mold = entry.value("mold", nlohmann::json());
  if (!mold.is_object() || mold.value("solid", "").empty())
    return failed("solid", "result.json: part has no \"mold\" entry with a \"solid\" file");
  return checkSolidFile((fs::path(dir) / mold.value("solid", "")).string());
}

CheckItem checkMoldRemoval(const nlohmann::json& result, const std::vector<TriMesh>& parts,
                           const std::vector<Vec3>& directions, const std::string& dir, const Progress& progress) {
  const nlohmann::json summary = result.value("mold", nlohmann::json());
  const nlohmann::json claim = summary.is_object() ? summary.value("removability", nlohmann::json()) : nlohmann::json();
  if (!claim.is_object() || !claim.contains("removable") || !claim["removable"].is_boolean())
    return failed("removal", "result.json: no \"mold.removability.removable\" verdict");
  std::vector<TriMesh> pieces;
  const nlohmann::json& list = result["parts"];
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string file = list[i].value("mold", nlohmann::json::object()).value("solid", "");
    try {
      pieces.push_back(readTriangles((fs::path(dir) / file).string()));
    } catch (const std::exception& e) {
      return failed("removal", std::string("cannot read a mold piece: ") + e.what());
    }
  }
  if (pieces.size() != parts.size()) return failed("removal", "result.json: pieces and parts differ in number");
  // Each piece must still mold its part, as result.json's "complete" says.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const TriMesh& p : pieces)
    for (const Vec3& v : p.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::vector<int> incomplete;
  for (size_t i = 0; i < pieces.size(); ++i)
    if (cavityCoverage(parts[i], pieces[i], kCoverageTolerance * (hi - lo).norm()) < kMinCavityCoverage)
      incomplete.push_back(static_cast<int>(i));
  const bool complete = incomplete.empty();
  if (summary.value("complete", !complete) != complete)
    return failed("removal", "result.json says the mold is " + std::string(complete ? "incomplete" : "complete") +
                                 ", but on the files " +
                                 (complete ? "every piece molds its part" : "pieces " + joined(incomplete) +
                                                                              " mold less than 99% of their part"));
  RemovabilityOptions options;
  options.samplesPerPiece = claim.value("samples_per_piece", options.samplesPerPiece);
  if (options.samplesPerPiece < 1 || options.samplesPerPiece > 10000000)
    return failed("removal", "result.json: samples_per_piece out of range");
  const RemovabilityResult found = moldRemovability(pieces, parts, directions, options, progress);
  const bool claimed = claim["removable"].get<bool>();
  std::string detail = found.removable ? "pieces come off in the order " + joined(found.order)
                                       : "pieces " + joined(found.stuck) + " cannot come off";
  if (!found.removable && !found.explain().empty()) detail += " (" + found.explain().front() + ")";
  if (claimed != found.removable)
    return failed("removal", "result.json says " + std::string(claimed ? "removable" : "not removable") +
                                 ", but on the files: " + detail);
  if (!complete) detail += "; pieces " + joined(incomplete) + " mold less than 99% of their part";
  return {"removal", true, detail + (claimed && complete ? "" : "; as result.json says")};
}

}  // namespace parting
