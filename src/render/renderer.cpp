#include "render/renderer.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "render/texture.h"
#include "render/memory_estimate.h"
#include "render/tile_renderer.h"
#include "scene/scene_json.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/stats.h"

namespace lumina {

TileGrid::TileGrid(const PixelBounds& w, int size)
    : window(w), tileSize(size), tilesX((w.width() + size - 1) / size), tilesY((w.height() + size - 1) / size) {}

PixelBounds TileGrid::tile(size_t t) const {
  const int tx = int(t % size_t(tilesX)), ty = int(t / size_t(tilesX));
  const int x0 = window.x0 + tx * tileSize, y0 = window.y0 + ty * tileSize;
  return {x0, std::min(x0 + tileSize, window.x1), y0, std::min(y0 + tileSize, window.y1)};
}

void renderTilesHere(const TileGrid& grid, const TileFunction& renderTile, const RenderOptions& options,
                     RenderResult& result, std::atomic<size_t>& next, ProgressBar& progress, int lanes) {
  tbb::combinable<RayCounts> counts;
  std::atomic<bool> cancelled{false};
  const int n = lanes > 0 ? lanes : tbb::this_task_arena::max_concurrency();
  // Each lane pulls tiles until none are left; TBB's scheduler keeps the lanes on
  // separate threads, and pulling one tile at a time balances tiles of uneven cost.
  tbb::parallel_for(
      0, n,
      [&](int) {
        RayCounts& local = counts.local();
        for (;;) {
          if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
            cancelled.store(true, std::memory_order_relaxed);
            return;
          }
          const size_t t = next.fetch_add(1, std::memory_order_relaxed);
          if (t >= grid.count()) return;
          if (!renderTile(grid.tile(t), result.film, local)) {
            cancelled.store(true, std::memory_order_relaxed);
            return;
          }
          result.ledger->markDone(t);
          progress.advance();
        }
      },
      tbb::simple_partitioner());
  result.rays += counts.combine([](RayCounts a, const RayCounts& b) { return a += b; });
  if (cancelled.load()) result.cancelled = true;
}

Film finishedTiles(const RenderResult& result, std::vector<float>& mask) {
  const Film& film = result.film;
  Film out(film.frameWidth(), film.frameHeight(), film.window(), film.aovs());
  mask.assign(film.window().area(), 0.f);
  for (size_t t = 0; t < result.grid.count(); ++t) {
    if (!result.ledger || !result.ledger->done(t)) continue;
    const PixelBounds tile = result.grid.tile(t);
    out.paste(film.extract(tile));
    for (int y = tile.y0; y < tile.y1; ++y)
      std::fill_n(mask.begin() + std::ptrdiff_t(out.index(tile.x0, y)), tile.width(), 1.f);
  }
  return out;
}

namespace {

// Refuses, before the BVH and the film are allocated, a render that cannot fit.
void checkMemory(const Scene& scene, const RenderOptions& options, const PixelBounds& window) {
  if (options.memoryLimit == UINT64_MAX) return;
  const MemoryEstimate e = estimateMemory(scene, options.aovs, window, options.accel);
  if (options.memoryLimit > 0) {
    if (e.total() > options.memoryLimit)
      throw MemoryLimitError("render needs an estimated " + e.describe() + ", more than --memory-limit " +
                             formatBytes(options.memoryLimit));
    return;
  }
  // The geometry is loaded already; what is left to allocate must fit in what is free.
  const uint64_t available = availableMemoryBytes();
  if (available > 0 && e.bvh + e.film > available)
    throw MemoryLimitError("render needs an estimated " + e.describe() + "; the BVH and film alone exceed the " +
                           formatBytes(available) + " this machine has available");
}

}  // namespace

RenderResult render(const Scene& scene, const RenderOptions& options) {
  validateResolution(scene.camera.width, scene.camera.height, "camera");
  const PixelBounds frame{0, scene.camera.width, 0, scene.camera.height};
  const PixelBounds window = options.window.empty() ? frame : options.window;
  if (!frame.contains(window)) throw InputError("pixel bounds", "lie outside the " + std::to_string(frame.x1) + "x" +
                                                                    std::to_string(frame.y1) + " frame");
  checkMemory(scene, options, window);
  RenderResult result{Film(frame.x1, frame.y1, window, options.aovs), {}, analyzeFeatures(scene, options.aovs)};
  const int all = tbb::this_task_arena::max_concurrency();
  const int threads = options.threads > 0 ? options.threads : all;
  // global_control caps TBB for Embree's build as well as for our tiles.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  // Maps: the caller's, or opened here when the scene has some (see RenderOptions).
  std::unique_ptr<Textures> ownTextures;
  RenderOptions opts = options;
  if (!opts.textures && scene.hasMaps()) {
    Warnings dropped;
    ownTextures = std::make_unique<Textures>(scene, TextureOptions{}, dropped);
    opts.textures = ownTextures.get();
  }
  if (opts.textures) opts.accel.cutout = opts.textures->cutoutTest();
  const auto body = [&] {
    Stopwatch build;
    ReferenceOptions ref;
    ref.bruteForce = opts.accel.bruteForce;
    ref.cutout = opts.accel.cutout;
    switch (opts.intersector) {
      case IntersectorKind::Embree: {
        const EmbreeAccel accel(scene, opts.accel);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, opts, result);
        break;
      }
      case IntersectorKind::Reference: {
        const ReferenceAccel<double> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, opts, result);
        break;
      }
      case IntersectorKind::ReferenceFloat: {
        const ReferenceAccel<float> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, opts, result);
        break;
      }
    }
  };
  // Only a render that asks for another thread count gets an arena of its own: oneTBB
  // 2021.8 keeps about 7 KB of every task_arena it destroys, which a long-running process
  // rendering scene after scene (tools/soak) would see as steady growth.
  if (threads == all) {
    body();
  } else {
    tbb::task_arena arena(threads);
    arena.execute(body);
  }
  return result;
}

}  // namespace lumina
