#include "check/cross_check.h"

#include <nlohmann/json.hpp>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "check/compare_rays.h"
#include "check/recording_accel.h"
#include "render/sampler.h"
#include "render/texture.h"
#include "render/tile_renderer.h"

namespace lumina {

const char* causeName(Cause c) {
  switch (c) {
    case Cause::Edge:
      return "edge/vertex";
    case Cause::Grazing:
      return "grazing";
    case Cause::Endpoint:
      return "interval endpoint";
    case Cause::Coincident:
      return "coincident surfaces";
    case Cause::Unexplained:
      return "unexplained";
    case Cause::Count:
      break;
  }
  return "?";
}

namespace {

std::vector<Ray> randomRays(const Scene& scene, size_t n, uint32_t seed) {
  Bounds3f b = scene.bounds();
  // A scalar margin: a flat scene (one triangle) must not put every origin in its plane.
  const Vec3f margin(0.1f * length(b.diagonal()));
  b.lo = b.lo - margin;
  b.hi = b.hi + margin;
  std::vector<Ray> rays(n);
  Pcg32 rng(seed, 0x9e3779b97f4a7c15ULL);
  for (Ray& r : rays) {
    r.org = {b.lo.x + rng.uniform() * (b.hi.x - b.lo.x), b.lo.y + rng.uniform() * (b.hi.y - b.lo.y),
             b.lo.z + rng.uniform() * (b.hi.z - b.lo.z)};
    // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
    const float z = 2.f * rng.uniform() - 1.f, phi = 2.f * float(M_PI) * rng.uniform();
    const float s = std::sqrt(std::max(0.f, 1.f - z * z));
    r.dir = {s * std::cos(phi), s * std::sin(phi), z};
    r.kind = RayKind::Count;  // marks "random" in the per-kind table
  }
  return rays;
}

}  // namespace

template CrossCheckReport compareRays(const Scene&, const EmbreeAccel&, const ReferenceAccel<double>&,
                                      const std::vector<Ray>&, const CheckTolerances&);
template CrossCheckReport compareRays(const Scene&, const ReferenceAccel<float>&, const ReferenceAccel<double>&,
                                      const std::vector<Ray>&, const CheckTolerances&);

CrossCheckReport crossCheck(const Scene& scene, const CheckOptions& options) {
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  // Maps and cut-outs, for both intersectors alike (the app reported their warnings).
  Warnings textureWarnings;
  const Textures textures(scene, TextureOptions{}, textureWarnings);
  AccelOptions ao;
  ao.robust = options.robust;
  ao.cutout = textures.cutoutTest();
  ReferenceOptions refOptions;
  refOptions.cutout = ao.cutout;
  const EmbreeAccel embree(scene, ao);
  const ReferenceAccel<double> reference(scene, refOptions);

  // The rays a 1-spp render traces: camera rays and every ray they spawn.
  Scene oneSample = scene;
  oneSample.render.spp = 1;
  RenderOptions ro;
  ro.threads = threads;
  ro.textures = &textures;
  const RecordingAccel<EmbreeAccel> recorder(embree);
  renderFrame(oneSample, recorder, ro);
  std::vector<Ray> rays = recorder.takeRays();
  const std::vector<Ray> random = randomRays(scene, options.randomRays, options.seed);
  rays.insert(rays.end(), random.begin(), random.end());

  CrossCheckReport report = compareRays(scene, embree, reference, rays, options.tolerances);
  if (options.compareImages) {
    const RenderResult a = renderFrame(scene, embree, ro), b = renderFrame(scene, reference, ro);
    report.hasImages = true;
    report.image = compareFilms(a.film, b.film, options.imageThreshold);
    if (!options.diffPng.empty()) writeDifferencePng(a.film, b.film, options.diffPng);
  }
  return report;
}

namespace {
const char* kindLabel(size_t i) {
  static const char* names[] = {"primary", "shadow", "reflection", "refraction", "random"};
  return names[i];
}
}  // namespace

std::string formatReportTable(const CrossCheckReport& r) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %12s %14s %14s\n", "rays", "count", "hit agreement", "prim agreement");
  s << line;
  for (size_t i = 0; i < r.byKind.size(); ++i) {
    const KindCounts& k = r.byKind[i];
    if (!k.rays) continue;
    std::snprintf(line, sizeof line, "%-12s %12zu %13.6f%% %13.6f%%\n", kindLabel(i), k.rays,
                  100.0 * double(k.hitAgree) / double(k.rays), 100.0 * double(k.primAgree) / double(k.rays));
    s << line;
  }
  std::snprintf(line, sizeof line, "%-12s %12zu %13.6f%% %13.6f%%\n", "all", r.rays, 100.0 * r.hitAgreement(),
                100.0 * r.primAgreement());
  s << line;
  if (r.occlusionRays) {
    std::snprintf(line, sizeof line, "any-hit (shadow rays, rtcOccluded vs reference): %zu of %zu agree\n",
                  r.occlusionAgree, r.occlusionRays);
    s << line;
  }
  s << "\ndistance error, rays both hit on the same primitive (" << r.distanceAbs.count << "):\n";
  std::snprintf(line, sizeof line, "  %-10s %12s %12s %12s\n", "", "max", "mean", "99.9th pct");
  s << line;
  std::snprintf(line, sizeof line, "  %-10s %12.3e %12.3e %12.3e\n", "absolute", r.distanceAbs.max, r.distanceAbs.mean,
                r.distanceAbs.p999);
  s << line;
  std::snprintf(line, sizeof line, "  %-10s %12.3e %12.3e %12.3e\n", "relative", r.distanceRel.max, r.distanceRel.mean,
                r.distanceRel.p999);
  s << line;
  std::snprintf(line, sizeof line, "  %-10s %12.3e %12.3e %12.3e\n", "normal rad", r.normalAngle.max,
                r.normalAngle.mean, r.normalAngle.p999);
  s << line;
  s << "\ndisagreements by cause:\n";
  for (size_t i = 0; i < r.causes.size(); ++i) {
    std::snprintf(line, sizeof line, "  %-20s %10zu\n", causeName(Cause(i)), r.causes[i]);
    s << line;
  }
  if (r.causes[size_t(Cause::Edge)]) {
    std::snprintf(line, sizeof line, "  (edge/vertex hits lay within %.3g of a triangle's size from its edge)\n",
                  r.maxEdgeDistanceExplained);
    s << line;
  }
  for (const std::string& e : r.unexplainedExamples) s << "  unexplained: " << e << "\n";
  if (r.hasImages) {
    std::snprintf(line, sizeof line,
                  "\nimages (Embree vs reference, full render): RMSE %.3e  PSNR %.2f dB  max abs %.3e  "
                  "pixels over %.4g: %.4f%%%s\n",
                  r.image.rmse, r.image.psnr, r.image.maxAbs, r.image.threshold, 100.0 * r.image.shareOver,
                  r.image.nonFinite ? "  NON-FINITE VALUES" : "");
    s << line;
  }
  return s.str();
}

std::string reportJson(const CrossCheckReport& r) {
  using nlohmann::json;
  auto stats = [](const ErrorStats& e) {
    return json{{"count", e.count}, {"max", e.max}, {"mean", e.mean}, {"p999", e.p999}};
  };
  json kinds = json::object();
  for (size_t i = 0; i < r.byKind.size(); ++i)
    if (r.byKind[i].rays)
      kinds[kindLabel(i)] = {
          {"rays", r.byKind[i].rays}, {"hit_agree", r.byKind[i].hitAgree}, {"prim_agree", r.byKind[i].primAgree}};
  json causes = json::object();
  for (size_t i = 0; i < r.causes.size(); ++i) causes[causeName(Cause(i))] = r.causes[i];
  json j = {{"rays", r.rays},
            {"hit_agree", r.hitAgree},
            {"prim_agree", r.primAgree},
            {"hit_agreement", r.hitAgreement()},
            {"prim_agreement", r.primAgreement()},
            {"occlusion_rays", r.occlusionRays},
            {"occlusion_agree", r.occlusionAgree},
            {"unexplained", r.unexplained()},
            {"by_kind", kinds},
            {"causes", causes},
            {"max_edge_distance_explained", r.maxEdgeDistanceExplained},
            {"distance_abs", stats(r.distanceAbs)},
            {"distance_rel", stats(r.distanceRel)},
            {"normal_angle_rad", stats(r.normalAngle)},
            {"unexplained_examples", r.unexplainedExamples}};
  if (r.hasImages) {
    const auto psnr = std::isfinite(r.image.psnr) ? json(r.image.psnr) : json("inf");
    j["image"] = {{"rmse", r.image.rmse},           {"psnr", psnr},
                  {"max_abs", r.image.maxAbs},      {"share_over_threshold", r.image.shareOver},
                  {"threshold", r.image.threshold}, {"non_finite", r.image.nonFinite}};
  }
  return j.dump(2);
}

}  // namespace lumina
