#include "app/render_summary.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "output/image_writer.h"
#include "util/stats.h"

namespace lumina {

namespace {

std::string millions(uint64_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3fM", double(n) / 1e6);
  return buf;
}

nlohmann::json rankStatsJson(const std::vector<RankStats>& ranks) {
  nlohmann::json out = nlohmann::json::array();
  for (const RankStats& r : ranks)
    out.push_back({{"rank", r.rank},
                   {"tiles", r.tiles},
                   {"busy_seconds", r.busySeconds},
                   {"bytes_sent", r.bytesSent},
                   {"rays", r.rays.total()}});
  return out;
}

}  // namespace

RenderSummary summarize(const Scene& scene, const RenderResult& r, const Textures& textures, RunFigures run) {
  RenderSummary s;
  s.triangles = scene.triangleCount();
  s.instances = scene.instances.size();
  s.instancedTriangles = scene.instancedTriangleCount();
  s.spheres = scene.spheres.size();
  s.lights = scene.lights.size();
  s.width = scene.camera.width;
  s.height = scene.camera.height;
  s.spp = scene.render.spp;
  s.window = r.film.window();
  s.meanSamples = r.rays.pixels ? double(r.rays.pixelSamples) / double(r.rays.pixels) : 0.0;
  s.maxSamples = r.rays.maxPixelSamples;
  s.adaptive = scene.render.adaptive();
  s.targetError = scene.render.targetError;
  s.minSpp = scene.render.minSpp;
  s.passes = r.passes;
  s.passSpp = r.passSpp;
  s.stoppedByTime = r.stoppedByTime;
  s.tiles = r.tiles;
  s.buildSeconds = r.buildSeconds;
  // Auto is left only where no Embree BVH was built (resolveBuildQuality).
  s.bvhQuality = r.bvhQuality == AccelOptions::Quality::Auto ? "reference" : buildQualityName(r.bvhQuality);
  s.filmSeconds = r.filmSeconds;
  s.filmMB = double(r.film.planeBytes()) / 1e6;
  s.renderSeconds = r.renderSeconds;
  s.run = std::move(run);
  s.textureMaps = textures.usableMaps();
  s.textureMemory = textures.memory();
  s.rays = r.rays;
  s.peakRssBytes = peakRssBytes();
  s.shadowStage = r.features.shadows();
  s.reflectionStage = r.features.reflection;
  s.refractionStage = r.features.refraction;
  s.aovStage = r.features.aovs.any();
  return s;
}

double RenderSummary::mraysPerSecond() const {
  return renderSeconds > 0 ? double(rays.total()) / renderSeconds / 1e6 : 0.0;
}

nlohmann::json RenderSummary::toJson() const {
  nlohmann::json j = {
      {"triangles", triangles},
      {"instances", instances},
      {"instanced_triangles", instancedTriangles},
      {"spheres", spheres},
      {"lights", lights},
      {"width", width},
      {"height", height},
      {"window", {window.x0, window.x1, window.y0, window.y1}},
      {"spp", spp},
      {"samples",
       {{"mean", meanSamples},
        {"max", maxSamples},
        {"adaptive", adaptive},
        {"target_error", targetError},
        {"min_spp", minSpp}}},
      {"progressive",
       {{"time_limit", run.timeLimit}, {"passes", passes}, {"spp", passSpp}, {"stopped_by_time", stoppedByTime}}},
      {"threads", run.threads},
      {"tiles", tiles},
      {"load_seconds", run.loadSeconds},
      {"build_seconds", buildSeconds},
      {"bvh_quality", bvhQuality},
      {"film_seconds", filmSeconds},
      {"render_seconds", renderSeconds},
      {"write_seconds", run.writeSeconds},
      {"preview_write_seconds", run.previewSeconds},
      {"compression", run.compression},
      {"textures",
       {{"maps", textureMaps}, {"cache_used_mb", textureMemory.usedMB}, {"cache_limit_mb", textureMemory.limitMB}}},
      {"rays",
       {{"primary", rays[RayKind::Primary]},
        {"shadow", rays[RayKind::Shadow]},
        {"reflection", rays[RayKind::Reflection]},
        {"refraction", rays[RayKind::Refraction]},
        {"total", rays.total()}}},
      {"mrays_per_second", mraysPerSecond()},
      {"peak_rss_bytes", peakRssBytes},
      {"stages",
       {{"shadow", shadowStage}, {"reflection", reflectionStage}, {"refraction", refractionStage}, {"aov", aovStage}}}};
  if (!ranks.empty()) j["ranks"] = rankStatsJson(ranks);
  if (reference)
    j["reference_image"] = {
        {"path", reference->path},
        {"mse", reference->rmse * reference->rmse},
        {"rmse", reference->rmse},
        {"psnr", std::isfinite(reference->psnr) ? nlohmann::json(reference->psnr) : nlohmann::json("inf")},
        {"max_abs", reference->maxAbs}};
  return j;
}

void RenderSummary::print() const {
  std::printf("geometry     %zu triangles, %zu spheres, %zu lights", triangles, spheres, lights);
  if (instances > 0) std::printf(", %zu instances placing %zu triangles", instances, instancedTriangles);
  std::printf("\n");
  std::printf("load         %.3f s\n", run.loadSeconds);
  std::printf("BVH build    %.3f s  (%s)\n", buildSeconds,
              bvhQuality == "reference" ? "the reference's BVH" : (bvhQuality + " quality").c_str());
  std::printf("film         %.3f s  (%.1f MB)\n", filmSeconds, filmMB);
  // The samples the image holds: an adaptive render's range (the samples line gives what
  // the pixels took), a progressive render's last pass, else the scene's count.
  const std::string samples = adaptive            ? std::to_string(minSpp) + "-" + std::to_string(spp) + " spp adaptive"
                              : run.timeLimit > 0 ? std::to_string(passSpp) + " spp"
                                                  : std::to_string(spp) + " spp";
  std::printf("render       %.3f s  (%dx%d, %s, %zu tiles, %d threads)\n", renderSeconds, width, height,
              samples.c_str(), tiles, run.threads);
  if (adaptive)
    std::printf("samples      adaptive to error %g: mean %.2f, max %u per pixel (min %d, cap %d)\n", targetError,
                meanSamples, maxSamples, minSpp, spp);
  if (run.timeLimit > 0)
    std::printf("progressive  %d passes in the %g s limit, the last at %d spp%s\n", passes, run.timeLimit, passSpp,
                stoppedByTime ? " (stopped by the time limit)" : "");
  if (textureMaps > 0)
    std::printf("textures     %zu maps, cache %.1f MB of %.0f MB\n", textureMaps, textureMemory.usedMB,
                textureMemory.limitMB);
  if (window.x0 != 0 || window.x1 != width || window.y0 != 0 || window.y1 != height)
    std::printf("window       x [%d, %d)  y [%d, %d) of the frame\n", window.x0, window.x1, window.y0, window.y1);
  std::printf("rays         primary %s  shadow %s  reflection %s  refraction %s  total %s\n",
              millions(rays[RayKind::Primary]).c_str(), millions(rays[RayKind::Shadow]).c_str(),
              millions(rays[RayKind::Reflection]).c_str(), millions(rays[RayKind::Refraction]).c_str(),
              millions(rays.total()).c_str());
  if (!ranks.empty()) {
    std::string tiles;
    for (const RankStats& r : ranks) tiles += (tiles.empty() ? "" : " / ") + std::to_string(r.tiles);
    std::printf("ranks        %zu MPI ranks, tiles per rank %s\n", ranks.size(), tiles.c_str());
  }
  const std::vector<std::string>& written = run.written;
  std::printf("write        %.3f s", run.writeSeconds);
  if (!written.empty() && formatForPath(written.front()) == ImageFormat::Exr)
    std::printf("  (EXR %s", run.compression.c_str());
  else
    std::printf("  (%s", written.empty() ? "" : written.front().c_str());
  if (run.previewSeconds > 0) std::printf("; preview %.3f s", run.previewSeconds);
  std::printf(")\n");
  std::printf("speed        %.2f Mrays/s\n", mraysPerSecond());
  std::printf("peak memory  %.1f MB\n", double(peakRssBytes) / 1e6);
  if (reference)
    std::printf("vs reference MSE %.3e  PSNR %s dB  max abs %.3e  (%s)\n", reference->rmse * reference->rmse,
                std::isfinite(reference->psnr) ? std::to_string(reference->psnr).c_str() : "inf", reference->maxAbs,
                reference->path.c_str());
  for (const std::string& w : written) std::printf("wrote        %s\n", w.c_str());
}

}  // namespace lumina
