#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "core/mesh_readers.h"

namespace parting {
namespace {

// PLY, STL and binary OFF go through OpenMesh's readers into our own importer, which keeps
// positions and polygons exactly in file order (a PolyMesh would drop
// non-manifold faces and hide what it dropped).

using OpenMesh::IO::BaseImporter;
namespace OM = OpenMesh;

class SoupImporter final : public BaseImporter {
 public:
  SoupImporter(TriMesh& soup, size_t maxElements, const std::string& path)
      : soup_(soup), maxElements_(maxElements), path_(path) {}

  long polygons() const { return polygons_; }
  long shortPolygons() const { return shortPolygons_; }

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override { return push(Vec3(p[0], p[1], p[2])); }
  OM::VertexHandle add_vertex(const OM::Vec3d& p) override { return push(Vec3(p[0], p[1], p[2])); }
  OM::VertexHandle add_vertex() override { return push(Vec3::Zero()); }
  void set_point(OM::VertexHandle v, const OM::Vec3f& p) override {
    if (v.idx() >= 0 && v.idx() < soup_.numVertices()) soup_.V[v.idx()] = Vec3(p[0], p[1], p[2]);
  }
  OM::FaceHandle add_face(const VHandles& handles) override {
    if (++polygons_ > static_cast<long>(maxElements_)) tooMany("faces");
    indices_.clear();
    for (const OM::VertexHandle& h : handles) indices_.push_back(h.idx());
    if (indices_.size() < 3) ++shortPolygons_;
    addPolygon(soup_, indices_.data(), indices_.size());
    return OM::FaceHandle(static_cast<int>(polygons_ - 1));
  }
  size_t n_vertices() const override { return soup_.V.size(); }
  size_t n_faces() const override { return static_cast<size_t>(polygons_); }
  size_t n_edges() const override { return 0; }

  // Everything below carries attributes parting does not use.
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override { return OM::HalfedgeHandle(); }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec2f>&) override {}
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec3f>&) override {}
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  OM::VertexHandle push(const Vec3& p) {
    if (soup_.V.size() >= maxElements_) tooMany("vertices");
    soup_.V.push_back(p);
    return OM::VertexHandle(soup_.numVertices() - 1);
  }
  // A corrupt header can announce billions of elements; no file holds more
  // elements than bytes, so stop there instead of exhausting memory.
  [[noreturn]] void tooMany(const char* what) const {
    throw InputError(path_, std::string("more ") + what + " than the file can hold (corrupt header?)");
  }

  TriMesh& soup_;
  const size_t maxElements_;
  const std::string& path_;
  std::vector<int> indices_;  // reused for every polygon
  long polygons_ = 0;
  long shortPolygons_ = 0;
};

// Lexicographic order of the vertex positions (all finite).

// STL triangles whose corners coincide: OpenMesh's STL reader merges equal
// positions (which gives us the topology) and then skips such triangles
// without a trace, shifting later input face ids. They are found by rescanning
// the file and put back (as degenerate faces, which validation drops with a warning).
struct StlScan {
  long triangles = 0;
  std::vector<std::pair<long, std::array<Vec3, 3>>> degenerate;  // input triangle index, corners
};

void noteTriangle(StlScan& scan, const std::array<Vec3, 3>& t) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) scan.degenerate.push_back({scan.triangles, t});
  ++scan.triangles;
}

// Same binary test as OpenMesh: the size matches the triangle count in the header.
bool isBinaryStl(const std::string& bytes) {
  if (bytes.size() < 84) return false;
  uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  return bytes.size() == 84 + 50 * static_cast<uint64_t>(n);
}

// Lines containing "outer": where OpenMesh's ASCII STL reader starts a triangle.
bool startsAsciiStlTriangle(const std::string& line) {
  return line.find("outer") != std::string::npos || line.find("OUTER") != std::string::npos;
}

// The file's triangle count, read cheaply (header, or counting "outer" lines).
long stlTriangleCount(const std::string& bytes) {
  if (isBinaryStl(bytes)) return static_cast<long>((bytes.size() - 84) / 50);
  std::istringstream in(bytes);
  long n = 0;
  for (std::string line; std::getline(in, line);) n += startsAsciiStlTriangle(line) ? 1 : 0;
  return n;
}

StlScan scanStl(const std::string& bytes) {
  StlScan scan;
  std::array<Vec3, 3> t;
  if (isBinaryStl(bytes)) {
    for (size_t offset = 84; offset + 50 <= bytes.size(); offset += 50) {
      float xyz[9];
      std::memcpy(xyz, bytes.data() + offset + 12, sizeof xyz);
      for (int k = 0; k < 3; ++k) t[k] = Vec3(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
      noteTriangle(scan, t);
    }
    return scan;
  }
  // ASCII: like OpenMesh, a line containing "outer" starts a triangle of the next three lines.
  std::istringstream in(bytes);
  std::string line, keyword;
  while (std::getline(in, line)) {
    if (!startsAsciiStlTriangle(line)) continue;
    for (Vec3& p : t) {
      std::getline(in, line);
      std::istringstream fields(line);
      float x = 0, y = 0, z = 0;
      fields >> keyword >> x >> y >> z;
      p = Vec3(x, y, z);
    }
    noteTriangle(scan, t);
  }
  return scan;
}

int findOrAddVertex(TriMesh& soup, const std::vector<int>& order, const Vec3& p) {
  const auto less = [&](int a, const Vec3& q) {
    const Vec3& v = soup.V[a];
    return v.x() != q.x() ? v.x() < q.x() : v.y() != q.y() ? v.y() < q.y() : v.z() < q.z();
  };
  const auto it = std::lower_bound(order.begin(), order.end(), p, less);
  if (it != order.end() && soup.V[*it] == p) return *it;
  soup.V.push_back(p);
  return soup.numVertices() - 1;
}

void restoreSkippedStlTriangles(const std::string& path, TriMesh& soup, std::vector<std::string>* warnings) {
  const std::string bytes = readWholeFile(path);
  const long received = soup.numFaces();
  if (stlTriangleCount(bytes) == received) return;  // the common case: nothing was skipped
  const StlScan scan = scanStl(bytes);
  if (scan.triangles - static_cast<long>(scan.degenerate.size()) != received || !allFinite(soup.V)) {
    warnings->push_back("the STL reader returned " + std::to_string(received) + " of " +
                        std::to_string(scan.triangles) + " triangles; later input face ids may be shifted");
    return;
  }
  const std::vector<int> order = positionOrder(soup.V);
  std::vector<Face> faces;
  faces.reserve(static_cast<size_t>(scan.triangles));
  size_t next = 0, skipped = 0;
  for (long i = 0; i < scan.triangles; ++i) {
    if (skipped < scan.degenerate.size() && scan.degenerate[skipped].first == i) {
      const auto& corners = scan.degenerate[skipped++].second;
      faces.push_back({findOrAddVertex(soup, order, corners[0]), findOrAddVertex(soup, order, corners[1]),
                       findOrAddVertex(soup, order, corners[2])});
    } else {
      faces.push_back(soup.F[next++]);
    }
  }
  soup.F = std::move(faces);
}

/// OpenMesh's ASCII PLY reader goes on with a failed stream after a value it
/// cannot read ("nan", a word), and then hands over garbage (uninitialized
/// counts and indices): every value after the header is checked first.
void checkAsciiPlyValues(const std::string& path) {
  {  // the header alone says whether the file is ASCII; a binary file is not read twice
    std::ifstream in(path, std::ios::binary);
    std::string head(1 << 16, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(in.gcount()));
    const size_t headerEnd = head.find("end_header");
    if (head.compare(0, 3, "ply") != 0 || headerEnd == std::string::npos || head.find("format ascii") > headerEnd)
      return;  // binary, or a header OpenMesh will reject
  }
  const std::string bytes = readWholeFile(path);
  const size_t headerEnd = bytes.find("end_header");
  size_t i = bytes.find('\n', headerEnd);
  if (i == std::string::npos) return;
  long line = 2 + static_cast<long>(std::count(bytes.begin(), bytes.begin() + static_cast<long>(i), '\n'));
  for (++i; i < bytes.size();) {
    const char c = bytes[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      line += c == '\n';
      ++i;
      continue;
    }
    size_t end = i;
    while (end < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[end]))) ++end;
    const char* first = bytes.data() + i + (c == '+' ? 1 : 0);
    double value = 0;
    const auto [ptr, ec] = std::from_chars(first, bytes.data() + end, value);
    if (ec != std::errc() || ptr != bytes.data() + end || !std::isfinite(value))
      throw InputError(path, "line " + std::to_string(line) + ": '" + bytes.substr(i, std::min<size_t>(end - i, 32)) +
                                 "' is not a finite number");
    i = end;
  }
}

}  // namespace

TriMesh readOpenMeshSoup(const std::string& path, std::vector<std::string>* warnings) {
  std::string format = std::filesystem::path(path).extension().string();
  format.erase(0, format.empty() ? 0 : 1);
  std::transform(format.begin(), format.end(), format.begin(), [](unsigned char c) { return std::toupper(c); });
  if (format == "PLY") checkAsciiPlyValues(path);
  TriMesh soup;
  // A corrupt header can announce billions of elements; no file holds more elements than bytes.
  SoupImporter importer(soup, static_cast<size_t>(std::filesystem::file_size(path)) + 16, path);
  OpenMesh::IO::Options options;
  bool ok = false;
  try {
    ok = OpenMesh::IO::IOManager().read(path, importer, options);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, "cannot parse as " + format + ": " + e.what());
  }
  if (!ok) throw InputError(path, "cannot parse as " + format + " (corrupt or not a " + format + " file)");
  warnShortPolygons(importer.shortPolygons(), warnings);
  if (format == "STL") restoreSkippedStlTriangles(path, soup, warnings);
  return soup;
}

}  // namespace parting
