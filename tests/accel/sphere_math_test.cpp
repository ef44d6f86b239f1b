// The paired SSE2 sphere test must give sphereHitT<double>'s root, bit for bit, lane for
// lane: misses, grazing rays, origins inside, either root cut off by [tnear, tfar], NaN.
#include "accel/sphere_math.h"

#include <gtest/gtest.h>

#include <cstring>

#include "render/sampler.h"
#include "util/cpu.h"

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

// The AVX-512 form takes Embree's float lanes, 16 at a time, and must give
// sphereHitT<double>'s root of each: the same cases, from a centre and radius that are
// not exact in float's neighbourhood of the origins (the products round).
TEST(SphereMath, SixteenLanesInAvx512AreTheScalarRootsBitForBit) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "this CPU has no AVX-512";
  const Vec3d centre(Vec3f(0.3f, -1.7f, 3.1f));  // a scene's sphere: float data
  const double radius = double(1.73f);
  Pcg32 rng(5, 9);
  const auto u = [&] { return 2.0 * double(rng.uniform()) - 1.0; };
  long lanes = 0, differ = 0, hits = 0, misses = 0;
  for (int n = 0; n < 20000; ++n) {
    float ox[16], oy[16], oz[16], dx[16], dy[16], dz[16], tn[16], tf[16];
    double t[16];
    for (int k = 0; k < 16; ++k) {
      const int c = n * 16 + k;
      const double scale = (c % 3 == 0) ? 1.0 : (c % 3 == 1) ? 4.0 : 40.0;
      ox[k] = float(centre.x + scale * u()), oy[k] = float(centre.y + scale * u()),
      oz[k] = float(centre.z + scale * u());
      const Vec3d aim = centre + Vec3d(u(), u(), u()) * (radius * 1.3) - Vec3d(ox[k], oy[k], oz[k]);
      dx[k] = float(aim.x), dy[k] = float(aim.y), dz[k] = float(aim.z);
      tn[k] = (c % 5 == 0) ? 0.6f : 0.f;
      tf[k] = (c % 7 == 0) ? 0.9f : INFINITY;
      if (c % 1009 == 0) dx[k] = NAN;
      if (c % 1013 == 0) dy[k] = INFINITY;
    }
    sphereHitT16(centre, radius, ox, oy, oz, dx, dy, dz, tn, tf, t);
    for (int k = 0; k < 16; ++k) {
      const double s = sphereHitT(centre, radius, Vec3d(ox[k], oy[k], oz[k]), Vec3d(dx[k], dy[k], dz[k]), double(tn[k]),
                                  double(tf[k]));
      differ += std::isnan(s) ? !std::isnan(t[k]) : std::memcmp(&s, &t[k], sizeof s) != 0;
      (std::isnan(s) ? misses : hits) += 1;
      ++lanes;
    }
  }
  EXPECT_EQ(differ, 0) << "of " << lanes << " rays";
  EXPECT_GT(hits, lanes / 4);  // both outcomes common
  EXPECT_GT(misses, lanes / 4);
}

}  // namespace
}  // namespace lumina
