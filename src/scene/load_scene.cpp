#include "scene/load_scene.h"

#include <algorithm>
#include <filesystem>

#include "scene/bare_obj.h"
#include "scene/sandbox.h"
#include "scene/scene_json.h"

namespace lumina {

Scene loadScene(const std::string& path, Warnings& warnings, const LoadOptions& options) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  LoadOptions o = options;
  if (o.sandbox && o.sandboxRoot.empty()) o.sandboxRoot = sandboxRootFor(path);
  Scene scene = ext == ".obj" ? loadBareObj(path, warnings, o) : loadSceneJson(path, warnings, o);
  rebaseNearCamera(scene);
  return scene;
}

}  // namespace lumina
