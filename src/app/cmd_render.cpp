// `lumina render`: the command itself, kept to its steps (pbrt-v4's cmd/pbrt.cpp is the
// model): check and load everything bad input can break (prepare), open the textures,
// render (on every MPI rank), then write the outputs (render_outputs.h) and the summary
// (render_summary.h). The options are in render_args.h.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <thread>

#include "app/commands.h"
#include "app/render_args.h"
#include "app/render_outputs.h"
#include "app/render_summary.h"
#include "check/image_compare.h"
#include "distributed/cluster.h"
#include "output/atomic_file.h"
#include "output/image_writer.h"
#include "render/memory_estimate.h"
#include "render/renderer.h"
#include "render/texture.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/progress.h"
#include "util/stats.h"

namespace lumina {

AovSet parseAovList(const std::string& list);

namespace {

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
  if (a.width > 0 || a.height > 0)
    resizeFrame(scene, a.width > 0 ? a.width : scene.camera.width, a.height > 0 ? a.height : scene.camera.height,
                "--width/--height");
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

// What a render needs that bad input can break, made before any rendering.
struct Prepared {
  Scene scene;
  Warnings warnings;
  AovSet aovs;
  PixelBounds window;
  std::optional<Film> reference;
  double loadSeconds = 0;
  uint64_t memoryLimit = 0;
  std::shared_ptr<const OcioView> view;  // the preview's view, resolved once (checkPreview)
};

Prepared prepare(const RenderArgs& a, const Cluster& cluster) {
  Prepared p;
  p.aovs = parseAovList(a.aovs);
  if (p.aovs.cryptoRanks > 0) p.aovs.cryptoRanks = a.cryptoRanks;
  if (a.memoryLimit == "none")
    p.memoryLimit = UINT64_MAX;
  else if (!a.memoryLimit.empty())
    p.memoryLimit = std::max<uint64_t>(1, parseByteSize(a.memoryLimit, "--memory-limit"));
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
  if (previews) p.view = checkPreview(a.view, "--view").resolved;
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
    if (!p.window.empty())
      throw InputError(a.referenceImage, "--reference-image needs a whole-frame render, not a crop");
    p.reference = readColorImage(a.referenceImage);
    if (p.reference->width() != p.scene.camera.width || p.reference->height() != p.scene.camera.height)
      throw InputError(a.referenceImage, "is " + std::to_string(p.reference->width()) + "x" +
                                             std::to_string(p.reference->height()) + ", the render " +
                                             std::to_string(p.scene.camera.width) + "x" +
                                             std::to_string(p.scene.camera.height));
  }
  return p;
}

// The renderer's options from the command line and what prepare() made.
RenderOptions renderOptionsFor(const RenderArgs& a, const Prepared& p, const Textures& textures, bool talk,
                               const std::atomic<bool>& interrupted) {
  RenderOptions options;
  options.textures = &textures;
  options.threads = a.threads;
  options.tileSize = a.tileSize;
  options.aovs = p.aovs;
  options.intersector = parseIntersectorKind(a.intersector);
  options.accel.quality = parseBuildQuality(a.quality);
  options.accel.robust = !a.fast;
  options.accel.avx512 = !a.noAvx512;
  options.accel.avx2 = !a.noAvx2;
  options.accel.bruteForce = a.bruteForce;
  options.progress = talk && ProgressBar::stderrIsTerminal();
  options.accel.progress = options.progress;
  options.cancel = &interrupted;
  options.window = p.window;
  options.memoryLimit = p.memoryLimit;
  if (a.timeLimit) options.timeLimit = *a.timeLimit;
  return options;
}

// Renders alone, or as one rank: past the ranks' agreement they wait on each other, so a
// rank that fails now ends the job.
RenderResult renderOn(const Cluster& cluster, const Scene& scene, const RenderOptions& options) {
  if (!cluster.distributed()) return render(scene, options);
  RenderResult r{Film(1, 1, {}), {}, {}};
  const Cluster::Failure f = failureOf([&] { r = render(scene, options); });
  if (!f.message.empty()) {
    std::fprintf(stderr, "lumina: error (rank %d): %s\n", cluster.rank(), f.message.c_str());
    cluster.abort(f.exitCode);
  }
  return r;
}

ReferenceComparison compareWithReference(const Film& film, const Film& reference, const std::string& path) {
  const ImageDifference d = compareFilms(film, reference);
  return {path, d.rmse, d.psnr, d.maxAbs};
}

void printWarnings(const Warnings& w) {
  for (const std::string& line : w.lines) std::fprintf(stderr, "%s\n", line.c_str());
}

}  // namespace

Command addRenderCommand(CLI::App& app, const Cluster& cluster) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = addRenderOptions(app, *a);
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
    const Cluster::Failure failure = cluster.agree(failureOf([&] { p = prepare(*a, cluster); }));
    if (!failure.message.empty()) {
      if (cluster.isRoot()) std::fprintf(stderr, "lumina: error: %s\n", failure.message.c_str());
      return failure.exitCode;
    }
    a->view.resolved = p.view;  // every preview write applies the view checked above
    const bool talk = !a->quiet && cluster.isRoot();
    if (cluster.isRoot()) printWarnings(p.warnings);
    const Scene& scene = p.scene;
    // Maps are opened now (headers only), so that a missing one warns before the render.
    Warnings textureWarnings;
    const Textures textures(scene, TextureOptions{a->textureMemoryMB}, textureWarnings);
    if (cluster.isRoot()) printWarnings(textureWarnings);

    RenderOptions options = renderOptionsFor(*a, p, textures, talk, interrupted);
    std::vector<RankStats> ranks;
    options.driver = cluster.tileDriver(options, ranks);
    std::atomic<bool> checkpointFailed{false};
    const bool partial = a->partial || a->partialEvery > 0;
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
    const RenderResult result = renderOn(cluster, scene, options);
    if (result.cancelled || interrupted.load()) return finishInterrupted(*a, scene, result, cluster.isRoot());
    if (!cluster.isRoot()) return 0;

    RunFigures run = writeOutputs(*a, scene, result);
    run.loadSeconds = p.loadSeconds;
    run.timeLimit = a->timeLimit.value_or(0.0);
    run.threads = a->threads > 0 ? a->threads : int(std::thread::hardware_concurrency());
    RenderSummary summary = summarize(scene, result, textures, std::move(run));
    if (cluster.distributed()) summary.ranks = ranks;
    if (p.reference) summary.reference = compareWithReference(result.film, *p.reference, a->referenceImage);
    if (!a->statsJson.empty()) writeTextAtomically(a->statsJson, summary.toJson().dump(2) + "\n");
    if (talk) summary.print();
    return 0;
  };
}

}  // namespace lumina
