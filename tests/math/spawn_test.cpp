#include "math/spawn.h"

#include <gtest/gtest.h>

namespace lumina {
namespace {

TEST(Spawn, OffsetsTowardTheSideTheRayLeavesBy) {
  const Vec3f p(0, 0, 0), n(0, 0, 1);
  EXPECT_GT(offsetRayOriginUnit(p, n, {0, 0.3f, 1}, 1.f).z, 0.f);
  EXPECT_LT(offsetRayOriginUnit(p, n, {0, 0.3f, -1}, 1.f).z, 0.f);
  // The orientation of the normal given does not matter, only the ray's side.
  EXPECT_GT(offsetRayOriginUnit(p, -n, {0, 0.3f, 1}, 1.f).z, 0.f);
}

TEST(Spawn, OffsetScalesWithCoordinateMagnitude) {
  // Far from the origin a float ulp is large; the offset must exceed it there and stay
  // tiny near the origin.
  for (float scale : {1e-4f, 1.f, 1e3f, 1e6f}) {
    const Vec3f p(scale, scale, scale);
    const Vec3f o = offsetRayOriginUnit(p, {0, 0, 1}, {0, 0, 1}, hitPointErrorScale(p, Vec3f(0.f), scale));
    const float ulp = std::nextafter(scale, INFINITY) - scale;
    EXPECT_GT(o.z - p.z, 8 * ulp) << scale;
    EXPECT_LT(o.z - p.z, 1e-4f * scale) << scale;
  }
}

}  // namespace
}  // namespace lumina
