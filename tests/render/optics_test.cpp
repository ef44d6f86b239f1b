#include "render/optics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "render/blinn_phong.h"
#include "render/sampler.h"

namespace lumina {
namespace {

TEST(Reflect, MirrorsAboutTheNormal) {
  // 45 degrees onto the floor: (1,-1,0) -> (1,1,0), exactly.
  EXPECT_EQ(reflect(Vec3f(1, -1, 0), Vec3f(0, 1, 0)), Vec3f(1, 1, 0));
  // Head-on comes straight back.
  EXPECT_EQ(reflect(Vec3f(0, 0, -1), Vec3f(0, 0, 1)), Vec3f(0, 0, 1));
}

TEST(Refract, ObeysSnellsLaw) {
  const float etaFrom = 1.f, etaTo = 1.5f;
  for (float degrees : {0.f, 10.f, 30.f, 45.f, 60.f, 80.f, 89.f}) {
    const float th = degrees * float(M_PI) / 180.f;
    const Vec3f d(std::sin(th), -std::cos(th), 0);
    const Refraction r = refract(d, {0, 1, 0}, etaFrom, etaTo);
    ASSERT_FALSE(r.total);
    const float sinT = r.dir.x;  // the transmitted ray's sine against the normal
    // n1 sin(i) = n2 sin(t), to float rounding of a handful of operations
    EXPECT_NEAR(etaFrom * std::sin(th), etaTo * sinT, 2e-6f) << degrees;
    EXPECT_LT(r.dir.y, 0.f);  // it continues through the surface
    EXPECT_NEAR(length(r.dir), 1.f, 1e-6f);
  }
}

TEST(Refract, HeadOnPassesStraightThrough) {
  const Refraction r = refract({0, -1, 0}, {0, 1, 0}, 1.f, 1.5f);
  ASSERT_FALSE(r.total);
  EXPECT_EQ(r.dir, Vec3f(0, -1, 0));
}

TEST(Refract, TotalInternalReflectionBeyondTheCriticalAngle) {
  // Glass to air: critical angle asin(1/1.5) = 41.81 degrees.
  const float critical = std::asin(1.f / 1.5f);
  auto at = [](float th) { return Vec3f(std::sin(th), -std::cos(th), 0); };
  EXPECT_FALSE(refract(at(critical - 0.01f), {0, 1, 0}, 1.5f, 1.f).total);
  EXPECT_TRUE(refract(at(critical + 0.01f), {0, 1, 0}, 1.5f, 1.f).total);
  // Entering the denser medium never reflects totally, even at grazing incidence.
  EXPECT_FALSE(refract(at(1.5607f), {0, 1, 0}, 1.f, 1.5f).total);
}

TEST(BlinnPhong, MatchesTheFormulaForAKnownConfiguration) {
  Material m;
  m.diffuse = {0.5f, 0.25f, 1.f};
  m.specular = {1.f, 1.f, 1.f};
  m.shininess = 2.f;
  // Light straight above, viewer at 90 degrees to it: n.l = 1, h = (l+v)/|l+v| at 45
  // degrees to n, so n.h = 1/sqrt2 and (n.h)^2 = 1/2.
  const Vec3f n(0, 1, 0), l(0, 1, 0), v(1, 0, 0);
  const Color c = blinnPhong(m, n, l, v, Color(2.f));
  EXPECT_NEAR(c.x, 2.f * (0.5f + 0.5f), 1e-6f);
  EXPECT_NEAR(c.y, 2.f * (0.25f + 0.5f), 1e-6f);
  EXPECT_NEAR(c.z, 2.f * (1.f + 0.5f), 1e-6f);
}

// x^n correctly rounded: against powl (64-bit mantissa, far beyond what float can tell),
// on 10^6 random nh per exponent where the power is not cut, and every computed power
// within one ulp of glibc's powf (which misrounds some of them).
TEST(BlinnPhong, WholeSpecularPowersAreCorrectlyRounded) {
  Pcg32 rng(5, 7);
  size_t checked = 0, powfDiffers = 0;
  for (uint32_t n : {1u, 2u, 3u, 7u, 8u, 48u, 300u, 1000u, 4097u, 65536u}) {
    const float lowest = std::max(0.f, 1.f - kSpecularExponentCut / float(n));
    for (int k = 0; k < 1000000; ++k) {
      const float nh = lowest + (1.f - lowest) * rng.uniform();
      const float fast = specularPower(nh, float(n));
      if (float(n) * (1.f - nh) > kSpecularExponentCut) continue;  // cut: the test below covers it
      const float exact = float(powl((long double)nh, (long double)n));
      ASSERT_EQ(fast, exact) << "n " << n << " nh " << nh;
      const float viaPowf = std::pow(nh, float(n));
      ASSERT_LE(std::abs(fast - viaPowf), std::nextafter(exact, 2.f) - exact) << "n " << n << " nh " << nh;
      powfDiffers += fast != viaPowf;
      ++checked;
    }
  }
  EXPECT_GT(checked, 9000000u);
  EXPECT_GT(powfDiffers, 0u);  // the cases where the two differ were sampled: powf's misroundings
  // A fractional exponent still goes through powf.
  EXPECT_EQ(specularPower(0.75f, 2.5f), std::pow(0.75f, 2.5f));
}

// The skipped powers are those the bound proves negligible, and only those: on both sides
// of the cut, for shininess from 1 to 1000, the result is within kSpecularFloor of x^s.
TEST(BlinnPhong, SkippedSpecularPowersAreUnderTheStatedFloor) {
  int skipped = 0, computed = 0;
  for (float s : {1.f, 8.f, 48.f, 300.f, 1000.f}) {
    for (int k = 0; k <= 20000; ++k) {
      const float nh = float(k) / 20000.f;
      const float exact = float(powl((long double)nh, (long double)s)), fast = specularPower(nh, s);
      EXPECT_LE(std::abs(fast - exact), kSpecularFloor) << "s " << s << " nh " << nh;
      (fast == 0.f && exact > 0.f ? skipped : computed) += 1;
      if (fast != 0.f) {
        EXPECT_EQ(fast, exact);
      }
    }
  }
  // The cut does skip work: pows that powf does not underflow to 0 lie below the cut for
  // nh in (0.11, 0.646) at s = 48, (0.71, 0.943) at 300 and (0.90, 0.983) at 1000: about
  // 17,000 of the 20,001 steps per exponent.
  EXPECT_GT(skipped, 15000);
  EXPECT_GT(computed, 50000);
  // Just past the cut for s = 300 (1 - 17/300 = 0.94333): skipped, and truly negligible.
  EXPECT_EQ(specularPower(0.9433f, 300.f), 0.f);
  EXPECT_LT(std::pow(0.9433f, 300.f), kSpecularFloor);
  EXPECT_GT(specularPower(0.9434f, 300.f), 0.f);
  EXPECT_EQ(specularPower(0.5f, 0.f), 1.f);
}

// Four lanes at once must be specularPower lane for lane, bit for bit: one shared whole
// exponent (the SIMD squaring), mixed and fractional exponents (lane by lane), lanes not
// asked for (0), the cut, and nh NaN.
TEST(BlinnPhong, FourLanePowersAreTheScalarPowersBitForBit) {
  Pcg32 rng(17, 3);
  const float exponents[] = {1.f, 2.f, 8.f, 48.f, 300.f, 65536.f, 7.5f, 0.f, 70000.f};
  long lanes = 0, differ = 0, shared = 0;
  for (int n = 0; n < 200000; ++n) {
    float nh[4], s[4], power[4];
    int ok[4];
    const float common = exponents[rng.next() % std::size(exponents)];
    const bool mixed = n % 4 == 0;
    shared += !mixed;
    for (int k = 0; k < 4; ++k) {
      nh[k] = rng.uniform();
      if (n % 3 == 0) nh[k] = 1.f - nh[k] * 0.05f;  // near the highlight, past the cut
      if (n % 997 == 0 && k == 2) nh[k] = NAN;
      s[k] = mixed ? exponents[rng.next() % std::size(exponents)] : common;
      ok[k] = rng.uniform() < 0.8f ? -1 : 0;
    }
    specularPower4(nh, s, ok, power);
    for (int k = 0; k < 4; ++k, ++lanes) {
      const float want = ok[k] ? specularPower(nh[k], s[k]) : 0.f;
      differ += std::memcmp(&want, &power[k], sizeof want) != 0;
    }
  }
  EXPECT_EQ(differ, 0) << "of " << lanes;
  EXPECT_GT(shared, 100000);
}

TEST(BlinnPhong, NothingFromLightsBelowTheSurface) {
  Material m;
  m.specular = Color(1.f);
  EXPECT_EQ(blinnPhong(m, {0, 1, 0}, {0, -1, 0}, {0, 1, 0}, Color(1.f)), Color(0.f));
}

}  // namespace
}  // namespace lumina
