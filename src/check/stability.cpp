#include "check/stability.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <filesystem>

#include "check/stability_harness.h"
#include "check/stability_scenes.h"
#include "scene/load_scene.h"

namespace lumina {

const char* intersectorName(StabilityIntersector i) {
  switch (i) {
    case StabilityIntersector::ReferenceFloat:
      return "reference-float";
    case StabilityIntersector::Reference:
      return "reference";
    case StabilityIntersector::Embree:
      return "embree";
    case StabilityIntersector::EmbreeRobust:
      return "embree-robust";
    case StabilityIntersector::Optics:
      return "(optics)";
  }
  return "?";
}

std::vector<StabilityCase> runStabilitySuite(const StabilityOptions& opt) {
  using namespace stability_detail;
  const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  std::vector<StabilityCase> cases;
  cases.push_back(watertightCase("icosphere (5120 triangles)", icosphere(4, 1.f, false), opt));
  cases.push_back(watertightCase("cube (12 triangles)", cube(1.f), opt));
  for (const char* model : {"bunny.obj", "teapot.obj", "suzanne.obj"}) {
    const std::string path = opt.modelsDir + "/" + model;
    if (!std::filesystem::exists(path)) continue;
    Warnings w;
    Scene s = loadScene(path, w);
    cases.push_back(watertightCase(model, s.meshes[0], opt));
  }
  cases.push_back(grazingCase(opt));
  cases.push_back(degenerateCase(opt));
  for (StabilityCase& c : scaleCases(opt)) cases.push_back(std::move(c));
  cases.push_back(refractionCase(opt));
  return cases;
}

}  // namespace lumina
