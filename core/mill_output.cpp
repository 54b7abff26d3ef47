#include "core/mill_output.h"

#include "core/errors.h"
#include "core/gcode.h"
#include "core/mesh_io.h"
#include "core/png16.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace parting {

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json partJson(int id, const MilledPart& m, const MillSettings& s) {
  const double fraction = m.reach.area > 0.0 ? m.reach.unreachableArea / m.reach.area : 0.0;
  return {{"solid", millFileName(id, "stl")},
          {"solid_obj", millFileName(id, "obj")},
          {"gcode", millFileName(id, "gcode")},
          {"heightmap", millFileName(id, "png")},
          {"heightmap_json", millFileName(id, "json")},
          {"frame", frameToJson(m.frame)},
          {"stock_min", vec(m.stockMin)},
          {"stock_max", vec(m.stockMax)},
          {"base_plane_z", 0.0},
          {"safe_z", m.safeZ},
          {"toolpath_points", m.toolpath.size()},
          {"heightmap_size", {m.heightMap.width, m.heightMap.height}},
          {"pixel_size", m.heightMap.pixelSize},
          {"solid_check", m.solidCheck.toJson()},
          {"area", m.reach.area},
          {"unreachable_area", m.reach.unreachableArea},
          {"unreachable_fraction", fraction},
          {"tolerance", s.tolerance}};
}

void writeGcodeFile(const fs::path& path, int id, const MilledPart& m, const MillSettings& s, const std::string& units) {
  GcodeHeader h;
  char title[96];
  std::snprintf(title, sizeof title, "parting mill finishing pass for part %02d (%s)", id, millFileName(id, "stl").c_str());
  h.title = title;
  h.units = units;
  h.toolRadius = s.toolRadius, h.stepover = s.stepover, h.feed = s.feed, h.plungeFeed = s.plungeFeed;
  h.safeZ = m.safeZ, h.stockMin = m.stockMin, h.stockMax = m.stockMax;
  writeTextFile(path.string(), writeGcode(m.toolpath, h));
}

}  // namespace

std::string millFileName(int id, const std::string& kind) {
  char buf[48];
  if (kind == "png" || kind == "json")
    std::snprintf(buf, sizeof buf, "heightmap_%02d.%s", id, kind.c_str());
  else
    std::snprintf(buf, sizeof buf, "mill_%02d.%s", id, kind.c_str());
  return buf;
}

std::vector<json> writeMillFiles(const std::string& dirName, const MillResult& mill, const std::string& units,
                                 json* summary) {
  const fs::path dir(dirName);
  const MillSettings& s = mill.settings;
  std::vector<json> parts;
  json depths = json::array();
  double area = 0.0, unreachable = 0.0;
  for (int id = 0; id < static_cast<int>(mill.parts.size()); ++id) {
    const MilledPart& m = mill.parts[id];
    writeStl((dir / millFileName(id, "stl")).string(), m.solid);
    writeObj((dir / millFileName(id, "obj")).string(), m.solid);
    writePng16((dir / millFileName(id, "png")).string(), m.heightMap.width, m.heightMap.height,
               encodeHeightMap(m.heightMap, m.zMin, m.zMax));
    const json sidecar = heightMapJson(m.heightMap, m.zMin, m.zMax, millFileName(id, "png"), frameToJson(m.frame), units);
    writeTextFile((dir / millFileName(id, "json")).string(), sidecar.dump(2) + "\n");
    writeGcodeFile(dir / millFileName(id, "gcode"), id, m, s, units);
    parts.push_back(partJson(id, m, s));
    depths.push_back({{"id", id}, {"face_depth", m.reach.faceDepth}});
    area += m.reach.area, unreachable += m.reach.unreachableArea;
  }
  const json reach = {{"format", "parting-unreachable"},
                      {"version", 1},
                      {"units", units},
                      {"meaning", "per face of part_NN.obj (file order): how far (model units, along the part's "
                                  "direction) the ball tangent to the face must be lifted because the surface "
                                  "elsewhere holds it up; 0 = the tool reaches the face"},
                      {"tool_radius", s.toolRadius},
                      {"tolerance", s.tolerance},
                      {"parts", depths}};
  writeTextFile((dir / "unreachable.json").string(), reach.dump() + "\n");
  *summary = {{"tool", "ball end"},
              {"tool_radius", s.toolRadius},
              {"stepover", s.stepover},
              {"feed", s.feed},
              {"plunge_feed", s.plungeFeed},
              {"base_thickness", s.baseThickness},
              {"pixel_size", s.pixelSize},
              {"tolerance", s.tolerance},
              {"units", units},
              {"frame", "per part: z = direction, base plane z = 0, stock from the origin to stock_max; "
                        "to_input maps mill-frame points to input coordinates (row-major 4x4)"},
              {"unreachable", "unreachable.json"},
              {"area", area},
              {"unreachable_area", unreachable},
              {"unreachable_fraction", area > 0.0 ? unreachable / area : 0.0}};
  return parts;
}

std::vector<std::vector<double>> readUnreachableDepths(const std::string& dir) {
  const std::string path = (fs::path(dir) / "unreachable.json").string();
  std::ifstream in(path);
  if (!in) return {};
  try {
    const json j = json::parse(in);
    if (j.value("format", "") != "parting-unreachable") throw InputError(path, "not a parting-unreachable file");
    std::vector<std::vector<double>> out;
    for (const json& p : j.at("parts")) {
      const int id = p.at("id").get<int>();
      if (id < 0 || id > 100000) throw InputError(path, "part id out of range");
      if (static_cast<int>(out.size()) <= id) out.resize(id + 1);
      out[id] = p.at("face_depth").get<std::vector<double>>();
    }
    return out;
  } catch (const json::exception& e) {
    throw InputError(path, std::string("malformed: ") + e.what());
  }
}

}  // namespace parting
