#pragma once
// The tile loop, as a template over the intersector so that every intersector (and the
// cross-check's recording wrapper) runs the same shading, sampling and tiles.
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <optional>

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
  // Camera rays go to the intersector 4x4 pixels at a time (one sample index across the
  // block): coherent packets, which Embree traverses together. Each pixel still sees
  // only its own samples, so the image does not depend on how pixels are grouped.
  constexpr int kBlock = 4, kLanes = kBlock * kBlock;
  const int spp = scene.render.spp;
  for (int by = tile.y0; by < tile.y1; by += kBlock) {
    for (int bx = tile.x0; bx < tile.x1; bx += kBlock) {
      int xs[kLanes], ys[kLanes], n = 0;
      for (int y = by; y < std::min(by + kBlock, tile.y1); ++y)
        for (int x = bx; x < std::min(bx + kBlock, tile.x1); ++x, ++n) {
          xs[n] = x;
          ys[n] = y;
        }
      // Built in place: a sampler carries a 512-byte permutation table, not worth copying.
      std::optional<PixelSampler> samplers[kLanes];
      PixelAccumulator acc[kLanes];
      for (int i = 0; i < n; ++i) samplers[i].emplace(xs[i], ys[i], spp, scene.render.sampleSeed);
      for (int s = 0; s < spp; ++s) {
        Ray rays[kLanes];
        Hit hits[kLanes];
        PixelSample ps[kLanes];
        for (int i = 0; i < n; ++i) {
          ps[i] = samplers[i]->sample(s);
          rays[i] = camera.generate(float(xs[i]) + ps[i].dx, float(ys[i]) + ps[i].dy);
          counts.add(RayKind::Primary);
        }
        integrator.accel().intersect(rays, hits, size_t(n));
        // The block's shadow rays, light by light, also go as packets.
        LocalFrame frames[kLanes];
        Color direct[kLanes];
        int hitLanes[kLanes], nh = 0;
        for (int i = 0; i < n; ++i) {
          if (hits[i].geomId == UINT32_MAX) continue;
          frames[i] = integrator.frame(rays[i], hits[i]);
          direct[i] = Color(0.f);
          hitLanes[nh++] = i;
        }
        for (size_t l = 0; l < scene.lights.size() && nh > 0; ++l) {
          ShadowTest tests[kLanes];
          Ray shadowRays[kLanes];
          bool blocked[kLanes];
          int lane[kLanes], ns = 0;
          for (int k = 0; k < nh; ++k) {
            const int i = hitLanes[k];
            if (!integrator.shadowTest(frames[i], l, tests[ns])) continue;
            shadowRays[ns] = tests[ns].ray;
            lane[ns++] = i;
          }
          if (ns == 0) continue;
          integrator.accel().occluded(shadowRays, blocked, size_t(ns));
          for (int k = 0; k < ns; ++k) {
            counts.add(RayKind::Shadow);
            if (!blocked[k]) direct[lane[k]] += tests[k].contribution;
          }
        }
        for (int i = 0; i < n; ++i) {
          FirstHit first;
          const Color c = hits[i].geomId == UINT32_MAX
                              ? scene.render.background
                              : integrator.shade(frames[i], hits[i], 0, 1.f, counts, &first, direct[i]);
          acc[i].add(c, first, first.hit ? first.t * dot(rays[i].dir, camera.forward()) : 0.f, ps[i]);
        }
      }
      for (int i = 0; i < n; ++i) acc[i].store(film, film.index(xs[i], ys[i]), spp);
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
