#pragma once
// The hard cases where ray tracers usually go wrong, generated in code and run through
// four intersectors: reference float, reference double, Embree default, Embree robust.
// Used by tools/stability-report (the table in docs/stability.md) and by the tests,
// which hold the bounds on every run.
#include <string>
#include <vector>

#include "check/cross_check.h"
#include "scene/scene.h"

namespace lumina {

struct StabilityRow {
  std::string caseName;
  std::string intersector;  // "reference-float", "reference", "embree", "embree-robust"
  size_t rays = 0;
  size_t hits = 0;        // rays that hit what they were aimed at (or anything, per case)
  size_t leaks = 0;       // rays aimed at a surface point that found no surface
  size_t doubleHits = 0;  // rays crossing one edge/vertex point that hit two or more triangles there
  size_t acne = 0;        // spawned rays that hit the surface they left
  size_t nanHits = 0;     // hits with a NaN or Inf distance or barycentric
  ErrorStats distanceRel; // against the exact answer the case is built on
  double psnr = -1;       // image cases: against the untransformed render (-1: not an image case)
  std::string note;
};

struct StabilityCase {
  std::string name;
  std::vector<StabilityRow> rows;
  // Embree (default) against the double reference on the case's rays, when it has rays.
  bool hasCrossCheck = false;
  CrossCheckReport crossCheck;
};

struct StabilityOptions {
  std::string modelsDir;    // scenes/models: the real meshes for the watertightness case
  double effort = 1.0;      // scales every ray count (the tests use less than the report)
  int threads = 0;
};

std::vector<StabilityCase> runStabilitySuite(const StabilityOptions& options);

// The cases' scenes, for tests and for scenes/stability/.
Mesh icosphere(int subdivisions, float radius, bool smoothNormals);
Mesh cube(float halfSize);
// A small test scene (ground, two spheres, a triangle, two lights) scaled by `scale`
// and moved by `offset`, camera and lights with it.
Scene scaleTestScene(double scale, const Vec3d& offset, int width, int height);
// The same scene as JSON text, every coordinate written in full double precision, for the
// cases that go through the scene loader (offsets float cannot hold).
std::string scaleTestSceneJson(double scale, const Vec3d& offset, int width, int height);

std::string stabilityMarkdown(const std::vector<StabilityCase>& cases, const std::string& date,
                              const std::string& machine);

}  // namespace lumina
