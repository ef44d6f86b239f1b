#pragma once
// What `lumina render` writes: the output and the preview when the render finished, the
// partial EXR (finished tiles and their mask) when it was interrupted or at checkpoints.
#include <string>

#include "app/render_args.h"
#include "app/render_summary.h"
#include "output/image_writer.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace lumina {

// How render `r` of `scene` is written (see render_outputs.cpp).
WriteOptions writeOptionsFor(const RenderArgs& a, const Scene& scene, const RenderResult& r);

// Writes the finished tiles so far as an EXR with a "finished" mask channel; returns how
// many tiles it holds.
size_t writePartial(const RenderResult& r, const std::string& path, WriteOptions wo);

// Writes the output, then the preview; the figures hold their times and paths.
RunFigures writeOutputs(const RenderArgs& a, const Scene& scene, const RenderResult& r);

// After SIGINT/SIGTERM: writes the partial EXR when --partial asked for one (and this
// rank writes), or nothing, and says which on stderr; returns the exit code, 128 + signal.
int finishInterrupted(const RenderArgs& a, const Scene& scene, const RenderResult& r, bool writes);

}  // namespace lumina
