#pragma once
#include <cstdint>

#include "math/ray.h"

namespace lumina {

// Rays traced, by kind. Each tile keeps its own and they are summed at the end, so the
// hot loop never touches a shared counter.
struct RayCounts {
  uint64_t byKind[size_t(RayKind::Count)] = {};
  // Camera samples per pixel: how many pixels, their samples, and the most any one took
  // (adaptive sampling makes them differ).
  uint64_t pixels = 0, pixelSamples = 0;
  uint32_t maxPixelSamples = 0;
  void addPixel(uint32_t samples) { addPixels(1, samples); }
  // n pixels of `samples` each.
  void addPixels(uint32_t n, uint32_t samples) {
    if (n == 0) return;
    pixels += n;
    pixelSamples += uint64_t(n) * samples;
    if (samples > maxPixelSamples) maxPixelSamples = samples;
  }
  void add(RayKind k) { ++byKind[size_t(k)]; }
  void add(RayKind k, uint64_t n) { byKind[size_t(k)] += n; }
  uint64_t operator[](RayKind k) const { return byKind[size_t(k)]; }
  uint64_t total() const {
    uint64_t t = 0;
    for (uint64_t n : byKind) t += n;
    return t;
  }
  RayCounts& operator+=(const RayCounts& o) {
    for (size_t i = 0; i < size_t(RayKind::Count); ++i) byKind[i] += o.byKind[i];
    pixels += o.pixels;
    pixelSamples += o.pixelSamples;
    if (o.maxPixelSamples > maxPixelSamples) maxPixelSamples = o.maxPixelSamples;
    return *this;
  }
};

}  // namespace lumina
