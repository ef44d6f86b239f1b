#pragma once
// OBJ loading: what a parsed OBJ is (ObjData), the choice of parser (readObj: Lumina's
// own, obj_parser.h, or tinyobjloader's, obj_tinyobj.h; both feed one core,
// obj_builder.h), and adding the result to a scene (zero-area triangles skipped and
// counted).
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "math/transform.h"
#include "scene/mtl.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

struct ObjData {
  // Positions are read in double and stored as their offset from the file's first vertex
  // (the anchor), so that a model far from the origin (survey coordinates, 5e5 to 4e6)
  // keeps float's precision at its own size; addObjToScene moves it in double.
  Vec3d anchor{0, 0, 0};
  Mesh mesh;                           // triangleMaterials index `materials` (empty if no MTL use)
  std::vector<Material> materials;     // from the MTL files, in file order
  std::vector<std::string> partNames;  // the o/g names; mesh.triangleNames index them
  size_t skippedDegenerate = 0;
};

// How scene files and OBJs are read.
struct LoadOptions {
  enum class ObjParser { Fast, Tinyobj };
  // Lumina's parallel parser by default; tinyobjloader on request (--obj-parser tinyobj).
  ObjParser objParser = ObjParser::Fast;
  bool progress = false;  // progress bars on stderr while parsing
  // --sandbox: files named by the scene and its OBJs must lie in this folder (canonical;
  // set by loadScene from the scene file when `sandbox` is on). Empty: no restriction.
  bool sandbox = false;
  std::filesystem::path sandboxRoot;
};

ObjData readObj(const std::string& path, Warnings& warnings, const LoadOptions& options);

// Reads one OBJ line as tinyobjloader splits them: a line ends at "\n", "\r\n" or a lone
// "\r" (classic Mac OS line endings). Every line count in both parsers uses this rule, so
// they see the same lines and name the same line in errors.
bool getObjLine(std::istream& in, std::string& line);

// Adds a loaded OBJ to the scene as one mesh named `objectName` (its o/g parts as
// "objectName/part", see Scene::objectNames): placed by `xf` and made relative to
// scene.origin, composed in double with the file's anchor; its MTL materials appended
// (unless `material` overrides them all), zero-area triangles removed and counted.
// Throws InputError when nothing usable is left.
// With asPrototype, the mesh goes to scene.prototypes (for instances) as it is, relative
// to its anchor (the instances' transforms carry the rest); returns its index in the list
// it went to.
size_t addObjToScene(ObjData data, const std::string& path, const std::string& objectName,
                     std::optional<uint32_t> material, const Transform& xf, uint32_t objectId, Scene& scene,
                     Warnings& warnings, bool asPrototype = false);

}  // namespace lumina
