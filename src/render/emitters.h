#pragma once
// Emitters as area lights: every mesh triangle whose material has an emission (MTL Ke,
// JSON "emission"), chosen in proportion to its power (area times the luminance of its
// radiance) and sampled uniformly over its area. Emission leaves the front side only
// (counter-clockwise winding), as with pbrt's and Mitsuba's area lights. Found once per
// render from the scene, in render space.
#include <cstdint>
#include <vector>

#include "scene/scene.h"

namespace lumina {

// A point on an emitter and the density with which it was chosen, per unit area of all
// emitters together.
struct EmitterPoint {
  Vec3f p;
  Vec3f n;  // unit
  Color radiance;
  float pdfArea;
};

class Emitters {
 public:
  explicit Emitters(const Scene& scene);

  bool empty() const { return tris_.empty(); }
  size_t triangles() const { return tris_.size(); }
  double totalArea() const { return area_; }

  // The point for (u0, u1, u2) in [0, 1)^3: u0 picks the triangle (so strata in u0 are
  // strata of power), u1 and u2 the point on it.
  void sample(float u0, float u1, float u2, EmitterPoint& out) const;

 private:
  struct Triangle {
    Vec3f p0, e1, e2, n;
    float area;
    Color radiance;
  };
  std::vector<Triangle> tris_;
  std::vector<double> cdf_;  // cumulative power, normalized; the last is 1
  std::vector<float> pdf_;   // per triangle: its share of the power over its area
  double area_ = 0;
};

// The n emitter samples of a shading point, a Latin hypercube: sample k's u0 lies in
// stratum k of n (a stratum of the emitters' power, so each triangle gets its share),
// and its u1 and u2 in strata (a k + b) mod n, with a coprime to n and b drawn per point,
// which makes every sample's u1 and u2 uniform (the estimate stays unbiased) while each
// dimension stays stratified. The draws are a hash of the shading point's seed (from its
// pixel, sample and path: LocalFrame::seed) and k, so they depend on nothing else: not on
// threads or tiles, nor on the last bits of a hit point (Embree and the reference then
// draw the same samples).
// A 32-bit mix (the "lowbias32" finalizer: every input bit affects every output bit), for
// seeds. Inline: the tile loop seeds every sample and every branch with it.
inline uint32_t mixBits(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

class EmitterPattern {
 public:
  explicit EmitterPattern(int n);
  int count() const { return n_; }
  void uniforms(uint32_t seed, uint32_t k, float out[3]) const;

 private:
  int n_;
  std::vector<uint32_t> multipliers_;  // coprime with n
};

}  // namespace lumina
