#pragma once
// Scene in, film out: builds the acceleration structure, then renders tiles in parallel
// with TBB. Every pixel depends only on the scene and its own coordinates, so the image
// is bit-identical for any thread count and tile order.
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "accel/intersector.h"
#include "output/film.h"
#include "render/features.h"
#include "render/ray_counts.h"
#include "scene/scene.h"

namespace lumina {

struct RenderResult;
class ProgressBar;
class Textures;
class FaceNormals;
class Emitters;

// The tiles covering a window of the frame, numbered row by row.
struct TileGrid {
  TileGrid() = default;
  TileGrid(const PixelBounds& window, int tileSize);
  size_t count() const { return size_t(tilesX) * size_t(tilesY); }
  PixelBounds tile(size_t t) const;

  PixelBounds window;
  int tileSize = 1, tilesX = 0, tilesY = 0;
};

// The tile edge a render of `window` uses: `requested` where it is set (> 0: --tile-size,
// the scene's tile_size), else the largest of 64, 32 and 16 pixels that still cuts the
// window into kMinAutoTiles tiles, so that many threads can share a small frame. Per
// tile a render pays its scheduling, its tile film's reset and its paste into the frame:
// 32-pixel tiles took 1.04-1.05 times as long as 64-pixel tiles on a bare-bunny frame and
// 1.03 on the POV-Ray frame. It depends on the window alone, never on the thread count,
// because MPI's ranks must number the same tiles.
int autoTileSize(const PixelBounds& window, int requested);
constexpr size_t kMinAutoTiles = 64;

// Which tiles are finished. Written by the render threads, readable at any moment from
// another thread (a checkpoint): a tile marked done is never written again, so its
// pixels can be copied while the render goes on.
class TileLedger {
 public:
  explicit TileLedger(size_t tiles) : done_(new std::atomic<uint8_t>[tiles]) {
    for (size_t t = 0; t < tiles; ++t) done_[t].store(0, std::memory_order_relaxed);
  }
  void markDone(size_t t) {
    done_[t].store(1, std::memory_order_release);
    count_.fetch_add(1, std::memory_order_relaxed);
  }
  bool done(size_t t) const { return done_[t].load(std::memory_order_acquire) != 0; }
  size_t count() const { return count_.load(std::memory_order_relaxed); }

 private:
  std::unique_ptr<std::atomic<uint8_t>[]> done_;
  std::atomic<size_t> count_{0};
};

// Renders one tile into `film` (whose window holds the tile) and counts its rays. Safe to
// call from many threads at once for different tiles. Returns false when the render was
// cancelled part-way through the tile (`film` is then left as it was).
using TileFunction = std::function<bool(const PixelBounds& tile, Film& film, RayCounts& counts)>;

// Decides which tiles this process renders and where finished tiles go. It runs inside
// the render's TBB arena and must leave the finished image in result.film, the summed
// ray counts in result.rays, and result.cancelled set if it stopped early. Empty: every
// tile is rendered here (renderTilesHere).
using TileDriver = std::function<void(const TileGrid&, const TileFunction&, RenderResult&)>;

struct RenderOptions {
  int threads = 0;   // 0: all cores
  int tileSize = 0;  // 0: the scene's render.tile_size
  AovSet aovs;
  IntersectorKind intersector = IntersectorKind::Embree;
  AccelOptions accel;
  bool progress = false;                      // draw a progress bar on stderr
  const std::atomic<bool>* cancel = nullptr;  // tiles not yet started are skipped once set
  PixelBounds window;                         // part of the frame to render (--crop, --pixel-bounds); empty: all of it
  TileDriver driver;                          // empty: render every tile in this process
  // The scene's texture maps (render/texture.h), made by the caller, who reports their
  // warnings. Null: render() opens them itself when the scene has maps (and drops the
  // warnings); renderTiles then renders the plain colours.
  const Textures* textures = nullptr;
  // The scene's cached triangle normals (render/face_normals.h). render() makes them once
  // per render, after the BVH, and counts them in buildSeconds (progressive passes share
  // them); null: renderTiles makes its own.
  const FaceNormals* faces = nullptr;
  // The scene's emitters (render/emitters.h): render() finds them once, for the features
  // and every progressive pass; null: renderTiles finds its own.
  const Emitters* emitters = nullptr;
  // Memory the render may use in all (bytes). 0: what the machine has available now,
  // checked against the BVH and film still to be allocated. UINT64_MAX: no check.
  uint64_t memoryLimit = 0;
  // Samples per pixel for this render instead of the scene's (0: the scene's); the
  // progressive passes of timeLimit set it.
  int spp = 0;
  // > 0: render progressively (docs/adaptive.md): whole-frame passes of 1, 2, 4, ...
  // samples per pixel (minSpp, 2 minSpp, ... with adaptive sampling) up to the scene's spp,
  // each a complete image, until this many seconds have passed; the result is the last
  // pass that finished. The first pass always finishes. checkpoint, if set, is called with
  // each finished pass (checkpointSeconds is not used then).
  double timeLimit = 0;
  // Called every checkpointSeconds (if > 0) from a thread of its own while tiles render,
  // with the result so far (see finishedTiles); for --partial-every.
  double checkpointSeconds = 0;
  std::function<void(const RenderResult& inProgress)> checkpoint;
};

// The tile edge of a render of `window` with `options`: its tileSize, else the scene's
// tile_size, else autoTileSize's choice. The render and its memory check both use it.
int tileSizeFor(const Scene& scene, const RenderOptions& options, const PixelBounds& window);

struct RenderResult {
  Film film;
  RayCounts rays;
  Features features;
  double buildSeconds = 0;
  // render(): allocating and clearing the frame's film, between the build and the tiles
  // (a fresh process pays for the first write of every page here, see docs/benchmarks.md).
  double filmSeconds = 0;
  double renderSeconds = 0;
  size_t tiles = 0;
  bool cancelled = false;
  TileGrid grid{};
  std::shared_ptr<TileLedger> ledger{};  // which tiles of `grid` are finished
  // Progressive renders (RenderOptions::timeLimit): the passes that finished, and the
  // samples per pixel of the last (the film's); renderSeconds counts every pass.
  int passes = 0, passSpp = 0;
  bool stoppedByTime = false;  // the time limit ended it before the scene's spp
  AccelOptions::Quality bvhQuality = AccelOptions::Quality::Medium;  // what the BVH was built at
};

// The finished tiles of a render (done or in progress) as a film of the same window:
// unfinished pixels are zero, and `mask` holds 1 for finished pixels, 0 for the rest.
Film finishedTiles(const RenderResult& result, std::vector<float>& mask);

RenderResult render(const Scene& scene, const RenderOptions& options);

// A build quality of Auto picks Low where the frame would trace fewer rays than this per
// stored triangle, estimated as a camera ray per sample and a shadow ray per light (misses
// trace fewer, reflections more). Measured here (docs/benchmarks.md), the Morton build
// saves 100-130 ns per triangle, and its BVH costs 2 ns more per ray on 1M triangles,
// 12-20 ns on 3M-10M: it pays below about 50 rays per triangle on the smaller scenes and
// 6-8 on the larger, hence 8.
constexpr double kLowQualityRaysPerTriangle = 8;

// options.accel.quality with Auto resolved (other qualities as they are): Low below
// kLowQualityRaysPerTriangle, Medium otherwise, for time-limited renders (whose rays have
// no bound), and where an explicit memoryLimit holds Medium's estimate but not Low's.
// A function of the scene and the options alone: the whole frame, never the window, and
// never the memory free at the moment, so that every crop of a frame, every thread count
// and every MPI rank builds the same BVH and so gives the same pixels. Auto for other
// intersectors (they build no Embree BVH).
AccelOptions::Quality resolveBuildQuality(const Scene& scene, const RenderOptions& options);

// The default driver: every tile of `grid` not yet taken from `next` goes through TBB,
// one tile per task, with a progress bar and the cancel flag checked between tiles.
// Tiles are pulled from the shared counter so that a distributed driver's own rendering
// can share the numbering with the tiles it hands out; `lanes` caps the threads used
// (0: the arena's).
void renderTilesHere(const TileGrid& grid, const TileFunction& renderTile, const RenderOptions& options,
                     RenderResult& result, std::atomic<size_t>& next, ProgressBar& progress, int lanes = 0);

}  // namespace lumina
