#pragma once
// The command line of `lumina render`: every option, and the subcommand that holds them.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

#include "output/cryptomatte.h"
#include "output/image_writer.h"
#include "render/texture.h"

namespace lumina {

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
  std::string quality = "auto";
  bool fast = false, bruteForce = false, noAvx512 = false, noAvx2 = false;
  std::string objParser = "fast";
  std::string referenceImage;
  std::vector<double> crop;      // X0 X1 Y0 Y1, fractions
  std::vector<int> pixelBounds;  // X0 X1 Y0 Y1, pixels, half-open
  bool partial = false;
  double partialEvery = 0;  // seconds; > 0 implies partial
  std::string memoryLimit;  // empty: what the machine has available
  bool sandbox = false;
  int textureMemoryMB = TextureOptions{}.maxMemoryMB;
  int cryptoRanks = kDefaultCryptoRanks;
  PreviewOptions view;
  std::optional<double> targetError;  // adaptive sampling, when given
  int minSpp = 0;
  std::optional<double> timeLimit;  // progressive passes, when given
};

// Registers `render` on `app` with every option, parsed into `a` (which must outlive it).
CLI::App* addRenderOptions(CLI::App& app, RenderArgs& a);

}  // namespace lumina
