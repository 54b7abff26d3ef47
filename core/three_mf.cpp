#include "core/three_mf.h"

#include "core/errors.h"
#include "core/zip_writer.h"

// lib3mf 1.x's flat C interface, for reading. Its headers define
// Windows-style names (DWORD, BOOL, _In_, ...), which is why only this file
// includes them (see core/CMakeLists.txt).
#include <Model/COM/NMR_DLLInterfaces.h>

#include <algorithm>
#include <array>
#include <cstdio>

namespace parting {

namespace {

/// Owns one lib3mf instance (model, writer, object, iterator...).
class Handle {
 public:
  Handle() = default;
  ~Handle() {
    if (p_) NMR::lib3mf_release(p_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  NMR::PLib3MFBase** out() { return &p_; }
  NMR::PLib3MFBase* get() const { return p_; }

 private:
  NMR::PLib3MFBase* p_ = nullptr;  // lib3mf's instances are PLib3MFBase* (void**)
};

/// lib3mf's message for the last failure on `instance`, or the code.
std::string lastError(NMR::PLib3MFBase* instance, LIB3MFRESULT code) {
  DWORD errorCode = 0;
  LPCSTR message = nullptr;
  if (instance && NMR::lib3mf_getlasterror(instance, &errorCode, &message) == LIB3MF_OK && message && *message)
    return message;
  char buf[48];
  std::snprintf(buf, sizeof buf, "lib3mf error 0x%08x", static_cast<unsigned>(code));
  return buf;
}

void require(LIB3MFRESULT code, NMR::PLib3MFBase* instance, const std::string& path, const char* what) {
  if (code != LIB3MF_OK) throw InputError(path, std::string(what) + ": " + lastError(instance, code));
}

const std::array<std::pair<const char*, NMR::eModelUnit>, 6> kUnits = {{
    {"micron", NMR::MODELUNIT_MICROMETER},
    {"millimeter", NMR::MODELUNIT_MILLIMETER},
    {"centimeter", NMR::MODELUNIT_CENTIMETER},
    {"inch", NMR::MODELUNIT_INCH},
    {"foot", NMR::MODELUNIT_FOOT},
    {"meter", NMR::MODELUNIT_METER},
}};

/// `text` with XML's five special characters escaped, for attributes and content.
std::string xmlEscaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

/// Nine significant digits: every float comes back exactly, so the file
/// carries the very coordinates of the STL pieces.
void appendFloat(std::string& out, double value) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(value)));
  out.append(buf, static_cast<size_t>(n));
}

/// x, y and z as floats, each after its own prefix.
void appendFloats(std::string& out, const Vec3& v, const std::array<const char*, 3>& prefixes) {
  for (int k = 0; k < 3; ++k) {
    out += prefixes[k];
    appendFloat(out, v[k]);
  }
}

void appendMesh(std::string& xml, const TriMesh& mesh) {
  xml += "   <mesh>\n    <vertices>\n";
  for (const Vec3& v : mesh.V) {
    appendFloats(xml, v, {"     <vertex x=\"", "\" y=\"", "\" z=\""});
    xml += "\"/>\n";
  }
  xml += "    </vertices>\n    <triangles>\n";
  for (const Face& f : mesh.F)
    xml += "     <triangle v1=\"" + std::to_string(f[0]) + "\" v2=\"" + std::to_string(f[1]) + "\" v3=\"" +
           std::to_string(f[2]) + "\"/>\n";
  xml += "    </triangles>\n   </mesh>\n";
}

/// 3D/3dmodel.model: the core specification's model part.
std::string modelXml(const ThreeMfModel& model) {
  std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"" + model.unit +
                    "\" xml:lang=\"en-US\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n";
  for (const auto& [name, value] : model.metadata)
    xml += " <metadata name=\"" + xmlEscaped(name) + "\">" + xmlEscaped(value) + "</metadata>\n";
  xml += " <resources>\n";
  for (size_t i = 0; i < model.items.size(); ++i) {
    xml += "  <object id=\"" + std::to_string(i + 1) + "\" name=\"" + xmlEscaped(model.items[i].name) +
           "\" type=\"model\">\n";
    appendMesh(xml, model.items[i].mesh);
    xml += "  </object>\n";
  }
  xml += " </resources>\n <build>\n";
  for (size_t i = 0; i < model.items.size(); ++i) {
    const Vec3& t = model.items[i].offset;
    xml += "  <item objectid=\"" + std::to_string(i + 1) + "\" transform=\"1 0 0 0 1 0 0 0 1";
    appendFloats(xml, t, {" ", " ", " "});
    xml += "\"/>\n";
  }
  xml += " </build>\n</model>\n";
  return xml;
}

std::string objectName(NMR::PLib3MFModelObjectResource* object) {
  ULONG needed = 0;
  if (NMR::lib3mf_object_getnameutf8(object, nullptr, 0, &needed) != LIB3MF_OK || needed == 0) return {};
  std::string name(needed + 1, '\0');
  if (NMR::lib3mf_object_getnameutf8(object, name.data(), static_cast<ULONG>(name.size()), &needed) != LIB3MF_OK)
    return {};
  name.resize(std::min<size_t>(needed, name.size()));
  while (!name.empty() && name.back() == '\0') name.pop_back();
  return name;
}

TriMesh readMeshObject(NMR::PLib3MFModelMeshObject* object, const std::string& path) {
  DWORD vertexCount = 0, triangleCount = 0;
  require(NMR::lib3mf_meshobject_getvertexcount(object, &vertexCount), object, path, "vertex count");
  require(NMR::lib3mf_meshobject_gettrianglecount(object, &triangleCount), object, path, "triangle count");
  std::vector<NMR::MODELMESHVERTEX> vertices(vertexCount);
  std::vector<NMR::MODELMESHTRIANGLE> triangles(triangleCount);
  DWORD got = 0;
  if (vertexCount > 0)
    require(NMR::lib3mf_meshobject_getvertices(object, vertices.data(), vertexCount, &got), object, path, "vertices");
  if (triangleCount > 0)
    require(NMR::lib3mf_meshobject_gettriangleindices(object, triangles.data(), triangleCount, &got), object, path,
            "triangles");
  TriMesh mesh;
  mesh.V.reserve(vertexCount);
  for (const NMR::MODELMESHVERTEX& v : vertices)
    mesh.V.emplace_back(v.m_fPosition[0], v.m_fPosition[1], v.m_fPosition[2]);
  mesh.F.reserve(triangleCount);
  for (const NMR::MODELMESHTRIANGLE& t : triangles) {
    Face f;
    for (int k = 0; k < 3; ++k) {
      if (t.m_nIndices[k] >= vertexCount) throw InputError(path, "a triangle refers to a vertex that does not exist");
      f[k] = static_cast<int>(t.m_nIndices[k]);
    }
    mesh.F.push_back(f);
  }
  return mesh;
}

}  // namespace

void writeThreeMf(const std::string& path, const ThreeMfModel& model) {
  bool unitKnown = false;
  for (const auto& unit : kUnits) unitKnown = unitKnown || model.unit == unit.first;
  if (!unitKnown) throw InputError(path, "3MF has no unit \"" + model.unit + "\"");
  ZipWriter zip(path);
  zip.add("[Content_Types].xml",
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\n"
          " <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\n"
          " <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\n"
          "</Types>\n");
  zip.add("_rels/.rels",
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
          "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">\n"
          " <Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
          "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/>\n"
          "</Relationships>\n");
  zip.add("3D/3dmodel.model", modelXml(model));
  zip.finish();
}

ThreeMfModel readThreeMf(const std::string& path) {
  Handle handle;
  require(NMR::lib3mf_createmodel(handle.out()), nullptr, path, "creating a 3MF model");
  NMR::PLib3MFModel* const m = handle.get();
  {
    Handle reader;
    require(NMR::lib3mf_model_queryreader(m, "3mf", reader.out()), m, path, "3MF reader");
    require(NMR::lib3mf_reader_readfromfileutf8(reader.get(), path.c_str()), reader.get(), path, "not a readable 3MF file");
  }
  ThreeMfModel model;
  DWORD unit = 0;
  require(NMR::lib3mf_model_getunit(m, &unit), m, path, "unit");
  model.unit.clear();
  for (const auto& [name, value] : kUnits)
    if (static_cast<DWORD>(value) == unit) model.unit = name;

  Handle items;
  require(NMR::lib3mf_model_getbuilditems(m, items.out()), m, path, "build items");
  BOOL hasNext = false;
  while (NMR::lib3mf_builditemiterator_movenext(items.get(), &hasNext) == LIB3MF_OK && hasNext) {
    Handle item, object;
    require(NMR::lib3mf_builditemiterator_getcurrent(items.get(), item.out()), items.get(), path, "build item");
    require(NMR::lib3mf_builditem_getobjectresource(item.get(), object.out()), item.get(), path, "build item object");
    BOOL isMesh = false;
    require(NMR::lib3mf_object_ismeshobject(object.get(), &isMesh), object.get(), path, "object type");
    if (!isMesh) throw InputError(path, "build item " + std::to_string(model.items.size()) + " is not a mesh object");
    NMR::MODELTRANSFORM t = {};
    require(NMR::lib3mf_builditem_getobjecttransform(item.get(), &t), item.get(), path, "build transform");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (t.m_fFields[r][c] != (r == c ? 1.0f : 0.0f))
          throw InputError(path, "build item " + std::to_string(model.items.size()) +
                                     " is rotated or scaled (parting writes translations only)");
    ThreeMfItem entry;
    entry.name = objectName(object.get());
    entry.mesh = readMeshObject(object.get(), path);
    entry.offset = Vec3(t.m_fFields[0][3], t.m_fFields[1][3], t.m_fFields[2][3]);
    model.items.push_back(std::move(entry));
  }
  return model;
}

}  // namespace parting
