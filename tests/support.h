// Shared helpers for the test suite: generated meshes with known answers and
// access to the real meshes in ../shared/meshes and Debian's libcgal-demo data.
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/pipeline.h"

#include <optional>
#include <string>

namespace parting::test {

/// Path of ../shared/meshes/<name> beside the source tree, if present.
std::optional<std::string> sharedMesh(const std::string& name);
/// Path of data/meshes/<name> from libcgal-demo's data.tar.gz, extracted on
/// first use into the build tree; nullopt if the package is not installed.
std::optional<std::string> cgalDemoMesh(const std::string& name);
/// A fresh empty directory under the build tree for one test's files.
std::string scratchDir(const std::string& testName);
/// Path of the built `parting` executable.
std::string partingExecutable();
/// Runs a shell command, returns its exit status; stdout+stderr go to *output if given.
int runCommand(const std::string& command, std::string* output = nullptr);

/// The emitted parts of a result as part_NN.obj has them (extractPartMesh).
std::vector<TriMesh> emittedParts(const DeformedResult& d);
/// GoogleTest expectations that every emitted part is a height field along its
/// direction ((C1), (C2), edge-connected; with `shell` (C3) on every seam) and
/// that no constraint failure is reported.
void expectHeightFields(const DeformedResult& d, bool shell = false);

/// UV sphere of radius r centred at the origin (outward normals, closed).
TriMesh makeSphere(int rings = 16, int segments = 32, double r = 1.0);
/// Upper hemisphere (z >= 0) of a UV sphere, open at the equator.
TriMesh makeHemisphere(int rings = 8, int segments = 32, double r = 1.0);
/// Fig. 2's overlapping ramp: a helicoidal strip, facing +z everywhere,
/// that turns `turns` times around the z axis (overlaps itself when > 1).
TriMesh makeSpiralRamp(double turns = 1.5, int steps = 96, int across = 4);
/// Axis-aligned box [0,sx]x[0,sy]x[0,sz], two triangles per side (closed).
TriMesh makeBox(double sx, double sy, double sz, int subdivisions = 1);
/// Responsiveness bounds (worker stop, UI frame time) are requirements of the
/// optimized build; under -fsanitize=address,undefined everything runs several
/// times slower, so they are scaled by this factor there.
#ifdef PARTING_SANITIZED
constexpr double kSanitizerSlowdown = 10.0;
#else
constexpr double kSanitizerSlowdown = 1.0;
#endif
/// The built-in default model (core/default_model.h), coarser for fast tests.
TriMesh makeDefaultModelForTests();
/// Compact patches for tests that need a plausible many-part labeling:
/// farthest-point seeds on face centroids grown by BFS over the face graph,
/// each patch's direction its area-weighted mean normal. Faces no seed reaches
/// (other components) join patch 0. Returns the patch per face.
std::vector<int> patchLabeling(const TriMesh& m, const MeshTopology& topo, int count, std::vector<Vec3>* dirs);
/// Writes `mesh` as OBJ to `path` (test fixtures).
void writeMeshFile(const std::string& path, const TriMesh& mesh);

}  // namespace parting::test
