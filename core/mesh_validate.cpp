#include "core/mesh_validate.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>

#include "core/errors.h"

namespace parting {

std::string formatPoint(const Vec3& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.6g, %.6g, %.6g)", p.x(), p.y(), p.z());
  return buffer;
}

namespace {

// A count with its noun: "1 face", "3 faces"; `plural` defaults to noun + "s".
std::string count(long n, const std::string& noun, const std::string& plural = "") {
  return std::to_string(n) + " " + (n == 1 ? noun : plural.empty() ? noun + "s" : plural);
}

void checkNotEmpty(const TriMesh& soup, const std::string& path) {
  if (soup.F.empty()) throw InputError(path, "no faces (empty mesh, or not a mesh file of this format)");
}

void checkFinite(const TriMesh& soup, const std::string& path) {
  long bad = 0;
  int first = -1;
  for (int v = 0; v < soup.numVertices(); ++v)
    if (!soup.V[v].allFinite()) {
      if (bad++ == 0) first = v;
    }
  if (bad > 0)
    throw InputError(path, count(bad, "vertex", "vertices") + (bad == 1 ? " has" : " have") +
                               " NaN or infinite coordinates, first vertex " + std::to_string(first) + " " +
                               formatPoint(soup.V[first]));
}

void checkIndices(const TriMesh& soup, const std::string& path) {
  const int n = soup.numVertices();
  long bad = 0;
  int firstFace = -1, firstIndex = 0;
  for (int f = 0; f < soup.numFaces(); ++f)
    for (const int v : soup.F[f])
      if (v < 0 || v >= n) {
        if (bad++ == 0) firstFace = f, firstIndex = v;
        break;
      }
  if (bad > 0)
    throw InputError(path, count(bad, "face") + " with out-of-range vertex indices, first input face " +
                               std::to_string(firstFace) + " refers to vertex " + std::to_string(firstIndex) +
                               " (0-based; the file has " + count(n, "vertex", "vertices") + ")");
}

bool hasRepeatedIndex(const Face& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

bool hasZeroArea(const TriMesh& soup, const Face& t) {
  const Vec3 n = (soup.V[t[1]] - soup.V[t[0]]).cross(soup.V[t[2]] - soup.V[t[0]]);
  return n.x() == 0.0 && n.y() == 0.0 && n.z() == 0.0;
}

// Fills inputToFace (kept faces numbered in input order) and returns the kept input faces.
std::vector<int> selectFaces(const TriMesh& soup, const std::string& path, const LoadOptions& options,
                             LoadedMesh* out) {
  long repeated = 0, zeroArea = 0;
  int firstRepeated = -1, firstZero = -1;
  std::vector<int> kept;
  kept.reserve(soup.F.size());
  out->inputToFace.assign(soup.F.size(), -1);
  for (int f = 0; f < soup.numFaces(); ++f) {
    const Face& t = soup.F[f];
    if (hasRepeatedIndex(t)) {
      if (repeated++ == 0) firstRepeated = f;
      if (options.dropDegenerate) continue;
      throw InputError(path, "input face " + std::to_string(f) + " repeats a vertex index (degenerate)");
    }
    if (hasZeroArea(soup, t)) {
      if (zeroArea++ == 0) firstZero = f;
      if (options.dropDegenerate) continue;
    }
    out->inputToFace[f] = static_cast<int>(kept.size());
    kept.push_back(f);
  }
  if (options.dropDegenerate && repeated > 0)
    out->warnings.push_back("dropped " + count(repeated, "face") + " with repeated vertex indices, first input face " +
                            std::to_string(firstRepeated));
  if (options.dropDegenerate && zeroArea > 0)
    out->warnings.push_back("dropped " + count(zeroArea, "face") + " with zero area, first input face " +
                            std::to_string(firstZero) + " at " + formatPoint(soup.V[soup.F[firstZero][0]]));
  if (kept.empty()) throw InputError(path, "no faces left after dropping degenerate faces");
  return kept;
}

// Copies the kept faces and the vertices they use (in file order) into out->mesh;
// vertexToInput maps the new vertex ids back to the file's, for messages.
void compactVertices(const TriMesh& soup, const std::vector<int>& kept, LoadedMesh* out,
                     std::vector<int>* vertexToInput) {
  std::vector<int> remap(soup.V.size(), -1);
  for (const int f : kept)
    for (const int v : soup.F[f]) remap[v] = 0;
  TriMesh& mesh = out->mesh;
  mesh.V.clear();
  vertexToInput->clear();
  for (int v = 0; v < soup.numVertices(); ++v)
    if (remap[v] == 0) {
      remap[v] = mesh.numVertices();
      mesh.V.push_back(soup.V[v]);
      vertexToInput->push_back(v);
    }
  mesh.F.resize(kept.size());
  for (size_t i = 0; i < kept.size(); ++i)
    for (int k = 0; k < 3; ++k) mesh.F[i][k] = remap[soup.F[kept[i]][k]];
  const long unused = soup.numVertices() - mesh.numVertices();
  if (unused > 0) out->warnings.push_back("removed " + count(unused, "unused vertex", "unused vertices"));
}

// Corner c = 3f + k stands for face f's edge k (from F[f][k] to F[f][(k+1)%3]) and for
// the corner of f at F[f][k].
int cornerVertex(const TriMesh& mesh, int c) { return mesh.F[c / 3][c % 3]; }
int cornerNextVertex(const TriMesh& mesh, int c) { return mesh.F[c / 3][(c % 3 + 1) % 3]; }

struct EdgeTable {
  std::vector<int> across;  // per corner: the corner of the other face on the same edge, or -1 on the boundary
  int boundaryEdges = 0;
};

std::string edgeText(const TriMesh& mesh, const std::vector<int>& vertexToInput, int a, int b) {
  return "between vertices " + std::to_string(vertexToInput[a]) + " and " + std::to_string(vertexToInput[b]) + " at " +
         formatPoint(0.5 * (mesh.V[a] + mesh.V[b]));
}

// A face edge in its bucket: the larger vertex of the edge and the corner.
struct EdgeEntry {
  int high;
  int corner;
  bool operator<(const EdgeEntry& o) const { return high != o.high ? high < o.high : corner < o.corner; }
};

// Records one edge's group of face edges: two faces are paired, one is a
// boundary edge, more are non-manifold (the first in face order is reported).
void recordEdge(const EdgeEntry* group, int n, EdgeTable& table, long& nonManifold, int& firstCorner) {
  if (n == 1) ++table.boundaryEdges;
  if (n == 2) table.across[group[0].corner] = group[1].corner, table.across[group[1].corner] = group[0].corner;
  if (n > 2) ++nonManifold, firstCorner = std::min(firstCorner, group[0].corner);
}

// Buckets hold a handful of entries: insertion sort beats std::sort there.
void sortBucket(EdgeEntry* begin, EdgeEntry* end) {
  if (end - begin > 16) return std::sort(begin, end);
  for (EdgeEntry* i = begin + 1; i < end; ++i)
    for (EdgeEntry* j = i; j > begin && *j < *(j - 1); --j) std::swap(*j, *(j - 1));
}

// Pairs the two faces of every edge: face edges are bucketed by their smaller
// vertex (a counting sort, linear), then sorted by (larger vertex, corner)
// within each small bucket, a total order, so the pairing depends only on the
// input. Throws for edges with more than two faces.
EdgeTable buildEdgeTable(const TriMesh& mesh, const std::string& path, const std::vector<int>& vertexToInput) {
  const int corners = 3 * mesh.numFaces();
  std::vector<int> start(mesh.V.size() + 1, 0);
  for (const Face& t : mesh.F)
    for (int k = 0; k < 3; ++k) ++start[std::min(t[k], t[(k + 1) % 3]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<int> fill(start.begin(), start.end() - 1);
  std::vector<EdgeEntry> bucket(corners);
  for (int f = 0; f < mesh.numFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F[f][k], b = mesh.F[f][(k + 1) % 3];
      bucket[fill[std::min(a, b)]++] = {std::max(a, b), 3 * f + k};
    }
  EdgeTable table;
  table.across.assign(corners, -1);
  long nonManifold = 0;
  int firstCorner = corners;
  for (size_t v = 0; v + 1 < start.size(); ++v) {
    EdgeEntry* const begin = bucket.data() + start[v];
    EdgeEntry* const end = bucket.data() + start[v + 1];
    sortBucket(begin, end);
    for (EdgeEntry* i = begin; i < end;) {
      EdgeEntry* j = i + 1;
      while (j < end && j->high == i->high) ++j;
      recordEdge(i, static_cast<int>(j - i), table, nonManifold, firstCorner);
      i = j;
    }
  }
  if (nonManifold > 0)
    throw InputError(
        path, count(nonManifold, "non-manifold edge") + " (shared by more than two faces), first " +
                  edgeText(mesh, vertexToInput, cornerVertex(mesh, firstCorner), cornerNextVertex(mesh, firstCorner)));
  return table;
}

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = findRoot(parent, a), b = findRoot(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

// The corner of face f at vertex v.
int cornerAt(const TriMesh& mesh, int f, int v) {
  const Face& t = mesh.F[f];
  return 3 * f + (t[0] == v ? 0 : t[1] == v ? 1 : 2);
}

// A vertex is manifold when its faces form one fan, i.e. its corners are
// connected through the edges at the vertex. Union-find over corners.
void checkManifoldVertices(const TriMesh& mesh, const EdgeTable& table, const std::string& path,
                           const std::vector<int>& vertexToInput) {
  const int corners = 3 * mesh.numFaces();
  std::vector<int> parent(corners);
  std::iota(parent.begin(), parent.end(), 0);
  for (int c = 0; c < corners; ++c) {
    const int d = table.across[c];
    if (d < c) continue;  // boundary, or the pair was handled from d
    const int a = cornerVertex(mesh, c), b = cornerNextVertex(mesh, c), g = d / 3;
    unite(parent, c, cornerAt(mesh, g, a));
    unite(parent, 3 * (c / 3) + (c % 3 + 1) % 3, cornerAt(mesh, g, b));
  }
  std::vector<int> fans(mesh.V.size(), 0);
  for (int c = 0; c < corners; ++c)
    if (findRoot(parent, c) == c) ++fans[cornerVertex(mesh, c)];
  long bad = 0;
  int first = -1;
  for (int v = 0; v < mesh.numVertices(); ++v)
    if (fans[v] > 1 && bad++ == 0) first = v;
  if (bad > 0)
    throw InputError(path, count(bad, "non-manifold vertex", "non-manifold vertices") +
                               " (its faces form separate fans), first vertex " + std::to_string(vertexToInput[first]) +
                               " at " + formatPoint(mesh.V[first]) + " with " + std::to_string(fans[first]) + " fans");
}

// Per face: its edge-connected component and whether it must be reversed to
// agree with the component's first face.
struct Orientation {
  std::vector<int> component;
  std::vector<char> flip;
  int components = 0;
};

// Two faces agree in orientation when they traverse their shared edge in opposite directions.
bool sameDirection(const TriMesh& mesh, int c, int d) { return cornerVertex(mesh, c) == cornerVertex(mesh, d); }

// Breadth-first search over the face graph G_F (Sec 5.1) propagating the
// orientation of each component's first face; a contradiction means the
// component is not orientable (a Moebius strip).
Orientation orientFaces(const TriMesh& mesh, const EdgeTable& table, const std::string& path,
                        const std::vector<int>& vertexToInput) {
  const int nf = mesh.numFaces();
  Orientation o;
  o.component.assign(nf, -1);
  o.flip.assign(nf, 0);
  std::vector<int> queue(nf);  // shared by all components: each face enters once
  int tail = 0, conflictCorner = -1;
  long bad = 0;
  for (int seed = 0; seed < nf; ++seed) {
    if (o.component[seed] >= 0) continue;
    const int id = o.components++;
    bool conflict = false;
    o.component[seed] = id;
    int head = tail;
    queue[tail++] = seed;
    while (head < tail) {
      const int f = queue[head++];
      for (int c = 3 * f; c < 3 * f + 3; ++c) {
        const int d = table.across[c], g = d / 3;
        if (d < 0) continue;
        const char want = static_cast<char>(o.flip[f] ^ (sameDirection(mesh, c, d) ? 1 : 0));
        if (o.component[g] < 0) {
          o.component[g] = id, o.flip[g] = want, queue[tail++] = g;
        } else if (o.flip[g] != want && !conflict) {
          conflict = true, ++bad;
          if (conflictCorner < 0) conflictCorner = c;
        }
      }
    }
  }
  if (bad > 0)
    throw InputError(path, "non-orientable surface: " + count(bad, "component") +
                               " cannot be oriented consistently (like a Moebius strip), first conflict at the edge " +
                               edgeText(mesh, vertexToInput, cornerVertex(mesh, conflictCorner),
                                        cornerNextVertex(mesh, conflictCorner)));
  return o;
}

// Within each component reverse the smaller of the two orientation classes, so
// that a single flipped face is the one that gets fixed. Returns the faces to flip.
long minimizeFlips(Orientation* o) {
  std::vector<int> size(o->components, 0), flipped(o->components, 0);
  for (size_t f = 0; f < o->flip.size(); ++f) ++size[o->component[f]], flipped[o->component[f]] += o->flip[f];
  long total = 0;
  for (size_t f = 0; f < o->flip.size(); ++f) {
    const int id = o->component[f];
    if (2 * flipped[id] > size[id]) o->flip[f] ^= 1;
    total += o->flip[f];
  }
  return total;
}

// Signed volume of each component as currently oriented, or NaN for open ones
// (an open surface encloses no volume). Centered at the bounding box for accuracy.
std::vector<double> componentVolumes(const TriMesh& mesh, const EdgeTable& table, const Orientation& o) {
  std::vector<double> volume(o.components, 0.0);
  const auto box = boundingBox(mesh);
  const Vec3 center = 0.5 * (box[0] + box[1]);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Face& t = mesh.F[f];
    const double six = (mesh.V[t[0]] - center).dot((mesh.V[t[1]] - center).cross(mesh.V[t[2]] - center));
    volume[o.component[f]] += (o.flip[f] ? -six : six) / 6.0;
  }
  for (int c = 0; c < 3 * mesh.numFaces(); ++c)
    if (table.across[c] < 0) volume[o.component[c / 3]] = std::nan("");
  return volume;
}

// Decides the final flips: consistent orientation first, then every closed
// component with negative volume reversed whole so its normals point outward.
void chooseFlips(const TriMesh& mesh, const EdgeTable& table, const LoadOptions& options, Orientation* o,
                 std::vector<std::string>* warnings) {
  const long inconsistent = minimizeFlips(o);
  const std::vector<double> volume = componentVolumes(mesh, table, *o);
  std::vector<int> size(o->components, 0);
  for (const int id : o->component) ++size[id];
  const std::string fix = options.fixOrientation ? "" : " (left as is: fixOrientation is off)";
  if (inconsistent > 0)
    warnings->push_back((options.fixOrientation ? "reoriented " : "found ") + count(inconsistent, "face") +
                        " whose orientation disagreed with their neighbours" + fix);
  std::vector<char> inward(o->components, 0);
  for (int id = 0; id < o->components; ++id) {
    if (!(volume[id] < 0.0)) continue;
    inward[id] = 1;
    const std::string which = o->components == 1 ? "the mesh" : "closed component " + std::to_string(id);
    warnings->push_back(which + " (" + count(size[id], "face") + ") was oriented inward (negative signed volume)" +
                        (options.fixOrientation ? "; flipped it whole to face outward" : fix));
  }
  for (size_t f = 0; f < o->flip.size(); ++f) {
    if (!options.fixOrientation)
      o->flip[f] = 0;
    else if (inward[o->component[f]])
      o->flip[f] ^= 1;
  }
}

void applyFlips(const Orientation& o, LoadedMesh* out) {
  out->flipped.assign(out->mesh.F.size(), 0);
  for (int f = 0; f < out->mesh.numFaces(); ++f)
    if (o.flip[f]) std::swap(out->mesh.F[f][1], out->mesh.F[f][2]), out->flipped[f] = 1;
}

}  // namespace

LoadedMesh validateMesh(const TriMesh& soup, const std::string& path, const LoadOptions& options) {
  LoadedMesh out;
  out.path = path;
  out.inputTriangles = soup.numFaces();
  checkNotEmpty(soup, path);
  checkFinite(soup, path);
  checkIndices(soup, path);
  std::vector<int> vertexToInput;
  compactVertices(soup, selectFaces(soup, path, options, &out), &out, &vertexToInput);
  const EdgeTable table = buildEdgeTable(out.mesh, path, vertexToInput);
  checkManifoldVertices(out.mesh, table, path, vertexToInput);
  Orientation orientation = orientFaces(out.mesh, table, path, vertexToInput);
  chooseFlips(out.mesh, table, options, &orientation, &out.warnings);
  applyFlips(orientation, &out);
  out.components = orientation.components;
  out.boundaryEdges = table.boundaryEdges;
  if (out.components > 1)
    out.warnings.push_back(count(out.components, "edge-connected component") +
                           " (each is processed on its own; parts never span two)");
  return out;
}

}  // namespace parting
