// writeOutputDirectory (core/pipeline.h): the files of `parting segment`.
#include "core/check.h"
#include "core/fabrication_frame.h"
#include "core/mill_output.h"
#include "core/mold_output.h"
#include "core/print_output.h"
#include "core/pipeline.h"
#include "core/scene_export.h"
#include "core/session.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace parting {

namespace {

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

std::string partName(int id, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "part_%02d.%s", id, ext);
  return buf;
}

/// Fabrication frame of a part (core/fabrication_frame.h) as result.json lists it.
json partFrame(const TriMesh& part, const Vec3& d) {
  const FabricationFrame f = fabricationFrame(part, d);
  return {{"x", vec(f.x)}, {"y", vec(f.y)}, {"z", vec(f.z)}, {"origin", vec(f.origin)}, {"extent", vec(f.extent)}};
}

// scene.glb: the parts exploded along their directions by a quarter of the
// input's diagonal; the mill solids or print pieces (placed from their frames)
// or the mold pieces (pulled apart along their directions by half the
// diagonal) as a second group beside them, one and a half bounding boxes along +x.
void writeScene(const fs::path& dir, const PreparedMesh& mesh, const PipelineResult& r, const std::string& units) {
  const DeformedResult& d = r.deformed;
  const auto box = boundingBox(mesh.loaded.mesh);
  const double explode = 0.25 * boundingBoxDiagonal(mesh.loaded.mesh);
  std::vector<SceneGroup> groups(1);
  groups[0].name = "parts";
  for (int id = 0; id < static_cast<int>(d.parts.size()); ++id) {
    SceneNode n;
    n.name = partName(id, "obj").substr(0, 7);
    n.mesh = extractPartMesh(d.deformed, d.deformedFacePart, id);
    n.offset = explode * d.parts[id].direction;
    n.colour = partColour(id);
    groups[0].nodes.push_back(std::move(n));
  }
  // Solids stored in their own frames, placed back into the input.
  const auto framedGroup = [&](const char* name, int count, const auto& pieceAt, const auto& fileName) {
    SceneGroup solids;
    solids.name = name;
    solids.translation = Vec3(1.5 * (box[1].x() - box[0].x()) + explode, 0.0, 0.0);
    for (int id = 0; id < count; ++id) {
      SceneNode n;
      n.name = fileName(id, "stl").substr(0, fileName(id, "stl").size() - 4);
      n.mesh = pieceAt(id).solid;
      n.transform = pieceAt(id).frame.toInputMatrix();
      n.offset = explode * d.parts[id].direction;
      n.colour = partColour(id);
      solids.nodes.push_back(std::move(n));
    }
    groups.push_back(std::move(solids));
  };
  if (r.mill)
    framedGroup("mill", static_cast<int>(r.mill->parts.size()), [&](int id) -> const MilledPart& { return r.mill->parts[id]; },
                millFileName);
  if (r.print)
    framedGroup("print", static_cast<int>(r.print->pieces.size()),
                [&](int id) -> const PrintPiece& { return r.print->pieces[id]; }, printFileName);
  if (r.mold) {
    const MoldResult* mold = &*r.mold;
    SceneGroup pieces;
    pieces.name = "mold";
    pieces.translation = Vec3(1.5 * (box[1].x() - box[0].x()) + 2.0 * explode, 0.0, 0.0);
    for (int id = 0; id < static_cast<int>(mold->pieces.size()); ++id) {
      SceneNode n;
      n.name = moldFileName(id, "stl").substr(0, 7);
      n.mesh = mold->pieces[id].solid;
      n.offset = 2.0 * explode * d.parts[id].direction;
      n.colour = partColour(id);
      pieces.nodes.push_back(std::move(n));
    }
    groups.push_back(std::move(pieces));
  }
  writeSceneGlb((dir / "scene.glb").string(), groups, units);
}

double seamLength(const PreparedMesh& mesh, const std::vector<int>& facePart) {
  double length = 0.0;
  for (int e = 0; e < mesh.topology.numEdges(); ++e) {
    const auto& ef = mesh.topology.edgeFaces[e];
    if (ef[1] < 0 || facePart[ef[0]] == facePart[ef[1]]) continue;
    const auto& ev = mesh.topology.edgeVertices[e];
    length += (mesh.loaded.mesh.V[ev[0]] - mesh.loaded.mesh.V[ev[1]]).norm();
  }
  return length;
}


json totalsJson(const PreparedMesh& mesh, const PipelineResult& r, double hausdorff) {
  const DeformedResult& d = r.deformed;
  const double diag = boundingBoxDiagonal(mesh.loaded.mesh);
  double meanDisp = 0.0, maxDisp = 0.0;
  for (const Vec3& v : d.vertexDisplacement) {
    meanDisp += v.norm();
    maxDisp = std::max(maxDisp, v.norm());
  }
  meanDisp /= std::max<size_t>(1, d.vertexDisplacement.size());
  return {{"parts", d.parts.size()},
          {"labels_used", labelsUsed(d)},
          {"candidate_sets", r.sets.size()},
          {"directions_sampled", r.directions.size()},
          {"seam_length", seamLength(mesh, d.facePart)},
          {"energy", r.segmentation.energy.finite()},
          {"energy_without_label_costs", r.segmentation.energy.seam},
          {"best_restart", r.segmentation.bestRestart},
          {"runner_up", r.runnerUp},
          {"arap_residual", d.arapResidual},
          {"faces_violating_c1_before_deformation", d.violatingBefore},
          {"faces_violating_c1_after_deformation", d.violatingAfterArap},
          {"faces_remeshed", d.remeshedFaces},
          {"repair_rounds", r.repairRounds},
          {"repaired_set_entries", r.repairedEntries},
          {"repair_moved_faces", r.repairMovedFaces},
          {"repair_note", r.repairNote},
          {"small_parts_absorbed", d.absorbedParts},
          {"small_part_faces_absorbed", d.absorbedFaces},
          {"removable_rounds", r.removableRounds},
          {"mean_displacement", diag > 0 ? meanDisp / diag : 0.0},
          {"max_displacement", diag > 0 ? maxDisp / diag : 0.0},
          {"hausdorff", hausdorff},
          {"deviation_units", "fractions of the input bounding-box diagonal"},
          {"failures", d.failures}};
}

void writeFiles(const fs::path& dir, const PreparedMesh& mesh, const PipelineResult& r) {
  const DeformedResult& d = r.deformed;
  const std::string units = unitName(r.options.units);
  // A result assembled without the process stage (the editor's export) gets it here.
  PipelineResult withProcess;
  const PipelineResult* full = &r;
  if ((r.options.process == Process::Mill && !r.mill) || (r.options.process == Process::Mold && !r.mold) ||
      (r.options.process == Process::Print && !r.print)) {
    withProcess = r;
    runProcessStage(mesh, withProcess);
    full = &withProcess;
  }
  json millSummary = nullptr;
  std::vector<json> millParts;
  if (full->mill) millParts = writeMillFiles(dir.string(), *full->mill, units, &millSummary);
  json moldSummary = nullptr;
  std::vector<json> moldParts;
  if (full->mold) moldParts = writeMoldFiles(dir.string(), *full->mold, units, &moldSummary);
  json printSummary = nullptr;
  std::vector<json> printParts;
  if (full->print) printParts = writePrintFiles(dir.string(), *full->print, units, &printSummary);
  writeScene(dir, mesh, *full, units);
  json parts = json::array();
  for (int id = 0; id < static_cast<int>(d.parts.size()); ++id) {
    const TriMesh part = extractPartMesh(d.deformed, d.deformedFacePart, id);
    writeObj((dir / partName(id, "obj")).string(), part);
    writeStl((dir / partName(id, "stl")).string(), part);
    double area = 0.0;
    for (int f = 0; f < part.numFaces(); ++f) area += faceArea(part, f);
    const json frame = partFrame(part, d.parts[id].direction);
    parts.push_back({{"id", id},
                     {"label", d.parts[id].label},
                     {"direction", vec(d.parts[id].direction)},
                     {"faces", part.numFaces()},
                     {"input_faces", d.parts[id].faces.size()},
                     {"area", area},
                     {"extent", frame["extent"]},
                     {"hausdorff", id < static_cast<int>(d.partDeviation.size()) ? d.partDeviation[id] : -1.0},
                     {"remeshing_failed", std::binary_search(d.failedParts.begin(), d.failedParts.end(), id)},
                     {"frame", frame},
                     {"file", partName(id, "obj")},
                     {"stl", partName(id, "stl")}});
    if (id < static_cast<int>(millParts.size())) parts.back()["mill"] = millParts[id];
    if (id < static_cast<int>(moldParts.size())) parts.back()["mold"] = moldParts[id];
    if (id < static_cast<int>(printParts.size())) parts.back()["print"] = printParts[id];
  }
  writeObj((dir / "deformed.obj").string(), d.deformed);

  std::ostringstream labels;
  for (int p : inputTriangleParts(mesh, d.facePart)) labels << p << '\n';
  writeTextFile((dir / "labels.txt").string(), labels.str());

  const double hausdorff = hausdorffDistance(d.deformed, mesh.loaded.mesh, CheckOptions{}.hausdorffSamples) /
                           std::max(1e-300, boundingBoxDiagonal(mesh.loaded.mesh));
  json timings = json::object();
  for (const auto& [name, seconds] : full->times.stages)  // stages that ran more than once (repair) add up
    timings[name] = (timings.contains(name) ? timings[name].get<double>() : 0.0) + seconds;
  const auto box = boundingBox(mesh.loaded.mesh);
  const json result = {
      {"format", "parting-result"},
      {"version", 1},
      {"input",
       {{"path", mesh.loaded.path},
        {"triangles", mesh.loaded.inputTriangles},
        {"faces_used", mesh.loaded.mesh.numFaces()},
        {"vertices", mesh.loaded.mesh.numVertices()},
        {"components", mesh.loaded.components},
        {"boundary_edges", mesh.loaded.boundaryEdges},
        {"bbox_min", vec(box[0])},
        {"bbox_max", vec(box[1])},
        {"warnings", mesh.loaded.warnings}}},
      {"parameters", optionsToJson(r.options)},
      {"process", processName(r.options.process)},
      {"length_unit", units},
      {"scene", "scene.glb"},
      {"mill", millSummary},
      {"mold", moldSummary},
      {"print", printSummary},
      {"parts", parts},
      {"totals", totalsJson(mesh, r, hausdorff)},
      {"timings", timings},
      {"units", std::string(r.options.units == LengthUnit::Millimetre ? "mm" : "input model units") +
                    " (length_unit); directions are unit vectors in the input frame"}};
  writeTextFile((dir / "result.json").string(), result.dump(2) + "\n");
}

}  // namespace

void checkOutputDirectoryReplaceable(const std::string& dirName) {
  std::error_code ec;
  const fs::path dir = fs::absolute(dirName, ec);
  if (ec || dirName.empty()) throw InputError(dirName, "not a usable output path");
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dirName, "exists and is not a directory; refusing to replace it");
  if (fs::is_empty(dir, ec)) return;
  // A whole directory is replaced: only ever one that an earlier run wrote,
  // so that `-o ~` or a typo cannot delete a user's files.
  std::ifstream in(dir / "result.json");
  nlohmann::json j;
  try {
    if (in) j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
  }
  if (!j.is_object() || j.value("format", "") != "parting-result")
    throw InputError(dirName, "exists and is not a parting output directory (no result.json); refusing to replace it");
}

void writeOutputDirectory(const std::string& dirName, const PreparedMesh& mesh, const PipelineResult& result,
                          bool writeInputCopy) {
  checkOutputDirectoryReplaceable(dirName);
  const fs::path dir = fs::absolute(dirName);
  const fs::path tmp = dir.string() + ".tmp-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) throw InputError(dirName, "cannot create output directory: " + ec.message());
  try {
    writeFiles(tmp, mesh, result);
    if (writeInputCopy) writeObj((tmp / "input.obj").string(), mesh.loaded.mesh);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // Swap in the complete directory; an older result is removed only now.
  const fs::path old = dir.string() + ".old-" + std::to_string(::getpid());
  if (fs::exists(dir)) fs::rename(dir, old);
  fs::rename(tmp, dir);
  fs::remove_all(old, ec);
}

}  // namespace parting
