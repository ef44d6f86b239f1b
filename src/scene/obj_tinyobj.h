#pragma once
// The OBJ parser through tinyobjloader (`--obj-parser tinyobj`): the cross-check of
// Lumina's own parser (obj_parser.h). tinyobjloader reads the geometry; what it does
// not check (non-finite numbers, faces over its 255-corner limit) is checked here, and
// the rest goes through the same core as the other parser (obj_builder.h).
#include <filesystem>
#include <string>

#include "scene/obj_mesh.h"

namespace lumina {

// Throws InputError naming the file and line for anything unusable. Texture names in its
// MTL files must lie in sandboxRoot when that is not empty.
ObjData parseObjTinyobj(const std::string& path, Warnings& warnings, const std::filesystem::path& sandboxRoot = {});

}  // namespace lumina
