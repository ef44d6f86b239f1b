#pragma once
#include <cstdint>

#include "math/vec.h"

namespace lumina {

// Kinds of rays, counted separately in the render summary.
enum class RayKind : uint8_t { Primary = 0, Shadow, Reflection, Refraction, Count };

struct Ray {
  Vec3f org;
  Vec3f dir;  // need not be normalized; t is measured in units of |dir|
  float tnear = 0.f;
  float tfar = INFINITY;
  RayKind kind = RayKind::Primary;  // bookkeeping only: intersectors ignore it
};

}  // namespace lumina
