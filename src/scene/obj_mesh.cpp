#include "scene/obj_mesh.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

namespace lumina {

namespace {

// 1-based line number of the n-th (0-based) line whose first token is `keyword`, for
// error messages only (tinyobjloader does not keep line numbers).
size_t lineOfNth(const std::string& path, const std::string& keyword, size_t n) {
  std::ifstream in(path);
  std::string line;
  size_t lineNo = 0, seen = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::istringstream tokens(line);
    std::string first;
    tokens >> first;
    if (first == keyword && seen++ == n) return lineNo;
  }
  return 0;
}

std::string at(const std::string& path, size_t line) {
  return line ? path + ":" + std::to_string(line) : path;
}

// tinyobjloader reports problems as newline-separated text; keep the first line.
std::string firstLine(const std::string& text) {
  std::string s = text.substr(0, text.find('\n'));
  if (s.rfind("ERROR: ", 0) == 0) s = s.substr(7);
  if (s.rfind("WARN: ", 0) == 0) s = s.substr(6);
  return s;
}

bool isBinary(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char buf[4096];
  in.read(buf, sizeof buf);
  const std::streamsize n = in.gcount();
  for (std::streamsize i = 0; i < n; ++i)
    if (buf[i] == '\0') return true;
  return false;
}

struct VertexKey {
  int v, vn;
  bool operator==(const VertexKey& o) const { return v == o.v && vn == o.vn; }
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    return std::hash<uint64_t>()((uint64_t(uint32_t(k.v)) << 32) | uint32_t(k.vn));
  }
};

}  // namespace

Material materialFromMtl(const std::string& name, const MtlValues& v) {
  Material m;
  m.name = name;
  m.ambient = {v.ka[0], v.ka[1], v.ka[2]};
  m.diffuse = {v.kd[0], v.kd[1], v.kd[2]};
  m.specular = {v.ks[0], v.ks[1], v.ks[2]};
  m.shininess = v.ns > 0 ? v.ns : 1.f;
  m.ior = v.ni > 0 ? v.ni : 1.f;
  // illum 3, 5 and 7 turn on ray-traced reflection; Ks is then the mirror colour, and
  // its largest component is the (scalar) reflection weight.
  if (v.illum == 3 || v.illum == 5 || v.illum == 7)
    m.reflect = std::max(v.ks[0], std::max(v.ks[1], v.ks[2]));
  // d is opacity; what is not opaque transmits.
  if (v.dissolve < 1.f) m.transmit = std::clamp(1.f - v.dissolve, 0.f, 1.f);
  return m;
}

ObjData loadObj(const std::string& path, Warnings& warnings) {
  {
    std::ifstream probe(path);
    if (!probe) throw InputError(path, "cannot open file");
  }
  if (isBinary(path)) throw InputError(path, "not a text OBJ file (binary data)");

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // we fan-triangulate ourselves to keep face numbers for errors
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(path, config)) {
    const std::string err = reader.Error().empty() ? "cannot parse OBJ" : firstLine(reader.Error());
    throw InputError(path, err);
  }
  if (!reader.Warning().empty()) {
    std::istringstream lines(reader.Warning());
    std::string line;
    while (std::getline(lines, line))
      if (!line.empty()) warnings.add(path, firstLine(line));
  }

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  const size_t vertexCount = attrib.vertices.size() / 3;
  const size_t normalCount = attrib.normals.size() / 3;
  for (size_t i = 0; i < attrib.vertices.size(); ++i) {
    if (!std::isfinite(attrib.vertices[i])) {
      throw InputError(at(path, lineOfNth(path, "v", i / 3)),
                       "vertex " + std::to_string(i / 3 + 1) + " has a non-finite coordinate");
    }
  }
  for (size_t i = 0; i < attrib.normals.size(); ++i) {
    if (!std::isfinite(attrib.normals[i])) {
      throw InputError(at(path, lineOfNth(path, "vn", i / 3)),
                       "normal " + std::to_string(i / 3 + 1) + " has a non-finite coordinate");
    }
  }

  ObjData out;
  for (const tinyobj::material_t& mt : reader.GetMaterials()) {
    MtlValues v{{mt.ambient[0], mt.ambient[1], mt.ambient[2]},
                {mt.diffuse[0], mt.diffuse[1], mt.diffuse[2]},
                {mt.specular[0], mt.specular[1], mt.specular[2]},
                mt.shininess, mt.ior, mt.dissolve, mt.illum};
    out.materials.push_back(materialFromMtl(mt.name, v));
  }

  // Smooth shading only when every face corner names a normal; a mesh that mixes
  // corners with and without normals is shaded with geometric normals throughout.
  bool allCornersHaveNormals = normalCount > 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes())
    for (const tinyobj::index_t& idx : shape.mesh.indices)
      if (idx.normal_index < 0) allCornersHaveNormals = false;

  Mesh& mesh = out.mesh;
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> vertexOf;
  vertexOf.reserve(vertexCount);
  bool anyMaterial = false;
  size_t faceOrdinal = 0;  // counts 'f' lines across shapes, in file order
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t corner = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++faceOrdinal) {
      const size_t n = shape.mesh.num_face_vertices[f];
      const int materialId = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      uint32_t local[255];
      for (size_t k = 0; k < n; ++k) {
        const tinyobj::index_t idx = shape.mesh.indices[corner + k];
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= vertexCount) {
          throw InputError(at(path, lineOfNth(path, "f", faceOrdinal)),
                           "face refers to vertex out of range (file has " +
                               std::to_string(vertexCount) + " vertices)");
        }
        if (idx.normal_index >= 0 && size_t(idx.normal_index) >= normalCount) {
          throw InputError(at(path, lineOfNth(path, "f", faceOrdinal)),
                           "face refers to normal out of range (file has " +
                               std::to_string(normalCount) + " normals)");
        }
        const VertexKey key{idx.vertex_index, allCornersHaveNormals ? idx.normal_index : -1};
        auto [it, inserted] = vertexOf.emplace(key, uint32_t(mesh.positions.size()));
        if (inserted) {
          const float* p = &attrib.vertices[3 * size_t(key.v)];
          mesh.positions.emplace_back(p[0], p[1], p[2]);
          if (key.vn >= 0) {
            const float* q = &attrib.normals[3 * size_t(key.vn)];
            mesh.normals.emplace_back(q[0], q[1], q[2]);
          }
        }
        local[k] = it->second;
      }
      corner += n;
      if (n < 3) {
        warnings.add(at(path, lineOfNth(path, "f", faceOrdinal)),
                     "face with " + std::to_string(n) + " vertices skipped");
        continue;
      }
      for (size_t k = 1; k + 1 < n; ++k) {  // fan triangulation
        mesh.indices.insert(mesh.indices.end(), {local[0], local[k], local[k + 1]});
        mesh.triangleMaterials.push_back(materialId < 0 ? UINT32_MAX : uint32_t(materialId));
        anyMaterial = anyMaterial || materialId >= 0;
      }
    }
  }
  if (!anyMaterial) mesh.triangleMaterials.clear();
  return out;
}

}  // namespace lumina
