#include "scene/obj_tinyobj.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "scene/obj_builder.h"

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

}  // namespace

ObjData parseObjTinyobj(const std::string& path, Warnings& warnings, const std::filesystem::path& sandboxRoot) {
  requireTextObj(path);
  checkCoordinatesAreNumbers(path);

  // Materials come from Lumina's own MTL reader (scene/mtl.h). tinyobjloader is given a
  // library of the same names in the same order instead of the files, so its material
  // ids are positions in ours.
  std::string objText;
  MtllibLines mtllibs;
  {
    std::ifstream in(path, std::ios::binary);
    objText.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::istringstream lines(objText);
    std::string line;
    for (size_t lineNo = 1; getObjLine(lines, line); ++lineNo) {
      std::istringstream tokens(line);
      std::string keyword, name;
      tokens >> keyword;
      if (keyword != "mtllib") continue;
      while (tokens >> name) mtllibs.emplace_back(lineNo, name);
    }
  }
  MtlLibrary lib = readObjMaterials(mtllibs, path, sandboxRoot, warnings);
  std::string names;
  for (const Material& m : lib.materials) names += "newmtl " + m.name + "\n";

  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // fanned by fanTriangles, as the other parser does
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
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    size_t corners = 0;
    for (const unsigned char n : shape.mesh.num_face_vertices) corners += n;
    if (corners != shape.mesh.indices.size())
      throw InputError(at(path, lineOfOversizedFace(path)),
                       "face has more than " + std::to_string(kMaxFaceCorners) + " vertices");
  }

  ObjCorners out;
  const std::vector<double> exact = positionsInDouble(objText);
  const bool haveExact = exact.size() == attrib.vertices.size();
  if (haveExact && !exact.empty()) out.anchor = {exact[0], exact[1], exact[2]};
  const Vec3d anchor = out.anchor;
  for (size_t i = 0; i + 2 < attrib.vertices.size(); i += 3)
    out.positions.push_back(haveExact
                                ? Vec3f(Vec3d(exact[i], exact[i + 1], exact[i + 2]) - anchor)
                                : Vec3f(float(attrib.vertices[i] - anchor.x), float(attrib.vertices[i + 1] - anchor.y),
                                        float(attrib.vertices[i + 2] - anchor.z)));
  for (size_t i = 0; i + 2 < attrib.normals.size(); i += 3)
    out.normals.emplace_back(attrib.normals[i], attrib.normals[i + 1], attrib.normals[i + 2]);
  for (size_t i = 0; i + 1 < attrib.texcoords.size(); i += 2)
    out.uvs.push_back({attrib.texcoords[i], attrib.texcoords[i + 1]});

  // tinyobjloader's indices are resolved and 0-based, -1 for none.
  auto index = [](int i) { return i < 0 ? ObjCorners::kNone : uint32_t(i); };
  auto vertex = [](int i) { return i < 0 ? ObjCorners::kBefore : uint32_t(i); };
  size_t faceOrdinal = 0;  // counts 'f' lines across shapes, in file order
  int material = -1;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    // tinyobjloader names a shape by its o/g line; "" before any.
    if (!shape.name.empty() || !out.partRuns.empty()) out.partRuns.emplace_back(out.v.size() / 3, shape.name);
    size_t corner = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++faceOrdinal) {
      const size_t n = shape.mesh.num_face_vertices[f];
      uint32_t cv[kMaxFaceCorners], cn[kMaxFaceCorners], ct[kMaxFaceCorners];
      for (size_t k = 0; k < n; ++k) {
        const tinyobj::index_t idx = shape.mesh.indices[corner + k];
        cv[k] = vertex(idx.vertex_index);
        cn[k] = index(idx.normal_index);
        ct[k] = index(idx.texcoord_index);
      }
      corner += n;
      if (n < 3) {
        warnings.add(at(path, lineOfNth(path, "f", faceOrdinal, 3)),
                     "face with " + std::to_string(n) + " vertices skipped");
        continue;
      }
      const int id = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      if (id != material) {
        material = id;
        out.materialRuns.emplace_back(out.v.size() / 3, id < 0 ? std::string() : lib.materials[size_t(id)].name);
      }
      fanTriangles(cv, n, out.v);
      fanTriangles(cn, n, out.vn);
      fanTriangles(ct, n, out.vt);
    }
  }
  return buildObjMesh(std::move(out), std::move(lib), path, warnings);
}

}  // namespace lumina
