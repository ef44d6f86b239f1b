// Adaptive sampling (--target-error) and progressive passes (--time-limit).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>

#include "render/camera.h"
#include "render/sampler.h"
#include "scene/load_scene.h"
#include "support/exr_image.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using namespace test;

AovSet samplesAov() {
  AovSet a;
  a.samples = true;
  return a;
}

RenderResult renderWith(const Scene& s, int threads, int tileSize, AovSet aovs = samplesAov()) {
  RenderOptions o;
  o.threads = threads;
  o.tileSize = tileSize;
  o.aovs = aovs;
  return render(s, o);
}

// The progressive sequence's prefixes are stratified: every aligned run of 2^m samples has
// one sample in each cell of every 2^a x 2^b grid with a + b = m.
TEST(ProgressiveSampler, EveryAlignedRunOfAPowerOfTwoIsANet) {
  const ProgressiveSampler sampler(17, 5, 3);
  for (int m = 0; m <= 6; ++m)
    for (uint32_t start = 0; start < 256; start += 1u << m)
      for (int a = 0; a <= m; ++a) {
        const int nx = 1 << a, ny = 1 << (m - a);
        std::vector<int> cells(size_t(nx * ny), 0);
        for (uint32_t i = start; i < start + (1u << m); ++i) {
          const PixelSample p = sampler.sample(i);
          ASSERT_GE(p.dx, 0.f);
          ASSERT_LT(p.dx, 1.f);
          ++cells[size_t(int(p.dy * float(ny)) * nx + int(p.dx * float(nx)))];
        }
        for (int c : cells) ASSERT_EQ(c, 1) << "m " << m << " start " << start << " grid " << nx << "x" << ny;
      }
}

Scene adaptiveShowcase() {
  Warnings w;
  Scene s = loadScene(sourcePath("scenes/showcase.json"), w);
  s.camera.width = 72;
  s.camera.height = 54;
  s.render.spp = 64;
  s.render.minSpp = 8;
  s.render.targetError = 0.02f;
  return s;
}

TEST(Adaptive, ImageAndSampleCountsAreBitIdenticalForAnyThreadCountAndTileSize) {
  const Scene s = adaptiveShowcase();
  const RenderResult a = renderWith(s, 1, 32), b = renderWith(s, 2, 7), c = renderWith(s, 2, 16);
  for (const RenderResult* r : {&b, &c}) {
    ASSERT_EQ(r->film.color.size(), a.film.color.size());
    for (size_t i = 0; i < a.film.color.size(); ++i) {
      ASSERT_EQ(r->film.samples[i], a.film.samples[i]) << i;
      ASSERT_EQ(r->film.color[i].x, a.film.color[i].x) << i;
      ASSERT_EQ(r->film.color[i].y, a.film.color[i].y) << i;
      ASSERT_EQ(r->film.color[i].z, a.film.color[i].z) << i;
    }
  }
  // Some pixels stopped early and some went on: the frame is neither uniform nor capped.
  EXPECT_LT(a.rays.pixelSamples, uint64_t(s.render.spp) * a.rays.pixels / 2);
  EXPECT_EQ(a.rays.maxPixelSamples, uint32_t(s.render.spp));
}

TEST(Adaptive, AFlatFrameStopsAtMinSpp) {
  Scene s = emptyScene(20, 12);
  s.render.background = {0.3f, 0.5f, 0.7f};
  s.render.spp = 256;
  s.render.minSpp = 4;
  s.render.targetError = 1e-6f;  // as strict as it gets: a flat frame's variance is 0
  // A flat, evenly lit matte quad over the lower half (no highlight to vary across a
  // pixel); the upper half is background.
  Material matte = defaultMaterial();
  matte.specular = Color(0.f);
  const uint32_t m = addMaterial(s, matte);
  addTriangle(s, {-100, -100, 0}, {100, -100, 0}, {100, -0.3f, 0}, m);
  addTriangle(s, {-100, -100, 0}, {100, -0.3f, 0}, {-100, -0.3f, 0}, m);
  s.lights.push_back(directionalLight({0, 0, -1}));
  const RenderResult r = renderWith(s, 2, 8);
  size_t edge = 0;
  for (size_t i = 0; i < r.film.samples.size(); ++i) {
    if (r.film.alpha[i] == 0.f || r.film.alpha[i] == 1.f)
      ASSERT_EQ(r.film.samples[i], 4.f) << i;  // flat: background or quad alone
    else
      ++edge;  // pixels the quad's edge crosses keep sampling
  }
  EXPECT_LE(edge, 20u);
}

TEST(Adaptive, AGlassSilhouetteTakesMoreSamplesThanTheBackground) {
  Scene s = emptyScene(48, 36);
  s.render.spp = 128;
  s.render.minSpp = 8;
  s.render.targetError = 0.02f;
  Material glass = defaultMaterial();
  glass.diffuse = Color(0.f);
  glass.ambient = Color(0.f);
  glass.transmit = 0.9f;
  glass.reflect = 0.1f;
  glass.ior = 1.5f;
  addSphere(s, {0, 0, 0}, 1.2f, addMaterial(s, glass));
  addTriangle(s, {-50, -1.3f, -50}, {50, -1.3f, 50}, {50, -1.3f, -50});  // a lit floor under it
  addTriangle(s, {-50, -1.3f, -50}, {-50, -1.3f, 50}, {50, -1.3f, 50});
  s.lights.push_back(pointLight({2, 4, 4}, 1.f));
  const RenderResult r = renderWith(s, 2, 16);
  double silhouette = 0, background = 0;
  size_t ns = 0, nb = 0;
  for (int y = 0; y < 36; ++y)
    for (int x = 0; x < 48; ++x) {
      const size_t i = r.film.index(x, y);
      const Vec3f d = normalize(PinholeCamera(s.camera).generate(x + 0.5f, y + 0.5f).dir);
      // The sphere's outline seen from (0, 0, 5): the angle to its centre near asin(r / 5).
      const float angle = std::acos(std::clamp(-d.z, -1.f, 1.f)), rim = std::asin(1.2f / 5.f);
      if (std::fabs(angle - rim) < 0.01f) {
        silhouette += r.film.samples[i];
        ++ns;
      } else if (r.film.alpha[i] == 0.f) {
        background += r.film.samples[i];
        ++nb;
      }
    }
  ASSERT_GT(ns, 10u);
  ASSERT_GT(nb, 10u);
  EXPECT_EQ(background / double(nb), 8.0);  // nothing there: the first round shows no variance
  EXPECT_GT(silhouette / double(ns), 3 * 8.0);
}

TEST(Progressive, EachPassIsExactlyTheRenderAtItsSpp) {
  Scene s = adaptiveShowcase();
  s.render.targetError = 0.f;  // uniform passes: 1, 2, 4, 8
  s.render.spp = 8;
  RenderOptions o;
  o.threads = 2;
  o.timeLimit = 600;  // never reached: all passes finish
  std::vector<int> seen;
  o.checkpoint = [&](const RenderResult& pass) { seen.push_back(pass.passSpp); };
  const RenderResult progressive = render(s, o);
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 4, 8}));
  EXPECT_EQ(progressive.passes, 4);
  EXPECT_FALSE(progressive.stoppedByTime);
  const RenderResult plain = renderWith(s, 1, 32, {});
  for (size_t i = 0; i < plain.film.color.size(); ++i) ASSERT_EQ(progressive.film.color[i].x, plain.film.color[i].x);
  // Every pass's rays count; the samples per pixel are the last pass's.
  EXPECT_EQ(progressive.rays[RayKind::Primary], plain.rays[RayKind::Primary] * 15 / 8);
  EXPECT_EQ(progressive.rays.pixelSamples, plain.rays.pixelSamples);
}

class AdaptiveCli : public TempDirTest {};

TEST_F(AdaptiveCli, SummaryAndStatsReportTheSamplesTheAovHolds) {
  const CliResult r =
      runLumina("render scenes/fig6-refraction.json --width 64 --height 48 --spp 64 --target-error 0.03 "
                "--aov samples -o " +
                file("a.exr") + " --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("adaptive to error 0.03"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(slurp(file("s.json")));
  const ExrImage img = readExr(file("a.exr"));
  ASSERT_TRUE(img.ok);
  const int c = img.spec.channelindex("samples");
  ASSERT_GE(c, 0);
  double sum = 0, most = 0;
  for (size_t i = 0; i < size_t(64 * 48); ++i) {
    const float v = img.px[i * size_t(img.spec.nchannels) + size_t(c)];
    sum += v;
    most = std::max(most, double(v));
  }
  EXPECT_DOUBLE_EQ(j["samples"]["mean"].get<double>(), sum / (64 * 48));
  EXPECT_EQ(j["samples"]["max"].get<double>(), most);
  EXPECT_TRUE(j["samples"]["adaptive"].get<bool>());
}

TEST_F(AdaptiveCli, BadTargetsAreOneLineAndExitTwo) {
  for (const char* args : {"--target-error 0", "--target-error -0.1", "--target-error nan", "--target-error inf",
                           "--target-error 0.1 --spp 16 --min-spp 32", "--time-limit 0", "--time-limit nan"}) {
    SCOPED_TRACE(args);
    const CliResult r = runLumina(std::string("render scenes/fig2-triangle.json -q -o ") + file("x.exr") + " " + args);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(file("x.exr")));
  }
}

// A frame that would take about a minute at its spp, limited to one second: a valid image
// of fewer samples, written well within the limit plus the process's own start and write.
TEST_F(AdaptiveCli, TimeLimitWritesTheLastFinishedPassInTime) {
  const auto start = std::chrono::steady_clock::now();
  const CliResult r = runLumina("render scenes/showcase.json --width 320 --height 240 --spp 8192 --time-limit 1 -o " +
                                file("t.exr") + " --stats-json " + file("s.json"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_LT(seconds, 1.0 + 10.0);  // generous: a loaded CI machine; the full render takes far longer
  const auto j = nlohmann::json::parse(slurp(file("s.json")));
  EXPECT_TRUE(j["progressive"]["stopped_by_time"].get<bool>());
  const int spp = j["progressive"]["spp"].get<int>();
  EXPECT_GE(spp, 1);
  EXPECT_LT(spp, 8192);
  EXPECT_LT(j["render_seconds"].get<double>(), 1.0 + 0.5);  // the running pass stops within a block
  const ExrImage img = readExr(file("t.exr"));
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.spec.get_int_attribute("lumina:spp"), spp);
  double total = 0;
  for (float v : img.px) total += v;
  EXPECT_GT(total, 0.0);
}

// --time-limit with --partial-every: the passes are handed to the checkpoint as they finish
// (Progressive.EachPassIsExactlyTheRenderAtItsSpp checks which), and the finished render
// replaces the last partial file: the final pass, without a "finished" channel.
TEST_F(AdaptiveCli, TimeLimitWorksWithPartialEvery) {
  const CliResult r = runLumina("render scenes/fig6-refraction.json --width 48 --height 36 --spp 16 --time-limit 60 "
                                "--partial-every 30 -q -o " +
                                file("p.exr") + " --stats-json " + file("s.json"));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(file("s.json")));
  EXPECT_EQ(j["progressive"]["passes"].get<int>(), 5);  // 1, 2, 4, 8, 16
  EXPECT_FALSE(j["progressive"]["stopped_by_time"].get<bool>());
  const ExrImage img = readExr(file("p.exr"));
  ASSERT_TRUE(img.ok);
  EXPECT_EQ(img.spec.get_int_attribute("lumina:spp"), 16);
  EXPECT_LT(img.spec.channelindex("finished"), 0);  // the finished render replaced the passes
}

}  // namespace
}  // namespace lumina
