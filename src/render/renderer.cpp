#include "render/renderer.h"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>


#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "render/tile_renderer.h"
#include "scene/scene_json.h"
#include "util/stats.h"

namespace lumina {

RenderResult render(const Scene& scene, const RenderOptions& options) {
  validateResolution(scene.camera.width, scene.camera.height, "camera");
  RenderResult result{Film(scene.camera.width, scene.camera.height, options.aovs), {}, analyzeFeatures(scene, options.aovs)};
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  // global_control caps TBB for Embree's build as well as for our tiles.
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  tbb::task_arena arena(threads);
  arena.execute([&] {
    Stopwatch build;
    ReferenceOptions ref;
    ref.bruteForce = options.accel.bruteForce;
    switch (options.intersector) {
      case IntersectorKind::Embree: {
        const EmbreeAccel accel(scene, options.accel);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
      case IntersectorKind::Reference: {
        const ReferenceAccel<double> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
      case IntersectorKind::ReferenceFloat: {
        const ReferenceAccel<float> accel(scene, ref);
        result.buildSeconds = build.seconds();
        renderTiles(scene, accel, options, result);
        break;
      }
    }
  });
  return result;
}

}  // namespace lumina
