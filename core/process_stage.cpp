// runProcessStage (core/pipeline.h): the outputs of the chosen process, made
// from the final parts (the remeshed height fields of deformAndRemesh).
#include "core/pipeline.h"

#include <chrono>

namespace parting {

void runProcessStage(const PreparedMesh& mesh, PipelineResult& r, const Progress& progress) {
  if (r.options.process == Process::Surface) return;
  const auto start = std::chrono::steady_clock::now();
  const DeformedResult& d = r.deformed;
  std::vector<TriMesh> parts;
  std::vector<Vec3> directions;
  for (int id = 0; id < static_cast<int>(d.parts.size()); ++id) {
    parts.push_back(extractPartMesh(d.deformed, d.deformedFacePart, id));
    directions.push_back(d.parts[id].direction);
  }
  const auto box = boundingBox(mesh.loaded.mesh);
  const double longestSide = (box[1] - box[0]).maxCoeff();
  const char* stage = processName(r.options.process);
  switch (r.options.process) {
    case Process::Mill:
      r.mill = millParts(parts, directions, resolveMillOptions(r.options.mill, longestSide), progress);
      break;
    case Process::Mold:
      r.mold = moldParts(parts, directions, resolveMoldOptions(r.options.mold, longestSide), progress);
      break;
    case Process::Print:
      r.print = printParts(parts, directions, resolvePrintOptions(r.options.print, longestSide), d.deformed, progress);
      break;
    case Process::Surface:
      break;
  }
  r.times.add(stage, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace parting
