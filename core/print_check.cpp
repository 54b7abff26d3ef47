#include "core/print_check.h"

#include "core/mesh_io.h"
#include "core/print_plate.h"
#include "core/solid_check.h"
#include "core/three_mf.h"

#include <tbb/parallel_for.h>

#include <array>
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
                                       const std::string& dir, TriMesh* solidOut) {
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
  if (solidOut) *solidOut = solid;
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

namespace {

/// Where a 3MF object differs from print_NN.stl; empty when they hold the
/// same triangles with bitwise the same corners (both store floats).
std::string compareCorners(const TriMesh& object, const TriMesh& stl) {
  if (object.numFaces() != stl.numFaces())
    return std::to_string(object.numFaces()) + " triangles, the STL has " + std::to_string(stl.numFaces());
  for (int f = 0; f < stl.numFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = object.V[object.F[f][k]];
      const Vec3& b = stl.V[stl.F[f][k]];
      if (a != b)
        return "triangle " + std::to_string(f) + " corner " + std::to_string(k) + " lies " + fmt((a - b).norm()) +
               " from the STL's";
    }
  return {};
}

}  // namespace

CheckItem checkPrintPlate(const nlohmann::json& result, const std::string& dir, const std::vector<TriMesh>& solids) {
  const nlohmann::json plate = result.value("print", nlohmann::json::object()).value("plate", nlohmann::json());
  if (!plate.is_object() || !plate.value("file", nlohmann::json()).is_string())
    return failed("plate", 1, "result.json: print has no \"plate\" with a \"file\"");
  const std::string path = (fs::path(dir) / plate.value("file", "")).string();
  ThreeMfModel model;
  try {
    model = readThreeMf(path);
  } catch (const std::exception& e) {
    return failed("plate", 1, e.what());
  }
  const nlohmann::json parts = result.value("parts", nlohmann::json::array());
  if (model.unit != kPlateUnit || plate.value("unit", "") != model.unit)
    return failed("plate", 1, path + ": unit \"" + model.unit + "\", result.json says \"" +
                                  plate.value("unit", "") + "\"");
  if (model.items.size() != parts.size() || solids.size() != parts.size())
    return failed("plate", 1, path + ": " + std::to_string(model.items.size()) + " build items for " +
                                  std::to_string(parts.size()) + " parts");
  const int n = static_cast<int>(parts.size());
  std::vector<std::string> problems(n);
  std::vector<std::array<Vec3, 2>> boxes(n);
  tbb::parallel_for(0, n, [&](int i) {
    const ThreeMfItem& item = model.items[i];
    std::string& problem = problems[i];
    if (item.name != plateObjectName(i)) {
      problem = "build item " + std::to_string(i) + " is named \"" + item.name + "\", not \"" + plateObjectName(i) + "\"";
      return;
    }
    TriMesh placed = item.mesh;
    for (Vec3& v : placed.V) v += item.offset;
    boxes[i] = boundingBox(placed);
    // The same triangles and floats as the STL, whose row "solid" checks it
    // as a solid: the slicer gets that solid.
    if (solids[i].F.empty()) {
      problem = "part " + std::to_string(i) + "'s print STL is unreadable (see its rows)";
      return;
    }
    const std::string differs = compareCorners(item.mesh, solids[i]);
    if (!differs.empty()) {
      const nlohmann::json print = parts[i].is_object() ? parts[i].value("print", nlohmann::json()) : nlohmann::json();
      problem = item.name + " differs from " + (print.is_object() ? print.value("solid", "its STL") : "its STL") +
                ": " + differs;
      return;
    }
    const double scale = std::max(1.0, (boxes[i][1] - boxes[i][0]).maxCoeff());
    if (std::abs(boxes[i][0].z()) > 1e-6 * scale)
      problem = item.name + " does not rest on the plate: its lowest point is at z = " + fmt(boxes[i][0].z());
  });
  for (int i = 0; i < n; ++i)
    if (!problems[i].empty()) return failed("plate", 1, path + ": " + problems[i]);
  // Footprints apart: few pieces, so all pairs.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const bool apart = boxes[i][1].x() < boxes[j][0].x() || boxes[j][1].x() < boxes[i][0].x() ||
                         boxes[i][1].y() < boxes[j][0].y() || boxes[j][1].y() < boxes[i][0].y();
      if (!apart)
        return failed("plate", 1, path + ": " + plateObjectName(i) + " and " + plateObjectName(j) +
                                      " overlap on the plate");
    }
  return {"plate", true, std::to_string(n) + " pieces on one plate, apart, each exactly its print_NN.stl"};
}

}  // namespace parting
