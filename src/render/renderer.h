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

struct RenderResult;
class ProgressBar;

// The tiles covering a window of the frame, numbered row by row.
struct TileGrid {
  TileGrid(const PixelBounds& window, int tileSize);
  size_t count() const { return size_t(tilesX) * size_t(tilesY); }
  PixelBounds tile(size_t t) const;

  PixelBounds window;
  int tileSize, tilesX, tilesY;
};

// Renders one tile into `film` (whose window holds the tile) and counts its rays. Safe to
// call from many threads at once for different tiles.
using TileFunction = std::function<void(const PixelBounds& tile, Film& film, RayCounts& counts)>;

// Decides which tiles this process renders and where finished tiles go. It runs inside
// the render's TBB arena and must leave the finished image in result.film, the summed
// ray counts in result.rays, and result.cancelled set if it stopped early. Empty: every
// tile is rendered here (renderTilesHere).
using TileDriver = std::function<void(const TileGrid&, const TileFunction&, RenderResult&)>;

struct RenderOptions {
  int threads = 0;    // 0: all cores
  int tileSize = 0;   // 0: the scene's render.tile_size
  AovSet aovs;
  IntersectorKind intersector = IntersectorKind::Embree;
  AccelOptions accel;
  bool progress = false;  // draw a progress bar on stderr
  const std::atomic<bool>* cancel = nullptr;  // tiles not yet started are skipped once set
  PixelBounds window;  // part of the frame to render (--crop, --pixel-bounds); empty: all of it
  TileDriver driver;   // empty: render every tile in this process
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

// The default driver: every tile of `grid` not yet taken from `next` goes through TBB,
// one tile per task, with a progress bar and the cancel flag checked between tiles.
// Tiles are pulled from the shared counter so that a distributed driver's own rendering
// can share the numbering with the tiles it hands out; `lanes` caps the threads used
// (0: the arena's).
void renderTilesHere(const TileGrid& grid, const TileFunction& renderTile, const RenderOptions& options,
                     RenderResult& result, std::atomic<size_t>& next, ProgressBar& progress, int lanes = 0);

}  // namespace lumina
