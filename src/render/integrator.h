#pragma once
// Whitted recursion: local Blinn-Phong with hard shadows, plus mirror reflection and
// Snell refraction, over any intersector (see accel/intersector.h).
#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "accel/intersector.h"
#include "math/spawn.h"
#include "output/film.h"
#include "render/blinn_phong.h"
#include "render/camera.h"
#include "render/emitters.h"
#include "render/face_normals.h"
#include "render/features.h"
#include "render/optics.h"
#include "render/ray_counts.h"
#include "render/texture.h"
#include "scene/scene.h"

namespace lumina {

// What a primary ray saw first, for the AOVs.
struct FirstHit {
  bool hit = false;
  float t = 0.f;
  Vec3f p;  // render space
  Vec3f normal;
  Color albedo;
  uint32_t objectId = 0;
  uint32_t geomId = 0, primId = 0, materialIndex = 0;  // for the Cryptomatte names
};

// Where a ray hit, resolved into what shading needs.
struct SurfacePoint {
  Vec3f p;
  Vec3f ng;  // unit geometric normal: outward for spheres, by winding for triangles
  Vec3f n;   // unit shading normal, same hemisphere as ng
  float errorScale;
  const Material* material;
  uint32_t objectId;
  uint32_t materialIndex;
  // What shading reads: the material's own values, or, for a material with maps, its
  // textures' values here, kept by the caller (WhittedIntegrator::frame's `textured`:
  // 68 bytes that untextured scenes' frames need not carry).
  const ShadingValues* shading;

  const ShadingValues& values() const { return *shading; }
};

// The unit geometric normal of triangle hit (geomId, primId), by its winding: the render's
// cached one if any, else in double (unitTriangleNormal), so that a sliver whose float
// cross product rounds to zero still has a normal. A triangle with none at all (collinear
// once placed) takes the intersector's `hitNg`, or faces the ray (`dir`).
[[gnu::always_inline]] inline Vec3f unitFaceNormal(const Scene& scene, const FaceNormals* faces, uint32_t geomId,
                                                   uint32_t primId, const Vec3f& hitNg, const Vec3f& dir) {
  if (const Vec3f* cached = faces ? faces->of(geomId, primId) : nullptr) return *cached;
  Vec3f v[3], ng;
  scene.triangle(geomId, primId, v);  // in render space, instances placed
  if (unitTriangleNormal(v, ng)) return ng;
  const float hl = length(hitNg);
  return hl > 0.f && std::isfinite(hl) ? hitNg / hl : -normalize(dir);
}

// Resolves a hit into what shading needs, in place (a SurfacePoint returned by value
// and copied into a frame costs store-forwarding stalls). Spheres are geomId ==
// scene.meshes.size(). `faces`: the render's cached triangle normals, if any.
[[gnu::always_inline]] inline void resolveSurfaceInto(const Scene& scene, const Ray& ray, const Hit& hit, SurfacePoint& sp,
                               const FaceNormals* faces = nullptr) {
  sp.p = ray.org + ray.dir * hit.t;
  sp.errorScale = hitPointErrorScale(sp.p, ray.org, hit.t * length(ray.dir));
  if (hit.geomId == scene.sphereGeom()) {
    const Sphere& s = scene.spheres[hit.primId];
    sp.ng = sp.n = normalize(sp.p - s.center);
    sp.materialIndex = s.material;
    sp.material = &scene.materials[s.material];
    sp.shading = sp.material;
    sp.objectId = s.objectId;
    return;
  }
  const Mesh& mesh = scene.meshOf(hit.geomId);
  const uint32_t* idx = &mesh.indices[3 * size_t(hit.primId)];
  sp.ng = unitFaceNormal(scene, faces, hit.geomId, hit.primId, hit.ng, ray.dir);
  sp.n = sp.ng;
  const bool instance = scene.isInstance(hit.geomId);
  if (!mesh.normals.empty()) {
    Vec3f ns =
        mesh.normals[idx[0]] * (1.f - hit.u - hit.v) + mesh.normals[idx[1]] * hit.u + mesh.normals[idx[2]] * hit.v;
    if (instance && dot(ns, ns) > 0.f) ns = Vec3f(scene.instanceOf(hit.geomId).toWorld.normal(Vec3d(ns)));
    const float len = length(ns);
    // Degenerate or zero normals in the file fall back to the geometric normal.
    if (len > 0.f && std::isfinite(len)) sp.n = dot(ns, sp.ng) >= 0.f ? ns / len : -ns / len;
  }
  sp.materialIndex = mesh.materialOf(hit.primId);
  sp.material = &scene.materials[sp.materialIndex];
  sp.shading = sp.material;
  sp.objectId = instance ? scene.instanceOf(hit.geomId).objectId : mesh.objectId;
}

inline SurfacePoint resolveSurface(const Scene& scene, const Ray& ray, const Hit& hit) {
  SurfacePoint sp;
  resolveSurfaceInto(scene, ray, hit, sp);
  return sp;
}

// A secondary ray leaving sp in direction dir, offset by the one rule in math/spawn.h.
// sp.ng is unit already (resolveSurfaceInto normalizes it).
// spawnRayAt: the same from a point, its unit geometric normal and its error scale.
// spawnedAt: the same from an origin worked out ahead (offsetRayOriginUnit's).
[[gnu::always_inline]] inline void spawnedAt(const Vec3f& origin, const Vec3f& dir, RayKind kind, Ray& r) {
  r.org = origin;
  r.dir = dir;
  r.tnear = 0.f;
  r.tfar = INFINITY;
  r.kind = kind;
}
[[gnu::always_inline]] inline void spawnRayAt(const Vec3f& p, const Vec3f& ng, float errorScale, const Vec3f& dir,
                                              RayKind kind, Ray& r) {
  spawnedAt(offsetRayOriginUnit(p, ng, dir, errorScale), dir, kind, r);
}
[[gnu::always_inline]] inline void spawnRayInto(const SurfacePoint& sp, const Vec3f& dir, RayKind kind, Ray& r) {
  spawnRayAt(sp.p, sp.ng, sp.errorScale, dir, kind, r);
}
inline Ray spawnRay(const SurfacePoint& sp, const Vec3f& dir, RayKind kind) {
  Ray r;
  spawnRayInto(sp, dir, kind, r);
  return r;
}

// A branch whose accumulated weight falls below this cannot change the image visibly
// (under 1e-4 of the primary ray's contribution), so it is not traced.
constexpr float kMinBranchWeight = 1e-4f;

// A hit seen from the side the ray arrived on: what shading needs besides the material.
struct LocalFrame {
  SurfacePoint sp;
  Vec3f d;         // unit ray direction
  Vec3f ngFacing;  // geometric normal, facing the ray's origin side
  Vec3f nFacing;   // shading normal, same side
  bool entering;   // the ray met the surface's front (outside)
  // Seeds the point's emitter samples: from its pixel and sample for camera hits, mixed
  // with the branch for each bounce (childSeed). Set by the caller; frame() keeps it.
  uint32_t seed = 0;
};

// What WhittedIntegrator::branches (and the waves' spawn) read of a frame.
inline const ShadingValues& shadingOf(const LocalFrame& f) {
  return f.sp.values();
}
inline const Vec3f& directionOf(const LocalFrame& f) {
  return f.d;
}
inline const Vec3f& facingNormalOf(const LocalFrame& f) {
  return f.nFacing;
}
inline bool enteringOf(const LocalFrame& f) {
  return f.entering;
}
inline uint32_t seedOf(const LocalFrame& f) {
  return f.seed;
}
inline void spawnFrom(const LocalFrame& f, const Vec3f& dir, RayKind kind, Ray& r) {
  spawnRayInto(f.sp, dir, kind, r);
}

// The seed of a pixel's sample, and of the k-th branch of a point with seed `parent`.
inline uint32_t pixelSeed(int x, int y, int sample, uint32_t sceneSeed) {
  return mixBits(uint32_t(x) * 0x8da6b343u ^ uint32_t(y) * 0xd8163841u ^ mixBits(uint32_t(sample) + sceneSeed));
}
inline uint32_t childSeed(uint32_t parent, int k) {
  return mixBits(parent ^ (0x9e3779b9u * uint32_t(k + 1)));
}

// The rays through the neighbouring pixels (x + 1 and y + 1) that a ray stands for: how
// its footprint grows (pbrt-v3's ray differentials). Camera rays get theirs from the
// camera; reflection and refraction carry them through perfect specular bounces.
struct RayDifferential {
  Vec3f rxOrigin, rxDir, ryOrigin, ryDir;
};

// How the hit point and the shading normal move from one pixel to the next, and the
// neighbours' directions: what texture filtering and the spawned rays' differentials need.
struct SurfaceDifferentials {
  bool valid = false;
  Vec3f dpdx, dpdy, dndx, dndy;  // dndx, dndy: of the facing shading normal
  Vec3f rxDir, ryDir;            // the incoming neighbours' directions, unit
};

// A reflection or refraction ray and what its radiance is worth to its parent.
struct Branch {
  Ray ray;
  Color coefficient;  // the parent material's reflect, or transmit times its filter
  float weight;       // the cutoff weight the ray carries (see kMinBranchWeight)
  bool hasDiff;       // `diff` holds the ray's differentials (scenes with maps only)
  RayDifferential diff;
};

// Sixteen hits' mirror and transmitted rays worked out ahead, as branches() would
// (render/frame_lanes.h's branchDirections).
struct alignas(64) BranchLanes {
  static constexpr int N = 16;   // a packet's lanes
  float rx[N], ry[N], rz[N];     // normalize(reflect(d, nFacing))
  float tx[N], ty[N], tz[N];     // the transmitted direction; the reflected one under total internal reflection
  float rox[N], roy[N], roz[N];  // where the reflected ray starts (spawnRayAt's origin)
  float tox[N], toy[N], toz[N];  // where the transmitted ray starts
  int32_t total[N];              // -1: total internal reflection
};
// Lane k of them, read where it lies: copied out into a struct of vectors first, the
// copy's 8-byte loads of the fields' 4-byte stores missed store forwarding.
struct BranchDirections {
  const BranchLanes& lanes;
  int k;
  Vec3f reflect() const { return {lanes.rx[k], lanes.ry[k], lanes.rz[k]}; }
  Vec3f refract() const { return {lanes.tx[k], lanes.ty[k], lanes.tz[k]}; }
  Vec3f reflectOrigin() const { return {lanes.rox[k], lanes.roy[k], lanes.roz[k]}; }
  Vec3f refractOrigin() const { return {lanes.tox[k], lanes.toy[k], lanes.toz[k]}; }
  bool total() const { return lanes.total[k] != 0; }
};

// Schlick's approximation of the Fresnel reflectance at cosine `cosi` for F0.
inline float schlick(float f0, float cosi) {
  const float m = std::clamp(1.f - cosi, 0.f, 1.f);
  const float m2 = m * m;
  return f0 + (1.f - f0) * m2 * m2 * m;
}

// What WhittedIntegrator::branchMaterials keeps of a material.
struct BranchMaterial {
  float ior;
  bool mayBranch;
};

template <class Accel>
class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const Accel& accel, const Features& features,
                    const Textures* textures = nullptr, const PixelSteps* steps = nullptr,
                    const Emitters* emitters = nullptr, const FaceNormals* faces = nullptr, bool avx512 = false,
                    bool avx2 = false)
      : scene_(scene), accel_(accel), features_(features), faces_(faces), avx512_(avx512), avx2_(avx2),
        textures_(textures && textures->any() ? textures : nullptr), steps_(steps),
        emitters_(emitters && !emitters->empty() && features.emitterTriangles > 0 ? emitters : nullptr),
        emitterSamples_(emitters_ ? size_t(std::max(1, scene.render.emitterSamples)) : 0),
        pattern_(scene.render.emitterSamples) {
    branchMaterials_.reserve(scene.materials.size());
    for (size_t i = 0; i < scene.materials.size(); ++i)
      branchMaterials_.push_back({scene.materials[i].ior, mayBranch(uint32_t(i))});
  }

  const Features& features() const { return features_; }
  // Shadow-ray slots per shading point: one per light, then the emitter samples.
  size_t lightSlots() const { return scene_.lights.size() + emitterSamples_; }

  // Radiance along `ray`; fills `first` for primary rays when non-null.
  // `diff`: the ray's differentials, if it carries any.
  Color trace(const Ray& ray, int depth, float weight, RayCounts& counts, FirstHit* first = nullptr,
              const RayDifferential* diff = nullptr, uint32_t seed = 0) const {
    counts.add(ray.kind);
    Hit hit;
    if (!accel_.intersect(ray, hit)) return scene_.render.background;
    LocalFrame f;
    f.seed = seed;
    SurfaceDifferentials sd;
    ShadingValues textured;
    frame(ray, hit, f, diff, &sd, &textured);
    return shade(f, hit, depth, weight, counts, first, direct(f, counts), &sd);
  }

  // Whether rays carry differentials: only scenes with filtered maps need them.
  bool differentials() const { return textures_ && textures_->filters(); }
  // Whether the scene has usable maps (frames then need storage for textured values).
  bool textured() const { return textures_ != nullptr; }
  // Whether shading points need seeds (LocalFrame::seed): only for emitter samples.
  bool seeded() const { return emitters_ != nullptr; }
  // Whether the 16-lane kernels run in AVX-512 (the same bits; see util/cpu.h).
  bool avx512() const { return avx512_; }
  // Whether the lane kernels run in AVX2 (the same bits; render/frame_lanes.h).
  bool avx2() const { return avx2_; }

  // Fills `f` in place: the tile loop keeps 16 frames in an array, and building one in a
  // temporary and copying it in costs store-forwarding stalls on every field.
  // With `sd` (and differentials()), also how the point moves per pixel, from `diff` (the
  // ray's differentials) or, for camera rays without them, from the camera.
  // A material with maps shades with their values at the hit, written to `textured`
  // (which must outlive the frame's use); without it, with its plain values.
  // Always inlined: the tile loop builds the Ray from its packet just before the call,
  // and through a call the narrow stores stall the callee's wide loads.
  [[gnu::always_inline]] void frame(const Ray& ray, const Hit& hit, LocalFrame& f, const RayDifferential* diff = nullptr,
             SurfaceDifferentials* sd = nullptr, ShadingValues* textured = nullptr) const {
    resolveSurfaceInto(scene_, ray, hit, f.sp, faces_);
    f.d = normalize(ray.dir);
    f.entering = dot(f.d, f.sp.ng) < 0.f;
    // Shade the side the ray arrived from.
    f.ngFacing = f.entering ? f.sp.ng : -f.sp.ng;
    f.nFacing = f.entering ? f.sp.n : -f.sp.n;
    if (sd) sd->valid = false;
    if (sd && differentials()) surfaceDifferentials(ray, hit, f, diff, *sd);
    if (textured && textures_ && (textures_->shades(f.sp.materialIndex) || textures_->bends(f.sp.materialIndex)))
      applyTextures(hit, f, sd, *textured);
  }

  // Everything but the direct light, which the caller traced (singly, or for the
  // camera's hits in packets): ambient, then reflection and refraction.
  Color shade(const LocalFrame& f, const Hit& hit, int depth, float weight, RayCounts& counts, FirstHit* first,
              const Color& directLight, const SurfaceDifferentials* sd = nullptr) const {
    Color result = local(f, hit, first, directLight);
    Branch next[2];
    const int n = branches(f, depth, weight, next, sd);
    for (int k = 0; k < n; ++k)
      result += trace(next[k].ray, depth + 1, next[k].weight, counts, nullptr,
                      next[k].hasDiff ? &next[k].diff : nullptr, childSeed(f.seed, k)) *
                next[k].coefficient;
    return result;
  }

  // What the surface itself gives: ambient plus the traced direct light. Fills `first`
  // (the primary hit's AOVs) when non-null.
  Color local(const LocalFrame& f, const Hit& hit, FirstHit* first, const Color& directLight) const {
    const ShadingValues& m = f.sp.values();
    if (first) {
      first->hit = true;
      first->t = hit.t;
      first->normal = f.nFacing;
      first->albedo = m.diffuse;
      first->objectId = f.sp.objectId;
      first->p = f.sp.p;
      first->geomId = hit.geomId;
      first->primId = hit.primId;
      first->materialIndex = f.sp.materialIndex;
    }
    return surfaceLight(*f.sp.material, m, f.entering, directLight);
  }

  // local() for an untextured hit on the material of index `material`, without a frame
  // (render/frame_lanes.h's lanes carry the index and the side).
  Color localOf(uint32_t material, bool entering, const Color& directLight) const {
    const Material& m = scene_.materials[material];
    return surfaceLight(m, m, entering, directLight);
  }

  // Whether a hit on this material can spawn reflection or refraction rays at all (the
  // depth and the cutoff decide the rest, in branches()).
  bool mayBranch(uint32_t material) const {
    const Material& m = scene_.materials[material];
    return (features_.reflection && m.reflect > 0.f) || (features_.refraction && m.transmit > 0.f);
  }
  // mayBranch and the index of refraction of every material, by scene index, in one small
  // table: what packets in lanes look up per hit (prepareBranches), instead of the
  // features and each hit's whole material.
  const BranchMaterial* branchMaterials() const { return branchMaterials_.data(); }

  // Whether hits can be resolved and shaded 16 lanes at a time (render/frame_lanes.h):
  // scenes without maps, whose frames need no textured values or differentials, and
  // without emitter samples, whose shadow tests go lane by lane from seeded frames.
  bool shadesInLanes() const { return !textures_ && !emitters_; }

  // local()'s terms apart, for the light passes: `diffuse` and `specular` are the traced
  // direct light's parts (directLight with terms). Writes the first four passes.
  void localPasses(const LocalFrame& f, const LightTerms& direct, Color passes[]) const {
    const ShadingValues& m = f.sp.values();
    const bool unlit = f.sp.material->unlit;
    const Color emitted = emittedAt(f);
    passes[size_t(Pass::Emission)] = unlit ? m.diffuse + emitted : emitted;
    passes[size_t(Pass::Ambient)] = unlit ? Color(0.f) : m.ambient * scene_.ambient;
    passes[size_t(Pass::Diffuse)] = direct.diffuse;
    passes[size_t(Pass::Specular)] = direct.specular;
  }

  // What a surface of material `mat` (shading with `m`, its textured values or its own)
  // gives, seen from its front (`entering`) or back, with the traced direct light.
  Color surfaceLight(const Material& mat, const ShadingValues& m, bool entering, const Color& directLight) const {
    const Color emitted = entering ? mat.emission : Color(0.f);
    if (mat.unlit) return m.diffuse + emitted;  // MTL illum 0: colour only
    return emitted + m.ambient * scene_.ambient + directLight;
  }

  // Emitters emit on their front side only (counter-clockwise winding, as pbrt's area
  // lights): a light quad under a ceiling must not light the ceiling.
  Color emittedAt(const LocalFrame& f) const { return f.entering ? f.sp.material->emission : Color(0.f); }

  // The reflection and refraction rays leaving a surface hit at `depth` by a ray of
  // cutoff weight `weight`, as many (0 to 2) as the material, the depth and the cutoff
  // allow; their radiance counts `coefficient` times.
  // With valid `sd`, each branch also gets its differentials (see specularDifferential).
  // `dirs`: the directions, when worked out ahead (the same bits).
  // `Frame`: a LocalFrame, or anything with the same accessors (shadingOf, directionOf,
  // facingNormalOf, enteringOf, spawnFrom): render/frame_lanes.h's LaneHit reads a lane
  // of a packet's frames where it lies, so that packets shaded in lanes need no frame.
  template <class Frame>
  [[gnu::always_inline]] int branches(const Frame& f, int depth, float weight, Branch out[2],
                                      const SurfaceDifferentials* sd = nullptr,
                                      const BranchDirections* dirs = nullptr) const {
    if (depth >= scene_.render.maxDepth) return 0;
    const ShadingValues& m = shadingOf(f);
    // The weights that decide the cutoff are shared out as if reflect + transmit were at
    // most 1. The format allows more (a material giving out more light than it gets), and
    // without the share a surface with both at 1 would double its rays at every bounce up
    // to the depth cap: 2^64 rays. With it, a ray's tree has at most 1 / kMinBranchWeight
    // leaves.
    const float share = std::max(1.f, m.reflect + m.transmit);
    float reflectWeight = weight * m.reflect, transmitWeight = weight * m.transmit;
    if (share > 1.f) {  // x / 1 is x: the division only where it changes something
      reflectWeight /= share;
      transmitWeight /= share;
    }
    float kr = m.reflect, kt = m.transmit;
    if (m.fresnelF0 >= 0.f) {  // MTL illum 5 and 7: Schlick's weights at this angle
      const float fr = schlick(m.fresnelF0, -dot(directionOf(f), facingNormalOf(f)));
      kr *= fr;
      kt *= 1.f - fr;
      reflectWeight *= fr;
      transmitWeight *= 1.f - fr;
    }
    // Only frames carry differentials: a branch from anything else never claims any.
    constexpr bool kFrame = std::is_same_v<Frame, LocalFrame>;
    int n = 0;
    if (features_.reflection && m.reflect > 0.f && reflectWeight >= kMinBranchWeight) {
      Vec3f r;
      if (dirs) {
        r = dirs->reflect();
        spawnedAt(dirs->reflectOrigin(), r, RayKind::Reflection, out[n].ray);
      } else {
        r = normalize(reflect(directionOf(f), facingNormalOf(f)));
        spawnFrom(f, r, RayKind::Reflection, out[n].ray);
      }
      out[n].coefficient = Color(kr);
      out[n].hasDiff = kFrame && sd && sd->valid;
      if constexpr (kFrame)
        if (out[n].hasDiff) specularDifferential(f, *sd, r, 1.f, false, out[n].diff);
      out[n++].weight = reflectWeight;
    }
    if (features_.refraction && m.transmit > 0.f && transmitWeight >= kMinBranchWeight) {
      // Entering goes from air into the material; leaving swaps the indices. The normal
      // passed to refract faces against the ray in both cases.
      const bool entering = enteringOf(f);
      const float etaFrom = entering ? 1.f : m.ior;
      const float etaTo = entering ? m.ior : 1.f;
      Vec3f dir;
      bool total;
      if (dirs) {
        dir = dirs->refract();
        total = dirs->total();
        spawnedAt(dirs->refractOrigin(), dir, RayKind::Refraction, out[n].ray);
      } else {
        const Refraction tr = refract(directionOf(f), facingNormalOf(f), etaFrom, etaTo);
        total = tr.total;
        dir = tr.total ? normalize(reflect(directionOf(f), facingNormalOf(f))) : tr.dir;
        spawnFrom(f, dir, RayKind::Refraction, out[n].ray);
      }
      out[n].coefficient = m.filter * kt;
      out[n].hasDiff = kFrame && sd && sd->valid;
      if constexpr (kFrame)
        if (out[n].hasDiff) specularDifferential(f, *sd, dir, etaFrom / etaTo, !total, out[n].diff);
      out[n++].weight = transmitWeight;
    }
    return n;
  }

  // Light `i`'s Blinn-Phong term at the frame's point (`contribution`) and the shadow
  // ray that decides it (`ray`, written in place); false when the light cannot
  // contribute there (inactive, below the geometric surface, or a zero shading term),
  // so that no shadow ray is spent on it.
  // Always inlined, with what it calls: the hot loop of every shading point (see
  // emitterTest).
  // With `terms`, also the contribution's diffuse and specular parts (light passes).
  [[gnu::always_inline]] bool shadowTest(const LocalFrame& f, size_t i, Ray& ray, Color& contribution,
                                         LightTerms* terms = nullptr) const {
    if (f.sp.material->unlit) return false;  // MTL illum 0 ignores every light
    if (i >= scene_.lights.size()) return emitterTest(f, i - scene_.lights.size(), ray, contribution, terms);
    if (!features_.lightActive[i]) return false;
    const Light& light = scene_.lights[i];
    Vec3f l;
    float distance;
    Color radiance = light.radiance();
    if (light.type == LightType::Directional) {
      l = -light.direction;
      distance = INFINITY;
    } else {
      const Vec3f toLight = light.position - f.sp.p;
      distance = length(toLight);
      if (!(distance > 0.f)) return false;
      l = toLight / distance;
      const Vec3f& k = light.falloff;
      radiance = radiance * (1.f / (k.x + k.y * distance + k.z * distance * distance));
    }
    if (dot(f.ngFacing, l) <= 0.f) return false;
    contribution = blinnPhong(f.sp.values(), f.nFacing, l, -f.d, radiance, terms);
    if (contribution.x <= 0.f && contribution.y <= 0.f && contribution.z <= 0.f) return false;
    spawnRayInto(f.sp, l, RayKind::Shadow, ray);
    ray.tfar = distance;  // the shadow ray ends at the light itself (lights are not geometry)
    return true;
  }

  const Accel& accel() const { return accel_; }
  const FaceNormals* faces() const { return faces_; }
  const Scene& scene() const { return scene_; }
  // Whether light i can light anything (Features::lightActive); shadowTest checks it too.
  bool lightActive(size_t i) const { return features_.lightActive[i] != 0; }

 private:
  Color direct(const LocalFrame& f, RayCounts& counts) const {
    Color sum(0.f);
    Ray ray;
    Color contribution;
    for (size_t i = 0; i < lightSlots(); ++i) {
      if (!shadowTest(f, i, ray, contribution)) continue;
      counts.add(RayKind::Shadow);
      if (!accel_.occluded(ray)) sum += contribution;
    }
    return sum;
  }

  // Emitter sample k of the point: a stratum of the emitters' power, a point in it, and
  // the Blinn-Phong term of its light. The estimate of the emitters' light is
  // Le cos_e / (d^2 pdf) per sample, averaged, and divided by pi so that an emitter of
  // radiance L filling the hemisphere lights a diffuse surface as a light of radiance L
  // straight above it would (docs/scene-format.md).
  // Kept out of line: inlined, it pushed shadowTest's point-light path (and blinnPhong,
  // normalize, spawnRayInto inside it) over GCC's inlining budget, 12% of the showcase.
  [[gnu::noinline]] bool emitterTest(const LocalFrame& f, size_t k, Ray& ray, Color& contribution,
                                     LightTerms* terms) const {
    float u[3];
    pattern_.uniforms(f.seed, uint32_t(k), u);
    EmitterPoint e;
    emitters_->sample(u[0], u[1], u[2], e);
    const Vec3f toLight = e.p - f.sp.p;
    const float d2 = dot(toLight, toLight);
    if (!(d2 > 0.f)) return false;
    const float distance = std::sqrt(d2);
    const Vec3f l = toLight / distance;
    if (dot(f.ngFacing, l) <= 0.f) return false;
    const float cosE = -dot(e.n, l);  // light leaves the emitter's front side only
    if (!(cosE > 0.f) || !(e.pdfArea > 0.f)) return false;
    const float g = cosE / (d2 * e.pdfArea * float(emitterSamples_) * float(M_PI));
    contribution = blinnPhong(f.sp.values(), f.nFacing, l, -f.d, e.radiance * g, terms);
    if (contribution.x <= 0.f && contribution.y <= 0.f && contribution.z <= 0.f) return false;
    spawnRayInto(f.sp, l, RayKind::Shadow, ray);
    // The ray stops short of the emitter it aims at: the point lies on it exactly.
    ray.tfar = distance * (1.f - kEmitterGap);
    return true;
  }
  static constexpr float kEmitterGap = 1e-4f;

  // The camera's differentials for a camera ray: pinhole, so the neighbours share its
  // origin, and the unnormalized direction steps by dDdx, dDdy (scaled for spp).
  bool cameraDifferential(const Ray& ray, const Vec3f& d, RayDifferential& out) const {
    if (!steps_ || ray.kind != RayKind::Primary) return false;
    const float along = dot(d, steps_->forward);
    if (!(along > 0.f)) return false;
    const Vec3f D = d * (1.f / along);
    out.rxOrigin = out.ryOrigin = ray.org;
    out.rxDir = D + steps_->dDdx * steps_->scale;
    out.ryDir = D + steps_->dDdy * steps_->scale;
    return true;
  }

  // Where the neighbouring rays meet the tangent plane at the hit (pbrt-v3), and how the
  // facing shading normal changes there: exactly for spheres (n = (p - c) / r), through
  // the barycentric derivatives for triangles with vertex normals, zero for flat ones.
  [[gnu::noinline]] void surfaceDifferentials(const Ray& ray, const Hit& hit, const LocalFrame& f,
                                              const RayDifferential* diff, SurfaceDifferentials& sd) const {
    RayDifferential camera;
    if (!diff) {
      if (!cameraDifferential(ray, f.d, camera)) return;
      diff = &camera;
    }
    const Vec3f& n = f.sp.ng;
    const float d = dot(n, f.sp.p);
    auto onPlane = [&](const Vec3f& o, const Vec3f& dir, Vec3f& dp) {
      const float dn = dot(n, dir);
      if (dn == 0.f) return false;
      dp = o + dir * ((d - dot(n, o)) / dn) - f.sp.p;
      return isFinite(dp);
    };
    if (!onPlane(diff->rxOrigin, diff->rxDir, sd.dpdx) || !onPlane(diff->ryOrigin, diff->ryDir, sd.dpdy)) return;
    sd.rxDir = normalize(diff->rxDir);
    sd.ryDir = normalize(diff->ryDir);
    sd.dndx = sd.dndy = Vec3f(0.f);
    if (hit.geomId == scene_.sphereGeom()) {
      const float r = scene_.spheres[hit.primId].radius;
      sd.dndx = sd.dpdx / r;
      sd.dndy = sd.dpdy / r;
    } else if (!scene_.meshOf(hit.geomId).normals.empty() && !scene_.isInstance(hit.geomId)) {
      // dn = dn/db1 db1 + dn/db2 db2 with db from dp = e1 db1 + e2 db2 (least squares).
      const Mesh& mesh = scene_.meshOf(hit.geomId);
      const uint32_t* idx = &mesh.indices[3 * size_t(hit.primId)];
      Vec3f v[3];
      scene_.triangle(hit.geomId, hit.primId, v);
      const Vec3f e1 = v[1] - v[0], e2 = v[2] - v[0];
      const UvFootprint b = uvFootprint(e1, e2, sd.dpdx, sd.dpdy);  // the same 2x2 solve
      const Vec3f n1 = mesh.normals[idx[1]] - mesh.normals[idx[0]], n2 = mesh.normals[idx[2]] - mesh.normals[idx[0]];
      sd.dndx = n1 * b.dudx + n2 * b.dvdx;
      sd.dndy = n1 * b.dudy + n2 * b.dvdy;
    }
    if (!f.entering) {  // the facing normal is the flipped one
      sd.dndx = -sd.dndx;
      sd.dndy = -sd.dndy;
    }
    sd.valid = isFinite(sd.dndx) && isFinite(sd.dndy);
  }

  // The differentials of a reflected (transmit false) or refracted ray leaving the hit
  // in direction wi, with eta = eta_from / eta_to: pbrt-v3's SpecularReflect and
  // SpecularTransmit, with the facing shading normal.
  void specularDifferential(const LocalFrame& f, const SurfaceDifferentials& sd, const Vec3f& wi, float eta,
                            bool transmit, RayDifferential& out) const {
    const Vec3f wo = -f.d;
    const Vec3f& ns = f.nFacing;
    out.rxOrigin = f.sp.p + sd.dpdx;
    out.ryOrigin = f.sp.p + sd.dpdy;
    const Vec3f dwodx = -sd.rxDir - wo, dwody = -sd.ryDir - wo;
    const float dDNdx = dot(dwodx, ns) + dot(wo, sd.dndx);
    const float dDNdy = dot(dwody, ns) + dot(wo, sd.dndy);
    if (!transmit) {
      out.rxDir = wi - dwodx + (sd.dndx * dot(wo, ns) + ns * dDNdx) * 2.f;
      out.ryDir = wi - dwody + (sd.dndy * dot(wo, ns) + ns * dDNdy) * 2.f;
      return;
    }
    const float cosWi = std::fabs(dot(wi, ns));
    const float mu = eta * dot(wo, ns) - cosWi;
    const float k = cosWi > 0.f ? eta - eta * eta * dot(wo, ns) / cosWi : 0.f;
    out.rxDir = wi - dwodx * eta + sd.dndx * mu + ns * (k * dDNdx);
    out.ryDir = wi - dwody * eta + sd.dndy * mu + ns * (k * dDNdy);
  }

  // The material's values at the hit from its maps, filtered over the footprint the
  // ray's differentials give (unfiltered, the finest level, without them).
  [[gnu::noinline]] void applyTextures(const Hit& hit, LocalFrame& f, const SurfaceDifferentials* sd,
                                       ShadingValues& textured) const {
    Vec2f uv;
    Vec3f dpdu, dpdv;
    if (!surfaceUv(scene_, hit, f.sp.p, uv, dpdu, dpdv)) return;
    UvFootprint fp;
    if (sd && sd->valid) fp = uvFootprint(dpdu, dpdv, sd->dpdx, sd->dpdy);
    textures_->shade(f.sp.materialIndex, uv, fp, textured);
    f.sp.shading = &textured;
    if (textures_->bends(f.sp.materialIndex)) {
      Vec3f n = f.sp.n;
      textures_->bend(f.sp.materialIndex, uv, fp, dpdu, dpdv, n);
      // A bent normal stays on the geometric side (shading never looks through the surface).
      if (dot(n, f.sp.ng) > 0.f) {
        f.sp.n = n;
        f.nFacing = f.entering ? n : -n;
      }
    }
  }

  const Scene& scene_;
  const Accel& accel_;
  const Features& features_;
  const FaceNormals* faces_;  // null: every hit computes its triangle's normal
  bool avx512_, avx2_;
  const Textures* textures_;
  const PixelSteps* steps_;
  const Emitters* emitters_;
  size_t emitterSamples_;
  EmitterPattern pattern_;
  std::vector<BranchMaterial> branchMaterials_;
};

}  // namespace lumina
