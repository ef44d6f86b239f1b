#pragma once
// `lumina check`: the same rays through Embree and through the double-precision
// reference, compared ray by ray, with every disagreement classified, plus a comparison
// of the two full renders.
#include <array>
#include <string>
#include <vector>

#include "accel/intersector.h"
#include "check/image_compare.h"
#include "math/ray.h"
#include "scene/scene.h"

namespace lumina {

// Why two intersectors may honestly disagree on a ray. Each tolerance below is in units
// of the hit's coordinate magnitude (max |component| of origin, hit point and t|d|),
// because float rounding error scales with it.
enum class Cause : uint8_t { Edge, Grazing, Endpoint, Coincident, Unexplained, Count };
const char* causeName(Cause c);

struct CheckTolerances {
  // A hit this close to a triangle edge (world distance / magnitude, times the sine of
  // the ray's angle to the plane) can fall on either side of it in float: about 128
  // float ulps.
  double edge = 1.0 / (1 << 16);
  // Rays this close to parallel with the surface (sine of the angle) lose precision in t
  // as 1/sin: 2^-10 rad, about 0.06 degrees.
  double grazingSine = 1.0 / (1 << 10);
  // Hits within this of the ray's tnear or tfar (relative to magnitude).
  double endpoint = 1.0 / (1 << 16);
};

struct ErrorStats {
  size_t count = 0;
  double max = 0, mean = 0, p999 = 0;
};

struct KindCounts {
  size_t rays = 0, hitAgree = 0, primAgree = 0;
};

struct CrossCheckReport {
  size_t rays = 0;
  size_t hitAgree = 0;                                          // both hit or both miss
  size_t primAgree = 0;                                         // both miss, or both hit the same primitive
  size_t occlusionRays = 0, occlusionAgree = 0;                 // shadow rays, through the any-hit path
  std::array<KindCounts, size_t(RayKind::Count) + 1> byKind{};  // the last slot: random rays
  std::array<size_t, size_t(Cause::Count)> causes{};
  ErrorStats distanceAbs, distanceRel, normalAngle;  // over rays both hit on the same primitive
  double maxEdgeDistanceExplained = 0;               // largest edge distance (triangle-size units) called "edge"
  bool hasImages = false;
  ImageDifference image;
  std::vector<std::string> unexplainedExamples;  // a few rays, for the report

  size_t unexplained() const { return causes[size_t(Cause::Unexplained)]; }
  double hitAgreement() const { return rays ? double(hitAgree) / double(rays) : 1.0; }
  double primAgreement() const { return rays ? double(primAgree) / double(rays) : 1.0; }
};

struct CheckOptions {
  size_t randomRays = 1000000;
  uint32_t seed = 1;
  int threads = 0;
  bool robust = true;         // Embree side with RTC_SCENE_FLAG_ROBUST, as Lumina renders by default
  bool compareImages = true;  // render both and compare the images
  double imageThreshold = 1.0 / 255.0;
  std::string diffPng;  // write the false-colour difference here when set
  CheckTolerances tolerances;
  // The image compared uses the scene's own spp; the ray set uses one centre sample
  // per pixel (AA adds nothing to what is compared per ray).
};

CrossCheckReport crossCheck(const Scene& scene, const CheckOptions& options);

// Compares one list of rays (for the hard-case suite): same statistics, no images.
// Defined in check/compare_rays.h; instantiated for Embree and reference-float vs reference.
template <class AccelA, class AccelB>
CrossCheckReport compareRays(const Scene& scene, const AccelA& a, const AccelB& b, const std::vector<Ray>& rays,
                             const CheckTolerances& tol);

std::string formatReportTable(const CrossCheckReport& r);
std::string reportJson(const CrossCheckReport& r);

}  // namespace lumina
