#include "accel/embree_accel.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cstring>
#include <random>

#include "support/test_scenes.h"

namespace lumina {
namespace {

using test::addSphere;
using test::addTriangle;
using test::emptyScene;

using test::ray;

// Ulps of a hit distance that Embree's reciprocal-based division may be off by.
constexpr float kReciprocalUlps = 4.f;

class TriangleHits : public ::testing::Test {
 protected:
  void SetUp() override { addTriangle(scene, {-1, -1, 0}, {1, -1, 0}, {0, 1, 0}); }
  Scene scene = emptyScene();
};

TEST_F(TriangleHits, HitsInsideAtTheExactDistance) {
  const EmbreeAccel accel(scene);
  Hit hit;
  ASSERT_TRUE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}), hit));
  // Every operand is a small integer, but Embree divides by a reciprocal: on AVX2 an
  // approximation refined by one Newton step, within about 2 ulps of 1/x (exact here on
  // AVX-512, seen 1 ulp off on an AVX2 EPYC). So t is 5 to a few ulps.
  EXPECT_NEAR(hit.t, 5.f, kReciprocalUlps * 5.f * FLT_EPSILON);
  EXPECT_EQ(hit.geomId, 0u);
  EXPECT_EQ(hit.primId, 0u);
  // (0,0,0) = a + u (b - a) + v (c - a) gives u = 1/4, v = 1/2; Embree's barycentrics
  // come from a few float products and one division, so within a few ulps.
  EXPECT_NEAR(hit.u, 0.25f, 4e-7f);
  EXPECT_NEAR(hit.v, 0.5f, 4e-7f);
  EXPECT_TRUE(accel.occluded(ray({0, 0, 5}, {0, 0, -1})));
}

TEST_F(TriangleHits, MissesOutside) {
  const EmbreeAccel accel(scene);
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray({2, 0, 5}, {0, 0, -1}), hit));
  EXPECT_FALSE(accel.intersect(ray({0, 1.01f, 5}, {0, 0, -1}), hit));
  EXPECT_FALSE(accel.occluded(ray({2, 0, 5}, {0, 0, -1})));
}

TEST_F(TriangleHits, MissesTrianglesBehindTheOrigin) {
  const EmbreeAccel accel(scene);
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray({0, 0, -5}, {0, 0, -1}), hit));
  EXPECT_FALSE(accel.occluded(ray({0, 0, -5}, {0, 0, -1})));
}

TEST_F(TriangleHits, MissesParallelRays) {
  const EmbreeAccel accel(scene);
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray({-5, 0, 1}, {1, 0, 0}), hit));  // above the plane
  EXPECT_FALSE(accel.intersect(ray({-5, 0, 0}, {1, 0, 0}), hit));  // in the plane
}

TEST_F(TriangleHits, RespectsTheRayInterval) {
  const EmbreeAccel accel(scene);
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}, 0.f, 4.5f), hit));
  EXPECT_FALSE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}, 5.5f), hit));
  EXPECT_FALSE(accel.occluded(ray({0, 0, 5}, {0, 0, -1}, 0.f, 4.5f)));
}

TEST_F(TriangleHits, HitsFromBehindToo) {
  // Triangles are two-sided for intersection; shading decides what the back looks like.
  const EmbreeAccel accel(scene);
  Hit hit;
  ASSERT_TRUE(accel.intersect(ray({0, 0, -5}, {0, 0, 1}), hit));
  EXPECT_NEAR(hit.t, 5.f, kReciprocalUlps * 5.f * FLT_EPSILON);  // as HitsInsideAtTheExactDistance
}

class SphereHits : public ::testing::Test {
 protected:
  void SetUp() override { addSphere(scene, {0, 0, 0}, 1.f); }
  Scene scene = emptyScene();
};

TEST_F(SphereHits, HitsFromOutsideAtTheNearRoot) {
  const EmbreeAccel accel(scene);
  Hit hit;
  ASSERT_TRUE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}), hit));
  EXPECT_EQ(hit.t, 4.f);
  EXPECT_EQ(hit.geomId, accel.sphereGeomId());
  EXPECT_EQ(hit.primId, 0u);
  EXPECT_GT(hit.ng.z, 0.f);
}

TEST_F(SphereHits, HitsFromInsideAtTheFarRoot) {
  const EmbreeAccel accel(scene);
  Hit hit;
  ASSERT_TRUE(accel.intersect(ray({0, 0, 0}, {0, 0, 1}), hit));
  EXPECT_EQ(hit.t, 1.f);
  ASSERT_TRUE(accel.intersect(ray({0, 0, 0.5f}, {0, 0, -1}), hit));
  EXPECT_EQ(hit.t, 1.5f);
}

TEST_F(SphereHits, TangentRayTouchesOnce) {
  const EmbreeAccel accel(scene);
  Hit hit;
  // x = 1 exactly: the discriminant is exactly zero, one (double) root at t = 5.
  ASSERT_TRUE(accel.intersect(ray({1, 0, 5}, {0, 0, -1}), hit));
  EXPECT_EQ(hit.t, 5.f);
  EXPECT_FALSE(accel.intersect(ray({1.0001f, 0, 5}, {0, 0, -1}), hit));
  EXPECT_FALSE(accel.occluded(ray({1.0001f, 0, 5}, {0, 0, -1})));
}

TEST_F(SphereHits, MissesBehindAndBeyondTfar) {
  const EmbreeAccel accel(scene);
  Hit hit;
  EXPECT_FALSE(accel.intersect(ray({0, 0, 5}, {0, 0, 1}), hit));
  EXPECT_FALSE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}, 0.f, 3.9f), hit));
  EXPECT_TRUE(accel.occluded(ray({0, 0, 5}, {0, 0, -1}, 0.f, 4.1f)));
  EXPECT_FALSE(accel.occluded(ray({0, 0, 5}, {0, 0, -1}, 0.f, 3.9f)));
}

// The batch (packet) queries give exactly what single-ray queries give, ray by ray.
void expectBatchesMatchSingleRays(const EmbreeAccel& accel, const std::vector<Ray>& rays) {
  std::vector<Hit> hits(rays.size());
  std::unique_ptr<bool[]> blocked(new bool[rays.size()]);
  accel.intersect(rays.data(), hits.data(), rays.size());
  accel.occluded(rays.data(), blocked.get(), rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    Hit single;
    const bool any = accel.intersect(rays[i], single);
    EXPECT_EQ(any, hits[i].geomId != UINT32_MAX) << i;
    EXPECT_EQ(any, blocked[i]) << i;
    if (any) {
      EXPECT_EQ(single.t, hits[i].t) << i;
      EXPECT_EQ(single.primId, hits[i].primId) << i;
    }
  }
}

TEST(EmbreeAccel, ClosestOfSeveralPrimitivesAndBatchesMatchSingleRays) {
  Scene scene = emptyScene();
  addSphere(scene, {0, 0, 0}, 1.f);
  addTriangle(scene, {-1, -1, 2}, {1, -1, 2}, {0, 1, 2});
  const EmbreeAccel accel(scene);
  Hit hit;
  ASSERT_TRUE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}), hit));
  // The triangle at z = 2 is in front of the sphere at z = 1 (t to Embree's reciprocal's rounding).
  EXPECT_NEAR(hit.t, 3.f, kReciprocalUlps * 3.f * FLT_EPSILON);
  EXPECT_EQ(hit.geomId, 0u);

  std::vector<Ray> rays;
  for (int i = 0; i < 50; ++i) rays.push_back(ray({-2.5f + 0.1f * float(i), 0.1f, 5}, {0, 0, -1}));
  expectBatchesMatchSingleRays(accel, rays);
}

TEST(EmbreeAccel, PacketsMatchSingleRaysInEveryMode) {
  // Packets and single rays must agree whatever the scene flags (robust, compact), or
  // the image would depend on how pixels are grouped.
  Scene s = emptyScene();
  addSphere(s, {0.f, 0.1f, 0.f}, 0.05f);
  addTriangle(s, {-1, 0, -1}, {1, 0, -1}, {0, 0.2f, 1});
  for (bool robust : {false, true})
    for (bool compact : {false, true}) {
      AccelOptions o;
      o.robust = robust;
      o.compact = compact;
      const EmbreeAccel accel(s, o);
      std::vector<Ray> rays;
      for (int i = 0; i < 64; ++i)
        rays.push_back(
            ray({0.01f * float(i % 8) - 0.04f, 0.1f, 3}, normalize(Vec3f(0.02f * float(i / 8) - 0.08f, -0.03f, -1))));
      SCOPED_TRACE(std::string("robust ") + (robust ? "on" : "off") + ", compact " + (compact ? "on" : "off"));
      expectBatchesMatchSingleRays(accel, rays);
    }
}

// Where Embree emulates 16-wide packets (AVX2 CPUs), a packet goes to it as two 8-wide
// halves (AccelOptions::packetHalves): in every live lane, what Embree writes (the distance, the hit's
// normal, barycentrics and ids) must be the whole packet's bits, for any set of live
// lanes (a dead half, one lane, none), for closest hits and occlusion alike.
TEST(EmbreeAccel, PacketHalvesGiveTheWholePacketsHitsInEveryLiveLane) {
  Scene s = emptyScene();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> at(-1.f, 1.f);
  for (int i = 0; i < 200; ++i) {
    const Vec3f c(at(rng), at(rng), at(rng));
    addTriangle(s, c, c + Vec3f(0.3f * at(rng), 0.3f * at(rng), 0.1f), c + Vec3f(0.1f, 0.3f * at(rng), 0.3f * at(rng)));
  }
  addSphere(s, {0.2f, -0.1f, 0.3f}, 0.25f);
  AccelOptions whole;
  whole.packetHalves = false;
  const EmbreeAccel halves(s), wholes(s, whole);
  if (!halves.packetHalves()) GTEST_SKIP() << "Embree runs 16-wide packets natively here";
  ASSERT_FALSE(wholes.packetHalves());
  int differ = 0, hits = 0, packets = 0;
  for (int n = 0; n < 600; ++n) {
    ++packets;
    RayPacket a;
    const Vec3f org(0.2f * at(rng), 0.2f * at(rng), 4.f);
    LaneMask valid;
    const int pattern = n % 4;  // both halves, the first only, the second only, random lanes
    for (int k = 0; k < kPacketLanes; ++k) {
      a.setRay(k, ray(org, normalize(Vec3f(0.3f * at(rng), 0.3f * at(rng), -1.f))));
      const bool live = pattern == 0 ? true : pattern == 1 ? k < 8 : pattern == 2 ? k >= 8 : at(rng) > 0.6f;
      valid[k] = live ? -1 : 0;
    }
    RayPacket b, c, d;
    std::memcpy(static_cast<void*>(&b), &a, sizeof a);
    std::memcpy(static_cast<void*>(&c), &a, sizeof a);
    std::memcpy(static_cast<void*>(&d), &a, sizeof a);
    halves.intersectPacket(a, valid);
    wholes.intersectPacket(b, valid);
    halves.occludedPacket(c, valid);
    wholes.occludedPacket(d, valid);
    // Live lanes only: Embree's 16-wide emulation writes results into dead lanes too.
    const auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    for (int k = 0; k < kPacketLanes; ++k) {
      if (!valid[k]) continue;
      bool ok = same(a.tfar[k], b.tfar[k]) && same(a.geomId[k], b.geomId[k]) && same(a.primId[k], b.primId[k]) &&
                same(a.instId[k], b.instId[k]) && same(c.tfar[k], d.tfar[k]);
      if (a.geomId[k] != UINT32_MAX)
        ok = ok && same(a.ngX[k], b.ngX[k]) && same(a.ngY[k], b.ngY[k]) && same(a.ngZ[k], b.ngZ[k]) &&
             same(a.u[k], b.u[k]) && same(a.v[k], b.v[k]);
      differ += !ok;
      hits += a.geomId[k] != UINT32_MAX;
    }
  }
  EXPECT_EQ(differ, 0) << "of the live lanes of " << packets << " packets";
  EXPECT_GT(hits, 1000);  // the rays do hit
}
}  // namespace
}  // namespace lumina
