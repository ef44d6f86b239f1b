#include "scene/obj_mesh.h"

#include <istream>

#include "scene/obj_parser.h"
#include "scene/obj_tinyobj.h"

namespace lumina {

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
    mesh.triangleNames.mapIds([&](uint32_t n) { return n == UINT32_MAX ? mesh.nameId : parts[n]; });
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
  applyTransform(mesh, asPrototype ? xf : Transform::translate(-scene.origin) * xf * Transform::translate(data.anchor));
  if (!allFinite(mesh.positions))
    throw InputError(path, "a transformed vertex is not finite (scale or translate too large)");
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
  if (options.objParser == LoadOptions::ObjParser::Tinyobj) return parseObjTinyobj(path, warnings, options.sandboxRoot);
  ObjParserOptions fast;
  fast.progress = options.progress;
  fast.sandboxRoot = options.sandboxRoot;
  return parseObjParallel(path, warnings, fast);
}

}  // namespace lumina
