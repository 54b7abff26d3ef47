#include "core/mesh_io.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <type_traits>

#include "core/errors.h"
#include "core/mesh_readers.h"
#include "core/mesh_validate.h"

namespace fs = std::filesystem;

namespace parting {

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot open file (") + std::strerror(errno) + ")");
  std::string bytes;
  in.seekg(0, std::ios::end);
  bytes.resize(static_cast<size_t>(std::max<std::streamoff>(0, in.tellg())));
  in.seekg(0, std::ios::beg);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) throw InputError(path, "read error");
  return bytes;
}

// Fan triangulation in input order: polygon (v0, ..., vn-1) gives (v0, vi, vi+1).
void addPolygon(TriMesh& soup, const int* idx, size_t n) {
  for (size_t i = 1; i + 1 < n; ++i) soup.F.push_back({idx[0], idx[i], idx[i + 1]});
}

void warnShortPolygons(long n, std::vector<std::string>* warnings) {
  if (n > 0) warnings->push_back("ignored " + std::to_string(n) + " face record(s) with fewer than 3 vertices");
}

// Lexicographic order of the vertex positions (all finite).
std::vector<int> positionOrder(const std::vector<Vec3>& V) {
  std::vector<int> order(V.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const Vec3 &p = V[a], &q = V[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  });
  return order;
}

bool allFinite(const std::vector<Vec3>& V) {
  return std::all_of(V.begin(), V.end(), [](const Vec3& p) { return p.allFinite(); });
}

namespace {

enum class Format { Obj, Off, Ply, Stl, Gltf, Glb };

Format formatOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return Format::Obj;
  if (ext == ".off") return Format::Off;
  if (ext == ".ply") return Format::Ply;
  if (ext == ".stl") return Format::Stl;
  if (ext == ".gltf") return Format::Gltf;
  if (ext == ".glb") return Format::Glb;
  throw InputError(path, "unknown extension '" + ext + "' (expected .obj, .off, .ply, .stl, .gltf or .glb)");
}

// Existence first, so a missing file is reported as missing whatever its extension.
void checkReadable(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path, "file not found");
  if (fs::is_directory(status)) throw InputError(path, "is a directory, not a mesh file");
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw InputError(path, std::string("cannot open file (") + std::strerror(errno) + ")");
}

TriMesh readSoup(const std::string& path, std::vector<std::string>* warnings) {
  checkReadable(path);
  const Format format = formatOf(path);
  switch (format) {
    case Format::Obj:
      return readObjSoup(path, warnings);
    case Format::Off:
      return readOffSoup(path, warnings);
    case Format::Gltf:
      return readGltfSoup(path, false, warnings);
    case Format::Glb:
      return readGltfSoup(path, true, warnings);
    case Format::Ply:
    case Format::Stl:
      return readOpenMeshSoup(path, warnings);
  }
  throw InputError(path, "unsupported format");
}

// Writes to `path + ".tmp"` through `body`, then renames, so a reader never sees a half-written file.
template <class Body>
void writeAtomically(const std::string& path, Body body) {
  const std::string tmp = path + ".tmp";
  FILE* file = std::fopen(tmp.c_str(), "wb");
  if (!file) throw InputError(path, std::string("cannot write file (") + std::strerror(errno) + ")");
  bool ok = body(file);
  ok = std::fflush(file) == 0 && ok;
  const int savedErrno = errno;
  ok = std::fclose(file) == 0 && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw InputError(path, std::string("write failed (") + std::strerror(savedErrno) + ")");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, "cannot rename the temporary file into place (" + ec.message() + ")");
  }
}

// The OBJ record "key a b c\n" with full double precision ("%.17g") or as integers.
template <class T>
void appendRecord(std::string& out, const char* key, T a, T b, T c) {
  char buffer[96];
  char* p = buffer;
  *p++ = key[0];
  for (const T x : {a, b, c}) {
    *p++ = ' ';
    if constexpr (std::is_floating_point_v<T>)
      p = std::to_chars(p, buffer + sizeof buffer, x, std::chars_format::general, 17).ptr;
    else
      p = std::to_chars(p, buffer + sizeof buffer, x).ptr;
  }
  *p++ = '\n';
  out.append(buffer, p);
}

void appendFloat(std::string& out, float x) {
  char bytes[4];
  std::memcpy(bytes, &x, 4);
  out.append(bytes, 4);  // x86/ARM hosts are little-endian, as STL requires
}

}  // namespace

LoadedMesh loadMesh(const std::string& path, const LoadOptions& options) {
  std::vector<std::string> readerWarnings;
  const TriMesh soup = readSoup(path, &readerWarnings);
  LoadedMesh loaded = validateMesh(soup, path, options);
  loaded.warnings.insert(loaded.warnings.begin(), readerWarnings.begin(), readerWarnings.end());
  return loaded;
}

TriMesh readTriangles(const std::string& path) {
  std::vector<std::string> warnings;
  TriMesh soup = readSoup(path, &warnings);
  for (size_t f = 0; f < soup.F.size(); ++f)
    for (const int v : soup.F[f])
      if (v < 0 || v >= soup.numVertices())
        throw InputError(path, "input face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                                   " (0-based; the file has " + std::to_string(soup.numVertices()) + " vertices)");
  return soup;
}

void writeObj(const std::string& path, const TriMesh& mesh) {
  std::string text;
  text.reserve(mesh.V.size() * 60 + mesh.F.size() * 24);
  for (const Vec3& p : mesh.V) appendRecord(text, "v", p.x(), p.y(), p.z());
  for (const Face& t : mesh.F) appendRecord(text, "f", t[0] + 1, t[1] + 1, t[2] + 1);  // 1-based
  writeTextFile(path, text);
}

void writeStl(const std::string& path, const TriMesh& mesh) {
  static_assert(sizeof(float) == 4, "STL stores float32");
  std::string bytes(80, '\0');
  std::memcpy(bytes.data(), "binary STL written by parting", 29);
  const uint32_t count = static_cast<uint32_t>(mesh.F.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  bytes.reserve(84 + 50 * mesh.F.size());
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const Vec3 n = faceNormal(mesh, f);
    for (int k = 0; k < 3; ++k) appendFloat(bytes, static_cast<float>(n[k]));
    for (const int v : mesh.F[f])
      for (int k = 0; k < 3; ++k) appendFloat(bytes, static_cast<float>(mesh.V[v][k]));
    bytes.append(2, '\0');  // attribute byte count
  }
  writeAtomically(path, [&](FILE* file) { return std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size(); });
}

void writeTextFile(const std::string& path, const std::string& text) {
  writeAtomically(path, [&](FILE* file) { return std::fwrite(text.data(), 1, text.size(), file) == text.size(); });
}

TriMesh roundedToFloat(const TriMesh& m) {
  // Through memory on purpose: GCC 12 at -O3 with -frounding-math has been
  // seen to drop a vectorised double->float->double round trip.
  const auto toFloat = [](double x) {
    volatile float f = static_cast<float>(x);
    return f;
  };
  TriMesh out;
  std::map<std::array<float, 3>, int> index;
  std::vector<int> remap(m.V.size());
  for (size_t v = 0; v < m.V.size(); ++v) {
    const std::array<float, 3> key{toFloat(m.V[v].x()), toFloat(m.V[v].y()), toFloat(m.V[v].z())};
    const auto [it, added] = index.emplace(key, out.numVertices());
    if (added) out.V.emplace_back(double(key[0]), double(key[1]), double(key[2]));
    remap[v] = it->second;
  }
  for (const Face& t : m.F) {
    const Face r{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (r[0] != r[1] && r[1] != r[2] && r[2] != r[0]) out.F.push_back(r);
  }
  return out;
}

LoadedMesh loadedFromMemory(TriMesh mesh, std::string name) {
  LoadedMesh loaded;
  loaded.mesh = std::move(mesh);
  loaded.path = std::move(name);
  loaded.inputTriangles = loaded.mesh.numFaces();
  loaded.inputToFace.resize(loaded.inputTriangles);
  for (int i = 0; i < loaded.inputTriangles; ++i) loaded.inputToFace[i] = i;
  loaded.flipped.assign(loaded.inputTriangles, 0);
  loaded.components = 1;
  return loaded;
}

}  // namespace parting
