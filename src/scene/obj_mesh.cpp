#include "scene/obj_mesh.h"
#include "scene/sandbox.h"

#include "scene/obj_parser.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

namespace lumina {

namespace {

// 1-based line number of the n-th (0-based) line whose first token is `keyword` and
// that has at least minFields more tokens, for error messages only (tinyobjloader does
// not keep line numbers). Faces need minFields 3: tinyobjloader drops shorter ones.
size_t lineOfNth(const std::string& path, const std::string& keyword, size_t n, size_t minFields = 0) {
  std::ifstream in(path);
  std::string line;
  size_t lineNo = 0, seen = 0;
  while (getObjLine(in, line)) {
    ++lineNo;
    std::istringstream tokens(line);
    std::string first, field;
    tokens >> first;
    if (first != keyword) continue;
    size_t fields = 0;
    while (fields < minFields && tokens >> field) ++fields;
    if (fields == minFields && seen++ == n) return lineNo;
  }
  return 0;
}

// tinyobjloader keeps a face's corner count in a byte: a face with more corners is cut
// short, and every later face of its shape starts at the wrong corner.
constexpr size_t kMaxFaceCorners = 255;

// Line of the first face with more than kMaxFaceCorners corners (0 if none).
size_t lineOfOversizedFace(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  size_t lineNo = 0;
  while (getObjLine(in, line)) {
    ++lineNo;
    std::istringstream tokens(line);
    std::string first, field;
    tokens >> first;
    if (first != "f") continue;
    size_t fields = 0;
    while (tokens >> field) ++fields;
    if (fields > kMaxFaceCorners) return lineNo;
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

// tinyobjloader reads "nan", "inf" or "1.#IND" as some finite number without a word, so
// vertex lines are checked here first: every coordinate must be a plain decimal number.
void checkCoordinatesAreNumbers(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  size_t lineNo = 0;
  while (getObjLine(in, line)) {
    ++lineNo;
    const size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != 'v') continue;
    const size_t keyEnd = line.find_first_of(" \t", i);
    if (keyEnd == std::string::npos) continue;
    const std::string key = line.substr(i, keyEnd - i);
    if (key != "v" && key != "vn" && key != "vt") continue;
    auto fail = [&](size_t k) {
      const size_t start = line.find_last_of(" \t", k) + 1;  // npos + 1 == 0
      const std::string token = line.substr(start, line.find_first_of(" \t\r", start) - start);
      throw InputError(path + ":" + std::to_string(lineNo),
                       "'" + key + "' coordinate \"" + token + "\" is not a finite number");
    };
    for (size_t k = keyEnd; k < line.size(); ++k) {
      const char c = line[k];
      const bool digit = (c >= '0' && c <= '9') || c == '.';
      // "1.#IND" and "1.#INF": a '#' right after a digit is part of the number, not a comment.
      if (digit && k + 1 < line.size() && line[k + 1] == '#') fail(k);
      if (c == '#') break;
      const bool numeric = digit || c == '-' || c == '+' || c == 'e' || c == 'E' || c == ' ' || c == '\t' || c == '\r';
      if (!numeric) fail(k);
    }
  }
}

// tinyobjloader's "... line 16.)" becomes "path:16: ..." with a plainer message.
InputError parseErrorFrom(const std::string& path, const std::string& text) {
  std::string msg = firstLine(text);
  const size_t pos = msg.find("line ");
  size_t line = 0;
  if (pos != std::string::npos) line = std::strtoul(msg.c_str() + pos + 5, nullptr, 10);
  if (msg.find("zero value for face index") != std::string::npos)
    msg = "face index 0 is not allowed (OBJ indices start at 1)";
  return InputError(at(path, line), msg);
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

// The 'v' lines' first three numbers in double (tinyobjloader reads them as float, which
// at 4e6 rounds to a quarter unit): the positions this path stores, less the anchor.
std::vector<double> positionsInDouble(const std::string& text) {
  std::vector<double> out;
  std::istringstream in(text);
  std::string line;
  while (getObjLine(in, line)) {
    const size_t i = line.find_first_not_of(" \t");
    if (i == std::string::npos || line[i] != 'v' || i + 1 >= line.size() || (line[i + 1] != ' ' && line[i + 1] != '\t'))
      continue;
    const char* p = line.c_str() + i + 1;
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      out.push_back(end == p ? 0.0 : v);
      p = end;
    }
  }
  return out;
}

struct VertexKey {
  int v, vt, vn;
  bool operator==(const VertexKey& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
};
struct VertexKeyHash {
  size_t operator()(const VertexKey& k) const {
    return std::hash<uint64_t>()((uint64_t(uint32_t(k.v)) << 32) | uint32_t(k.vn)) ^
           (std::hash<uint32_t>()(uint32_t(k.vt)) * 0x9e3779b97f4a7c15ull);
  }
};

}  // namespace

bool getObjLine(std::istream& in, std::string& line) {
  line.clear();
  std::streambuf* sb = in.rdbuf();
  for (;;) {
    const int c = sb->sbumpc();
    if (c == '\n') return true;
    if (c == '\r') {
      if (sb->sgetc() == '\n') sb->sbumpc();
      return true;
    }
    if (c == std::char_traits<char>::eof()) return !line.empty();
    line += char(c);
  }
}

ObjData loadObj(const std::string& path, Warnings& warnings, const std::filesystem::path& sandboxRoot) {
  {
    std::ifstream probe(path);
    if (!probe) throw InputError(path, "cannot open file");
  }
  if (isBinary(path)) throw InputError(path, "not a text OBJ file (binary data)");
  checkCoordinatesAreNumbers(path);

  // Materials come from Lumina's own MTL reader (scene/mtl.h). tinyobjloader is given a
  // library of the same names in the same order instead of the files, so its material
  // ids are positions in ours.
  MtlLibrary lib;
  std::string objText;
  {
    std::ifstream in(path, std::ios::binary);
    objText.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::istringstream lines(objText);
    std::string line;
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    while (getObjLine(lines, line)) {
      std::istringstream tokens(line);
      std::string keyword, name;
      tokens >> keyword;
      if (keyword != "mtllib") continue;
      while (tokens >> name) readMtlFile(dir / name, path, MtlOptions{sandboxRoot}, lib, warnings);
    }
  }
  std::string names;
  for (const Material& m : lib.materials) names += "newmtl " + m.name + "\n";

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // we fan-triangulate ourselves to keep face numbers for errors
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(objText, names, config)) {
    if (reader.Error().empty()) throw InputError(path, "cannot parse OBJ");
    throw parseErrorFrom(path, reader.Error());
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
  const size_t uvCount = attrib.texcoords.size() / 2;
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
  out.materials = std::move(lib.materials);
  const std::vector<double> exact = positionsInDouble(objText);
  const bool haveExact = exact.size() == attrib.vertices.size();
  if (haveExact && !exact.empty()) out.anchor = {exact[0], exact[1], exact[2]};
  auto position = [&](size_t v) {
    if (!haveExact) return Vec3f(float(attrib.vertices[3 * v] - out.anchor.x), float(attrib.vertices[3 * v + 1] - out.anchor.y),
                                 float(attrib.vertices[3 * v + 2] - out.anchor.z));
    return Vec3f(Vec3d(exact[3 * v], exact[3 * v + 1], exact[3 * v + 2]) - out.anchor);
  };

  // Smooth shading only when every face corner names a normal; a mesh that mixes
  // corners with and without normals is shaded with geometric normals throughout.
  bool allCornersHaveNormals = normalCount > 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes())
    for (const tinyobj::index_t& idx : shape.mesh.indices)
      if (idx.normal_index < 0) allCornersHaveNormals = false;
  // Texture coordinates by the same rule.
  bool allCornersHaveUvs = uvCount > 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes())
    for (const tinyobj::index_t& idx : shape.mesh.indices)
      if (idx.texcoord_index < 0) allCornersHaveUvs = false;

  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t corners = 0;
    for (const unsigned char n : shape.mesh.num_face_vertices) corners += n;
    if (corners != shape.mesh.indices.size())
      throw InputError(at(path, lineOfOversizedFace(path)),
                       "face has more than " + std::to_string(kMaxFaceCorners) + " vertices");
  }

  Mesh& mesh = out.mesh;
  std::unordered_map<VertexKey, uint32_t, VertexKeyHash> vertexOf;
  vertexOf.reserve(vertexCount);
  bool anyMaterial = false, anyPart = false;
  size_t faceOrdinal = 0;  // counts 'f' lines across shapes, in file order
  std::map<std::string, uint32_t> partIds;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t corner = 0;
    // tinyobjloader names a shape by its o/g line; "" before any.
    uint32_t part = UINT32_MAX;
    if (!shape.name.empty()) {
      const auto [it, inserted] = partIds.emplace(shape.name, uint32_t(out.partNames.size()));
      if (inserted) out.partNames.push_back(shape.name);
      part = it->second;
      anyPart = true;
    }
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++faceOrdinal) {
      const size_t n = shape.mesh.num_face_vertices[f];
      const int materialId = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      uint32_t local[255];
      for (size_t k = 0; k < n; ++k) {
        const tinyobj::index_t idx = shape.mesh.indices[corner + k];
        if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= vertexCount) {
          throw InputError(at(path, lineOfNth(path, "f", faceOrdinal, 3)),
                           "face refers to vertex out of range (file has " +
                               std::to_string(vertexCount) + " vertices)");
        }
        if (idx.normal_index >= 0 && size_t(idx.normal_index) >= normalCount) {
          throw InputError(at(path, lineOfNth(path, "f", faceOrdinal, 3)),
                           "face refers to normal out of range (file has " +
                               std::to_string(normalCount) + " normals)");
        }
        if (idx.texcoord_index >= 0 && size_t(idx.texcoord_index) >= uvCount) {
          throw InputError(at(path, lineOfNth(path, "f", faceOrdinal, 3)),
                           "face refers to texture coordinate out of range (file has " +
                               std::to_string(uvCount) + " texture coordinates)");
        }
        const VertexKey key{idx.vertex_index, allCornersHaveUvs ? idx.texcoord_index : -1,
                            allCornersHaveNormals ? idx.normal_index : -1};
        auto [it, inserted] = vertexOf.emplace(key, uint32_t(mesh.positions.size()));
        if (inserted) {
          mesh.positions.push_back(position(size_t(key.v)));
          if (key.vn >= 0) {
            const float* q = &attrib.normals[3 * size_t(key.vn)];
            mesh.normals.emplace_back(q[0], q[1], q[2]);
          }
          if (key.vt >= 0) {
            const float* q = &attrib.texcoords[2 * size_t(key.vt)];
            mesh.uvs.push_back({q[0], q[1]});
          }
        }
        local[k] = it->second;
      }
      corner += n;
      if (n < 3) {
        warnings.add(at(path, lineOfNth(path, "f", faceOrdinal, 3)),
                     "face with " + std::to_string(n) + " vertices skipped");
        continue;
      }
      for (size_t k = 1; k + 1 < n; ++k) {  // fan triangulation
        mesh.indices.insert(mesh.indices.end(), {local[0], local[k], local[k + 1]});
        const uint32_t id = materialId < 0 ? UINT32_MAX : uint32_t(materialId);
        mesh.triangleMaterials.push_back(id);
        mesh.triangleNames.push_back(part);
        anyMaterial = anyMaterial || id != UINT32_MAX;
      }
    }
  }
  if (!anyMaterial) mesh.triangleMaterials.clear();
  if (!anyPart) mesh.triangleNames.clear();
  return out;
}

size_t addObjToScene(ObjData data, const std::string& path, const std::string& objectName,
                     std::optional<uint32_t> material, const Transform& xf, uint32_t objectId, Scene& scene,
                     Warnings& warnings, bool asPrototype) {
  Mesh& mesh = data.mesh;
  mesh.name = path;
  mesh.objectId = objectId;
  // An unnamed object (a bare OBJ) takes its file's stem, and its parts their own names.
  mesh.nameId = scene.addObjectName(objectName.empty() ? std::filesystem::path(path).stem().string() : objectName);
  if (!mesh.triangleNames.empty()) {
    const std::string prefix = objectName.empty() ? "" : objectName + "/";
    std::vector<std::string> named;
    for (const std::string& part : data.partNames) named.push_back(prefix + part);
    const std::vector<uint32_t> parts = scene.addObjectNames(named);
    for (uint32_t& n : mesh.triangleNames) n = n == UINT32_MAX ? mesh.nameId : parts[n];
  }
  if (material) {
    mesh.material = *material;
    mesh.triangleMaterials.clear();
  } else {
    mesh.material = 0;  // the default grey for faces without usemtl
    const uint32_t base = uint32_t(scene.materials.size());
    for (uint32_t& m : mesh.triangleMaterials) m = (m == UINT32_MAX) ? mesh.material : m + base;
    scene.materials.insert(scene.materials.end(), data.materials.begin(), data.materials.end());
  }
  applyTransform(mesh, asPrototype ? xf
                                   : Transform::translate(-scene.origin) * xf * Transform::translate(data.anchor));
  for (const Vec3f& p : mesh.positions)
    if (!isFinite(p)) throw InputError(path, "a transformed vertex is not finite (scale or translate too large)");
  const size_t removed = removeDegenerateTriangles(mesh);
  if (removed) warnings.add(path, std::to_string(removed) + " zero-area triangles skipped");
  scene.stats.skippedDegenerateTriangles += removed;
  if (mesh.triangleCount() == 0)
    throw InputError(path, "no usable geometry (no face with three or more vertices and non-zero area)");
  // Spare capacity lets Embree share the vertex buffer (it reads 4 bytes past the end).
  mesh.positions.reserve(mesh.positions.size() + 1);
  std::vector<Mesh>& list = asPrototype ? scene.prototypes : scene.meshes;
  list.push_back(std::move(mesh));
  return list.size() - 1;
}

ObjData readObj(const std::string& path, Warnings& warnings, const LoadOptions& options) {
  if (options.objParser == LoadOptions::ObjParser::Tinyobj) {
    // tinyobjloader opens mtllib files itself: check their names first.
    if (!options.sandboxRoot.empty()) {
      std::ifstream in(path);
      std::string line;
      const std::filesystem::path dir = std::filesystem::path(path).parent_path();
      for (size_t lineNo = 1; getObjLine(in, line); ++lineNo) {
        std::istringstream tokens(line);
        std::string keyword, lib;
        tokens >> keyword;
        if (keyword != "mtllib") continue;
        while (tokens >> lib) {
          const std::string refused = sandboxViolation(lib, dir, options.sandboxRoot);
          if (!refused.empty()) throw InputError(path + ":" + std::to_string(lineNo), "mtllib " + refused);
        }
      }
    }
    return loadObj(path, warnings, options.sandboxRoot);
  }
  ObjParserOptions fast;
  fast.progress = options.progress;
  fast.sandboxRoot = options.sandboxRoot;
  return parseObjParallel(path, warnings, fast);
}

}  // namespace lumina
