#pragma once
// The scenes the project ships (scenes/*.json and the Cornell OBJs), for tests that must
// hold on all of them, and a small render of each.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "support/test_scenes.h"

namespace lumina::test {

inline std::vector<std::string> shippedScenes() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(sourcePath("scenes")))
    if (e.path().extension() == ".json" ||
        (e.path().extension() == ".obj" && e.path().parent_path().filename() == "cornell"))
      out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The scene at 64x48 and `spp` samples per pixel, framed as lumina render --width frames it.
inline Scene loadSmall(const std::string& path, int spp) {
  Warnings w;
  Scene s = loadScene(path, w);
  s.camera.width = 64;
  s.camera.height = 48;
  if (s.autoFramed) {
    frameBounds(s.bounds(), s.camera);
    s.lights = defaultLightRig(s.camera);
  }
  s.render.spp = spp;
  return s;
}

}  // namespace lumina::test
