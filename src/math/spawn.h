#pragma once
// The one rule for where secondary rays start, so that a spawned ray never re-hits the
// surface it leaves (shadow acne, speckled mirrors and glass).
//
// Scheme: offset the origin along the geometric normal, toward the side the new ray
// travels, by a distance proportional to the magnitude of the hit point's coordinates.
// A hit point computed in float as o + t*d carries an absolute error of a few ulps of the
// largest coordinate involved (|o|, |t*d|, |p|); an offset of kRelative times that
// magnitude clears it at every scale, from scenes of 1e-4 units to 1e6 units from the
// origin, while staying far below any feature a scene at that scale can resolve.
// kAbsolute guards hit points at the origin itself, where relative error degenerates.
#include "math/vec.h"

namespace lumina {

struct SpawnOffset {
  static constexpr float kRelative = 1.0f / (1 << 17);  // ~7.6e-6, ~64 float ulps
  static constexpr float kAbsolute = 1e-30f;
};

// Error magnitude of a hit point p reached at distance t along a ray from org.
inline float hitPointErrorScale(const Vec3f& p, const Vec3f& org, float tTimesDirLen) {
  return std::max(maxComponent(vabs(p)), std::max(maxComponent(vabs(org)), tTimesDirLen));
}

// How far a spawned ray's origin moves off a hit point of that error scale.
inline float spawnOffsetSize(float errorScale) {
  return SpawnOffset::kRelative * errorScale + SpawnOffset::kAbsolute;
}

// Origin for a ray leaving p in direction dir; n is the unit geometric normal (any side).
// Always inlined: it runs for every secondary and shadow ray, and as a call its result
// comes back through the stack. (p + n * -eps is bit for bit p - n * eps.)
[[gnu::always_inline]] inline Vec3f offsetRayOriginUnit(const Vec3f& p, const Vec3f& n, const Vec3f& dir,
                                                        float errorScale) {
  const float eps = spawnOffsetSize(errorScale);
  return p + n * (dot(dir, n) >= 0.f ? eps : -eps);
}

}  // namespace lumina
