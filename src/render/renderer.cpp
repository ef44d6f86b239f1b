#include "render/renderer.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "accel/build_intersector.h"
#include "render/emitters.h"
#include "render/face_normals.h"
#include "render/memory_estimate.h"
#include "render/texture.h"
#include "render/tile_renderer.h"
#include "scene/scene_json.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/stats.h"
#include "util/ticker.h"

namespace lumina {

TileGrid::TileGrid(const PixelBounds& w, int size)
    : window(w), tileSize(size), tilesX((w.width() + size - 1) / size), tilesY((w.height() + size - 1) / size) {}

int autoTileSize(const PixelBounds& window, int requested) {
  if (requested > 0) return requested;
  for (const int size : {64, 32})
    if (TileGrid(window, size).count() >= kMinAutoTiles) return size;
  return 16;
}

int tileSizeFor(const Scene& scene, const RenderOptions& options, const PixelBounds& window) {
  return autoTileSize(window, options.tileSize > 0 ? options.tileSize : scene.render.tileSize);
}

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

// Sets `flag` once `seconds` have passed, or as soon as `also` is set (the user's
// interrupt), for as long as it lives; checked every 5 ms.
class Deadline {
 public:
  Deadline(double seconds, const std::atomic<bool>* also, std::atomic<bool>& flag)
      : end_(std::chrono::steady_clock::now() +
             std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                 std::chrono::duration<double>(std::min(seconds, 1e9)))),  // 1e9 s: no overflow
        ticker_(std::chrono::milliseconds(5), [this, also, &flag] {
          if (std::chrono::steady_clock::now() < end_ && !(also && also->load())) return true;
          flag.store(true);
          return false;
        }) {}

 private:
  std::chrono::steady_clock::time_point end_;
  Ticker ticker_;
};

// RenderOptions::timeLimit: passes of doubling spp, each rendered anew (a pass's pixels
// are then exactly those of a render at its spp), the last finished one kept.
template <class Accel>
void renderProgressively(const Scene& scene, const Accel& accel, const RenderOptions& options, RenderResult& result) {
  Stopwatch clock;
  const int cap = scene.render.spp;
  std::atomic<bool> timeUp{false};
  const Deadline deadline(options.timeLimit, options.cancel, timeUp);
  RenderOptions pass = options;
  pass.checkpointSeconds = 0;
  for (int spp = scene.render.adaptive() ? scene.render.minSpp : 1;; spp = std::min(cap, 2 * spp)) {
    // The first pass always finishes (there is no image before it), unless interrupted.
    pass.cancel = result.passes == 0 ? options.cancel : &timeUp;
    pass.spp = spp;
    RenderResult r{Film(result.film.frameWidth(), result.film.frameHeight(), result.film.window(), result.film.aovs()),
                   {},
                   result.features};
    renderTiles(scene, accel, pass, r);
    const bool interrupted = options.cancel && options.cancel->load();
    if (r.cancelled && (interrupted || result.passes == 0)) {
      result.cancelled = true;  // the user's signal: as a render without passes
      if (result.passes == 0) result = std::move(r);
      break;
    }
    if (r.cancelled) {  // the time ran out part-way: keep the pass before
      result.stoppedByTime = true;
      break;
    }
    const int passes = result.passes + 1;
    RayCounts rays = result.rays;
    rays += r.rays;  // every pass's rays count; the samples per pixel are the last pass's
    rays.pixels = r.rays.pixels;
    rays.pixelSamples = r.rays.pixelSamples;
    rays.maxPixelSamples = r.rays.maxPixelSamples;
    result = std::move(r);
    result.rays = rays;
    result.passes = passes;
    result.passSpp = spp;
    if (options.checkpoint) options.checkpoint(result);
    // Done at the cap, or when adaptive pixels all met the target before it.
    if (spp >= cap || (scene.render.adaptive() && rays.maxPixelSamples < uint32_t(spp))) break;
    if (timeUp.load()) {
      result.stoppedByTime = true;
      break;
    }
  }
  result.renderSeconds = clock.seconds();
}

// Refuses, before the BVH and the film are allocated, a render that cannot fit.
// `threads`: the render's thread count (each holds a tile film while tiles render).
void checkMemory(const Scene& scene, const RenderOptions& options, const PixelBounds& window, int threads) {
  if (options.memoryLimit == UINT64_MAX) return;
  const uint64_t tile = uint64_t(tileSizeFor(scene, options, window));
  const MemoryEstimate e = estimateMemory(scene, options.aovs, window, options.accel, uint64_t(threads) * tile * tile);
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

AccelOptions::Quality resolveBuildQuality(const Scene& scene, const RenderOptions& options) {
  using Quality = AccelOptions::Quality;
  if (options.intersector != IntersectorKind::Embree) return Quality::Auto;  // no Embree BVH at all
  if (options.accel.quality != Quality::Auto) return options.accel.quality;
  const size_t triangles = scene.triangleCount();
  if (options.timeLimit > 0 || triangles == 0) return Quality::Medium;
  const double spp = options.spp > 0 ? options.spp : scene.render.spp;
  const double rays = double(scene.camera.width) * double(scene.camera.height) * spp * double(1 + scene.lights.size());
  if (!(rays < kLowQualityRaysPerTriangle * double(triangles))) return Quality::Medium;
  // The whole frame's film and no tile films: the same for every crop and thread count.
  if (options.memoryLimit > 0 && options.memoryLimit != UINT64_MAX) {
    AccelOptions low = options.accel;
    low.quality = Quality::Low;
    const PixelBounds frame{0, scene.camera.width, 0, scene.camera.height};
    if (estimateMemory(scene, options.aovs, frame, low).total() > options.memoryLimit) return Quality::Medium;
  }
  return Quality::Low;
}

RenderResult render(const Scene& scene, const RenderOptions& options) {
  validateResolution(scene.camera.width, scene.camera.height, "camera");
  const PixelBounds frame{0, scene.camera.width, 0, scene.camera.height};
  const PixelBounds window = options.window.empty() ? frame : options.window;
  if (!frame.contains(window))
    throw InputError("pixel bounds",
                     "lie outside the " + std::to_string(frame.x1) + "x" + std::to_string(frame.y1) + " frame");
  const int all = tbb::this_task_arena::max_concurrency();
  const int threads = options.threads > 0 ? options.threads : all;
  RenderOptions opts = options;
  opts.accel.quality = resolveBuildQuality(scene, options);
  checkMemory(scene, opts, window, threads);
  if (scene.render.adaptive()) {
    if (!std::isfinite(scene.render.targetError))
      throw InputError("--target-error", "must be a positive finite number");
    if (scene.render.minSpp < 1 || scene.render.minSpp > scene.render.spp)
      throw InputError("--min-spp", std::to_string(scene.render.minSpp) + " must lie in [1, --spp " +
                                        std::to_string(scene.render.spp) + "] (--spp is the cap)");
  }
  // The film is allocated once the BVH is built: alive during the build, it would add
  // to the build's peak (Embree's temporary arrays) rather than to the render's.
  std::optional<Emitters> ownEmitters;
  if (!opts.emitters) opts.emitters = &ownEmitters.emplace(scene);
  RenderResult result{
      Film(frame.x1, frame.y1, PixelBounds{}, options.aovs), {}, analyzeFeatures(scene, options.aovs, opts.emitters)};
  result.bvhQuality = opts.accel.quality;
  // global_control caps TBB for Embree's build as well as for our tiles.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  // Maps: the caller's, or opened here when the scene has some (see RenderOptions).
  std::unique_ptr<Textures> ownTextures;
  if (!opts.textures && scene.hasMaps()) {
    Warnings dropped;
    ownTextures = std::make_unique<Textures>(scene, TextureOptions{}, dropped);
    opts.textures = ownTextures.get();
  }
  if (opts.textures) opts.accel.cutout = opts.textures->cutoutTest();
  // Renders through `accel`: once, or in progressive passes.
  const auto run = [&](const auto& accel) {
    if (opts.timeLimit > 0)
      renderProgressively(scene, accel, opts, result);
    else
      renderTiles(scene, accel, opts, result);
  };
  const auto body = [&] {
    Stopwatch build;
    withIntersector(opts.intersector, scene, opts.accel, [&](const auto& accel) {
      const FaceNormals faces(scene, window.area() * size_t(opts.spp > 0 ? opts.spp : scene.render.spp));
      opts.faces = &faces;
      result.buildSeconds = build.seconds();
      const Stopwatch filmClock;
      result.film = Film(frame.x1, frame.y1, window, options.aovs);
      result.filmSeconds = filmClock.seconds();
      run(accel);
    });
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
