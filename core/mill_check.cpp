#include "core/mill_check.h"

#include "core/mesh_io.h"
#include "core/solid_check.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

namespace fs = std::filesystem;

namespace parting {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

CheckItem failedItem(const std::string& name, const std::string& detail) { return {name, false, detail, 1}; }

}  // namespace

double maxBallPenetration(const std::vector<GcodeMove>& moves, const TriMesh& surface, double radius, double spacing,
                          double* lowestTip) {
  std::vector<Triangle> triangles;
  for (const Face& t : surface.F) {
    const auto p = [&](int k) { return Kernel::Point_3(surface.V[t[k]].x(), surface.V[t[k]].y(), surface.V[t[k]].z()); };
    triangles.emplace_back(p(0), p(1), p(2));
  }
  Tree tree(triangles.begin(), triangles.end());
  tree.accelerate_distance_queries();
  std::vector<double> worst(moves.size(), -radius), lowest(moves.size(), INFINITY);
  tbb::parallel_for(size_t(0), moves.size(), [&](size_t i) {
    const GcodeMove& m = moves[i];
    const int n = std::max(1, static_cast<int>(std::ceil((m.to - m.from).norm() / spacing)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 tip = m.from + (m.to - m.from) * (static_cast<double>(k) / n);
      const Kernel::Point_3 c(tip.x(), tip.y(), tip.z() + radius);
      lowest[i] = std::min(lowest[i], tip.z());
      double depth = radius - std::sqrt(tree.squared_distance(c));
      // A centre under the surface is inside the material however far the
      // nearest face is: the vertical ray up from it meets the height field.
      if (tree.do_intersect(Kernel::Ray_3(c, Kernel::Vector_3(0, 0, 1)))) depth = std::max(depth, radius);
      worst[i] = std::max(worst[i], depth);
    }
  });
  if (lowestTip) *lowestTip = moves.empty() ? 0.0 : *std::min_element(lowest.begin(), lowest.end());
  return moves.empty() ? -radius : *std::max_element(worst.begin(), worst.end());
}

namespace {

// The mill frame of an entry: input -> frame is the inverse of to_input.
bool readFrame(const nlohmann::json& frame, Eigen::Matrix4d* toInput) {
  const auto& rows = frame.value("to_input", nlohmann::json());
  if (!rows.is_array() || rows.size() != 4) return false;
  for (int i = 0; i < 4; ++i) {
    if (!rows[i].is_array() || rows[i].size() != 4) return false;
    for (int j = 0; j < 4; ++j) {
      if (!rows[i][j].is_number()) return false;
      (*toInput)(i, j) = rows[i][j].get<double>();
    }
  }
  return toInput->allFinite() && std::abs(toInput->block<3, 3>(0, 0).determinant() - 1.0) < 1e-6;
}

CheckItem checkGcodeFile(const fs::path& path, const TriMesh& partInFrame, double radius, double tolerance) {
  std::ifstream in(path);
  if (!in) return failedItem("gcode", path.string() + ": missing or unreadable");
  std::stringstream text;
  text << in.rdbuf();
  try {
    const std::vector<GcodeMove> moves = parseGcodeMoves(text.str(), path.string());
    std::vector<GcodeMove> fromSafe;
    // The program starts wherever the machine is; its first move goes to the safe height.
    for (size_t i = 1; i < moves.size(); ++i) fromSafe.push_back(moves[i]);
    if (fromSafe.empty()) return failedItem("gcode", path.filename().string() + ": no moves");
    double lowest = 0.0;
    const double depth = maxBallPenetration(fromSafe, partInFrame, radius, radius * kGougeCheckSpacing, &lowest);
    const std::string detail = std::to_string(fromSafe.size()) + " moves; deepest ball intrusion " + fmt(depth) +
                               " (tolerance " + fmt(tolerance) + "), lowest tip " + fmt(lowest);
    if (depth > tolerance) return failedItem("gcode", path.filename().string() + ": gouges: " + detail);
    if (lowest < -tolerance) return failedItem("gcode", path.filename().string() + ": below the base plane: " + detail);
    return {"gcode", true, detail};
  } catch (const std::exception& e) {
    return failedItem("gcode", e.what());
  }
}

}  // namespace

std::vector<CheckItem> checkMillPart(const nlohmann::json& entry, const nlohmann::json& summary, const TriMesh& part,
                                     const std::string& dirName) {
  const fs::path dir(dirName);
  const nlohmann::json mill = entry.value("mill", nlohmann::json());
  if (!mill.is_object()) return {failedItem("solid", "result.json: part has no \"mill\" entry"),
                                 failedItem("gcode", "result.json: part has no \"mill\" entry")};
  std::vector<CheckItem> items;
  items.push_back(mill.value("solid_obj", "").empty() ? failedItem("solid", "result.json: no \"solid_obj\"")
                                                       : checkSolidFile((dir / mill.value("solid_obj", "")).string()));
  Eigen::Matrix4d toInput;
  const double radius = summary.value("tool_radius", 0.0), tol = summary.value("tolerance", 0.0);
  if (!readFrame(mill.value("frame", nlohmann::json::object()), &toInput) || !(radius > 0.0) || !(tol > 0.0)) {
    items.push_back(failedItem("gcode", "result.json: mill frame, tool_radius or tolerance missing or invalid"));
    return items;
  }
  const Eigen::Matrix4d toFrame = toInput.inverse();
  TriMesh inFrame = part;
  for (Vec3& p : inFrame.V) p = (toFrame * p.homogeneous()).head<3>();
  items.push_back(checkGcodeFile(dir / mill.value("gcode", ""), inFrame, radius, tol));
  return items;
}

}  // namespace parting
