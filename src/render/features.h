#pragma once
// Only what a scene needs: which stages of the renderer this scene can use at all.
#include <string>
#include <vector>

#include "output/film.h"
#include "scene/scene.h"

namespace lumina {

class Emitters;

struct Features {
  bool reflection = false;           // some material has reflect > 0 and max_depth > 0
  bool refraction = false;           // some material has transmit > 0 and max_depth > 0
  std::vector<uint8_t> lightActive;  // per light: non-zero radiance and something to light
  size_t activeLights = 0;
  size_t emitterTriangles = 0;  // mesh triangles that emit: area lights (render/emitters.h)
  bool textures = false;        // some material has a map
  bool cutouts = false;         // some material has an opacity map (Embree filter functions)
  AovSet aovs;

  bool shadows() const { return activeLights > 0 || emitterTriangles > 0; }
  // Lines for `lumina info`: stage, on/off and why.
  std::vector<std::string> describe(const Scene& scene) const;
};

// `emitters`: the scene's, where the caller has found them already (render() shares them
// with the render); null: found here for their count.
Features analyzeFeatures(const Scene& scene, const AovSet& aovs, const Emitters* emitters = nullptr);

}  // namespace lumina
