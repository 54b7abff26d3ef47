// Candidate fabrication directions (Sec 4, 4.3): a near-uniform sampling of
// the Gauss sphere, refined adaptively around directions whose largest
// front-face component has a locally maximal area (Fig. 5).
#pragma once

#include "core/mesh.h"
#include "core/mesh_topology.h"
#include "core/progress.h"

#include <vector>

namespace parting {

struct DirectionOptions {
  int count = 600;             ///< Sec 4/8.1: uniform samples on the sphere (spherical Fibonacci)
  int refineMaxima = 8;        ///< Sec 4.3: local maxima of the score that get new samples (best first)
  int refineSamples = 6;       ///< new directions added on a ring around each refined maximum
  double refineRadius = 0.5;   ///< ring radius around a maximum, as a fraction of the mean spacing sqrt(4 pi / #dirs)
  int neighbors = 8;           ///< size of the direction neighbourhood (k nearest) that defines a local maximum
};

/// `count` unit vectors on a spherical Fibonacci lattice: deterministic, near
/// uniform (every spherical cap of area 4 pi / count holds about one sample).
/// Returns an empty vector for count <= 0.
std::vector<Vec3> sampleDirections(int count);

/// Sec 4.3 adaptive refinement. A direction is a local maximum when its score
/// is at least that of its `options.neighbors` nearest directions (ties go to
/// the lower index, so a plateau yields one maximum). Around each of the best
/// `options.refineMaxima` maxima (highest score first, ties by index),
/// `options.refineSamples` directions are placed on a ring of angular radius
/// refineRadius * sqrt(4 pi / #dirs). Returns `dirs` followed by the new
/// directions (all unit). Throws InputError if score.size() != dirs.size().
std::vector<Vec3> refineDirections(const std::vector<Vec3>& dirs, const std::vector<double>& score,
                                   const DirectionOptions& options = {});

/// The refinement score of Sec 4.3 (Fig. 5): per direction d, the area of the
/// largest edge-connected component of front faces (d.n >= 0 on the given
/// unit normals; near-tangent faces may differ from the exact test of
/// buildCandidateSets, which does not matter for a score). No gamma
/// relaxation: one cheap O(#F) pass per direction (one per antipodal pair),
/// parallel over directions. `areas` and `normals` are the mesh's per-face
/// values (unit-cube frame). The pipeline takes the same score, bit for bit
/// where no face is near-tangent, from building the sets
/// (CandidateSetBuilder::add); this stand-alone pass is for callers without
/// sets, and the reference the builder is tested against.
std::vector<double> largestFrontComponentArea(const TriMesh& mesh, const MeshTopology& topo,
                                              const std::vector<double>& areas, const std::vector<Vec3>& normals,
                                              const std::vector<Vec3>& dirs, const Progress& progress = {});

/// For each direction, the index of the one exactly opposite it (dirs[j] ==
/// -dirs[i] coordinate by coordinate), if any, else -1; each direction is in
/// at most one pair, non-finite ones in none. Front faces of -d are the back
/// faces of d, so per-direction passes can share their work.
std::vector<int> oppositeDirections(const std::vector<Vec3>& dirs);

/// The work items of a per-direction pass that does each pair of
/// `opposite` (oppositeDirections) at once: every unpaired direction and the
/// first of each pair, ascending.
std::vector<int> firstOfEachPair(const std::vector<int>& opposite);

/// Antipodally symmetric near-uniform directions: a spherical Fibonacci lattice
/// on the upper hemisphere, its mirror image -d, and the six axis directions
/// (count + 6 in all, count rounded up to even). Mold pieces are pulled in
/// opposite directions in the commonest case (a two-piece mold splits along the
/// silhouette of d and -d), and scanned or modelled meshes are often aligned
/// with an axis; an unsymmetric sampling has neither exactly.
std::vector<Vec3> sampleSymmetricDirections(int count);

}  // namespace parting
