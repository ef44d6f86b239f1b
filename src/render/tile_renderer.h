#pragma once
// The tile loop, as a template over the intersector so that every intersector (and the
// cross-check's recording wrapper) runs the same shading, sampling and tiles.
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <atomic>

#include "render/camera.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/sampler.h"
#include "util/progress.h"
#include "util/stats.h"

namespace lumina {

namespace detail {

struct TileRect {
  int x0, y0, x1, y1;
};

// Accumulates one pixel's samples, then stores the averages into the film.
struct PixelAccumulator {
  Color color{0.f};
  float coverage = 0.f;
  double depthSum = 0.0;
  int hits = 0;
  Vec3f normalSum{0.f};
  Color albedoSum{0.f};
  float bestCentreDistance = INFINITY;
  uint32_t objectId = 0;

  void add(const Color& c, const FirstHit& first, float depth, const PixelSample& s) {
    color += c;
    if (!first.hit) return;
    coverage += 1.f;
    ++hits;
    depthSum += depth;
    normalSum += first.normal;
    albedoSum += first.albedo;
    // The object id cannot be averaged: take the hit sample nearest the pixel centre.
    const float dc = (s.dx - 0.5f) * (s.dx - 0.5f) + (s.dy - 0.5f) * (s.dy - 0.5f);
    if (dc < bestCentreDistance) {
      bestCentreDistance = dc;
      objectId = first.objectId;
    }
  }

  void store(Film& film, size_t i, int spp) const {
    const float inv = 1.f / float(spp);
    film.color[i] = color * inv;
    film.alpha[i] = coverage * inv;
    const AovSet& a = film.aovs();
    if (a.depth && hits) film.depth[i] = float(depthSum / hits);
    if (a.normal && hits) {
      const float len = length(normalSum);
      film.normal[i] = len > 0.f ? normalSum / len : Vec3f(0.f);
    }
    if (a.albedo) film.albedo[i] = albedoSum * inv;
    if (a.object) film.objectId[i] = float(objectId);
  }
};

template <class Accel>
void renderTile(const TileRect& tile, const Scene& scene, const PinholeCamera& camera,
                const WhittedIntegrator<Accel>& integrator, Film& film, RayCounts& counts) {
  const int spp = scene.render.spp;
  for (int y = tile.y0; y < tile.y1; ++y) {
    for (int x = tile.x0; x < tile.x1; ++x) {
      PixelSampler sampler(x, y, spp);
      PixelAccumulator acc;
      for (int s = 0; s < spp; ++s) {
        const PixelSample ps = sampler.sample(s);
        const Ray ray = camera.generate(float(x) + ps.dx, float(y) + ps.dy);
        FirstHit first;
        const Color c = integrator.trace(ray, 0, 1.f, counts, &first);
        acc.add(c, first, first.hit ? first.t * dot(ray.dir, camera.forward()) : 0.f, ps);
      }
      acc.store(film, film.index(x, y), spp);
    }
  }
}

// Renders every tile of the scene's image into result.film through `accel`.
template <class Accel>
void renderTiles(const Scene& scene, const Accel& accel, const RenderOptions& options, RenderResult& result) {
  const PinholeCamera camera(scene.camera);
  const WhittedIntegrator<Accel> integrator(scene, accel, result.features);
  const int tileSize = options.tileSize > 0 ? options.tileSize : scene.render.tileSize;
  const int tilesX = (scene.camera.width + tileSize - 1) / tileSize;
  const int tilesY = (scene.camera.height + tileSize - 1) / tileSize;
  result.tiles = size_t(tilesX) * size_t(tilesY);
  tbb::combinable<RayCounts> counts;
  ProgressBar progress("render", result.tiles, options.progress);
  std::atomic<bool> cancelled{false};
  Stopwatch clock;
  // One tile per task; TBB's work stealing balances tiles of uneven cost.
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, result.tiles, 1),
      [&](const tbb::blocked_range<size_t>& r) {
        RayCounts& local = counts.local();
        for (size_t t = r.begin(); t != r.end(); ++t) {
          if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
            cancelled.store(true, std::memory_order_relaxed);
            return;
          }
          const int tx = int(t % size_t(tilesX)), ty = int(t / size_t(tilesX));
          const TileRect rect{tx * tileSize, ty * tileSize, std::min((tx + 1) * tileSize, scene.camera.width),
                              std::min((ty + 1) * tileSize, scene.camera.height)};
          renderTile(rect, scene, camera, integrator, result.film, local);
          progress.advance();
        }
      },
      tbb::simple_partitioner());
  progress.finish();
  result.renderSeconds = clock.seconds();
  result.rays = counts.combine([](RayCounts a, const RayCounts& b) { return a += b; });
  result.cancelled = cancelled.load();
}

}  // namespace detail

using detail::renderTiles;

}  // namespace lumina
