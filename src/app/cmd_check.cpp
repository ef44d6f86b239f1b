#include <cstdio>
#include <fstream>

#include "app/commands.h"
#include "check/cross_check.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "scene/scene_json.h"
#include "util/error.h"

namespace lumina {

namespace {
struct CheckArgs {
  std::string scene, json, diff;
  size_t rays = 1000000;
  int width = 0, height = 0, threads = 0;
  double threshold = 1.0 / 255.0;
  bool fast = false, noImages = false;
};
}  // namespace

Command addCheckCommand(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand(
      "check", "Trace the same rays through Embree and the double-precision reference and compare them");
  cmd->add_option("scene", a->scene, "Scene file (.json) or bare .obj")->required();
  cmd->add_option("--rays", a->rays, "Random rays through the scene's bounds, besides the render's rays")
      ->capture_default_str();
  cmd->add_option("--json", a->json, "Write the report as JSON to this file ('-' for stdout)");
  cmd->add_option("--diff", a->diff, "Write a false-colour PNG of the difference between the two renders");
  cmd->add_option("--threshold", a->threshold, "Pixel difference counted in 'pixels over' (default 1/255)");
  cmd->add_option("--width", a->width, "Image width (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--height", a->height, "Image height (overrides the scene)")
      ->check(CLI::Range(1, SceneLimits::kMaxDimension));
  cmd->add_option("--threads", a->threads, "Worker threads (0 = all cores)");
  cmd->add_flag("--no-robust", a->fast, "Check Embree without RTC_SCENE_FLAG_ROBUST (render's --no-robust)");
  cmd->add_flag("--no-images", a->noImages, "Skip the full-render image comparison");
  return [a]() {
    Warnings warnings;
    Scene scene = loadScene(a->scene, warnings);
    for (const std::string& w : warnings.lines) std::fprintf(stderr, "%s\n", w.c_str());
    if (a->width > 0 || a->height > 0)
      resizeFrame(scene, a->width > 0 ? a->width : scene.camera.width, a->height > 0 ? a->height : scene.camera.height,
                  "--width/--height");
    CheckOptions o;
    o.randomRays = a->rays;
    o.threads = a->threads;
    o.robust = !a->fast;
    o.compareImages = !a->noImages;
    o.imageThreshold = a->threshold;
    o.diffPng = a->diff;
    const CrossCheckReport r = crossCheck(scene, o);
    const std::string json = reportJson(r);
    if (a->json == "-") {
      std::printf("%s\n", json.c_str());
    } else {
      std::printf("%s", formatReportTable(r).c_str());
      if (!a->json.empty()) {
        std::ofstream out(a->json);
        out << json << "\n";
        if (!out) throw InputError(a->json, "cannot write file");
      }
    }
    if (r.unexplained() > 0) {
      std::fprintf(stderr, "lumina: check failed: %zu unexplained disagreements\n", r.unexplained());
      return 4;
    }
    return 0;
  };
}

}  // namespace lumina
