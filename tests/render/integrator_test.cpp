// Whitted shading on one-pixel scenes whose answer follows from the formulas by hand.
#include "render/integrator.h"

#include <gtest/gtest.h>

#include "render/face_normals.h"
#include "render/sampler.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using namespace test;

// A sphere of radius 1 at the origin seen head-on by the 1x1 camera at (0,0,5): the
// centre ray hits (0,0,1) with normal (0,0,1) and view vector (0,0,1).
Scene headOnSphere(const Material& m) {
  Scene s = emptyScene();
  addSphere(s, {0, 0, 0}, 1.f, addMaterial(s, m));
  return s;
}

Material plastic() {
  Material m;
  m.ambient = {0.5f, 0.5f, 0.5f};
  m.diffuse = {0.25f, 0.5f, 0.75f};
  m.specular = {0.125f, 0.125f, 0.125f};
  m.shininess = 10.f;
  return m;
}

TEST(Integrator, AmbientIsMaterialAmbientTimesSceneAmbient) {
  Scene s = headOnSphere(plastic());
  s.ambient = {0.5f, 0.25f, 1.f};
  EXPECT_EQ(pixel(renderScene(s).film, 0, 0), Color(0.25f, 0.125f, 0.5f));
}

TEST(Integrator, HeadOnLightGivesDiffusePlusFullSpecular) {
  Scene s = headOnSphere(plastic());
  s.lights.push_back(directionalLight({0, 0, -1}, 2.f));
  // n.l = 1 and n.h = 1: I = (kd + ks) * 2, all exact in binary.
  const Color c = pixel(renderScene(s).film, 0, 0);
  EXPECT_FLOAT_EQ(c.x, (0.25f + 0.125f) * 2.f);
  EXPECT_FLOAT_EQ(c.y, (0.5f + 0.125f) * 2.f);
  EXPECT_FLOAT_EQ(c.z, (0.75f + 0.125f) * 2.f);
}

TEST(Integrator, PointLightsHaveNoFalloffUnlessAsked) {
  Scene s = headOnSphere(plastic());
  s.lights.push_back(pointLight({0, 0, 3}, 1.f));  // 2 units above the hit point
  const Color near = pixel(renderScene(s).film, 0, 0);
  s.lights[0].position = {0, 0, 30};
  EXPECT_EQ(pixel(renderScene(s).film, 0, 0), near);
  s.lights[0].falloff = {0, 0, 1};  // inverse square: 1 / 29^2
  const Color far = pixel(renderScene(s).film, 0, 0);
  EXPECT_NEAR(far.x, near.x / (29.f * 29.f), 1e-7f);
}

TEST(Integrator, BlockedLightLeavesOnlyAmbient) {
  Scene s = headOnSphere(plastic());
  s.ambient = Color(0.5f);
  s.lights.push_back(pointLight({0, 0, 4}, 1.f));
  const Color lit = pixel(renderScene(s).film, 0, 0);
  // Move the light off-axis and put a blocker on the shadow ray's path, clear of the
  // camera ray, so only the shadow ray can see it.
  s.lights[0].position = {3, 0, 1.5f};
  addTriangle(s, {1.5f, -0.5f, 0.5f}, {1.5f, 0.5f, 0.5f}, {1.5f, 0.f, 2.f});
  const Color shadowed = pixel(renderScene(s).film, 0, 0);
  EXPECT_EQ(shadowed, Color(0.25f));  // ambient 0.5 * 0.5, nothing else
  EXPECT_GT(lit.x, shadowed.x);
}

TEST(Integrator, MirrorShowsWhatItFaces) {
  // A mirror sphere head-on reflects straight back toward the camera, where an
  // emissive-looking (ambient-only) triangle sits behind the camera.
  Material mirror;
  mirror.ambient = mirror.diffuse = mirror.specular = Color(0.f);
  mirror.reflect = 0.5f;
  Scene s = headOnSphere(mirror);
  s.ambient = Color(1.f);
  Material glow;
  glow.ambient = {0.f, 1.f, 0.f};
  glow.diffuse = Color(0.f);
  addTriangle(s, {-10, -10, 8}, {10, -10, 8}, {0, 10, 8}, addMaterial(s, glow));
  EXPECT_EQ(pixel(renderScene(s).film, 0, 0), Color(0.f, 0.5f, 0.f));
  s.render.maxDepth = 0;  // no recursion: the mirror is black
  EXPECT_EQ(pixel(renderScene(s).film, 0, 0), Color(0.f));
}

TEST(Integrator, GlassSphereShowsTheBackgroundBehindIt) {
  // Head-on through a glass sphere: two refractions at normal incidence, no bending,
  // so the background is seen scaled by kt twice.
  Material glass;
  glass.ambient = glass.diffuse = glass.specular = Color(0.f);
  glass.transmit = 0.5f;
  glass.ior = 1.5f;
  Scene s = headOnSphere(glass);
  s.render.background = {0.f, 0.f, 1.f};
  EXPECT_EQ(pixel(renderScene(s).film, 0, 0), Color(0.f, 0.f, 0.25f));
  // Alpha is coverage: the primary ray hit the sphere.
  EXPECT_EQ(renderScene(s).film.alpha[0], 1.f);
}

TEST(Integrator, RecursionStopsAtMaxDepth) {
  // Two facing mirrors: each bounce adds ambient*0.5^k; depth d gives sum_{k<=d}.
  Material mirror;
  mirror.ambient = Color(1.f);
  mirror.diffuse = Color(0.f);
  mirror.reflect = 0.5f;
  Scene s = emptyScene();
  s.ambient = Color(1.f);
  const uint32_t m = addMaterial(s, mirror);
  addTriangle(s, {-10, -10, 0}, {10, -10, 0}, {0, 10, 0}, m);
  addTriangle(s, {-10, -10, 10}, {0, 10, 10}, {10, -10, 10}, m);
  s.camera.position = {0, 0, 5};
  s.camera.lookAt = {0, 0, 0};
  for (int depth : {0, 1, 3}) {
    s.render.maxDepth = depth;
    float expected = 0.f, w = 1.f;
    for (int k = 0; k <= depth; ++k, w *= 0.5f) expected += w;
    EXPECT_EQ(pixel(renderScene(s).film, 0, 0).x, expected) << depth;
  }
}

// The render's cache of triangle normals (render/face_normals.h) holds the very bits that
// resolving each hit computes: on tilted triangles whose normals round differently in
// float and double far from the origin (a fifth of them 1e-7 thin), and with no entry for
// triangles that have no normal at all (they keep the intersector's).
TEST(FaceNormals, CachedNormalsAreTheBitsEachHitWouldCompute) {
  Scene s;
  s.materials.push_back(defaultMaterial());
  Mesh m;
  Pcg32 rng(3, 9);
  for (int t = 0; t < 500; ++t) {
    const uint32_t b = uint32_t(m.positions.size());
    const Vec3f o(1234.5f * rng.uniform(), 10.f * rng.uniform() - 5.f, 3.f * rng.uniform());
    const float tiny = t % 5 == 0 ? 1e-7f : 0.7f;
    m.positions.insert(m.positions.end(),
                       {o, o + Vec3f(1.f, 0.1f * rng.uniform(), 0.f), o + Vec3f(0.5f, tiny, 0.3f * rng.uniform())});
    m.indices.insert(m.indices.end(), {b, b + 1, b + 2});
  }
  const uint32_t flat = uint32_t(m.positions.size());  // collinear: no normal of its own
  m.positions.insert(m.positions.end(), {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});
  m.indices.insert(m.indices.end(), {flat, flat + 1, flat + 2});
  m.positions.reserve(m.positions.size() + 1);
  s.meshes.push_back(m);
  const FaceNormals cache(s, 1u << 20), none(s, 0);
  size_t cached = 0;
  for (uint32_t t = 0; t < m.triangleCount(); ++t) {
    Ray ray;
    ray.org = m.positions[3 * t] + Vec3f(0.2f, 0.3f, 5.f);
    ray.dir = Vec3f(0.f, 0.f, -1.f);
    Hit hit;
    hit.t = 5.f;
    hit.u = hit.v = 0.25f;
    hit.ng = Vec3f(0.f, 0.f, 2.f);
    hit.geomId = 0;
    hit.primId = t;
    SurfacePoint a, b;
    resolveSurfaceInto(s, ray, hit, a, &cache);
    resolveSurfaceInto(s, ray, hit, b, nullptr);
    EXPECT_EQ(a.ng, b.ng) << "triangle " << t;
    EXPECT_EQ(none.of(0, t), nullptr);
    cached += cache.of(0, t) != nullptr;
  }
  EXPECT_EQ(cached, 500u);               // every triangle but the collinear one
  EXPECT_EQ(cache.of(0, 500), nullptr);  // which keeps the intersector's normal
  EXPECT_EQ(cache.of(1, 0), nullptr);    // not a mesh of the scene's own
}

}  // namespace
}  // namespace lumina
