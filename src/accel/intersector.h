#pragma once
// The one interface between the integrator and whatever finds ray/primitive hits.
//
// An intersector is any type with these members (the integrator is a template over it,
// so the hot loop makes no virtual calls):
//
//   bool intersect(const Ray& ray, Hit& hit) const;   // closest hit with t in [tnear, tfar]
//   bool occluded(const Ray& ray) const;              // any hit with t in [tnear, tfar]
//   void intersect(const Ray* rays, Hit* hits, size_t n) const;   // batches of independent
//   void occluded(const Ray* rays, bool* blocked, size_t n) const; // rays, same results
//
// Hits name primitives the same way for every intersector, so shading never needs to
// know which one found them: geomId < scene.meshes.size() is a mesh and primId its
// triangle (u, v the barycentric weights of its 2nd and 3rd vertex); geomId ==
// scene.meshes.size() (kSphereGeom) is the sphere scene.spheres[primId].
#include <cstddef>
#include <cstdint>
#include <string>

#include "math/ray.h"

namespace lumina {

struct Hit {
  float t = INFINITY;
  Vec3f ng;  // geometric normal, not normalized, either orientation (shading derives its own)
  float u = 0.f, v = 0.f;
  uint32_t geomId = UINT32_MAX;
  uint32_t primId = UINT32_MAX;
};

// Decides whether a hit on a triangle of a cut-out material (a map_d) is a hole, which
// every ray passes as if nothing were there. Intersectors call it only for meshes that
// have a cut-out material (Scene::meshCuts), so other scenes pay nothing; render/
// texture.h supplies it. Empty: no cut-outs.
struct CutoutTest {
  const void* context = nullptr;
  // u, v: the barycentric weights of the triangle's 2nd and 3rd vertex.
  bool (*hole)(const void* context, const struct Mesh& mesh, uint32_t primId, float u, float v) = nullptr;
  explicit operator bool() const { return hole != nullptr; }
};

// Which intersector traces the rays: Embree (the default), or the reference in double
// or float precision.
enum class IntersectorKind { Embree, Reference, ReferenceFloat };

// "embree", "reference", "reference-float"; throws std::invalid_argument otherwise.
IntersectorKind parseIntersectorKind(const std::string& name);
const char* intersectorName(IntersectorKind kind);

struct AccelOptions {
  // Embree's build quality. Low is its Morton build: a third to a fifth of Medium's
  // time, for a BVH that traverses 5-20% slower and holds 40% more. Auto is for render()
  // to resolve (resolveBuildQuality, render/renderer.h); built as it is, it is Medium.
  enum class Quality { Low, Medium, High, Auto };
  Quality quality = Quality::Medium;
  // RTC_SCENE_FLAG_ROBUST: watertight traversal. On by default: without it Embree lets
  // 1-4% of rays aimed exactly at shared edges through meshes (docs/stability.md),
  // for a few percent of speed.
  bool robust = true;
  bool bruteForce = false;  // reference only: no BVH, every primitive for every ray
  bool allHits = false;     // Embree only: enable allHits() (a context filter; slower traversal)
  // Embree only: RTC_SCENE_FLAG_COMPACT (leaves index the shared vertex buffer instead
  // of copying triangles). On automatically from kCompactTriangles triangles, where
  // memory matters more than the few percent of speed it costs.
  bool compact = false;
  static constexpr size_t kCompactTriangles = 2000000;
  bool progress = false;  // Embree only: a progress bar on stderr while the BVH builds
  // The AVX-512 forms of the 16-lane kernels (sphere tests, shadow tests) where the CPU
  // has AVX-512 (util/cpu.h). The same bits as the SSE2 forms; false runs those, for
  // the tests that compare the two and for side-by-side timings (--no-avx512).
  bool avx512 = true;
  // The AVX2 forms of the lane kernels (a packet's frames and branch directions, and the
  // shadow tests where the AVX-512 form is off) where the CPU has AVX2. The same bits as
  // the lane-by-lane and SSE2 forms; false runs those (tests, timings: --no-avx2).
  bool avx2 = true;
  // Embree only: where Embree emulates 16-wide packets (its widest kernels here are 8
  // wide, as on AVX2 CPUs: RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED is 0), each packet
  // goes to it as two 8-wide halves, and a half without a live lane not at all. false
  // keeps rtcIntersect16/rtcOccluded16 everywhere (tests, timings).
  bool packetHalves = true;
  CutoutTest cutout;
};

// "low", "medium", "high", "auto"; parseBuildQuality throws std::invalid_argument otherwise.
AccelOptions::Quality parseBuildQuality(const std::string& name);
const char* buildQualityName(AccelOptions::Quality quality);

}  // namespace lumina
