#include "render/renderer.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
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
          renderTile(grid.tile(t), result.film, local);
          progress.advance();
        }
      },
      tbb::simple_partitioner());
  result.rays += counts.combine([](RayCounts a, const RayCounts& b) { return a += b; });
  if (cancelled.load()) result.cancelled = true;
}

RenderResult render(const Scene& scene, const RenderOptions& options) {
  validateResolution(scene.camera.width, scene.camera.height, "camera");
  const PixelBounds frame{0, scene.camera.width, 0, scene.camera.height};
  const PixelBounds window = options.window.empty() ? frame : options.window;
  if (!frame.contains(window)) throw InputError("pixel bounds", "lie outside the " + std::to_string(frame.x1) + "x" +
                                                                    std::to_string(frame.y1) + " frame");
  RenderResult result{Film(frame.x1, frame.y1, window, options.aovs), {}, analyzeFeatures(scene, options.aovs)};
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  // global_control caps TBB for Embree's build as well as for our tiles.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    Stopwatch build;
    ReferenceOptions ref;
    ref.bruteForce = options.accel.bruteForce;
    switch (options.intersector) {
      case IntersectorKind::Embree: {
        const EmbreeAccel accel(scene, options.accel);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
      case IntersectorKind::Reference: {
        const ReferenceAccel<double> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
      case IntersectorKind::ReferenceFloat: {
        const ReferenceAccel<float> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
    }
  });
  return result;
}

}  // namespace lumina
