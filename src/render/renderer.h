#pragma once
// Scene in, film out: builds the acceleration structure, then renders tiles in parallel
// with TBB. Every pixel depends only on the scene and its own coordinates, so the image
// is bit-identical for any thread count and tile order.
#include <atomic>
#include <functional>

#include "accel/intersector.h"
#include "output/film.h"
#include "render/features.h"
#include "render/ray_counts.h"
#include "scene/scene.h"

namespace lumina {

struct RenderOptions {
  int threads = 0;    // 0: all cores
  int tileSize = 0;   // 0: the scene's render.tile_size
  AovSet aovs;
  IntersectorKind intersector = IntersectorKind::Embree;
  AccelOptions accel;
  bool progress = false;  // draw a progress bar on stderr
  const std::atomic<bool>* cancel = nullptr;  // tiles not yet started are skipped once set
};

struct RenderResult {
  Film film;
  RayCounts rays;
  Features features;
  double buildSeconds = 0;
  double renderSeconds = 0;
  size_t tiles = 0;
  bool cancelled = false;
};

RenderResult render(const Scene& scene, const RenderOptions& options);

}  // namespace lumina
