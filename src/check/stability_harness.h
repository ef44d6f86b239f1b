#pragma once
// What the stability cases share (internal to src/check/stability_*.cpp): running one
// body on each of the four intersectors, per-thread tallies gathered into a row, rays
// aimed at a known exact distance, renders, and the case functions runStabilitySuite
// calls.
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "check/compare_rays.h"
#include "check/stability.h"
#include "render/features.h"
#include "render/renderer.h"
#include "render/tile_renderer.h"

namespace lumina::stability_detail {

// Calls fn(name, accel, allHitsAccel) for each of the four intersectors on `scene`.
template <class Fn>
void forEachIntersector(const Scene& scene, bool needAllHits, Fn&& fn) {
  {
    const ReferenceAccel<float> f(scene);
    fn(StabilityIntersector::ReferenceFloat, f, f);
  }
  {
    const ReferenceAccel<double> d(scene);
    fn(StabilityIntersector::Reference, d, d);
  }
  for (bool robust : {false, true}) {
    AccelOptions o;
    o.robust = robust;
    const EmbreeAccel plain(scene, o);
    if (needAllHits) {
      o.allHits = true;
      const EmbreeAccel all(scene, o);
      fn(robust ? StabilityIntersector::EmbreeRobust : StabilityIntersector::Embree, plain, all);
    } else {
      fn(robust ? StabilityIntersector::EmbreeRobust : StabilityIntersector::Embree, plain, plain);
    }
  }
}

inline bool finiteHit(const Hit& h) {
  return std::isfinite(h.t) && std::isfinite(h.u) && std::isfinite(h.v);
}

// Per-thread tallies for one (case, intersector) row.
struct Tally {
  size_t rays = 0, hits = 0, leaks = 0, doubleHits = 0, acne = 0, nanHits = 0;
  std::vector<double> rel;
};

template <class Body>
StabilityRow tallyRows(const std::string& caseName, StabilityIntersector intersector, StabilityProbe probe, size_t n,
                       Body&& body) {
  tbb::combinable<Tally> tallies;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
    Tally& t = tallies.local();
    std::vector<Hit> scratch;
    for (size_t i = r.begin(); i != r.end(); ++i) body(i, t, scratch);
  });
  StabilityRow row;
  row.caseName = caseName;
  row.intersector = intersector;
  row.probe = probe;
  std::vector<double> rel;
  tallies.combine_each([&](const Tally& t) {
    row.rays += t.rays;
    row.hits += t.hits;
    row.leaks += t.leaks;
    row.doubleHits += t.doubleHits;
    row.acne += t.acne;
    row.nanHits += t.nanHits;
    rel.insert(rel.end(), t.rel.begin(), t.rel.end());
  });
  check_detail::summarize(rel, row.distanceRel);
  return row;
}

inline size_t scaled(double effort, size_t n) {
  return std::max<size_t>(16, size_t(double(n) * effort));
}

inline Scene meshScene(Mesh mesh) {
  Scene s;
  s.materials.push_back(defaultMaterial());
  mesh.objectId = 1;
  mesh.positions.reserve(mesh.positions.size() + 1);
  s.meshes.push_back(std::move(mesh));
  return s;
}

// A unit vector from two uniform numbers.
inline Vec3d uniformSphere(float u1, float u2) {
  const double z = 2.0 * u1 - 1.0, phi = 2.0 * M_PI * u2;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Embree (as Lumina renders) against the double reference on a case's rays.
inline CrossCheckReport embreeAgainstReference(const Scene& scene, const std::vector<Ray>& rays) {
  const EmbreeAccel e(scene);
  const ReferenceAccel<double> d(scene);
  return compareRays(scene, e, d, rays, CheckTolerances{});
}

// Traces a ray aimed at a surface: a miss is a leak, a hit is counted (and its NaNs).
template <class Accel>
bool traceAimed(const Accel& accel, const Ray& ray, Tally& t, Hit& h) {
  ++t.rays;
  if (!accel.intersect(ray, h)) {
    ++t.leaks;
    return false;
  }
  ++t.hits;
  t.nanHits += !finiteHit(h);
  return true;
}

// Rays aimed at a point of a surface with a known exact distance: a miss is a leak, a
// hit's distance error is measured against the truth.
template <class Accel>
StabilityRow aimedRays(const std::string& caseName, StabilityIntersector intersector, StabilityProbe probe,
                       const Accel& accel, const std::vector<Ray>& rays, const std::vector<double>& truth) {
  return tallyRows(caseName, intersector, probe, rays.size(), [&](size_t i, Tally& t, auto&) {
    Hit h;
    if (traceAimed(accel, rays[i], t, h)) t.rel.push_back(std::abs(double(h.t) - truth[i]) / truth[i]);
  });
}

template <class Accel>
Film renderWith(const Scene& s, const Accel& accel) {
  return renderFrame(s, accel, RenderOptions{}).film;
}

StabilityCase watertightCase(const std::string& name, const Mesh& mesh, const StabilityOptions& opt);
StabilityCase grazingCase(const StabilityOptions& opt);
StabilityCase degenerateCase(const StabilityOptions& opt);
// The scale and translation images, then self-intersection (acne and the terminator).
std::vector<StabilityCase> scaleCases(const StabilityOptions& opt);
StabilityCase refractionCase(const StabilityOptions& opt);

}  // namespace lumina::stability_detail
