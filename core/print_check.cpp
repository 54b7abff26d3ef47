#include "core/print_check.h"

#include "core/mesh_io.h"
#include "core/solid_check.h"

#include <cmath>
#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace parting {

namespace {

CheckItem failed(const std::string& name, int violations, const std::string& detail) {
  return {name, false, detail, std::max(violations, 1)};
}

std::string fmt(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

}  // namespace

std::optional<PrintSettings> readPrintSettings(const nlohmann::json& summary) {
  if (!summary.is_object()) return std::nullopt;
  const auto angle = summary.find("overhang_angle"), tolerance = summary.find("base_tolerance");
  if (angle == summary.end() || !angle->is_number() || tolerance == summary.end() || !tolerance->is_number())
    return std::nullopt;
  PrintSettings s;
  s.overhangAngle = angle->get<double>();
  s.baseTolerance = tolerance->get<double>();
  if (!(s.overhangAngle >= 0.0 && s.overhangAngle < 90.0 && s.baseTolerance >= 0.0)) return std::nullopt;
  return s;
}

CheckItem checkPrintSurface(const TriMesh& part, const Vec3& direction, const PrintSettings& settings,
                            int claimedOverhangFaces) {
  if (!(direction.norm() > 0.0)) return failed("C1", 1, "direction is zero");
  // The part alone, printed along its direction: its faces on its lowest
  // plane rest on the plate, every other face keeps Eq. 17 but those of small
  // parts merged into it, which result.json must count.
  const SupportReport s = printSupport(part, direction, settings);
  const std::string found = std::to_string(s.supportFaces) + " faces (area " + fmt(s.supportArea) +
                            ") overhang more than " + fmt(settings.overhangAngle) + " degrees along the part's direction";
  if (s.supportFaces != claimedOverhangFaces)
    return failed("C1", std::abs(s.supportFaces - claimedOverhangFaces),
                  found + " (Eq. 17), result.json says " + std::to_string(claimedOverhangFaces));
  if (s.supportFaces == 0)
    return {"C1", true, "Eq. 17: no face overhangs more than " + fmt(settings.overhangAngle) + " degrees"};
  return {"C1", true, found + ": merged small parts, as result.json states"};
}

std::vector<CheckItem> checkPrintPiece(const nlohmann::json& entry, const PrintSettings& settings,
                                       const std::string& dir) {
  const nlohmann::json print = entry.value("print", nlohmann::json());
  if (!print.is_object() || print.value("solid", "").empty())
    return {failed("solid", 1, "result.json: part has no \"print\" entry with a \"solid\" file"),
            failed("support", 1, "result.json: part has no \"print\" entry")};
  const std::string path = (fs::path(dir) / print.value("solid", "")).string();
  std::vector<CheckItem> items = {checkSolidFile(path)};
  TriMesh solid;
  try {
    solid = readTriangles(path);
  } catch (const std::exception& e) {
    items.push_back(failed("support", 1, e.what()));
    return items;
  }
  const SupportReport s = printSupport(solid, Vec3::UnitZ(), settings);
  const double claimedArea = print.value("support_area", -1.0);
  const int claimedIslands = print.value("islands", -1);
  const bool claimedFree = print.value("support_free", false);
  const double tolerance = 1e-6 * std::max(s.supportArea + s.baseArea, 1e-30);
  const std::string measured = "needs support under " + fmt(s.supportArea) + " of area (" +
                               std::to_string(s.supportFaces) + " faces) and " + std::to_string(s.islands) +
                               " islands, printed as placed (z up)";
  if (std::abs(claimedArea - s.supportArea) > tolerance || claimedIslands != s.islands ||
      claimedFree != s.supportFree())
    return items.push_back(failed("support", 1,
                                  path + " " + measured + "; result.json claims " + fmt(claimedArea) + " and " +
                                      std::to_string(claimedIslands) + " islands")),
           items;
  items.push_back({"support", true, s.supportFree() ? "support-free, as result.json states" : measured + ", as result.json states"});
  return items;
}

}  // namespace parting
