// Every scene in scenes/ renders cleanly, and each seed figure shows its feature.
#include <gtest/gtest.h>

#include <filesystem>

#include "scene/load_scene.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using namespace test;

Scene load(const std::string& name) {
  Warnings w;
  Scene s = loadScene(sourcePath("scenes/" + name + ".json"), w);
  EXPECT_TRUE(w.lines.empty()) << w.lines.front();
  return s;
}

AovSet objectIds() {
  AovSet a;
  a.object = true;
  return a;
}

TEST(Scenes, EveryShippedSceneRendersWithoutNanOrInf) {
  size_t count = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(sourcePath("scenes"))) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    Warnings w;
    Scene s = loadScene(e.path().string(), w);
    for (const std::string& line : w.lines)  // zero-area triangles in slivers.json are deliberate
      EXPECT_NE(line.find("zero-area"), std::string::npos) << line;
    s.camera.width = std::min(s.camera.width, 200);
    s.camera.height = std::min(s.camera.height, 150);
    const RenderResult r = renderScene(s, 2);
    for (const Color& c : r.film.color) ASSERT_TRUE(isFinite(c));
    float total = 0;
    for (const Color& c : r.film.color) total += luminance(c);
    EXPECT_GT(total, 0.f);  // something is visible
    ++count;
  }
  EXPECT_GE(count, 7u);
}

TEST(Figures, Fig1FlatSphereIsOneFlatColour) {
  const Scene s = load("fig1-flat-sphere");
  const Film f = renderScene(s, 2).film;
  const Color flat = s.materials[1].ambient * s.ambient;  // no lights: ambient only
  EXPECT_EQ(pixel(f, 160, 120), flat);
  EXPECT_EQ(pixel(f, 140, 100), flat);
  EXPECT_EQ(pixel(f, 0, 0), s.render.background);
}

TEST(Figures, Fig2TriangleIsLitInsideAndAbsentOutside) {
  const Scene s = load("fig2-triangle");
  const Film f = renderScene(s, 2).film;
  const Color inside = pixel(f, 160, 140);
  EXPECT_GT(inside.z, inside.x);  // blue
  EXPECT_EQ(f.alpha[f.index(160, 140)], 1.f);
  EXPECT_EQ(f.alpha[f.index(10, 10)], 0.f);
}

TEST(Figures, Fig3BlinnPhongHasAHighlightBrighterThanDiffuseAlone) {
  Scene s = load("fig3-blinn-phong");
  const Film lit = renderScene(s, 2).film;
  for (Material& m : s.materials) m.specular = Color(0.f);
  const Film diffuseOnly = renderScene(s, 2).film;
  float peakGain = 0.f;
  for (size_t i = 0; i < lit.color.size(); ++i) peakGain = std::max(peakGain, lit.color[i].y - diffuseOnly.color[i].y);
  // ks = 0.6 at the centre of the highlight, where n.h = 1; stratified AA smears it a little.
  EXPECT_GT(peakGain, 0.5f);
  EXPECT_LE(peakGain, 0.6f + 1e-5f);
}

TEST(Figures, Fig4TriangleCastsShadowsOfBothLightsOntoTheSphere) {
  Scene s = load("fig4-shadows");
  const RenderResult with = renderScene(s, 2, objectIds());
  Scene noTriangle = s;
  noTriangle.meshes.clear();
  const RenderResult without = renderScene(noTriangle, 2, objectIds());
  // Sphere pixels (object 1 in both renders) that the triangle darkens are its shadows;
  // they fall on both sides, one per light.
  size_t left = 0, right = 0;
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      const size_t i = with.film.index(x, y);
      if (with.film.objectId[i] != 1.f || with.film.alpha[i] < 1.f) continue;
      if (luminance(with.film.color[i]) < 0.8f * luminance(without.film.color[i])) (x < 160 ? left : right)++;
    }
  EXPECT_GT(left, 200u);
  EXPECT_GT(right, 200u);
}

TEST(Figures, Fig5MirrorSphereShowsTheRedSphere) {
  Scene s = load("fig5-reflection");
  const RenderResult with = renderScene(s, 2, objectIds());
  Scene noRed = s;
  noRed.spheres.pop_back();
  const RenderResult without = renderScene(noRed, 2, objectIds());
  size_t reflectedRed = 0;
  for (size_t i = 0; i < with.film.color.size(); ++i) {
    if (with.film.objectId[i] != 1.f) continue;  // pixels of the mirror sphere
    const Color a = with.film.color[i], b = without.film.color[i];
    if (a.x > b.x + 0.2f && a.x > 2.f * a.y) ++reflectedRed;
  }
  EXPECT_GT(reflectedRed, 50u);
}

TEST(Figures, Fig6GlassSphereShowsTheBackgroundInverted) {
  const Scene s = load("fig6-refraction");
  const RenderResult r = renderScene(s, 2, objectIds());
  // The wall is red above y = 0 and blue below. Through the sphere (object 1), the
  // view is flipped: pixels in the upper half of the sphere see blue, the lower half red.
  size_t upperBlue = 0, upperRed = 0, lowerBlue = 0, lowerRed = 0;
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      const size_t i = r.film.index(x, y);
      if (r.film.objectId[i] != 1.f) continue;
      const Color c = r.film.color[i];
      const bool upper = y < s.camera.height / 2;
      if (c.z > c.x) (upper ? upperBlue : lowerBlue)++;
      if (c.x > c.z) (upper ? upperRed : lowerRed)++;
    }
  EXPECT_GT(upperBlue, 4 * upperRed);
  EXPECT_GT(lowerRed, 4 * lowerBlue);
}

TEST(Figures, ShowcaseHasShadowsAMirrorAndGlass) {
  Scene s = load("showcase");
  s.camera.width = 200;
  s.camera.height = 150;
  const RenderResult r = renderScene(s, 2);
  EXPECT_TRUE(r.features.shadows());
  EXPECT_TRUE(r.features.reflection);
  EXPECT_TRUE(r.features.refraction);
  EXPECT_GT(r.rays[RayKind::Reflection], 1000u);
  EXPECT_GT(r.rays[RayKind::Refraction], 1000u);
  EXPECT_GT(s.triangleCount(), 69000u);  // the Stanford bunny
}

}  // namespace
}  // namespace lumina
