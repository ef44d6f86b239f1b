#pragma once
// The JSON scene format (documented key by key in docs/scene-format.md).
#include <string>

#include "scene/obj_mesh.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

// Limits checked before anything is allocated for the image.
struct SceneLimits {
  static constexpr int kMaxDimension = 32768;
  static constexpr long long kMaxPixels = 1LL << 28;  // 268M pixels
  static constexpr int kMaxSpp = 1 << 16;
  static constexpr int kMaxDepth = 64;  // deeper requests are clamped, with a warning
};

// Parses a scene from JSON text; `path` names it in messages and anchors relative paths.
Scene parseSceneJson(const std::string& text, const std::string& path, Warnings& warnings,
                     const LoadOptions& options = {});
Scene loadSceneJson(const std::string& path, Warnings& warnings, const LoadOptions& options = {});

// Checks width/height against SceneLimits; `where` prefixes the message.
void validateResolution(long long width, long long height, const std::string& where);

}  // namespace lumina
