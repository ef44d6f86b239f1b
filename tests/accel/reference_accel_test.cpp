#include "accel/reference_accel.h"

#include <gtest/gtest.h>

#include "accel/cramer.h"
#include "render/sampler.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using test::addSphere;
using test::addTriangle;
using test::emptyScene;

using test::ray;

template <typename T>
class ReferenceTest : public ::testing::Test {};
using Precisions = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ReferenceTest, Precisions);

TYPED_TEST(ReferenceTest, CramerMatchesTheHandSolution) {
  using T = TypeParam;
  const Vec3<T> a(-1, -1, 0), b(1, -1, 0), c(0, 1, 0);
  TriangleHit<T> h;
  // (0,0,0) = a + beta (b - a) + gamma (c - a): beta = 1/4, gamma = 1/2, from t = 5.
  ASSERT_TRUE(intersectTriangleCramer(Vec3<T>(0, 0, 5), Vec3<T>(0, 0, -1), a, b, c, T(0), T(INFINITY), h));
  EXPECT_EQ(h.t, T(5));
  EXPECT_EQ(h.beta, T(0.25));
  EXPECT_EQ(h.gamma, T(0.5));
  // Outside, behind the origin, parallel, beyond tfar.
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(2, 0, 5), Vec3<T>(0, 0, -1), a, b, c, T(0), T(INFINITY), h));
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(0, 0, -5), Vec3<T>(0, 0, -1), a, b, c, T(0), T(INFINITY), h));
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(-5, 0, 1), Vec3<T>(1, 0, 0), a, b, c, T(0), T(INFINITY), h));
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(-5, 0, 0), Vec3<T>(1, 0, 0), a, b, c, T(0), T(INFINITY), h));
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(0, 0, 5), Vec3<T>(0, 0, -1), a, b, c, T(0), T(4.5), h));
}

TYPED_TEST(ReferenceTest, CramerEdgesAreExclusiveAndDegenerateTrianglesMiss) {
  using T = TypeParam;
  const Vec3<T> a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  TriangleHit<T> h;
  // Exactly on the edge a-b (gamma = 0): the method's strict inequalities reject it.
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(0.5, 0, 1), Vec3<T>(0, 0, -1), a, b, c, T(0), T(INFINITY), h));
  // Collinear vertices: M = 0, never a NaN hit.
  EXPECT_FALSE(
      intersectTriangleCramer(Vec3<T>(0.5, 0, 1), Vec3<T>(0, 0, -1), a, b, Vec3<T>(2, 0, 0), T(0), T(INFINITY), h));
  EXPECT_FALSE(intersectTriangleCramer(Vec3<T>(0.5, 0, 1), Vec3<T>(0, 0, -1), a, a, c, T(0), T(INFINITY), h));
}

TYPED_TEST(ReferenceTest, SpheresOutsideInsideTangent) {
  Scene s = emptyScene();
  addSphere(s, {0, 0, 0}, 1.f);
  const ReferenceAccel<TypeParam> accel(s);
  Hit h;
  ASSERT_TRUE(accel.intersect(ray({0, 0, 5}, {0, 0, -1}), h));
  EXPECT_EQ(h.t, 4.f);
  ASSERT_TRUE(accel.intersect(ray({0, 0, 0}, {0, 0, 1}), h));
  EXPECT_EQ(h.t, 1.f);
  ASSERT_TRUE(accel.intersect(ray({1, 0, 5}, {0, 0, -1}), h));
  EXPECT_EQ(h.t, 5.f);
  EXPECT_FALSE(accel.intersect(ray({1.0001f, 0, 5}, {0, 0, -1}), h));
  EXPECT_TRUE(accel.occluded(ray({0, 0, 5}, {0, 0, -1}, 0.f, 4.1f)));
  EXPECT_FALSE(accel.occluded(ray({0, 0, 5}, {0, 0, -1}, 0.f, 3.9f)));
}

TYPED_TEST(ReferenceTest, BvhFindsExactlyWhatBruteForceFinds) {
  // A few hundred triangles and spheres scattered at random; random rays through them.
  Scene s = emptyScene();
  Pcg32 rng(7, 1);
  auto u = [&] { return rng.uniform() * 10.f - 5.f; };
  for (int i = 0; i < 300; ++i) {
    const Vec3f p(u(), u(), u());
    addTriangle(s, p, p + Vec3f(u(), u(), u()) * 0.2f, p + Vec3f(u(), u(), u()) * 0.2f);
  }
  for (int i = 0; i < 20; ++i) addSphere(s, {u(), u(), u()}, 0.1f + 0.05f * rng.uniform());
  ReferenceOptions brute;
  brute.bruteForce = true;
  const ReferenceAccel<TypeParam> bvh(s), all(s, brute);
  EXPECT_GT(bvh.nodeCount(), 50u);
  size_t hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Ray r = ray({u(), u(), u()}, normalize(Vec3f(u(), u(), u())));
    Hit a, b;
    const bool ha = bvh.intersect(r, a), hb = all.intersect(r, b);
    ASSERT_EQ(ha, hb) << i;
    ASSERT_EQ(bvh.occluded(r), all.occluded(r)) << i;
    if (!ha) continue;
    ++hits;
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.geomId, b.geomId);
    EXPECT_EQ(a.primId, b.primId);
  }
  EXPECT_GT(hits, 1000u);  // the comparison saw plenty of hits
}

TEST(ReferenceAccel, AllHitsListsEveryCrossing) {
  Scene s = emptyScene();
  addSphere(s, {0, 0, 0}, 1.f);
  addTriangle(s, {-2, -2, 3}, {2, -2, 3}, {0, 2, 3});
  const ReferenceAccel<double> accel(s);
  std::vector<Hit> hits;
  accel.allHits(ray({0, 0, 5}, {0, 0, -1}), hits);
  // The triangle, and the sphere's near root (the analytic intersector reports the
  // nearest root in the interval, as a closest-hit query would).
  EXPECT_EQ(hits.size(), 2u);
}

}  // namespace
}  // namespace lumina
