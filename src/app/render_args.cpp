#include "app/render_args.h"

#include "scene/scene.h"

namespace lumina {

CLI::App* addRenderOptions(CLI::App& app, RenderArgs& a) {
  CLI::App* cmd = app.add_subcommand("render", "Render a scene (.json) or a bare .obj to an image");
  cmd->add_option("scene", a.scene, "Scene file (.json) or bare .obj")->required();
  cmd->add_option("-o,--output", a.output,
                  "Output image: .exr (linear half-float RGBA, A = coverage), .png/.jpg (sRGB 8-bit preview)")
      ->capture_default_str();
  cmd->add_option("--preview", a.preview, "Also write an sRGB PNG preview to this path");
  cmd->add_flag("--float", a.fullFloat, "Write EXR colour channels as 32-bit float instead of half");
  cmd->add_option("--compression", a.compression,
                  "EXR compression: zip (default: lossless, 16-row blocks), zips, piz, rle, none (fastest, largest), "
                  "or lossy pxr24, b44, b44a, dwaa, dwab")
      ->check(CLI::IsMember(compressionNames()))
      ->capture_default_str();
  cmd->add_option("--zip-level", a.zipLevel, "Deflate level for zip and zips, 1 (fastest) to 9 (smallest)")
      ->check(CLI::Range(1, 9))
      ->capture_default_str();
  cmd->add_option("--width", a.width, "Image width (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--height", a.height, "Image height (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--spp", a.spp, "Samples per pixel, stratified jitter (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxSpp));
  cmd->add_option("--target-error", a.targetError,
                  "Adaptive sampling: each pixel takes samples in rounds of --min-spp until the relative standard "
                  "error of its mean luminance is at most E (docs/adaptive.md), --spp at most");
  cmd->add_option("--time-limit", a.timeLimit,
                  "Render progressively, whole-frame passes of doubling samples up to --spp, and write the last "
                  "pass that finished when SECONDS have passed (or --target-error is met everywhere)");
  cmd->add_option("--min-spp", a.minSpp,
                  "With --target-error: the samples of a round, and the fewest a pixel takes (default 8)")
      ->check(CLI::Range(1, SceneLimits::kMaxSpp));
  cmd->add_option("--emitter-samples", a.emitterSamples,
                  "Shadow rays toward emitters (MTL Ke, JSON emission) per shading point (overrides the scene's "
                  "render.emitter_samples; default 4)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--max-depth", a.maxDepth, "Maximum reflection/refraction depth (overrides the scene; capped at 64)")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--threads", a.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 4096))
      ->capture_default_str();
  cmd->add_option(
         "--tile-size", a.tileSize,
         "Tile edge in pixels (overrides the scene; default: 64, or 32 or 16 on frames too small for 64 tiles)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--aov", a.aovs,
                  "Extra EXR channels, comma-separated: depth (Z), normal (N.X/N.Y/N.Z), albedo (albedo.R/G/B), "
                  "object (object id), position (P.X/P.Y/P.Z, world space), passes (light passes ambient, diffuse, "
                  "specular, emission, reflection, refraction, background: .R/.G/.B each, summing to the beauty), "
                  "cryptomatte (CryptoObject and CryptoMaterial), all");
  cmd->add_option("--crypto-ranks", a.cryptoRanks,
                  "Cryptomatte ids kept per pixel and layer, by coverage (2 per RGBA group)")
      ->check(CLI::Range(1, 32))
      ->capture_default_str();
  cmd->add_option("--intersector", a.intersector,
                  "embree (default), reference (Cramer's rule + analytic spheres in double over a plain BVH), "
                  "or reference-float")
      ->check(CLI::IsMember({"embree", "reference", "reference-double", "reference-float"}))
      ->capture_default_str();
  cmd->add_option("--bvh-quality", a.quality,
                  "Embree BVH build quality: low, medium, high, or auto (low where the frame traces under 8 rays "
                  "per triangle, a build that costs more than the traversal it speeds up; medium otherwise)")
      ->check(CLI::IsMember({"auto", "low", "medium", "high"}))
      ->capture_default_str();
  cmd->add_flag("--no-robust", a.fast,
                "Embree without RTC_SCENE_FLAG_ROBUST: a few percent faster, but rays can slip through shared edges");
  cmd->add_flag("--no-avx512", a.noAvx512,
                "Run the 16-lane kernels in AVX2 or SSE2 even where the CPU has AVX-512 (the same image; for timings)");
  cmd->add_flag(
      "--no-avx2", a.noAvx2,
      "Run the lane kernels lane by lane or in SSE2 even where the CPU has AVX2 (the same image; for timings)");
  cmd->add_flag("--brute-force", a.bruteForce, "Reference: test every primitive for every ray (no BVH)");
  cmd->add_option("--obj-parser", a.objParser,
                  "fast (Lumina's parallel parser, default) or tinyobj (tinyobjloader, single-threaded)")
      ->check(CLI::IsMember({"fast", "tinyobj"}))
      ->capture_default_str();
  cmd->add_option("--reference-image", a.referenceImage,
                  "Compare the render with this image (same size): prints MSE and PSNR, adds them to --stats-json");
  auto* crop = cmd->add_option("--crop", a.crop,
                               "Render only this part of the frame, X0 X1 Y0 Y1 as fractions (pbrt's crop window); "
                               "the EXR's data window is the part, its display window the frame")
                   ->expected(4);
  cmd->add_option("--pixel-bounds", a.pixelBounds,
                  "Render only pixels X0 <= x < X1, Y0 <= y < Y1 of the frame (as --crop, in pixels)")
      ->expected(4)
      ->excludes(crop);
  cmd->add_flag("--partial", a.partial,
                "If interrupted (SIGINT/SIGTERM), write the finished tiles as a valid EXR, with a channel "
                "\"finished\" (1 finished, 0 not) and RGBA 0 where not, instead of writing nothing");
  cmd->add_option("--partial-every", a.partialEvery,
                  "Also write that partial EXR to the output every SECONDS while rendering (implies --partial); "
                  "the finished render replaces it")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--memory-limit", a.memoryLimit,
                  "Refuse, before building the BVH, a render whose memory estimate exceeds SIZE (512M, 8G; "
                  "default: the memory available now; \"none\": no check)");
  cmd->add_flag("--sandbox", a.sandbox,
                "Untrusted scenes: refuse any file the scene or its OBJs name outside the scene file's folder "
                "(absolute paths, .., symlinks out)");
  cmd->add_option("--texture-memory", a.textureMemoryMB,
                  "Most memory the texture cache may hold, in MB (OpenImageIO's max_memory_MB; default " +
                      std::to_string(a.textureMemoryMB) + ")")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--exposure", a.view.exposure,
                  "Preview (.png/.jpg) exposure in stops: values are scaled by 2^STOPS before the view")
      ->capture_default_str();
  cmd->add_option("--view", a.view.view,
                  "Preview view transform: clip (default: sRGB, over 1.0 clips), standard (OpenColorIO's sRGB), "
                  "filmic (ACES 1.0 SDR output transform: highlights roll off), or with --ocio-config a view of "
                  "that config (default: its default view)");
  cmd->add_option("--display", a.view.display, "With --ocio-config: the display (default: the config's default)");
  cmd->add_option("--ocio-config", a.view.config,
                  "OpenColorIO config (.ocio) for the preview's view (default: $OCIO when set); the render's "
                  "colours are its scene_linear role");
  cmd->add_option("--stats-json", a.statsJson, "Write the render summary as JSON to this file");
  cmd->add_flag("-q,--quiet", a.quiet, "No progress bar, no summary (errors and warnings still print)");
  return cmd;
}

}  // namespace lumina
