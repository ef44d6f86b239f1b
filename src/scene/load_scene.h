#pragma once
#include <string>

#include "scene/obj_mesh.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

// A .obj file becomes a framed bare-OBJ scene; anything else is read as a JSON scene.
// Every scene is made camera-relative (see rebaseNearCamera).
Scene loadScene(const std::string& path, Warnings& warnings, const LoadOptions& options = {});

}  // namespace lumina
