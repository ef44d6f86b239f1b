// tools/soak: renders every scene in scenes/ (JSON scenes and the bare OBJ models) many
// times in one process, as a long-running render service would, and checks that peak
// memory stays flat and that every image is identical to the first pass's. Exit 0 when
// both hold, 1 otherwise.
//
// Measured here: the peak rises over the first few passes and not at all after that:
// about 0.5 MB of allocator and thread warm-up, and about 8 MB while OpenImageIO's shared
// texture cache warms (which threads read which tiles first, and automip's temporary
// copies, vary from pass to pass; the cache itself is bounded by max_memory_MB). So the
// checks are: the peak grows under 1% from the end of pass kWarmupPasses to the end, and
// the memory held between renders (current RSS) under 1 MB from the end of pass 1 to the
// end. A leak of 10 KB a render fails both at 50 passes.
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "util/stats.h"

using namespace lumina;
namespace fs = std::filesystem;

namespace {

constexpr int kWarmupPasses = 10;

// FNV-1a over every plane of the film: any changed bit changes it.
uint64_t hashFilm(const Film& f) {
  uint64_t h = 1469598103934665603ull;
  f.forEachPlane([&](const float* p, size_t k) {
    const auto* b = reinterpret_cast<const unsigned char*>(p);
    for (size_t i = 0; i < f.window().area() * k * sizeof(float); ++i) h = (h ^ b[i]) * 1099511628211ull;
  });
  return h;
}

uint64_t currentRssBytes() {
  std::ifstream statm("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

std::vector<std::string> sceneFiles(const std::string& root) {
  std::vector<std::string> files;
  for (const std::string& folder : {root, root + "/stability", root + "/models"})
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".json" || e.path().extension() == ".obj") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  int passes = 50, width = 48, height = 32, threads = 0;
  std::string root = "scenes";
  CLI::App app{"Renders every scene many times in one process: peak memory must stay flat, images identical"};
  app.add_option("--passes", passes, "Passes over the scenes")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--width", width, "Image width")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--height", height, "Image height")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--threads", threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--scenes", root, "Folder of scenes")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  keepLargeAllocationsInTheirOwnMappings();  // as the lumina binary does
  // One cap for the whole run (not per render: see render()'s note on task arenas).
  std::optional<tbb::global_control> cap;
  if (threads > 0) cap.emplace(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const std::vector<std::string> files = sceneFiles(root);
  std::vector<uint64_t> firstHashes(files.size());
  uint64_t peakAfterFirst = 0, currentAfterFirst = 0, peakAfterWarmup = 0;
  size_t mismatches = 0;
  for (int pass = 0; pass < passes; ++pass) {
    for (size_t i = 0; i < files.size(); ++i) {
      Warnings w;
      Scene s = loadScene(files[i], w);
      resizeFrame(s, width, height, "--width/--height");
      s.render.spp = std::min(s.render.spp, 4);
      RenderOptions o;
      o.aovs = {true, true, true, true};
      const uint64_t h = hashFilm(render(s, o).film);
      if (pass == 0) {
        firstHashes[i] = h;
      } else if (h != firstHashes[i]) {
        ++mismatches;
        std::fprintf(stderr, "soak: pass %d: %s differs from pass 1\n", pass + 1, files[i].c_str());
      }
    }
    if (pass == 0) {
      peakAfterFirst = peakRssBytes();
      currentAfterFirst = currentRssBytes();
    }
    if (pass == std::min(kWarmupPasses, passes) - 1) peakAfterWarmup = peakRssBytes();
  }
  const uint64_t peak = peakRssBytes(), current = currentRssBytes();
  const double growth = 100.0 * (double(peak) - double(peakAfterFirst)) / double(peakAfterFirst);
  const double growthAfterWarmup = 100.0 * (double(peak) - double(peakAfterWarmup)) / double(peakAfterWarmup);
  std::printf("soak: %zu scenes x %d passes at %dx%d, all AOVs\n", files.size(), passes, width, height);
  std::printf("peak RSS     after pass 1 %.1f MB, after pass %d %.1f MB: %+.2f%%\n", double(peakAfterFirst) / 1e6,
              passes, double(peak) / 1e6, growth);
  std::printf("peak RSS     after pass %d %.1f MB, after pass %d %.1f MB: %+.2f%%\n", std::min(kWarmupPasses, passes),
              double(peakAfterWarmup) / 1e6, passes, double(peak) / 1e6, growthAfterWarmup);
  std::printf("current RSS  after pass 1 %.1f MB, after pass %d %.1f MB\n", double(currentAfterFirst) / 1e6, passes,
              double(current) / 1e6);
  std::printf("images       %zu of %zu renders after pass 1 differ from it\n", mismatches,
              files.size() * size_t(std::max(passes - 1, 0)));
  const bool ok = mismatches == 0 && growthAfterWarmup < 1.0 && current < currentAfterFirst + 1000000;
  std::printf("%s\n", ok ? "PASS"
                         : "FAIL (peak RSS grew by 1% after warm-up, or the RSS held between renders by 1 MB, or "
                           "an image changed)");
  return ok ? 0 : 1;
}
