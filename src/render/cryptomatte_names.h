#pragma once
// The names Cryptomatte hashes, from the scene: objects by Scene::objectNames, materials
// by their names (docs/scene-format.md says which names objects get).
#include <string>
#include <vector>

#include "output/cryptomatte.h"
#include "scene/scene.h"

namespace lumina {

// A material's Cryptomatte name: its name, or "default" for an unnamed one.
inline std::string cryptoMaterialName(const Material& m) {
  return m.name.empty() ? "default" : m.name;
}

inline std::vector<std::string> cryptoMaterialNames(const Scene& scene) {
  std::vector<std::string> names;
  for (const Material& m : scene.materials) names.push_back(cryptoMaterialName(m));
  return names;
}

// The object names a manifest lists: Scene::objectNames, or kUnnamedObject for a scene
// built without names (by code, not a loader), whose objects all take that name.
constexpr const char* kUnnamedObject = "object";
inline std::vector<std::string> cryptoObjectNames(const Scene& scene) {
  if (scene.objectNames.empty()) return {kUnnamedObject};
  return scene.objectNames;
}

// The ids of every object name and material, hashed once per render.
struct CryptoIds {
  CryptoIds() = default;
  explicit CryptoIds(const Scene& scene) : unnamed(cryptoId(kUnnamedObject)) {
    for (const std::string& n : scene.objectNames) objects.push_back(cryptoId(n));
    for (const Material& m : scene.materials) materials.push_back(cryptoId(cryptoMaterialName(m)));
  }
  float object(uint32_t nameId) const { return nameId < objects.size() ? objects[nameId] : unnamed; }
  float material(uint32_t index) const { return materials[index]; }

  std::vector<float> objects;    // by Scene::objectNames index
  std::vector<float> materials;  // by material index
  float unnamed = 0.f;
};

}  // namespace lumina
