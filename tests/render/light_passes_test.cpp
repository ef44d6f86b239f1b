// The light passes rebuild the beauty; Cryptomatte's coverage follows the geometry; the
// camera matrices and P agree with the rays the camera traced.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "output/cryptomatte.h"
#include "render/camera.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "support/shipped_scenes.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using namespace test;

AovSet passesOnly() {
  AovSet a;
  a.passes = true;
  return a;
}

TEST(LightPasses, SumToTheBeautyOnEveryShippedSceneAndLeaveItUnchanged) {
  const std::vector<std::string> scenes = shippedScenes();
  ASSERT_GE(scenes.size(), 10u);
  for (const std::string& path : scenes)
    for (int spp : {1, 4}) {
      SCOPED_TRACE(path + " at " + std::to_string(spp) + " spp");
      const Scene s = loadSmall(path, spp);
      const RenderResult plain = renderScene(s, 2);
      const RenderResult r = renderScene(s, 2, passesOnly());
      double passTotal = 0;
      // The plain render takes the beauty-only path (colour and alpha sums per lane), the
      // passes render the full pixel state: the same arithmetic, so the same bits.
      EXPECT_EQ(r.rays.pixels, plain.rays.pixels);
      EXPECT_EQ(r.rays.pixelSamples, plain.rays.pixelSamples);
      EXPECT_EQ(r.rays.maxPixelSamples, plain.rays.maxPixelSamples);
      for (size_t i = 0; i < r.film.color.size(); ++i) {
        // Passes are accumulated beside the beauty, never instead of it.
        ASSERT_EQ(r.film.alpha[i], plain.film.alpha[i]);
        ASSERT_EQ(r.film.color[i].x, plain.film.color[i].x);
        ASSERT_EQ(r.film.color[i].y, plain.film.color[i].y);
        ASSERT_EQ(r.film.color[i].z, plain.film.color[i].z);
        for (int c = 0; c < 3; ++c) {
          double sum = 0, magnitude = 0;
          for (size_t p = 0; p < kPasses; ++p) {
            sum += r.film.passes[p][i][c];
            magnitude += std::fabs(r.film.passes[p][i][c]);
          }
          passTotal += magnitude;
          // The passes regroup the beauty's own terms (all non-negative in this model):
          // each float sum of n such terms is within (n - 1) 2^-24 of their total, with
          // n under 64 terms per sample (lights, emitter samples, bounces) plus the spp.
          const double bound = double(spp + 64) * std::ldexp(1.0, -24) * magnitude;
          ASSERT_LE(std::fabs(sum - r.film.color[i][c]), bound) << "pixel " << i << " channel " << c;
        }
      }
      EXPECT_GT(passTotal, 0.0);
    }
}

TEST(LightPasses, EachTermGoesToItsOwnPass) {
  auto total = [](const Film& f, Pass p) {
    double t = 0;
    for (const Color& c : f.passes[size_t(p)]) t += c.x + c.y + c.z;
    return t;
  };
  // fig6: a glass sphere, no mirror; the Cornell sphere box: mirror and glass spheres.
  const Scene glass = loadSmall(sourcePath("scenes/fig6-refraction.json"), 1);
  const Film g = renderScene(glass, 2, passesOnly()).film;
  EXPECT_GT(total(g, Pass::Refraction), 0.0);
  EXPECT_GT(total(g, Pass::Diffuse), 0.0);
  EXPECT_EQ(total(g, Pass::Emission), 0.0);
  const Scene cornell = loadSmall(sourcePath("scenes/cornell/CornellBox-Sphere.obj"), 1);
  const Film c = renderScene(cornell, 2, passesOnly()).film;
  EXPECT_GT(total(c, Pass::Reflection), 0.0);
  EXPECT_GT(total(c, Pass::Refraction), 0.0);

  // An emitter seen by the camera: its Ke, all in the emission pass, nothing elsewhere.
  Scene e = emptyScene(16, 12);
  Material glow = defaultMaterial();
  glow.emission = {2.f, 3.f, 4.f};
  addTriangle(e, {-1, -1, 0}, {1, -1, 0}, {0, 1, 0}, addMaterial(e, glow));  // facing the camera
  const Film ef = renderScene(e, 1, passesOnly()).film;
  for (size_t i = 0; i < ef.color.size(); ++i) {
    const Color expect = glow.emission * ef.alpha[i];
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(ef.passes[size_t(Pass::Emission)][i][k], expect[k], 1e-6f);
  }
  EXPECT_GT(total(ef, Pass::Emission), 0.0);

  // A background seen by camera rays goes to its pass: background x (1 - coverage).
  Scene s = emptyScene(16, 12);
  s.render.background = {0.2f, 0.3f, 0.4f};
  s.render.spp = 4;
  addSphere(s, {0, 0, 0}, 1.f);
  s.lights.push_back(directionalLight({0, 0, -1}));
  const Film b = renderScene(s, 1, passesOnly()).film;
  for (size_t i = 0; i < b.color.size(); ++i) {
    const Color expect = s.render.background * (1.f - b.alpha[i]);
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(b.passes[size_t(Pass::Background)][i][k], expect[k], 1e-6f);
  }
}

// Two quads meeting at a vertical edge 0.3 of the way across pixel column 4, filling the
// frame: Cryptomatte's coverage there must be 0.3 and 0.7, 1 and 0 elsewhere, and every
// pixel's ranks must add up to 1.
TEST(Cryptomatte, CoverageFollowsTheGeometryAndAddsUpToOne) {
  Scene s = emptyScene(8, 8);
  s.render.spp = 256;  // a 16 x 16 jittered grid: the edge's column of strata is 1/16 wide
  const double halfWidth = 5.0 * std::tan(0.5 * 45.0 * M_PI / 180.0);  // at z = 0, 5 from the camera
  const float edge = float(-halfWidth + 2.0 * halfWidth * 4.3 / 8.0);
  Material red = defaultMaterial(), blue = defaultMaterial();
  red.name = "red";
  blue.name = "blue";
  const uint32_t mr = addMaterial(s, red), mb = addMaterial(s, blue);
  auto quad = [&](float x0, float x1, uint32_t material, const char* name) {
    addTriangle(s, {x0, -10, 0}, {x1, -10, 0}, {x1, 10, 0}, material);
    s.meshes.back().nameId = s.addObjectName(name);
    addTriangle(s, {x0, -10, 0}, {x1, 10, 0}, {x0, 10, 0}, material);
    s.meshes.back().nameId = s.addObjectName(name);
  };
  quad(-10, edge, mr, "left");
  quad(edge, 10, mb, "right");
  AovSet a;
  a.cryptoRanks = kDefaultCryptoRanks;
  const Film f = renderScene(s, 2, a).film;
  const float left = cryptoId("left"), right = cryptoId("right");
  // The reference decoders' rule: a name's matte is the sum of the coverages of every
  // rank that holds its id.
  auto matte = [&](const std::vector<float>& plane, size_t i, float id) {
    float m = 0;
    for (int r = 0; r < a.cryptoRanks; ++r)
      if (plane[i * size_t(2 * a.cryptoRanks) + size_t(2 * r)] == id)
        m += plane[i * size_t(2 * a.cryptoRanks) + size_t(2 * r + 1)];
    return m;
  };
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      SCOPED_TRACE("pixel " + std::to_string(x) + ", " + std::to_string(y));
      const size_t i = f.index(x, y);
      const float l = matte(f.cryptoObject, i, left), r = matte(f.cryptoObject, i, right);
      EXPECT_EQ(l + r, 1.f);  // counts over 256, a power of two: exact
      EXPECT_EQ(matte(f.cryptoMaterial, i, cryptoId("red")), l);
      EXPECT_EQ(matte(f.cryptoMaterial, i, cryptoId("blue")), r);
      if (x < 4) {
        EXPECT_EQ(l, 1.f);
      }
      if (x > 4) {
        EXPECT_EQ(r, 1.f);
      }
      // The edge's column of strata holds 16 samples, each left or right.
      if (x == 4) {
        EXPECT_NEAR(l, 0.3f, 1.f / 16.f);
      }
      if (x == 4) {
        EXPECT_GT(l, 0.f);
      }
      // Rank 0 is the larger.
      EXPECT_GE(f.cryptoObject[i * size_t(2 * a.cryptoRanks) + 1], f.cryptoObject[i * size_t(2 * a.cryptoRanks) + 3]);
    }
}

// worldToNDC takes each pixel's first hit (P, at 1 spp the pixel centre's ray) back to
// that pixel's centre, and worldToCamera's z is the depth (Z) the render wrote; with the
// camera far from the world origin, so that the matrices must carry the scene's origin.
TEST(CameraMatrices, ProjectEveryHitBackToItsPixel) {
  Warnings w;
  Scene s = loadScene(sourcePath("scenes/showcase.json"), w);
  s.camera.width = 40;
  s.camera.height = 30;
  s.render.spp = 1;
  s.origin = s.origin + Vec3d(1000.25, -20.5, 300.125);  // the same scene, elsewhere in the world
  AovSet a;
  a.position = a.depth = true;
  const Film f = renderScene(s, 2, a).film;
  const CameraMatrices m = cameraMatrices(s.camera, s.origin);
  int checked = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const size_t i = f.index(x, y);
      if (f.alpha[i] == 0.f) continue;
      const Vec3d p(f.position[i]);
      ASSERT_GT(p.x, 990.0);  // world space: the origin's shift is in P
      double h[4], c[4];
      for (int k = 0; k < 4; ++k) {
        h[k] =
            p.x * m.worldToNDC.m[0][k] + p.y * m.worldToNDC.m[1][k] + p.z * m.worldToNDC.m[2][k] + m.worldToNDC.m[3][k];
        c[k] = p.x * m.worldToCamera.m[0][k] + p.y * m.worldToCamera.m[1][k] + p.z * m.worldToCamera.m[2][k] +
               m.worldToCamera.m[3][k];
      }
      // P is stored in float near 1000: 6e-5 apart, over distances of about 6 from the
      // camera, about 1e-5 of the frame's width; the matrices' float entries add as much.
      EXPECT_NEAR(h[0] / h[3], (x + 0.5) / 40.0, 1e-4) << x << "," << y;
      EXPECT_NEAR(h[1] / h[3], (y + 0.5) / 30.0, 1e-4) << x << "," << y;
      EXPECT_NEAR(c[2], f.depth[i], 1e-3 * f.depth[i]);
      ++checked;
    }
  EXPECT_GT(checked, 400);
}

}  // namespace
}  // namespace lumina
