#include <cstdio>

#include "app/commands.h"
#include "render/features.h"
#include "render/texture.h"
#include "scene/load_scene.h"

namespace lumina {

namespace {
struct InfoArgs {
  std::string scene;
  std::string aovs;
};
}  // namespace

AovSet parseAovList(const std::string& list);

Command addInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Print a scene's statistics and which renderer stages it needs");
  cmd->add_option("scene", args->scene, "Scene file (.json) or bare .obj")->required();
  cmd->add_option("--aov", args->aovs,
                  "AOVs that would be requested (depth, normal, albedo, object, position, passes, cryptomatte, all)");
  return [args]() {
    Warnings warnings;
    const Scene scene = loadScene(args->scene, warnings);
    for (const std::string& w : warnings.lines) std::fprintf(stderr, "%s\n", w.c_str());
    warnings.lines.clear();
    const Features f = analyzeFeatures(scene, parseAovList(args->aovs));
    const Bounds3f b = scene.bounds();
    std::printf("scene               %s%s\n", args->scene.c_str(), scene.autoFramed ? " (bare OBJ, auto-framed)" : "");
    std::printf("triangles           %zu in %zu meshes (%zu zero-area skipped)\n", scene.triangleCount(),
                scene.meshes.size(), scene.stats.skippedDegenerateTriangles);
    std::printf("spheres             %zu\n", scene.spheres.size());
    std::printf("instances           %zu (of %zu prototypes, placing %zu triangles)\n", scene.instances.size(),
                scene.prototypes.size(), scene.instancedTriangleCount());
    std::printf("materials           %zu\n", scene.materials.size());
    if (scene.hasMaps()) {
      // Opening the maps reads their headers only, and says which are unusable.
      const Textures textures(scene, TextureOptions{}, warnings);
      for (const std::string& w : warnings.lines) std::fprintf(stderr, "%s\n", w.c_str());
      size_t cutouts = 0;
      for (uint32_t m = 0; m < scene.materials.size(); ++m) cutouts += textures.cuts(m);
      std::printf("texture maps        %zu usable (%zu cut-out materials); cache at most %d MB\n",
                  textures.usableMaps(), cutouts, textures.maxMemoryMB());
    }
    std::printf("lights              %zu\n", scene.lights.size());
    const Vec3d lo = Vec3d(b.lo) + scene.origin, hi = Vec3d(b.hi) + scene.origin;
    std::printf("bounds              [%.9g %.9g %.9g] - [%.9g %.9g %.9g]\n", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    std::printf("render space        camera-relative (world = render + [%.9g %.9g %.9g])\n", scene.origin.x,
                scene.origin.y, scene.origin.z);
    std::printf("image               %dx%d, %d spp, max depth %d\n", scene.camera.width, scene.camera.height,
                scene.render.spp, scene.render.maxDepth);
    std::printf("stages:\n");
    for (const std::string& line : f.describe(scene)) std::printf("  %s\n", line.c_str());
    return 0;
  };
}

}  // namespace lumina
