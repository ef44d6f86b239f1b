#pragma once
// The JSON scene format (documented key by key in docs/scene-format.md).
#include <string>

#include "scene/obj_mesh.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

// Parses a scene from JSON text; `path` names it in messages and anchors relative paths.
Scene parseSceneJson(const std::string& text, const std::string& path, Warnings& warnings,
                     const LoadOptions& options = {});
Scene loadSceneJson(const std::string& path, Warnings& warnings, const LoadOptions& options = {});

}  // namespace lumina
