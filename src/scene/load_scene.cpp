#include "scene/load_scene.h"

#include <algorithm>
#include <filesystem>

#include "scene/bare_obj.h"
#include "scene/scene_json.h"

namespace lumina {

Scene loadScene(const std::string& path, Warnings& warnings, const LoadOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  Scene scene = ext == ".obj" ? loadBareObj(path, warnings, options) : loadSceneJson(path, warnings, options);
  rebaseNearCamera(scene);
  return scene;
}

}  // namespace lumina
