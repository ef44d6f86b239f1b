// The 16-lane shadow tests must decide, lane for lane, exactly what the scalar
// WhittedIntegrator::shadowTest decides: the same rejections, the same contribution and
// light-pass terms, the same shadow ray, bit for bit (the renderer uses one for lights and
// the other for emitter samples, and the image must not depend on which).
#include "render/light_lanes.h"

#include <gtest/gtest.h>

#include <cstring>

#include "render/features.h"
#include "render/sampler.h"
#include "support/test_scenes.h"
#include "util/cpu.h"

namespace lumina {
namespace {

using namespace test;

struct NoAccel {};  // shadowTest traces nothing

template <class T>
bool sameBits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

Vec3f unitVector(Pcg32& rng) {
  for (;;) {
    const Vec3f v(2.f * rng.uniform() - 1.f, 2.f * rng.uniform() - 1.f, 2.f * rng.uniform() - 1.f);
    const float l2 = dot(v, v);
    if (l2 > 1e-4f && l2 <= 1.f) return normalize(v);
  }
}

using ShadowKernel = int (*)(const FrameLanes&, const Light&, RayPacket&, ColorLanes&, LightTerms*, int*);

// Runs `kernel` on 3000 packets of random shading points against three lights and holds
// every lane to shadowTest. A third of the packets give all their lanes one material:
// the kernels square a shared whole exponent in SIMD, and mixed packets take another path.
void expectScalarDecisions(ShadowKernel kernel) {
  Scene s = emptyScene();
  addSphere(s, {0, 0, 0}, 1.f);
  // Whole exponents of several bit patterns (1, 10, 300 and the largest wholePower
  // takes), one past that bound, fractional and no specular exponents; no specular at
  // all; unlit.
  std::vector<uint32_t> materials;
  for (float shininess : {10.f, 300.f, 7.5f, 0.f, 1.f, 65536.f, 65537.f}) {
    Material m;
    m.diffuse = {0.3f, 0.55f, 0.7f};
    m.specular = {0.4f, 0.2f, 0.1f};
    m.shininess = shininess;
    materials.push_back(addMaterial(s, m));
  }
  Material matte;
  matte.specular = Color(0.f);
  materials.push_back(addMaterial(s, matte));
  Material unlit;
  unlit.unlit = true;
  materials.push_back(addMaterial(s, unlit));
  Light falloff = pointLight({1.5f, 2.25f, -0.7f}, 3.f);
  falloff.falloff = {1.f, 0.3f, 0.05f};
  s.lights = {falloff, pointLight({-2.f, 0.5f, 1.3f}, 1.7f), directionalLight({0.3f, -0.8f, 0.52f}, 0.9f)};
  s.lights[2].direction = normalize(s.lights[2].direction);
  const Features features = analyzeFeatures(s, {});
  const NoAccel accel;
  const WhittedIntegrator<NoAccel> integrator(s, accel, features);

  Pcg32 rng(7, 11);
  long lanes = 0, live = 0, rejected = 0, differ = 0;
  LocalFrame frames[16];
  for (int packet = 0; packet < 3000; ++packet) {
    FrameLanes f;
    bool hit[16];
    for (int k = 0; k < 16; ++k) {
      hit[k] = rng.uniform() < 0.9f;
      if (!hit[k]) {
        f.clear(k);
        continue;
      }
      LocalFrame& fr = frames[k];
      fr.sp.p = Vec3f(6.f * rng.uniform() - 3.f, 6.f * rng.uniform() - 3.f, 6.f * rng.uniform() - 3.f);
      if (packet % 97 == 0 && k == 3) fr.sp.p = s.lights[0].position;  // at the light: no direction
      if (packet % 79 == 0 && k == 9) fr.sp.p = Vec3f(3e38f, -3e38f, 3e38f);  // an infinite distance to a light
      fr.sp.ng = unitVector(rng);
      fr.sp.n = normalize(fr.sp.ng + unitVector(rng) * 0.4f);
      if (dot(fr.sp.n, fr.sp.ng) < 0.f) fr.sp.n = -fr.sp.n;
      if (packet % 89 == 0 && k == 5) fr.sp.n = Vec3f(NAN, 0.f, 1.f);  // NaN lanes must go the same way
      fr.sp.errorScale = std::max(maxComponent(vabs(fr.sp.p)), 5.f * rng.uniform());
      const uint32_t pick = packet % 3 == 0 ? uint32_t(packet / 3) : rng.next();
      const Material& m = s.materials[materials[size_t(pick % materials.size())]];
      fr.sp.material = &m;
      fr.sp.shading = &m;
      fr.d = unitVector(rng);
      fr.entering = dot(fr.d, fr.sp.ng) < 0.f;
      fr.ngFacing = fr.entering ? fr.sp.ng : -fr.sp.ng;
      fr.nFacing = fr.entering ? fr.sp.n : -fr.sp.n;
      f.set(k, fr);
    }
    for (size_t l = 0; l < s.lights.size(); ++l) {
      ASSERT_TRUE(integrator.lightActive(l));
      RayPacket rays;
      ColorLanes contribution;
      LightTerms terms[16];
      int mask[16];
      const int count = kernel(f, s.lights[l], rays, contribution, terms, mask);
      int counted = 0;
      for (int k = 0; k < 16; ++k) {
        counted += mask[k] != 0;
        if (!hit[k]) {
          differ += mask[k] != 0;
          continue;
        }
        ++lanes;
        Ray ray;
        Color c;
        LightTerms t;
        const bool on = integrator.shadowTest(frames[k], l, ray, c, &t);
        if (on != (mask[k] != 0)) {
          ++differ;
          continue;
        }
        if (!on) {
          ++rejected;
          continue;
        }
        ++live;
        const Ray lane = rays.ray(k);
        differ += !sameBits(c, contribution.at(k)) || !sameBits(t.diffuse, terms[k].diffuse) ||
                  !sameBits(t.specular, terms[k].specular) || !sameBits(ray.org, lane.org) ||
                  !sameBits(ray.dir, lane.dir) || !sameBits(ray.tfar, lane.tfar) || ray.tnear != lane.tnear;
      }
      EXPECT_EQ(count, counted);
    }
  }
  EXPECT_EQ(differ, 0) << "of " << lanes << " lanes";
  // Both outcomes are common, so both paths were compared.
  EXPECT_GT(live, lanes / 5);
  EXPECT_GT(rejected, lanes / 5);
}

TEST(LightLanes, SixteenLanesDecideAsTheScalarShadowTestBitForBit) { expectScalarDecisions(shadowTestLanes); }

TEST(LightLanes, AndSoDoesTheAvx2Form) {
  if (!cpuHasAvx2()) GTEST_SKIP() << "this CPU has no AVX2";
  expectScalarDecisions(shadowTestLanes8);
}

TEST(LightLanes, AndSoDoesTheAvx512Form) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "this CPU has no AVX-512";
  expectScalarDecisions(shadowTestLanes512);
}

}  // namespace
}  // namespace lumina
