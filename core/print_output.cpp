#include "core/print_output.h"

#include "core/mesh_io.h"
#include "core/print_plate.h"

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;
using nlohmann::json;

namespace parting {

namespace {

json pieceJson(int id, const PrintPiece& p) {
  json j = {{"solid", printFileName(id, "stl")},
            {"solid_obj", printFileName(id, "obj")},
            {"frame", frameToJson(p.frame)},
            {"method", p.method},
            {"stands_on", p.standsOn},
            {"overhang_faces", p.overhangFaces},
            {"caps", p.caps},
            {"ears_removed", p.earsRemoved},
            {"cap_area", p.capArea},
            {"cap_flatness", p.capFlatness},
            {"support_area", p.support.supportArea},
            {"support_faces", p.support.supportFaces},
            {"islands", p.support.islands},
            {"base_area", p.support.baseArea},
            {"support_free", p.support.supportFree()},
            {"solid_check", p.solidCheck.toJson()}};
  if (!p.problem.empty()) j["problem"] = p.problem;
  return j;
}

}  // namespace

std::string printFileName(int id, const std::string& kind) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "print_%02d.%s", id, kind.c_str());
  return buf;
}

std::vector<json> writePrintFiles(const std::string& dirName, const PrintResult& print, const std::string& units,
                                  json* summary) {
  const fs::path dir(dirName);
  std::vector<json> parts;
  for (int id = 0; id < static_cast<int>(print.pieces.size()); ++id) {
    const PrintPiece& p = print.pieces[id];
    writeStl((dir / printFileName(id, "stl")).string(), p.solid);
    writeObj((dir / printFileName(id, "obj")).string(), p.solid);
    parts.push_back(pieceJson(id, p));
  }
  const PlateLayout layout = printPlate(print);
  writePlate((dir / kPlateFile).string(), printSolids(print), layout, units);
  *summary = {{"overhang_angle", print.settings.overhangAngle},
              {"base_tolerance", print.settings.baseTolerance},
              {"units", units},
              {"coordinates", "print_NN.stl/.obj are each in their print frame: z up, resting on z = 0; "
                              "frame.to_input places a piece back in the input"},
              {"support_area", print.supportArea()},
              {"support_free", print.supportFree()},
              {"solids_ok", print.allSolid()},
              {"plate", plateJson(kPlateFile, layout, units)}};
  return parts;
}

}  // namespace parting
