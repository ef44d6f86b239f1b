#pragma once
// Lumina's own OBJ parser for large files: the file is read in chunks split at line
// boundaries (never held whole), the chunks are parsed in parallel with TBB, and the
// result goes straight into Lumina's mesh (a vertex buffer shared as it is in the file
// when faces name no normals). It accepts what tinyobjloader accepts for geometry
// (v, vn, f in all four corner forms, negative indices, polygons), reads MTL files
// through tinyobjloader, and is cross-checked against it in tests.
#include <filesystem>
#include <string>

#include "scene/obj_mesh.h"

namespace lumina {

struct FastObjOptions {
  bool progress = false;  // a progress bar on stderr while parsing
  size_t chunkBytes = 8u << 20;
  std::filesystem::path sandboxRoot;  // --sandbox: mtllib files must lie in it (empty: anywhere)
};

ObjData parseObjFast(const std::string& path, Warnings& warnings, const FastObjOptions& options = {});

}  // namespace lumina
