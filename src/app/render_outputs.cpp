#include "app/render_outputs.h"

#include <cstdio>

#include "output/atomic_file.h"
#include "render/camera.h"
#include "render/cryptomatte_names.h"
#include "util/interrupt.h"
#include "util/stats.h"

namespace lumina {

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

size_t writePartial(const RenderResult& r, const std::string& path, WriteOptions wo) {
  std::vector<float> mask;
  const Film film = finishedTiles(r, mask);
  wo.finished = &mask;
  wo.tiles = r.grid.count();
  wo.tilesFinished = r.ledger ? r.ledger->count() : 0;
  writeImage(film, path, wo);
  return wo.tilesFinished;
}

RunFigures writeOutputs(const RenderArgs& a, const Scene& scene, const RenderResult& r) {
  RunFigures run;
  Stopwatch writeClock;
  const ReuseFreedBlocks reuse;  // main() set keepLargeAllocationsInTheirOwnMappings()
  const WriteOptions wo = writeOptionsFor(a, scene, r);
  writeImage(r.film, a.output, wo);
  run.written.push_back(a.output);
  Stopwatch previewClock;
  if (!a.preview.empty()) {
    writeImage(r.film, a.preview, wo);
    run.written.push_back(a.preview);
    run.previewSeconds = previewClock.seconds();
  }
  run.writeSeconds = writeClock.seconds();
  run.compression = a.compression;
  return run;
}

int finishInterrupted(const RenderArgs& a, const Scene& scene, const RenderResult& r, bool writes) {
  const int sig = InterruptFlag::signal();
  if (writes && (a.partial || a.partialEvery > 0)) {
    const size_t done = writePartial(r, a.output, writeOptionsFor(a, scene, r));
    std::fprintf(stderr, "lumina: interrupted by signal %d; wrote %zu of %zu tiles to %s (--partial)\n", sig, done,
                 r.grid.count(), a.output.c_str());
  } else {
    // Nothing is written: an existing output stays as it was.
    std::fprintf(stderr, "lumina: interrupted by signal %d; no output written\n", sig);
  }
  return 128 + sig;
}

}  // namespace lumina
