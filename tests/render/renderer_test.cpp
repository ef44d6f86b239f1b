// The tile scheduler and what it renders: determinism, coverage, AOVs, stages skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "accel/embree_accel.h"
#include "render/camera.h"
#include "render/memory_estimate.h"
#include "render/tile_renderer.h"
#include "scene/load_scene.h"
#include "scene/scene_json.h"
#include "support/shipped_scenes.h"
#include "support/test_scenes.h"
#include "util/cpu.h"

namespace lumina {
namespace {

using namespace test;

Scene showcase() {
  Warnings w;
  Scene s = loadScene(sourcePath("scenes/showcase.json"), w);
  s.camera.width = 160;
  s.camera.height = 120;
  return s;
}

bool sameBits(const Film& a, const Film& b) {
  return a.color.size() == b.color.size() &&
         std::memcmp(a.color.data(), b.color.data(), a.color.size() * sizeof(Color)) == 0 &&
         std::memcmp(a.alpha.data(), b.alpha.data(), a.alpha.size() * sizeof(float)) == 0;
}

TEST(Renderer, ImageIsBitIdenticalForAnyThreadCountAndTileSize) {
  Scene s = showcase();
  s.render.spp = 3;  // non-square: the Latin hypercube path
  RenderOptions o;
  o.threads = 1;
  o.tileSize = 16;
  const RenderResult one = render(s, o);
  o.threads = 2;
  const RenderResult two = render(s, o);
  o.tileSize = 7;
  const RenderResult oddTiles = render(s, o);
  EXPECT_TRUE(sameBits(one.film, two.film));
  EXPECT_TRUE(sameBits(one.film, oddTiles.film));
  EXPECT_EQ(one.rays.total(), two.rays.total());
}

// The tile edge a render picks when nobody sets one: 64 pixels down to 32 and 16 while the
// window holds fewer than kMinAutoTiles tiles, from the window's size alone; a set edge is
// kept. Boundaries: 512x512 is exactly 64 tiles of 64, 448x512 one column short.
TEST(Renderer, AutoTileSizeKeepsSixtyFourTilesAndASetSize) {
  EXPECT_EQ(autoTileSize({0, 1024, 0, 768}, 0), 64);
  EXPECT_EQ(autoTileSize({0, 512, 0, 512}, 0), 64);
  EXPECT_EQ(autoTileSize({0, 448, 0, 512}, 0), 32);
  EXPECT_EQ(autoTileSize({0, 320, 0, 240}, 0), 32);
  EXPECT_EQ(autoTileSize({0, 160, 0, 120}, 0), 16);
  EXPECT_EQ(autoTileSize({0, 16, 0, 16}, 0), 16);
  EXPECT_EQ(autoTileSize({1000, 1512, 2000, 2512}, 0), 64);  // a crop: its own size, not where it lies
  EXPECT_EQ(autoTileSize({0, 1024, 0, 768}, 7), 7);
  // A render with neither --tile-size nor tile_size cuts its frame so.
  Scene s = showcase();
  s.camera.width = 320;
  s.camera.height = 240;
  s.render.spp = 1;
  ASSERT_EQ(s.render.tileSize, 0);
  EXPECT_EQ(render(s, RenderOptions{}).tiles, size_t(10 * 8));
  s.render.tileSize = 100;
  EXPECT_EQ(render(s, RenderOptions{}).tiles, size_t(4 * 3));
}

// Every shipped scene at 1 and 4 spp (with the light passes at 1 spp), rendered with the
// options `a` and `b` set: the same bits in the image and in every pass, the same rays.
// Spheres, glass, mirrors and instances are in several of them, and the secondary waves
// resolve their hits in lanes in every render but the textured ones.
template <class A, class B>
void expectTheSameImages(const A& a, const B& b) {
  int compared = 0;
  for (const std::string& path : shippedScenes())
    for (int spp : {1, 4}) {
      SCOPED_TRACE(path + " at " + std::to_string(spp) + " spp");
      const Scene s = loadSmall(path, spp);
      RenderOptions o;
      o.threads = 2;
      o.aovs.passes = spp == 1;
      RenderOptions p = o;
      a(o);
      b(p);
      const RenderResult one = render(s, o), other = render(s, p);
      ASSERT_TRUE(sameBits(one.film, other.film));
      for (size_t q = 0; q < kPasses && o.aovs.passes; ++q) {
        ASSERT_EQ(one.film.passes[q].size(), other.film.passes[q].size());
        ASSERT_EQ(0, std::memcmp(one.film.passes[q].data(), other.film.passes[q].data(),
                                 one.film.passes[q].size() * sizeof(Color)));
      }
      EXPECT_EQ(one.rays.total(), other.rays.total());
      ++compared;
    }
  EXPECT_GE(compared, 20);
}

// The AVX-512 or AVX2 kernels (shadow tests, the sphere callbacks; a packet's frames and
// branch directions) give the SSE2 and lane-by-lane kernels' image bit for bit (the
// shadow tests' split terms too, in the passes).
void baselineKernels(RenderOptions& o) {
  o.accel.avx512 = o.accel.avx2 = false;
}

TEST(Renderer, Avx512KernelsGiveTheSse2ImageBitForBit) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "this CPU has no AVX-512";
  expectTheSameImages([](RenderOptions&) {}, baselineKernels);
}

TEST(Renderer, Avx2KernelsGiveTheSse2ImageBitForBit) {
  if (!cpuHasAvx2()) GTEST_SKIP() << "this CPU has no AVX2";
  expectTheSameImages([](RenderOptions& o) { o.accel.avx512 = false; }, baselineKernels);
}

// Packets traced as two 8-wide halves, where Embree emulates 16-wide ones (AVX2 CPUs),
// give the image of whole packets bit for bit (camera blocks, partial secondary
// packets, shadow packets with a dead half).
TEST(Renderer, PacketHalvesGiveTheWholePacketsImageBitForBit) {
  if (!EmbreeAccel(showcase()).packetHalves()) GTEST_SKIP() << "Embree runs 16-wide packets natively here";
  expectTheSameImages([](RenderOptions&) {}, [](RenderOptions& o) { o.accel.packetHalves = false; });
}

Scene nestedGlass() {
  Warnings w;
  Scene s = loadScene(sourcePath("scenes/stability/nested-glass.json"), w);
  s.camera.width = 64;
  s.camera.height = 48;
  return s;
}

// No shipped scene has Fresnel glass (MTL illum 5 and 7) where packets shade in lanes
// (the Cornell box's has emitters): nested glass with Schlick's weights, at 4 spp, over
// the waves' cap, in the AVX-512 kernels (branchChildren16's Fresnel factor) and in SSE2.
TEST(Renderer, Avx512KernelsGiveTheSse2ImageOfFresnelGlass) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "this CPU has no AVX-512";
  Scene s = nestedGlass();
  s.render.spp = 4;
  int fresnel = 0;
  for (Material& m : s.materials)
    if (m.transmit > 0.f) m.fresnelF0 = 0.04f, ++fresnel;
  ASSERT_GT(fresnel, 0);
  RenderOptions o;
  o.threads = 2;
  RenderOptions baseline = o;
  baselineKernels(baseline);
  const RenderResult wide = render(s, o), sse2 = render(s, baseline);
  EXPECT_TRUE(sameBits(wide.film, sse2.film));
  EXPECT_EQ(wide.rays.total(), sse2.rays.total());
  Scene constant = nestedGlass();
  constant.render.spp = 4;
  EXPECT_FALSE(sameBits(render(constant, o).film, wide.film));  // Schlick's weights are in the image
}

// Glass inside glass at depth 12 gives pixels more reflection and refraction rays per
// depth than a wave holds for them (4), so part of their trees is traced by the
// recursion: the image must still not depend on how pixels are grouped into blocks
// (tile size 1 puts every pixel alone in its block) or on the thread count.
TEST(Renderer, SecondaryWavesDoNotDependOnBlocksTilesOrThreads) {
  Scene s = nestedGlass();
  s.render.spp = 2;
  RenderOptions o;
  o.threads = 2;
  o.tileSize = 32;
  const RenderResult a = render(s, o);
  o.tileSize = 1;
  const RenderResult b = render(s, o);
  o.threads = 1;
  o.tileSize = 5;
  const RenderResult c = render(s, o);
  EXPECT_TRUE(sameBits(a.film, b.film));
  EXPECT_TRUE(sameBits(a.film, c.film));
  EXPECT_EQ(a.rays.total(), b.rays.total());
  EXPECT_GT(a.rays[RayKind::Refraction], 8u * 64 * 48);  // deep trees: several per camera ray
}

// The cap that keeps the image independent of blocks, checked directly: a pixel gets at
// most kPerLane rays into a wave, the rest are traced at once by the recursion (their
// light is in the pixel already), and another pixel's cap is its own.
TEST(Renderer, AWaveTakesAtMostFourRaysAPixelAndTracesTheRestAtOnce) {
  const Scene s = nestedGlass();
  const EmbreeAccel accel(s);
  const Features features = analyzeFeatures(s, {});
  const WhittedIntegrator<EmbreeAccel> integrator(s, accel, features);
  const Ray centre = PinholeCamera(s.camera).generate(0.5f * float(s.camera.width), 0.5f * float(s.camera.height));
  Hit hit;
  ASSERT_TRUE(accel.intersect(centre, hit));
  LocalFrame glass;
  integrator.frame(centre, hit, glass);
  Branch both[2];
  ASSERT_EQ(integrator.branches(glass, 0, 1.f, both), 2);  // reflect 0.1 and transmit 0.9

  detail::SecondaryWave wave;
  wave.clear();
  ColorLanes colour;
  colour.clear();
  RayCounts counts;
  for (int k = 0; k < 3; ++k) wave.spawn(integrator, glass, 0, 1.f, Color(1.f), 5, colour, counts);  // 6 branches
  EXPECT_EQ(wave.count, detail::SecondaryWave::kPerLane);
  EXPECT_EQ(wave.perLane[5], detail::SecondaryWave::kPerLane);
  EXPECT_GT(counts.total(), 0u);                                     // the two over the cap were traced...
  EXPECT_GT(colour.at(5).x + colour.at(5).y + colour.at(5).z, 0.f);  // ...and their light added
  EXPECT_EQ(colour.at(4), Color(0.f));
  wave.spawn(integrator, glass, 0, 1.f, Color(1.f), 6, colour, counts);
  EXPECT_EQ(wave.count, detail::SecondaryWave::kPerLane + 2);
  EXPECT_EQ(wave.depth, 1);

  // The rays by kind, each kind in spawn order, and (joined) the reflections first, each
  // place with its pixel and its worth.
  EXPECT_EQ(wave.listCount[0], 3);
  EXPECT_EQ(wave.listCount[1], 3);
  wave.joinLists(false);
  const int lanes[] = {5, 5, 6, 5, 5, 6};
  for (int j = 0; j < wave.count; ++j) {
    const Branch& want = both[j < 3 ? 0 : 1];
    EXPECT_EQ(Vec3f(wave.rays.dirX[j], wave.rays.dirY[j], wave.rays.dirZ[j]), want.ray.dir) << j;
    EXPECT_EQ(Vec3f(wave.rays.orgX[j], wave.rays.orgY[j], wave.rays.orgZ[j]), want.ray.org) << j;
    EXPECT_EQ(wave.rays.lane[j], lanes[j]) << j;
    EXPECT_EQ(wave.rays.scale(j), want.coefficient) << j;
    EXPECT_EQ(wave.rays.weight[j], want.weight) << j;
  }
  RayPacket packet;
  wave.fillPacket(0, packet);
  for (int k = 0; k < detail::kLanes; ++k)
    EXPECT_EQ(packet.kind[k], k < 3 ? RayKind::Reflection : RayKind::Refraction) << k;
  EXPECT_EQ(packet.dirX[3], both[1].ray.dir.x);
}

// The tile loop traces reflection and refraction breadth-first; the integrator's trace()
// is the plain Whitted recursion. Both sum the same terms, in another order, so they
// agree to float rounding: a pixel here sums a few dozen terms, each a product of at most
// 12 coefficients, so the two orders differ by some tens of ulps (6e-8) at most; 64 ulps
// is the bound. (Measured: 4e-7.) A wrong scale, depth or cutoff would be off by percents.
TEST(Renderer, SecondaryWavesSumWhatTheRecursionSums) {
  Scene s = nestedGlass();
  s.render.spp = 1;  // every camera ray goes through its pixel's centre
  const EmbreeAccel accel(s);
  RenderResult r{Film(s.camera.width, s.camera.height, {}), {}, analyzeFeatures(s, {})};
  renderTiles(s, accel, RenderOptions{}, r);
  const WhittedIntegrator<EmbreeAccel> integrator(s, accel, r.features);
  const PinholeCamera camera(s.camera);
  double worst = 0;
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      RayCounts counts;
      const Color expected = integrator.trace(camera.generate(float(x) + 0.5f, float(y) + 0.5f), 0, 1.f, counts);
      const Color got = r.film.color[r.film.index(x, y)];
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(double(got[c]) - expected[c]) / std::max(1e-3, double(expected[c])));
    }
  EXPECT_LT(worst, 64 * 6e-8);
}

TEST(Renderer, AWindowHoldsExactlyThoseSamePixelsOfTheFrame) {
  Scene s = showcase();
  RenderOptions o;
  o.threads = 2;
  o.aovs = {true, true, true, true};
  const RenderResult full = render(s, o);
  o.window = {37, 101, 5, 77};  // not aligned with the 32-pixel tiles
  o.tileSize = 13;
  const RenderResult part = render(s, o);
  ASSERT_EQ(part.film.width(), 64);
  ASSERT_EQ(part.film.height(), 72);
  EXPECT_EQ(part.film.frameWidth(), 160);
  EXPECT_EQ(part.tiles, 5u * 6u);
  // Pasted into a frame of -1s, the window must give the full render's pixels there and change nothing else.
  Film pasted = full.film;
  std::fill(pasted.color.begin(), pasted.color.end(), Color(-1.f));
  Film expected = pasted;
  pasted.paste(part.film);
  size_t differing = 0;
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 160; ++x) {
      const size_t i = full.film.index(x, y);
      const bool inside = x >= 37 && x < 101 && y >= 5 && y < 77;
      const Color want = inside ? full.film.color[i] : expected.color[i];
      if (std::memcmp(&pasted.color[i], &want, sizeof(Color)) != 0) ++differing;
      if (inside && (pasted.depth[i] != full.film.depth[i] || pasted.objectId[i] != full.film.objectId[i] ||
                     std::memcmp(&pasted.normal[i], &full.film.normal[i], sizeof(Vec3f)) != 0))
        ++differing;
    }
  EXPECT_EQ(differing, 0u);
  // Only the window's primary rays were traced.
  EXPECT_EQ(part.rays[RayKind::Primary], 64u * 72u * uint64_t(s.render.spp));
  o.window = {0, 161, 0, 10};
  EXPECT_THROW(render(s, o), InputError);
}

TEST(Renderer, AutoBuildQualityIsLowExactlyWhereTheFrameTracesUnderItsRaysPerTriangle) {
  using Quality = AccelOptions::Quality;
  Scene s = showcase();
  s.lights.clear();  // one ray per camera sample: the bound is width x height x spp
  s.render.spp = 1;
  const size_t n = s.triangleCount();
  ASSERT_GT(n, 60000u);
  RenderOptions o;
  o.accel.quality = Quality::Auto;
  static_assert(kLowQualityRaysPerTriangle == double(int(kLowQualityRaysPerTriangle)));
  s.camera.width = int(kLowQualityRaysPerTriangle);
  s.camera.height = int(n);  // exactly kLowQualityRaysPerTriangle rays per triangle: not under
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Medium);
  s.camera.height = int(n) - 1;
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Low);
  o.spp = 2;  // the render's own spp counts, not the scene's
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Medium);
  o.spp = 0;
  o.timeLimit = 1;  // progressive: no bound on the rays
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Medium);
  o.timeLimit = 0;
  s.lights.resize(1);  // a shadow ray per light: twice the rays
  s.camera.height = int(n / 2) + 1;
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Medium);
  s.camera.height = int(n / 2) - 1;
  EXPECT_EQ(resolveBuildQuality(s, o), Quality::Low);
  for (Quality q : {Quality::Low, Quality::Medium, Quality::High}) {
    o.accel.quality = q;  // asked for: kept
    EXPECT_EQ(resolveBuildQuality(s, o), q);
  }
}

TEST(Renderer, AutoBuildQualityFollowsTheFrameNotTheWindow) {
  // A crop must build what the whole frame builds, or crops of one frame would differ
  // from it (and from each other) wherever the two BVHs round a hit differently.
  Scene s = showcase();
  s.camera.width = 1024;
  s.camera.height = 768;  // 2.4M rays against 69k triangles: medium
  s.render.spp = 1;
  RenderOptions o;
  o.accel.quality = AccelOptions::Quality::Auto;
  o.window = {480, 544, 300, 364};
  Scene windowSized = s;
  windowSized.camera.width = windowSized.camera.height = 64;
  ASSERT_EQ(resolveBuildQuality(windowSized, o), AccelOptions::Quality::Low);  // what the window alone would give
  EXPECT_EQ(render(s, o).bvhQuality, AccelOptions::Quality::Medium);
}

TEST(Renderer, AutoBuildQualityIsMediumWhereOnlyItsBvhFitsTheMemoryLimit) {
  Scene s = showcase();  // 160x120x4: low
  RenderOptions o;
  o.threads = 1;
  o.accel.quality = AccelOptions::Quality::Auto;
  ASSERT_EQ(resolveBuildQuality(s, o), AccelOptions::Quality::Low);
  const PixelBounds frame{0, s.camera.width, 0, s.camera.height};
  AccelOptions low, medium;
  low.quality = AccelOptions::Quality::Low;
  const uint64_t edge = uint64_t(autoTileSize(frame, s.render.tileSize)), tile = edge * edge;  // one thread's tile film
  const uint64_t lowBytes = estimateMemory(s, o.aovs, frame, low, tile).total();
  const uint64_t mediumBytes = estimateMemory(s, o.aovs, frame, medium, tile).total();
  ASSERT_GT(lowBytes, mediumBytes);
  o.memoryLimit = lowBytes;
  EXPECT_EQ(render(s, o).bvhQuality, AccelOptions::Quality::Low);
  o.memoryLimit = estimateMemory(s, o.aovs, frame, low).total() - 1;  // the frame's, without tile films
  EXPECT_EQ(render(s, o).bvhQuality, AccelOptions::Quality::Medium);
  // A crop decides as its frame does, though its own film would let low fit.
  o.window = {0, 16, 0, 16};
  ASSERT_LE(estimateMemory(s, o.aovs, o.window, low, tile).total(), o.memoryLimit);
  EXPECT_EQ(render(s, o).bvhQuality, AccelOptions::Quality::Medium);
  o.window = {};
  o.memoryLimit = 0;  // the memory free now never decides (it differs between runs and ranks)
  EXPECT_EQ(resolveBuildQuality(s, o), AccelOptions::Quality::Low);
  o.memoryLimit = mediumBytes - 1;  // neither fits: refused
  EXPECT_THROW(render(s, o), MemoryLimitError);
  o.memoryLimit = 0;
  o.intersector = IntersectorKind::Reference;  // no Embree BVH, no quality
  EXPECT_EQ(resolveBuildQuality(s, o), AccelOptions::Quality::Auto);
}

TEST(Renderer, AlphaIsAntialiasedCoverage) {
  // A vertical edge through the centre of pixel column 4 of an 8x8 image: with 16
  // samples in a 4x4 grid, exactly the two right-hand columns of cells are covered.
  Scene s = emptyScene(8, 8);
  s.render.spp = 16;
  const float halfWidth = 5.f * std::tan(0.5f * s.camera.fovDegrees * float(M_PI) / 180.f);
  const float edgeX = halfWidth / 8.f;  // centre of column 4: 0.5 of a pixel right of the axis
  addTriangle(s, {edgeX, -100, 0}, {100, -100, 0}, {edgeX, 100, 0});
  const Film f = renderScene(s).film;
  EXPECT_EQ(f.alpha[f.index(0, 4)], 0.f);
  EXPECT_EQ(f.alpha[f.index(6, 4)], 1.f);
  EXPECT_EQ(f.alpha[f.index(4, 4)], 0.5f);
}

// Pixels whose every camera ray misses take the background and nothing else, in packets
// of sky (which skip the shading) as in packets with hits, at 1 and at 4 spp; the mirror
// and glass spheres' rays that leave for the sky bring it back scaled (checked against the
// recursion in SecondaryWavesSumWhatTheRecursionSums). The background's channels are
// dyadic, so a pixel's mean of 4 is exactly it.
TEST(Renderer, SkyPixelsAreExactlyTheBackground) {
  for (const int spp : {1, 4}) {
    Scene s = showcase();
    s.render.spp = spp;
    s.render.background = Color(0.25f, 0.5f, 0.125f);
    const Film f = renderScene(s).film;
    size_t sky = 0, covered = 0;
    for (size_t i = 0; i < f.alpha.size(); ++i) {
      if (f.alpha[i] == 1.f) ++covered;
      if (f.alpha[i] != 0.f) continue;
      ++sky;
      ASSERT_EQ(f.color[i].x, 0.25f) << "pixel " << i << " spp " << spp;
      ASSERT_EQ(f.color[i].y, 0.5f) << "pixel " << i << " spp " << spp;
      ASSERT_EQ(f.color[i].z, 0.125f) << "pixel " << i << " spp " << spp;
    }
    EXPECT_GT(sky, f.alpha.size() / 10) << spp;  // whole packets of sky among them
    EXPECT_GT(covered, f.alpha.size() / 10) << spp;
  }
}

TEST(Renderer, CountsRaysByKindAndSkipsStagesASceneDoesNotUse) {
  Scene s = showcase();
  const RenderResult full = renderScene(s, 2);
  EXPECT_EQ(full.rays[RayKind::Primary], uint64_t(160 * 120 * s.render.spp));
  EXPECT_GT(full.rays[RayKind::Shadow], 0u);
  EXPECT_GT(full.rays[RayKind::Reflection], 0u);
  EXPECT_GT(full.rays[RayKind::Refraction], 0u);
  EXPECT_TRUE(full.features.refraction);

  for (Material& m : s.materials) m.transmit = 0.f;
  const RenderResult opaque = renderScene(s, 2);
  EXPECT_FALSE(opaque.features.refraction);
  EXPECT_EQ(opaque.rays[RayKind::Refraction], 0u);

  for (Material& m : s.materials) m.reflect = 0.f;
  for (Light& l : s.lights) l.intensity = 0.f;  // lights that cannot contribute
  const RenderResult flat = renderScene(s, 2);
  EXPECT_EQ(flat.rays[RayKind::Reflection], 0u);
  EXPECT_EQ(flat.rays[RayKind::Shadow], 0u);
  EXPECT_EQ(flat.rays.total(), flat.rays[RayKind::Primary]);
}

TEST(Renderer, AovBuffersExistOnlyWhenAsked) {
  Scene s = emptyScene(5, 5);
  addSphere(s, {0, 0, 0}, 1.f);
  const RenderResult plain = renderScene(s);
  EXPECT_TRUE(plain.film.depth.empty());
  EXPECT_TRUE(plain.film.normal.empty());
  EXPECT_TRUE(plain.film.albedo.empty());
  EXPECT_TRUE(plain.film.objectId.empty());
  AovSet all;
  all.depth = all.normal = all.albedo = all.object = true;
  const Film f = renderScene(s, 1, all).film;
  ASSERT_EQ(f.depth.size(), 25u);
  // The centre pixel's ray runs down the axis and meets the sphere's front at t = 4.
  const size_t c = f.index(2, 2);
  EXPECT_EQ(f.depth[c], 4.f);
  EXPECT_EQ(f.normal[c], Vec3f(0, 0, 1));
  EXPECT_EQ(f.albedo[c], defaultMaterial().diffuse);
  EXPECT_EQ(f.objectId[c], 1.f);
  // A corner pixel sees only background.
  EXPECT_EQ(f.depth[0], kBackgroundDepth);
  EXPECT_EQ(f.objectId[0], 0.f);
}

TEST(Renderer, CancelStopsBeforeTheRemainingTiles) {
  Scene s = showcase();
  std::atomic<bool> cancel{true};
  RenderOptions o;
  o.cancel = &cancel;
  const RenderResult r = render(s, o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.rays.total(), 0u);
}

TEST(Renderer, InstancesRenderLikeTheSameCopiesFlattened) {
  // Three placed copies of suzanne against the same three copies as ordinary meshes:
  // the instance path (object-space rays in Embree, world-space shading) must give the
  // same picture, up to float rounding of the two ways of placing the vertices.
  Warnings w;
  const std::string json = R"({"camera":{"position":[0,1,7],"width":96,"height":72},
      "objects":[{"type":"instances","file":"models/suzanne.obj","transforms":[
        {"translate":[-2.2,0,0]},{"rotate":[0,1,0,40]},{"scale":0.8,"translate":[2.2,0.3,0]}]}]})";
  const Scene inst = parseSceneJson(json, sourcePath("scenes/x.json"), w);
  Scene flat = inst;
  flat.instances.clear();
  flat.prototypes.clear();
  for (const Instance& i : inst.instances) {
    Mesh m = inst.prototypes[i.prototype];
    applyTransform(m, i.toWorld);
    m.positions.reserve(m.positions.size() + 1);
    flat.meshes.push_back(std::move(m));
  }
  const Film a = renderScene(inst, 2).film, b = renderScene(flat, 2).film;
  size_t covered = 0;
  for (size_t p = 0; p < a.color.size(); ++p) covered += a.alpha[p] > 0.f;
  EXPECT_GT(covered, 1000u);
  size_t differing = 0;
  for (size_t p = 0; p < a.color.size(); ++p) differing += maxComponent(vabs(a.color[p] - b.color[p])) > 1e-3f;
  EXPECT_LT(differing, a.color.size() / 200);  // a few silhouette pixels at most
}

}  // namespace
}  // namespace lumina
