#pragma once
// What `lumina render` reports when it is done: the figures of one render, gathered once
// (summarize), then printed as the summary lines or written as --stats-json. Both read
// the same fields, so the two can never disagree.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "distributed/cluster.h"
#include "render/renderer.h"
#include "render/texture.h"
#include "scene/scene.h"

namespace lumina {

// The render against --reference-image.
struct ReferenceComparison {
  std::string path;
  double rmse = 0, psnr = 0, maxAbs = 0;  // psnr: +inf when identical
};

// What the command measured around the render itself.
struct RunFigures {
  double loadSeconds = 0;
  double writeSeconds = 0;    // every output, the preview included
  double previewSeconds = 0;  // the preview alone (0: none)
  double timeLimit = 0;       // --time-limit (0: not progressive)
  int threads = 0;
  std::string compression;
  std::vector<std::string> written;  // output paths, the main output first
};

struct RenderSummary {
  size_t triangles = 0, instances = 0, instancedTriangles = 0, spheres = 0, lights = 0;
  int width = 0, height = 0, spp = 0;
  PixelBounds window;
  // Samples per pixel as taken (adaptive sampling takes fewer than spp where it can).
  double meanSamples = 0;
  uint32_t maxSamples = 0;
  bool adaptive = false;
  double targetError = 0;
  int minSpp = 0;
  int passes = 0, passSpp = 0;  // progressive rendering under a time limit
  bool stoppedByTime = false;
  size_t tiles = 0;
  double buildSeconds = 0, filmSeconds = 0, renderSeconds = 0;
  double filmMB = 0;       // the frame's film: its planes' size
  std::string bvhQuality;  // "low", "medium", "high": the Embree BVH's build quality; "reference": none
  RunFigures run;
  size_t textureMaps = 0;
  Textures::Memory textureMemory;
  RayCounts rays;
  uint64_t peakRssBytes = 0;
  bool shadowStage = false, reflectionStage = false, refractionStage = false, aovStage = false;
  std::vector<RankStats> ranks;  // MPI ranks (empty alone)
  std::optional<ReferenceComparison> reference;

  double mraysPerSecond() const;
  // The --stats-json document (its keys are documented in the README).
  nlohmann::json toJson() const;
  // The summary lines on stdout.
  void print() const;
};

RenderSummary summarize(const Scene& scene, const RenderResult& result, const Textures& textures, RunFigures run);

}  // namespace lumina
