#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>

#include "core/errors.h"
#include "core/mesh_readers.h"

namespace parting {
namespace {

// OBJ. OpenMesh's OBJ reader rounds coordinates to float and silently skips
// faces with repeated indices, which would shift every later input face id;
// OBJ is simple enough to parse here, in doubles, so that writeObj's "%.17g"
// round-trips exactly and every face record stays in file order.

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
const char* skipBlanks(const char* p, const char* end) {
  while (p < end && isBlank(*p)) ++p;
  return p;
}
const char* skipToken(const char* p, const char* end) {
  while (p < end && !isBlank(*p)) ++p;
  return p;
}

template <class T>
bool parseNumber(const char*& p, const char* end, T& value) {
  p = skipBlanks(p, end);
  if (p < end && *p == '+') ++p;  // from_chars does not accept a leading '+'
  const auto [next, ec] = std::from_chars(p, end, value);
  if (ec != std::errc()) return false;
  p = next;
  return true;
}

struct ObjState {
  TriMesh soup;
  std::vector<int> polygon;  // reused for every face record
  long shortFaces = 0;
};

void parseObjFace(const char* p, const char* end, long line, const std::string& path, ObjState& s) {
  s.polygon.clear();
  const long nv = static_cast<long>(s.soup.V.size());
  for (p = skipBlanks(p, end); p < end; p = skipBlanks(p, end)) {
    long index = 0;
    if (!parseNumber(p, end, index))
      throw InputError(path, "line " + std::to_string(line) + ": cannot parse face vertex '" +
                                 std::string(p, skipToken(p, end)) + "'");
    p = skipToken(p, end);  // "/vt/vn" suffixes
    // 1-based, negative = relative to the vertices so far; 0 is invalid (kept out of range).
    const long zeroBased = index > 0 ? index - 1 : index < 0 ? nv + index : -1;
    s.polygon.push_back(static_cast<int>(std::clamp<long>(zeroBased, -1, INT32_MAX)));
  }
  if (s.polygon.size() < 3) ++s.shortFaces;
  addPolygon(s.soup, s.polygon.data(), s.polygon.size());
}

void parseObjLine(const char* p, const char* end, long line, const std::string& path, ObjState& s) {
  p = skipBlanks(p, end);
  const char* keyEnd = skipToken(p, end);
  const size_t keyLength = static_cast<size_t>(keyEnd - p);
  if (keyLength == 1 && *p == 'v') {
    Vec3 v;
    if (!parseNumber(keyEnd, end, v.x()) || !parseNumber(keyEnd, end, v.y()) || !parseNumber(keyEnd, end, v.z()))
      throw InputError(path, "line " + std::to_string(line) + ": cannot parse vertex coordinates");
    s.soup.V.push_back(v);
  } else if (keyLength == 1 && *p == 'f') {
    parseObjFace(keyEnd, end, line, path, s);
  }
  // Other records (vt, vn, g, o, s, usemtl, l, ...) carry nothing parting uses.
}

}  // namespace

TriMesh readObjSoup(const std::string& path, std::vector<std::string>* warnings) {
  const std::string text = readWholeFile(path);
  if (text.find('\0') != std::string::npos) throw InputError(path, "binary data in a text OBJ file (not an OBJ file?)");
  ObjState s;
  const char* p = text.data();
  const char* const end = p + text.size();
  for (long line = 1; p < end; ++line) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    if (!eol) eol = end;
    parseObjLine(p, eol, line, path, s);
    p = eol + 1;
  }
  warnShortPolygons(s.shortFaces, warnings);
  return std::move(s.soup);
}

namespace {

// ASCII OFF, parsed here for the same reasons as OBJ (OpenMesh reads floats)
// and because OpenMesh's OFF reader trusts the header: a corrupt vertex count
// makes it push billions of indices. Binary OFF still goes to OpenMesh.

// Iterates over the non-blank, non-comment lines of a text file.
class LineReader {
 public:
  explicit LineReader(const std::string& text) : p_(text.data()), end_(p_ + text.size()) {}
  bool next(const char*& begin, const char*& end) {
    while (p_ < end_) {
      const char* eol = static_cast<const char*>(std::memchr(p_, '\n', static_cast<size_t>(end_ - p_)));
      if (!eol) eol = end_;
      begin = skipBlanks(p_, eol), end = eol;
      p_ = eol + 1, ++line_;
      if (begin < end && *begin != '#') return true;
    }
    return false;
  }
  long line() const { return line_; }
  /// The bytes after the last line returned.
  const char* rest() const { return p_; }
  size_t restSize() const { return static_cast<size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* const end_;
  long line_ = 0;
};

struct OffHeader {
  bool binary = false;
  long vertices = 0, faces = 0;
};

// Binary OFF: three little-endian uint32 counts after the header line (OpenMesh's layout).
OffHeader binaryOffCounts(const LineReader& lines, const std::string& path) {
  OffHeader header;
  header.binary = true;
  uint32_t counts[3] = {0, 0, 0};
  if (lines.restSize() < sizeof counts) throw InputError(path, "cannot parse as OFF (binary header cut short)");
  std::memcpy(counts, lines.rest(), sizeof counts);
  header.vertices = counts[0], header.faces = counts[1];
  // A vertex takes 12 bytes, a face at least 4: check before OpenMesh trusts the counts.
  if (12 * static_cast<uint64_t>(counts[0]) + 4 * static_cast<uint64_t>(counts[1]) > lines.restSize())
    throw InputError(path, "OFF header announces " + std::to_string(counts[0]) + " vertices and " +
                               std::to_string(counts[1]) + " faces, more than the file can hold");
  return header;
}

// "[ST][C][N]OFF [BINARY]", then the vertex and face counts (possibly on the same line).
OffHeader readOffHeader(LineReader& lines, const std::string& path, size_t fileSize) {
  const char *p = nullptr, *end = nullptr;
  if (!lines.next(p, end)) throw InputError(path, "no faces (empty file)");
  const char* keyEnd = skipToken(p, end);
  const std::string key(p, keyEnd);
  if (key.size() < 3 || key.compare(key.size() - 3, 3, "OFF") != 0)
    throw InputError(path, "cannot parse as OFF (no OFF header)");
  if (key.find_first_of("4n") != std::string::npos)
    throw InputError(path, "only 3D OFF files are supported, not " + key);
  p = skipBlanks(keyEnd, end);
  if (std::string(p, skipToken(p, end)) == "BINARY") return binaryOffCounts(lines, path);
  OffHeader header;
  if (p == end && !lines.next(p, end)) throw InputError(path, "cannot parse as OFF (no element counts)");
  if (!parseNumber(p, end, header.vertices) || !parseNumber(p, end, header.faces) || header.vertices < 0 ||
      header.faces < 0)
    throw InputError(path, "line " + std::to_string(lines.line()) + ": cannot parse the OFF element counts");
  // Every vertex and face takes at least two bytes.
  if (static_cast<size_t>(header.vertices + header.faces) > fileSize / 2 + 1)
    throw InputError(path, "OFF header announces " + std::to_string(header.vertices) + " vertices and " +
                               std::to_string(header.faces) + " faces, more than the file can hold");
  return header;
}

void readOffElements(LineReader& lines, const OffHeader& header, const std::string& path, TriMesh& soup,
                     long& shortFaces) {
  const char *p = nullptr, *end = nullptr;
  const auto fail = [&](const std::string& what) {
    throw InputError(path, "line " + std::to_string(lines.line()) + ": " + what);
  };
  for (long v = 0; v < header.vertices; ++v) {
    if (!lines.next(p, end))
      throw InputError(path,
                       "file ends after " + std::to_string(v) + " of " + std::to_string(header.vertices) + " vertices");
    Vec3 x;
    if (!parseNumber(p, end, x.x()) || !parseNumber(p, end, x.y()) || !parseNumber(p, end, x.z()))
      fail("cannot parse vertex coordinates");
    soup.V.push_back(x);  // normals, colours, texture coordinates after them are ignored
  }
  std::vector<int> polygon;
  for (long f = 0; f < header.faces; ++f) {
    if (!lines.next(p, end))
      throw InputError(path, "file ends after " + std::to_string(f) + " of " + std::to_string(header.faces) + " faces");
    long n = 0;
    if (!parseNumber(p, end, n) || n < 0 || n > end - p) fail("cannot parse face vertex count");
    polygon.resize(static_cast<size_t>(n));
    for (int& v : polygon)
      if (!parseNumber(p, end, v)) fail("cannot parse face vertex index");
    if (n < 3) ++shortFaces;
    addPolygon(soup, polygon.data(), polygon.size());
  }
}

}  // namespace

TriMesh readOffSoup(const std::string& path, std::vector<std::string>* warnings) {
  const std::string text = readWholeFile(path);
  LineReader lines(text);
  const OffHeader header = readOffHeader(lines, path, text.size());
  if (header.binary) return readOpenMeshSoup(path, warnings);
  TriMesh soup;
  long shortFaces = 0;
  readOffElements(lines, header, path, soup, shortFaces);
  warnShortPolygons(shortFaces, warnings);
  return soup;
}

}  // namespace parting
