#pragma once
// The hard cases where ray tracers usually go wrong, generated in code and run through
// four intersectors: reference float, reference double, Embree default, Embree robust.
// Used by tools/stability-report (the table in docs/stability.md) and by the tests,
// which hold the bounds on every run. The cases live in stability_surfaces.cpp
// (watertightness, grazing rays, degenerate triangles), stability_scale.cpp (scale,
// translation, self-intersection) and stability_refraction.cpp; their scenes in
// stability_scenes.h.
#include <cstdint>
#include <string>
#include <vector>

#include "check/cross_check.h"

namespace lumina {

enum class StabilityIntersector : uint8_t { ReferenceFloat, Reference, Embree, EmbreeRobust, Optics };
// "reference-float", "reference", "embree", "embree-robust", "(optics)" (no intersector).
const char* intersectorName(StabilityIntersector i);

enum class StabilityCaseKind : uint8_t { Watertight, Grazing, Degenerate, Scale, SelfIntersection, Refraction };

// What a row measures. Tests pick rows by these fields, never by their labels, so that a
// renamed label cannot make a test pass on no rows.
enum class StabilityProbe : uint8_t {
  Watertight,     // rays aimed at shared edges and vertices
  Grazing,        // rays nearly parallel to a triangle
  ZeroArea,       // collinear, duplicate-vertex and point triangles
  Slivers,        // triangles of aspect ratio 1e2..1e6
  Image,          // a render against the untransformed scene's
  Acne,           // spawned rays against the surface they left
  Terminator,     // smooth-shaded points facing away by the geometric normal
  InsideSphere,   // rays starting inside a sphere
  CriticalAngle,  // refraction at the critical angle
  NestedGlass,    // a render of nested and touching glass spheres
};

// How the scene of an Image or Acne row was placed.
enum class StabilityPlacement : uint8_t {
  None,            // not a placed scene
  Raw,             // world coordinates as they are
  CameraRelative,  // made camera-relative (what Lumina's loaders do)
  LoadedFromJson,  // written as JSON in double and read by the scene loader
  FloatFirst,      // the comparison: rounded to float, then made camera-relative
};

struct StabilityRow {
  std::string caseName;  // the report's label
  StabilityIntersector intersector = StabilityIntersector::Reference;
  StabilityProbe probe = StabilityProbe::Watertight;
  StabilityPlacement placement = StabilityPlacement::None;
  double offset = 0;  // Image and Acne rows: the largest coordinate of the scene's move (0: not moved)
  size_t rays = 0;
  size_t hits = 0;         // rays that hit what they were aimed at (or anything, per case)
  size_t leaks = 0;        // rays aimed at a surface point that found no surface
  size_t doubleHits = 0;   // rays crossing one edge/vertex point that hit two or more triangles there
  size_t acne = 0;         // spawned rays that hit the surface they left
  size_t nanHits = 0;      // hits with a NaN or Inf distance or barycentric
  ErrorStats distanceRel;  // against the exact answer the case is built on
  double psnr = -1;        // image cases: against the untransformed render (-1: not an image case)
  std::string note;
};

struct StabilityCase {
  std::string name;
  StabilityCaseKind kind = StabilityCaseKind::Watertight;
  std::vector<StabilityRow> rows;
  // Embree (default) against the double reference on the case's rays, when it has rays.
  bool hasCrossCheck = false;
  CrossCheckReport crossCheck;
};

struct StabilityOptions {
  std::string modelsDir;  // scenes/models: the real meshes for the watertightness case
  double effort = 1.0;    // scales every ray count (the tests use less than the report)
  int threads = 0;
};

std::vector<StabilityCase> runStabilitySuite(const StabilityOptions& options);

}  // namespace lumina
