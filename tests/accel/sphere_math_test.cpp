// The paired SSE2 sphere test must give sphereHitT<double>'s root, bit for bit, lane for
// lane: misses, grazing rays, origins inside, either root cut off by [tnear, tfar], NaN.
#include "accel/sphere_math.h"

#include <gtest/gtest.h>

#include <cstring>

#include "render/sampler.h"

namespace lumina {
namespace {

TEST(SphereMath, PairedRootsAreTheScalarRootsBitForBit) {
  const Vec3d centre(0.25, -1.5, 3.0);
  const double radius = 1.75;
  Pcg32 rng(3, 5);
  const auto u = [&] { return 2.0 * double(rng.uniform()) - 1.0; };
  long pairs = 0, differ = 0, hits = 0, misses = 0;
  for (int n = 0; n < 200000; ++n) {
    double ox[2], oy[2], oz[2], dx[2], dy[2], dz[2], tn[2], tf[2], t[2];
    for (int k = 0; k < 2; ++k) {
      // Origins inside, near and far; directions toward the sphere, past it, or away.
      const double scale = (n % 3 == 0) ? 1.0 : (n % 3 == 1) ? 4.0 : 40.0;
      ox[k] = centre.x + scale * u(), oy[k] = centre.y + scale * u(), oz[k] = centre.z + scale * u();
      const Vec3d aim = centre + Vec3d(u(), u(), u()) * (radius * 1.3) - Vec3d(ox[k], oy[k], oz[k]);
      dx[k] = float(aim.x), dy[k] = float(aim.y), dz[k] = float(aim.z);  // rays' directions are floats
      tn[k] = (n % 5 == 0) ? 0.6 : 0.0;
      tf[k] = (n % 7 == 0) ? 0.9 : INFINITY;
      if (n % 1009 == 0 && k == 1) dx[k] = NAN;
    }
    sphereHitTPair(centre, radius, ox, oy, oz, dx, dy, dz, tn, tf, t);
    for (int k = 0; k < 2; ++k) {
      const double s = sphereHitT(centre, radius, Vec3d(ox[k], oy[k], oz[k]), Vec3d(dx[k], dy[k], dz[k]), tn[k], tf[k]);
      differ += std::isnan(s) ? !std::isnan(t[k]) : std::memcmp(&s, &t[k], sizeof s) != 0;
      (std::isnan(s) ? misses : hits) += 1;
    }
    ++pairs;
  }
  EXPECT_EQ(differ, 0) << "of " << 2 * pairs << " rays";
  EXPECT_GT(hits, pairs / 4);  // both outcomes common
  EXPECT_GT(misses, pairs / 4);
}

}  // namespace
}  // namespace lumina
