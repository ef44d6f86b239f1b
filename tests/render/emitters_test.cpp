#include "render/emitters.h"

#include <gtest/gtest.h>

#include <cmath>

#include "accel/embree_accel.h"
#include "render/integrator.h"
#include "scene/load_scene.h"
#include "support/temp_dir.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

// A horizontal quad at height y, centred on (cx, cz), of half-size r, facing `up`.
void addFlatQuad(Scene& s, float cx, float cz, float r, float y, bool up, uint32_t material) {
  Mesh m;
  m.positions = {{cx - r, y, cz - r}, {cx + r, y, cz - r}, {cx + r, y, cz + r}, {cx - r, y, cz + r}};
  m.positions.reserve(5);
  m.indices = up ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
  m.material = material;
  s.meshes.push_back(std::move(m));
}

// A grey floor, no point lights, no ambient, and an emitting square above the origin.
Scene floorUnderEmitter(float emitterHalfSize, int samples) {
  Scene s = test::emptyScene(8, 8);
  Material floor = defaultMaterial();
  floor.diffuse = Color(0.5f);
  floor.specular = Color(0.f);
  addFlatQuad(s, 0, 0, 5, 0, true, test::addMaterial(s, floor));
  Material light = defaultMaterial();
  light.diffuse = light.specular = Color(0.f);
  light.emission = Color(10.f);
  addFlatQuad(s, 0, 0, emitterHalfSize, 1, false, test::addMaterial(s, light));
  s.render.emitterSamples = samples;
  return s;
}

// What the floor at p gets from the emitter: kd / pi * integral of L cos_i cos_e / d^2
// over the emitter, by the midpoint rule on a fine grid (in double).
double expectedFloor(const Vec3d& p, double half, double height, double L, double kd) {
  const int n = 400;
  double sum = 0;
  const double cell = 2 * half / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3d q(-half + (i + 0.5) * cell, height, -half + (j + 0.5) * cell);
      const Vec3d d = q - p;
      const double d2 = dot(d, d);
      const double cosI = d.y / std::sqrt(d2), cosE = d.y / std::sqrt(d2);
      sum += L * cosI * cosE / d2 * cell * cell;
    }
  return kd / M_PI * sum;
}

Color shadeFloorAt(const Scene& s, const Vec3f& p) {
  const EmbreeAccel accel(s);
  const Features features = analyzeFeatures(s, {});
  const Emitters emitters(s);
  const WhittedIntegrator<EmbreeAccel> integrator(s, accel, features, nullptr, nullptr, &emitters);
  RayCounts counts;
  // Straight down onto p from just above it (below the emitter and any blocker).
  return integrator.trace(test::ray(p + Vec3f(0.f, 0.05f, 0.f), {0, -1, 0}), 0, 1.f, counts);
}

TEST(Emitters, AFloorLitOnlyByAnEmissiveQuadGetsItsIrradiance) {
  const Scene s = floorUnderEmitter(0.25f, 4096);
  EXPECT_TRUE(s.lights.empty());
  ASSERT_EQ(Emitters(s).triangles(), 2u);
  for (const Vec3f p : {Vec3f(0, 0, 0), Vec3f(0.6f, 0, 0.3f)}) {
    const double expected = expectedFloor(Vec3d(p), 0.25, 1.0, 10.0, 0.5);
    const Color c = shadeFloorAt(s, p);
    // 4096 stratified samples of an integrand that varies by under 20% over the
    // emitter: the estimate is within a fraction of a percent (1% allowed).
    EXPECT_NEAR(c.y, expected, 0.01 * expected) << p.x;
    EXPECT_EQ(c.x, c.y);
  }
}

// A small blocker under a large emitter: the floor under it is partly lit (the blocker
// hides only part of the emitter), and the fraction lit grows smoothly with the distance
// from the shadow's centre until the blocker no longer hides any of it.
TEST(Emitters, ABlockerUnderALargeEmitterCastsASoftShadow) {
  Scene s = floorUnderEmitter(0.5f, 1024);
  test::addSphere(s, {0, 0.5f, 0}, 0.1f, test::addMaterial(s, defaultMaterial()));
  auto litFraction = [&](float x) {
    return double(shadeFloorAt(s, {x, 0, 0}).y) / expectedFloor({x, 0, 0}, 0.5, 1.0, 10.0, 0.5);
  };
  const double centre = litFraction(0.f), near = litFraction(0.3f), far = litFraction(0.6f);
  // From the centre the blocker hides a disc of radius 0.2 of the 1 x 1 emitter, where
  // its light is strongest: about a fifth of the light.
  EXPECT_GT(centre, 0.5);
  EXPECT_LT(centre, 0.95);
  EXPECT_GT(near, centre);
  EXPECT_GT(far, near);
  // From x = 1 the blocker's shadow cone meets the emitter's plane near x = -1, off the
  // emitter: fully lit, to the estimate's noise (under 1% with 1024 stratified samples).
  EXPECT_NEAR(litFraction(1.f), 1.0, 0.01);
}

// Emitters are seen with their radiance from the front, and light only that side.
TEST(Emitters, AnEmitterIsSeenWithItsRadianceFromTheFront) {
  const Scene s = floorUnderEmitter(0.25f, 4);
  const EmbreeAccel accel(s);
  const Features features = analyzeFeatures(s, {});
  const Emitters emitters(s);
  const WhittedIntegrator<EmbreeAccel> integrator(s, accel, features, nullptr, nullptr, &emitters);
  RayCounts counts;
  EXPECT_EQ(integrator.trace(test::ray({0, 0.5f, 0}, {0, 1, 0}), 0, 1.f, counts), Color(10.f));
  // From above: its back, black (no diffuse, and no light reaches it).
  EXPECT_EQ(integrator.trace(test::ray({0, 2, 0}, {0, -1, 0}), 0, 1.f, counts), Color(0.f));
  // A ceiling just above it gets no light from it.
  Scene ceiling = s;
  addFlatQuad(ceiling, 0, 0, 2, 1.01f, false, 1);
  const EmbreeAccel accel2(ceiling);
  const Features features2 = analyzeFeatures(ceiling, {});
  const Emitters emitters2(ceiling);
  const WhittedIntegrator<EmbreeAccel> above(ceiling, accel2, features2, nullptr, nullptr, &emitters2);
  EXPECT_EQ(above.trace(test::ray({0.5f, 0.5f, 0}, {0, 1, 0}), 0, 1.f, counts), Color(0.f));
}

TEST(Emitters, SamplesDependOnThePixelAloneSoRendersAreThreadIndependent) {
  Scene s = floorUnderEmitter(0.5f, 8);
  s.camera.width = 48;
  s.camera.height = 32;
  s.camera.position = {0, 0.6f, 3};
  s.camera.lookAt = {0, 0, 0};
  s.render.spp = 2;
  test::addSphere(s, {0, 0.3f, 0}, 0.2f, 0);
  const RenderResult one = test::renderScene(s, 1), two = test::renderScene(s, 2);
  ASSERT_EQ(one.film.color.size(), two.film.color.size());
  for (size_t i = 0; i < one.film.color.size(); ++i) ASSERT_EQ(one.film.color[i], two.film.color[i]) << i;
  EXPECT_GT(one.rays[RayKind::Shadow], 0u);
}

class EmitterScenes : public test::TempDirTest {};

// "lights": [] removes the point and directional lights only; a scene with emitters and
// no "lights" gets no automatic rig.
TEST_F(EmitterScenes, EmittersLightScenesWithoutLights) {
  const std::string objects = R"("materials": {"lamp": {"diffuse": [0, 0, 0], "emission": [4, 4, 4]}},
    "objects": [{"type": "quad", "vertices": [[-1,0,-1],[1,0,-1],[1,0,1],[-1,0,1]]},
                {"type": "quad", "vertices": [[-0.2,1,-0.2],[-0.2,1,0.2],[0.2,1,0.2],[0.2,1,-0.2]], "material": "lamp"}])";
  Warnings w;
  const Scene none = loadScene(write("a.json", "{" + objects + "}"), w);
  EXPECT_TRUE(none.lights.empty());
  EXPECT_EQ(Emitters(none).triangles(), 2u);
  const Scene empty = loadScene(write("b.json", "{\"lights\": [], " + objects + "}"), w);
  EXPECT_TRUE(empty.lights.empty());
  const Scene plain = loadScene(write("c.json", R"({"objects": [{"type": "sphere"}]})"), w);
  EXPECT_EQ(plain.lights.size(), 2u);  // nothing emits: the key-and-fill rig
}

// The public-domain Cornell box: lit by its Ke ceiling light alone (no rig).
TEST(EmitterFiles, CornellBoxIsLitByItsCeilingLight) {
  Warnings w;
  Scene s = loadScene(test::sourcePath("scenes/cornell/CornellBox-Sphere.obj"), w);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_EQ(Emitters(s).triangles(), 2u);
  s.camera.width = 64;
  s.camera.height = 48;
  const RenderResult r = test::renderScene(s, 2);
  double sum = 0;
  for (const Color& c : r.film.color) sum += test::luminance(c);
  EXPECT_GT(sum / double(r.film.color.size()), 0.01);
}

}  // namespace
}  // namespace lumina
