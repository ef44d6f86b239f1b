#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include <cmath>
#include <optional>

#include "app/commands.h"
#include "check/image_compare.h"
#include "distributed/cluster.h"
#include "output/atomic_file.h"
#include "output/image_writer.h"
#include "render/camera.h"
#include "render/cryptomatte_names.h"
#include "render/memory_estimate.h"
#include "render/renderer.h"
#include "render/texture.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "scene/scene_json.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/progress.h"
#include "util/stats.h"

namespace lumina {

AovSet parseAovList(const std::string& list);

namespace {

struct RenderArgs {
  std::string scene;
  std::string output = "out.exr";
  std::string preview;
  std::string statsJson;
  std::string aovs;
  int width = 0, height = 0, spp = 0, maxDepth = -1, threads = 0, tileSize = 0, emitterSamples = 0;
  bool fullFloat = false, quiet = false;
  std::string compression = compressionName(kDefaultCompression);
  int zipLevel = kDefaultZipLevel;
  std::string intersector = "embree";
  std::string quality = "medium";
  bool fast = false, bruteForce = false;
  std::string objParser = "fast";
  std::string referenceImage;
  std::vector<double> crop;       // X0 X1 Y0 Y1, fractions
  std::vector<int> pixelBounds;   // X0 X1 Y0 Y1, pixels, half-open
  bool partial = false;
  double partialEvery = 0;        // seconds; > 0 implies partial
  std::string memoryLimit;        // empty: what the machine has available
  bool sandbox = false;
  int textureMemoryMB = TextureOptions{}.maxMemoryMB;
  int cryptoRanks = kDefaultCryptoRanks;
  PreviewOptions view;
  std::optional<double> targetError;  // adaptive sampling, when given
  int minSpp = 0;
  std::optional<double> timeLimit;    // progressive passes, when given
};

// How render `r` of `scene` is written: the options' output settings, and what the EXR
// header records of the frame: OpenEXR's standard camera matrices (world space, so that
// a compositor can rebuild the camera and use Z, N and P with it), the renderer, its
// version, the scene, spp and the render time; the Cryptomatte names.
WriteOptions writeOptionsFor(const RenderArgs& a, const Scene& scene, const RenderResult& r) {
  WriteOptions wo;
  wo.fullFloat = a.fullFloat;
  wo.compression = parseCompression(a.compression, "--compression");
  wo.zipLevel = a.zipLevel;
  wo.threads = a.threads;
  wo.preview = a.view;
  const CameraMatrices m = cameraMatrices(scene.camera, scene.origin);
  wo.attributes = {{"worldToCamera", m.worldToCamera},
                   {"worldToNDC", m.worldToNDC},
                   {"lumina:version", std::string(LUMINA_VERSION)},
                   {"lumina:scene", a.scene},
                   {"lumina:spp", r.passSpp > 0 ? r.passSpp : scene.render.spp},
                   {"lumina:maxDepth", scene.render.maxDepth},
                   {"lumina:renderSeconds", float(r.renderSeconds)}};
  if (scene.render.adaptive()) {
    wo.attributes.push_back({"lumina:targetError", scene.render.targetError});
    wo.attributes.push_back({"lumina:minSpp", scene.render.minSpp});
  }
  if (r.film.aovs().cryptoRanks > 0) {
    wo.cryptoObjectNames = cryptoObjectNames(scene);
    wo.cryptoMaterialNames = cryptoMaterialNames(scene);
  }
  return wo;
}

// Writes the finished tiles so far as an EXR with a "finished" mask channel.
size_t writePartial(const RenderResult& r, const std::string& path, WriteOptions wo) {
  std::vector<float> mask;
  const Film film = finishedTiles(r, mask);
  wo.finished = &mask;
  wo.tiles = r.grid.count();
  wo.tilesFinished = r.ledger ? r.ledger->count() : 0;
  writeImage(film, path, wo);
  return wo.tilesFinished;
}

// The part of the frame to render, from --crop or --pixel-bounds (empty: all of it).
PixelBounds renderWindow(const RenderArgs& a, const Scene& scene) {
  const int w = scene.camera.width, h = scene.camera.height;
  if (!a.crop.empty()) return cropWindowToPixels(a.crop[0], a.crop[1], a.crop[2], a.crop[3], w, h, "--crop");
  if (a.pixelBounds.empty()) return {};
  const PixelBounds b{a.pixelBounds[0], a.pixelBounds[1], a.pixelBounds[2], a.pixelBounds[3]};
  validatePixelBounds(b, w, h, "--pixel-bounds");
  return b;
}

void applyOverrides(const RenderArgs& a, Scene& scene) {
  if (a.width > 0 || a.height > 0) {
    validateResolution(a.width > 0 ? a.width : scene.camera.width, a.height > 0 ? a.height : scene.camera.height,
                       "--width/--height");
    if (a.width > 0) scene.camera.width = a.width;
    if (a.height > 0) scene.camera.height = a.height;
    // An auto-framed camera must be re-framed for the new aspect ratio.
    if (scene.autoFramed) {
      frameBounds(scene.bounds(), scene.camera);
      scene.lights = defaultLightRig(scene.camera);
    }
  }
  if (a.spp > 0) scene.render.spp = a.spp;
  if (a.maxDepth >= 0) scene.render.maxDepth = std::min(a.maxDepth, SceneLimits::kMaxDepth);
  if (a.emitterSamples > 0) scene.render.emitterSamples = a.emitterSamples;
  if (a.targetError) {
    if (!(*a.targetError > 0.0) || !std::isfinite(*a.targetError) || *a.targetError > 1e30)
      throw InputError("--target-error", "must be a positive finite number, got " + std::to_string(*a.targetError));
    scene.render.targetError = float(*a.targetError);
  }
  if (a.minSpp > 0) scene.render.minSpp = a.minSpp;
  if (scene.render.adaptive() && scene.render.minSpp > scene.render.spp)
    throw InputError("--min-spp", std::to_string(scene.render.minSpp) + " is above --spp " +
                                      std::to_string(scene.render.spp) + " (--spp is the adaptive cap)");
}

std::string millions(uint64_t n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3fM", double(n) / 1e6);
  return buf;
}

struct Summary {
  double loadSeconds, writeSeconds, previewSeconds;  // writeSeconds includes the preview's
  double timeLimit;  // 0: not progressive
  int threads;
  std::string compression;
  size_t textureMaps;
  Textures::Memory textureMemory;
};

nlohmann::json statsJson(const Scene& scene, const RenderResult& r, const Summary& s) {
  const double mrays = r.renderSeconds > 0 ? double(r.rays.total()) / r.renderSeconds / 1e6 : 0.0;
  return {{"triangles", scene.triangleCount()},
          {"instances", scene.instances.size()},
          {"instanced_triangles", scene.instancedTriangleCount()},
          {"spheres", scene.spheres.size()},
          {"lights", scene.lights.size()},
          {"width", scene.camera.width},
          {"height", scene.camera.height},
          {"window", {r.film.window().x0, r.film.window().x1, r.film.window().y0, r.film.window().y1}},
          {"spp", scene.render.spp},
          {"samples", {{"mean", r.rays.pixels ? double(r.rays.pixelSamples) / double(r.rays.pixels) : 0.0},
                       {"max", r.rays.maxPixelSamples},
                       {"adaptive", scene.render.adaptive()},
                       {"target_error", scene.render.targetError},
                       {"min_spp", scene.render.minSpp}}},
          {"progressive", {{"time_limit", s.timeLimit}, {"passes", r.passes}, {"spp", r.passSpp},
                           {"stopped_by_time", r.stoppedByTime}}},
          {"threads", s.threads},
          {"tiles", r.tiles},
          {"load_seconds", s.loadSeconds},
          {"build_seconds", r.buildSeconds},
          {"render_seconds", r.renderSeconds},
          {"write_seconds", s.writeSeconds},
          {"preview_write_seconds", s.previewSeconds},
          {"compression", s.compression},
          {"textures", {{"maps", s.textureMaps}, {"cache_used_mb", s.textureMemory.usedMB},
                        {"cache_limit_mb", s.textureMemory.limitMB}}},
          {"rays",
           {{"primary", r.rays[RayKind::Primary]},
            {"shadow", r.rays[RayKind::Shadow]},
            {"reflection", r.rays[RayKind::Reflection]},
            {"refraction", r.rays[RayKind::Refraction]},
            {"total", r.rays.total()}}},
          {"mrays_per_second", mrays},
          {"peak_rss_bytes", peakRssBytes()},
          {"stages",
           {{"shadow", r.features.shadows()},
            {"reflection", r.features.reflection},
            {"refraction", r.features.refraction},
            {"aov", r.features.aovs.any()}}}};
}

void printSummary(const nlohmann::json& j, const std::vector<std::string>& written) {
  const auto& rays = j["rays"];
  std::printf("geometry     %llu triangles, %llu spheres, %llu lights", j["triangles"].get<unsigned long long>(),
              j["spheres"].get<unsigned long long>(), j["lights"].get<unsigned long long>());
  if (j["instances"].get<size_t>() > 0)
    std::printf(", %llu instances placing %llu triangles", j["instances"].get<unsigned long long>(),
                j["instanced_triangles"].get<unsigned long long>());
  std::printf("\n");
  std::printf("load         %.3f s\n", j["load_seconds"].get<double>());
  std::printf("BVH build    %.3f s\n", j["build_seconds"].get<double>());
  std::printf("render       %.3f s  (%dx%d, %d spp, %llu tiles, %d threads)\n", j["render_seconds"].get<double>(),
              j["width"].get<int>(), j["height"].get<int>(), j["spp"].get<int>(),
              j["tiles"].get<unsigned long long>(), j["threads"].get<int>());
  if (const auto& smp = j["samples"]; smp["adaptive"].get<bool>())
    std::printf("samples      adaptive to error %g: mean %.2f, max %u per pixel (min %d, cap %d)\n",
                smp["target_error"].get<double>(), smp["mean"].get<double>(), smp["max"].get<unsigned>(),
                smp["min_spp"].get<int>(), j["spp"].get<int>());
  if (const auto& pr = j["progressive"]; pr["time_limit"].get<double>() > 0)
    std::printf("progressive  %d passes in the %g s limit, the last at %d spp%s\n", pr["passes"].get<int>(),
                pr["time_limit"].get<double>(), pr["spp"].get<int>(),
                pr["stopped_by_time"].get<bool>() ? " (stopped by the time limit)" : "");
  if (const auto& t = j["textures"]; t["maps"].get<size_t>() > 0)
    std::printf("textures     %zu maps, cache %.1f MB of %.0f MB\n", t["maps"].get<size_t>(),
                t["cache_used_mb"].get<double>(), t["cache_limit_mb"].get<double>());
  const auto& w = j["window"];
  if (w[0] != 0 || w[1] != j["width"] || w[2] != 0 || w[3] != j["height"])
    std::printf("window       x [%d, %d)  y [%d, %d) of the frame\n", w[0].get<int>(), w[1].get<int>(), w[2].get<int>(),
                w[3].get<int>());
  std::printf("rays         primary %s  shadow %s  reflection %s  refraction %s  total %s\n",
              millions(rays["primary"]).c_str(), millions(rays["shadow"]).c_str(),
              millions(rays["reflection"]).c_str(), millions(rays["refraction"]).c_str(),
              millions(rays["total"]).c_str());
  if (j.contains("ranks")) {
    std::string tiles;
    for (const auto& r : j["ranks"]) tiles += (tiles.empty() ? "" : " / ") + std::to_string(r["tiles"].get<uint64_t>());
    std::printf("ranks        %zu MPI ranks, tiles per rank %s\n", j["ranks"].size(), tiles.c_str());
  }
  std::printf("write        %.3f s", j["write_seconds"].get<double>());
  if (!written.empty() && formatForPath(written.front()) == ImageFormat::Exr)
    std::printf("  (EXR %s", j["compression"].get<std::string>().c_str());
  else
    std::printf("  (%s", written.empty() ? "" : written.front().c_str());
  if (j["preview_write_seconds"].get<double>() > 0) std::printf("; preview %.3f s", j["preview_write_seconds"].get<double>());
  std::printf(")\n");
  std::printf("speed        %.2f Mrays/s\n", j["mrays_per_second"].get<double>());
  std::printf("peak memory  %.1f MB\n", double(j["peak_rss_bytes"].get<uint64_t>()) / 1e6);
  if (j.contains("reference_image")) {
    const auto& r = j["reference_image"];
    std::printf("vs reference MSE %.3e  PSNR %s dB  max abs %.3e  (%s)\n", r["mse"].get<double>(),
                r["psnr"].is_string() ? "inf" : std::to_string(r["psnr"].get<double>()).c_str(),
                r["max_abs"].get<double>(), r["path"].get<std::string>().c_str());
  }
  for (const std::string& w : written) std::printf("wrote        %s\n", w.c_str());
}

// What a render needs that bad input can break, made before any rendering.
struct Prepared {
  Scene scene;
  Warnings warnings;
  AovSet aovs;
  PixelBounds window;
  std::optional<Film> reference;
  double loadSeconds = 0;
  uint64_t memoryLimit = 0;
};

Prepared prepare(const RenderArgs& a, const Cluster& cluster) {
  Prepared p;
  p.aovs = parseAovList(a.aovs);
  if (p.aovs.cryptoRanks > 0) p.aovs.cryptoRanks = a.cryptoRanks;
  if (a.memoryLimit == "none") p.memoryLimit = UINT64_MAX;
  else if (!a.memoryLimit.empty()) p.memoryLimit = std::max<uint64_t>(1, parseByteSize(a.memoryLimit, "--memory-limit"));
  if (a.timeLimit) {
    if (!(*a.timeLimit > 0.0) || !std::isfinite(*a.timeLimit))
      throw InputError("--time-limit", "must be a positive number of seconds, got " + std::to_string(*a.timeLimit));
    if (cluster.distributed())
      throw InputError("--time-limit", "is not supported under mpirun (the ranks would end passes apart)");
  }
  const ImageFormat format = formatForPath(a.output);
  if (p.aovs.any() && format != ImageFormat::Exr) throw InputError(a.output, "AOVs need an .exr output");
  if ((a.partial || a.partialEvery > 0) && format != ImageFormat::Exr)
    throw InputError(a.output, "--partial needs an .exr output (the unfinished pixels are marked in a channel)");
  if (!a.preview.empty() && formatForPath(a.preview) == ImageFormat::Exr)
    throw InputError(a.preview, "--preview must be .png or .jpg");
  const bool previews = !a.preview.empty() || format != ImageFormat::Exr;
  if (previews) checkPreview(a.view, "--view");
  // Only rank 0 writes, so only its view of the output folder matters.
  if (cluster.isRoot()) {
    checkWritable(a.output);
    if (!a.preview.empty()) checkWritable(a.preview);
    if (!a.statsJson.empty()) checkCanCreate(a.statsJson);
  }
  Stopwatch loadClock;
  LoadOptions lo;
  lo.objParser = a.objParser == "tinyobj" ? LoadOptions::ObjParser::Tinyobj : LoadOptions::ObjParser::Fast;
  lo.progress = !a.quiet && cluster.isRoot() && ProgressBar::stderrIsTerminal();
  lo.sandbox = a.sandbox;
  p.scene = loadScene(a.scene, p.warnings, lo);
  applyOverrides(a, p.scene);
  p.window = renderWindow(a, p.scene);
  p.loadSeconds = loadClock.seconds();
  if (!a.referenceImage.empty()) {
    if (!p.window.empty()) throw InputError(a.referenceImage, "--reference-image needs a whole-frame render, not a crop");
    p.reference = readColorImage(a.referenceImage);
    if (p.reference->width() != p.scene.camera.width || p.reference->height() != p.scene.camera.height)
      throw InputError(a.referenceImage, "is " + std::to_string(p.reference->width()) + "x" +
                                             std::to_string(p.reference->height()) + ", the render " +
                                             std::to_string(p.scene.camera.width) + "x" +
                                             std::to_string(p.scene.camera.height));
  }
  return p;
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

Command addRenderCommand(CLI::App& app, const Cluster& cluster) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene (.json) or a bare .obj to an image");
  cmd->add_option("scene", a->scene, "Scene file (.json) or bare .obj")->required();
  cmd->add_option("-o,--output", a->output,
                  "Output image: .exr (linear half-float RGBA, A = coverage), .png/.jpg (sRGB 8-bit preview)")
      ->capture_default_str();
  cmd->add_option("--preview", a->preview, "Also write an sRGB PNG preview to this path");
  cmd->add_flag("--float", a->fullFloat, "Write EXR colour channels as 32-bit float instead of half");
  cmd->add_option("--compression", a->compression,
                  "EXR compression: zip (default: lossless, 16-row blocks), zips, piz, rle, none (fastest, largest), "
                  "or lossy pxr24, b44, b44a, dwaa, dwab")
      ->check(CLI::IsMember(compressionNames()))
      ->capture_default_str();
  cmd->add_option("--zip-level", a->zipLevel, "zlib level for zip and zips, 1 (fastest) to 9 (smallest)")
      ->check(CLI::Range(1, 9))
      ->capture_default_str();
  cmd->add_option("--width", a->width, "Image width (overrides the scene)")->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--height", a->height, "Image height (overrides the scene)")->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--spp", a->spp, "Samples per pixel, stratified jitter (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxSpp));
  cmd->add_option("--target-error", a->targetError,
                  "Adaptive sampling: each pixel takes samples in rounds of --min-spp until the relative standard "
                  "error of its mean luminance is at most E (docs/adaptive.md), --spp at most");
  cmd->add_option("--time-limit", a->timeLimit,
                  "Render progressively, whole-frame passes of doubling samples up to --spp, and write the last "
                  "pass that finished when SECONDS have passed (or --target-error is met everywhere)");
  cmd->add_option("--min-spp", a->minSpp,
                  "With --target-error: the samples of a round, and the fewest a pixel takes (default 8)")
      ->check(CLI::Range(1, SceneLimits::kMaxSpp));
  cmd->add_option("--emitter-samples", a->emitterSamples,
                  "Shadow rays toward emitters (MTL Ke, JSON emission) per shading point (overrides the scene's "
                  "render.emitter_samples; default 4)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--max-depth", a->maxDepth, "Maximum reflection/refraction depth (overrides the scene; capped at 64)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 4096))->capture_default_str();
  cmd->add_option("--tile-size", a->tileSize, "Tile edge in pixels (overrides the scene; default 32)")->check(CLI::Range(1, 4096));
  cmd->add_option("--aov", a->aovs,
                  "Extra EXR channels, comma-separated: depth (Z), normal (N.X/N.Y/N.Z), albedo (albedo.R/G/B), "
                  "object (object id), position (P.X/P.Y/P.Z, world space), passes (light passes ambient, diffuse, "
                  "specular, emission, reflection, refraction, background: .R/.G/.B each, summing to the beauty), "
                  "cryptomatte (CryptoObject and CryptoMaterial), all");
  cmd->add_option("--crypto-ranks", a->cryptoRanks,
                  "Cryptomatte ids kept per pixel and layer, by coverage (2 per RGBA group)")
      ->check(CLI::Range(1, 32))
      ->capture_default_str();
  cmd->add_option("--intersector", a->intersector,
                  "embree (default), reference (Cramer's rule + analytic spheres in double over a plain BVH), "
                  "or reference-float")
      ->check(CLI::IsMember({"embree", "reference", "reference-double", "reference-float"}))
      ->capture_default_str();
  cmd->add_option("--bvh-quality", a->quality, "Embree BVH build quality: low, medium, high")
      ->check(CLI::IsMember({"low", "medium", "high"}))
      ->capture_default_str();
  cmd->add_flag("--no-robust", a->fast,
                "Embree without RTC_SCENE_FLAG_ROBUST: a few percent faster, but rays can slip through shared edges");
  cmd->add_flag("--brute-force", a->bruteForce, "Reference: test every primitive for every ray (no BVH)");
  cmd->add_option("--obj-parser", a->objParser,
                  "fast (Lumina's parallel parser, default) or tinyobj (tinyobjloader, single-threaded)")
      ->check(CLI::IsMember({"fast", "tinyobj"}))
      ->capture_default_str();
  cmd->add_option("--reference-image", a->referenceImage,
                  "Compare the render with this image (same size): prints MSE and PSNR, adds them to --stats-json");
  auto* crop = cmd->add_option("--crop", a->crop,
                                "Render only this part of the frame, X0 X1 Y0 Y1 as fractions (pbrt's crop window); "
                                "the EXR's data window is the part, its display window the frame")
                   ->expected(4);
  cmd->add_option("--pixel-bounds", a->pixelBounds,
                  "Render only pixels X0 <= x < X1, Y0 <= y < Y1 of the frame (as --crop, in pixels)")
      ->expected(4)
      ->excludes(crop);
  cmd->add_flag("--partial", a->partial,
                "If interrupted (SIGINT/SIGTERM), write the finished tiles as a valid EXR, with a channel "
                "\"finished\" (1 finished, 0 not) and RGBA 0 where not, instead of writing nothing");
  cmd->add_option("--partial-every", a->partialEvery,
                  "Also write that partial EXR to the output every SECONDS while rendering (implies --partial); "
                  "the finished render replaces it")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--memory-limit", a->memoryLimit,
                  "Refuse, before building the BVH, a render whose memory estimate exceeds SIZE (512M, 8G; "
                  "default: the memory available now; \"none\": no check)");
  cmd->add_flag("--sandbox", a->sandbox,
                "Untrusted scenes: refuse any file the scene or its OBJs name outside the scene file's folder "
                "(absolute paths, .., symlinks out)");
  cmd->add_option("--texture-memory", a->textureMemoryMB,
                  "Most memory the texture cache may hold, in MB (OpenImageIO's max_memory_MB; default " +
                      std::to_string(a->textureMemoryMB) + ")")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--exposure", a->view.exposure,
                  "Preview (.png/.jpg) exposure in stops: values are scaled by 2^STOPS before the view")
      ->capture_default_str();
  cmd->add_option("--view", a->view.view,
                  "Preview view transform: clip (default: sRGB, over 1.0 clips), standard (OpenColorIO's sRGB), "
                  "filmic (ACES 1.0 SDR output transform: highlights roll off), or with --ocio-config a view of "
                  "that config (default: its default view)");
  cmd->add_option("--display", a->view.display, "With --ocio-config: the display (default: the config's default)");
  cmd->add_option("--ocio-config", a->view.config,
                  "OpenColorIO config (.ocio) for the preview's view (default: $OCIO when set); the render's "
                  "colours are its scene_linear role");
  cmd->add_option("--stats-json", a->statsJson, "Write the render summary as JSON to this file");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress bar, no summary (errors and warnings still print)");
  return [a, cmd, &cluster]() {
    // $OCIO names the config, as for every OpenColorIO application, unless one is given;
    // a view named on the command line without a config stays a built-in one.
    if (a->view.config.empty() && cmd->count("--view") == 0)
      if (const char* env = std::getenv("OCIO"); env && *env) a->view.config = env;
    if (!a->view.config.empty() && a->view.view == "clip") a->view.view.clear();
    // main() installed the handlers before anything else; this is the flag they set.
    const std::atomic<bool>& interrupted = InterruptFlag::install();
    // Everything bad input can break happens first, on every rank; the ranks agree on
    // the outcome so that a job with a bad scene stops whole, with one message.
    Prepared p;
    Cluster::Failure failure = failureOf([&] { p = prepare(*a, cluster); });
    failure = cluster.agree(failure);
    if (!failure.message.empty()) {
      if (cluster.isRoot()) std::fprintf(stderr, "lumina: error: %s\n", failure.message.c_str());
      return failure.exitCode;
    }
    const bool talk = !a->quiet && cluster.isRoot();
    if (cluster.isRoot())
      for (const std::string& w : p.warnings.lines) std::fprintf(stderr, "%s\n", w.c_str());
    const Scene& scene = p.scene;
    // Maps are opened now (headers only), so that a missing one warns before the render.
    Warnings textureWarnings;
    const Textures textures(scene, TextureOptions{a->textureMemoryMB}, textureWarnings);
    if (cluster.isRoot())
      for (const std::string& w : textureWarnings.lines) std::fprintf(stderr, "%s\n", w.c_str());

    RenderOptions options;
    options.textures = &textures;
    options.threads = a->threads;
    options.tileSize = a->tileSize;
    options.aovs = p.aovs;
    options.intersector = parseIntersectorKind(a->intersector);
    options.accel.quality = a->quality == "low"    ? AccelOptions::Quality::Low
                            : a->quality == "high" ? AccelOptions::Quality::High
                                                   : AccelOptions::Quality::Medium;
    options.accel.robust = !a->fast;
    options.accel.bruteForce = a->bruteForce;
    options.progress = talk && ProgressBar::stderrIsTerminal();
    options.accel.progress = options.progress;
    options.cancel = &interrupted;
    options.window = p.window;
    options.memoryLimit = p.memoryLimit;
    if (a->timeLimit) options.timeLimit = *a->timeLimit;
    std::vector<RankStats> ranks;
    options.driver = cluster.tileDriver(options, ranks);
    const bool partial = a->partial || a->partialEvery > 0;
    std::atomic<bool> checkpointFailed{false};
    if ((a->partialEvery > 0 || (a->timeLimit && partial)) && cluster.isRoot()) {
      options.checkpointSeconds = a->partialEvery;
      options.checkpoint = [&](const RenderResult& inProgress) {
        try {
          writePartial(inProgress, a->output, writeOptionsFor(*a, scene, inProgress));
        } catch (const std::exception& e) {
          // A failed checkpoint must not stop the render; say so once.
          if (!checkpointFailed.exchange(true)) std::fprintf(stderr, "lumina: warning: checkpoint: %s\n", e.what());
        }
      };
    }
    RenderResult result = [&] {
      if (!cluster.distributed()) return render(scene, options);
      // Past the agreement the ranks wait on each other, so a rank that fails now ends the job.
      RenderResult r{Film(1, 1, {}), {}, {}};
      const Cluster::Failure f = failureOf([&] { r = render(scene, options); });
      if (!f.message.empty()) {
        std::fprintf(stderr, "lumina: error (rank %d): %s\n", cluster.rank(), f.message.c_str());
        cluster.abort(f.exitCode);
      }
      return r;
    }();
    if (result.cancelled || options.cancel->load()) {
      const int sig = InterruptFlag::signal();
      if (partial && cluster.isRoot()) {
        const size_t done = writePartial(result, a->output, writeOptionsFor(*a, scene, result));
        std::fprintf(stderr, "lumina: interrupted by signal %d; wrote %zu of %zu tiles to %s (--partial)\n", sig, done,
                     result.grid.count(), a->output.c_str());
      } else {
        // Nothing is written: an existing output stays as it was.
        std::fprintf(stderr, "lumina: interrupted by signal %d; no output written\n", sig);
      }
      return 128 + sig;
    }
    if (!cluster.isRoot()) return 0;

    Stopwatch writeClock;
    const ReuseFreedBlocks reuse;  // main() set keepLargeAllocationsInTheirOwnMappings()
    const WriteOptions wo = writeOptionsFor(*a, scene, result);
    std::vector<std::string> written;
    writeImage(result.film, a->output, wo);
    written.push_back(a->output);
    Stopwatch previewClock;
    if (!a->preview.empty()) {
      writeImage(result.film, a->preview, wo);
      written.push_back(a->preview);
    }
    const Summary s{p.loadSeconds, writeClock.seconds(), a->preview.empty() ? 0.0 : previewClock.seconds(),
                    a->timeLimit.value_or(0.0),
                    a->threads > 0 ? a->threads : int(std::thread::hardware_concurrency()), a->compression,
                    textures.usableMaps(), textures.memory()};
    nlohmann::json j = statsJson(scene, result, s);
    if (cluster.distributed()) j["ranks"] = rankStatsJson(ranks);
    if (p.reference) {
      const ImageDifference d = compareFilms(result.film, *p.reference);
      j["reference_image"] = {{"path", a->referenceImage},
                              {"mse", d.rmse * d.rmse},
                              {"rmse", d.rmse},
                              {"psnr", std::isfinite(d.psnr) ? nlohmann::json(d.psnr) : nlohmann::json("inf")},
                              {"max_abs", d.maxAbs}};
    }
    if (!a->statsJson.empty()) writeTextAtomically(a->statsJson, j.dump(2) + "\n");
    if (talk) printSummary(j, written);
    return 0;
  };
}

}  // namespace lumina
