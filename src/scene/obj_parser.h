#pragma once
// Lumina's own OBJ parser for large files (`--obj-parser fast`, the default): the file is
// read in chunks split at line boundaries (never held whole), the chunks are parsed in
// parallel with TBB, and the result goes straight into Lumina's mesh (a vertex buffer
// shared as it is in the file when faces name neither normals nor texture coordinates).
// It accepts what tinyobjloader accepts for geometry (v, vt, vn, f in all four corner
// forms, negative indices, polygons), reads positions in double (stored from the file's
// first vertex, see ObjData), reads MTL files with scene/mtl.h, and is cross-checked
// against tinyobjloader in tests. (It was fast_obj.*: that name is a well-known
// third-party OBJ library's.)
#include <filesystem>
#include <string>

#include "scene/obj_mesh.h"

namespace lumina {

struct ObjParserOptions {
  bool progress = false;  // a progress bar on stderr while parsing
  size_t chunkBytes = 8u << 20;
  std::filesystem::path sandboxRoot;  // --sandbox: mtllib files must lie in it (empty: anywhere)
};

ObjData parseObjParallel(const std::string& path, Warnings& warnings, const ObjParserOptions& options = {});

}  // namespace lumina
