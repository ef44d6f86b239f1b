#pragma once
// Whitted recursion: local Blinn-Phong with hard shadows, plus mirror reflection and
// Snell refraction, over any intersector (see accel/intersector.h).
#include <cmath>

#include "math/spawn.h"
#include "render/blinn_phong.h"
#include "render/features.h"
#include "render/optics.h"
#include "render/ray_counts.h"
#include "scene/scene.h"
#include "accel/intersector.h"

namespace lumina {

// What a primary ray saw first, for the AOVs.
struct FirstHit {
  bool hit = false;
  float t = 0.f;
  Vec3f normal;
  Color albedo;
  uint32_t objectId = 0;
};

// Where a ray hit, resolved into what shading needs.
struct SurfacePoint {
  Vec3f p;
  Vec3f ng;        // unit geometric normal: outward for spheres, by winding for triangles
  Vec3f n;         // unit shading normal, same hemisphere as ng
  float errorScale;
  const Material* material;
  uint32_t objectId;
};

// Resolves a hit into what shading needs. Spheres are geomId == scene.meshes.size().
inline SurfacePoint resolveSurface(const Scene& scene, const Ray& ray, const Hit& hit) {
  SurfacePoint sp;
  sp.p = ray.org + ray.dir * hit.t;
  sp.errorScale = hitPointErrorScale(sp.p, ray.org, hit.t * length(ray.dir));
  if (hit.geomId == uint32_t(scene.meshes.size())) {
    const Sphere& s = scene.spheres[hit.primId];
    sp.ng = sp.n = normalize(sp.p - s.center);
    sp.material = &scene.materials[s.material];
    sp.objectId = s.objectId;
    return sp;
  }
  const Mesh& mesh = scene.meshes[hit.geomId];
  const uint32_t* idx = &mesh.indices[3 * size_t(hit.primId)];
  const Vec3f& a = mesh.positions[idx[0]];
  const Vec3f& b = mesh.positions[idx[1]];
  const Vec3f& c = mesh.positions[idx[2]];
  sp.ng = normalize(cross(b - a, c - a));
  sp.n = sp.ng;
  if (!mesh.normals.empty()) {
    const Vec3f ns = mesh.normals[idx[0]] * (1.f - hit.u - hit.v) + mesh.normals[idx[1]] * hit.u +
                     mesh.normals[idx[2]] * hit.v;
    const float len = length(ns);
    // Degenerate or zero normals in the file fall back to the geometric normal.
    if (len > 0.f && std::isfinite(len)) sp.n = dot(ns, sp.ng) >= 0.f ? ns / len : -ns / len;
  }
  sp.material = &scene.materials[mesh.materialOf(hit.primId)];
  sp.objectId = mesh.objectId;
  return sp;
}

// A secondary ray leaving sp in direction dir, offset by the one rule in math/spawn.h.
inline Ray spawnRay(const SurfacePoint& sp, const Vec3f& dir, RayKind kind) {
  Ray r;
  r.org = offsetRayOrigin(sp.p, sp.ng, dir, sp.errorScale);
  r.dir = dir;
  r.kind = kind;
  return r;
}

// A branch whose accumulated weight falls below this cannot change the image visibly
// (under 1e-4 of the primary ray's contribution), so it is not traced.
constexpr float kMinBranchWeight = 1e-4f;

template <class Accel>
class WhittedIntegrator {
 public:
  WhittedIntegrator(const Scene& scene, const Accel& accel, const Features& features)
      : scene_(scene), accel_(accel), features_(features) {}

  // Radiance along `ray`; fills `first` for primary rays when non-null.
  Color trace(const Ray& ray, int depth, float weight, RayCounts& counts, FirstHit* first = nullptr) const {
    counts.add(ray.kind);
    Hit hit;
    if (!accel_.intersect(ray, hit)) return scene_.render.background;
    const SurfacePoint sp = resolve(ray, hit);
    const Vec3f d = normalize(ray.dir);
    const bool entering = dot(d, sp.ng) < 0.f;
    // Shade the side the ray arrived from.
    const Vec3f ngFacing = entering ? sp.ng : -sp.ng;
    const Vec3f nFacing = entering ? sp.n : -sp.n;
    const Material& m = *sp.material;
    if (first) {
      first->hit = true;
      first->t = hit.t;
      first->normal = nFacing;
      first->albedo = m.diffuse;
      first->objectId = sp.objectId;
    }

    Color result = m.ambient * scene_.ambient;
    result += direct(sp, m, ngFacing, nFacing, -d, counts);

    if (depth >= scene_.render.maxDepth) return result;
    if (features_.reflection && m.reflect > 0.f && weight * m.reflect >= kMinBranchWeight) {
      const Vec3f r = normalize(reflect(d, nFacing));
      result += trace(spawn(sp, r, RayKind::Reflection), depth + 1, weight * m.reflect, counts) * m.reflect;
    }
    if (features_.refraction && m.transmit > 0.f && weight * m.transmit >= kMinBranchWeight) {
      // Entering goes from air into the material; leaving swaps the indices. The normal
      // passed to refract faces against the ray in both cases.
      const float etaFrom = entering ? 1.f : m.ior;
      const float etaTo = entering ? m.ior : 1.f;
      const Refraction tr = refract(d, nFacing, etaFrom, etaTo);
      const Vec3f dir = tr.total ? normalize(reflect(d, nFacing)) : tr.dir;
      result += trace(spawn(sp, dir, RayKind::Refraction), depth + 1, weight * m.transmit, counts) * m.transmit;
    }
    return result;
  }

 private:
  SurfacePoint resolve(const Ray& ray, const Hit& hit) const { return resolveSurface(scene_, ray, hit); }
  Ray spawn(const SurfacePoint& sp, const Vec3f& dir, RayKind kind) const { return spawnRay(sp, dir, kind); }

  Color direct(const SurfacePoint& sp, const Material& m, const Vec3f& ngFacing, const Vec3f& n, const Vec3f& v,
               RayCounts& counts) const {
    Color sum(0.f);
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      if (!features_.lightActive[i]) continue;
      const Light& light = scene_.lights[i];
      Vec3f l;
      float distance;
      Color radiance = light.radiance();
      if (light.type == LightType::Directional) {
        l = -light.direction;
        distance = INFINITY;
      } else {
        const Vec3f toLight = light.position - sp.p;
        distance = length(toLight);
        if (!(distance > 0.f)) continue;
        l = toLight / distance;
        const Vec3f& f = light.falloff;
        radiance = radiance * (1.f / (f.x + f.y * distance + f.z * distance * distance));
      }
      // A light below the geometric surface, or one that adds nothing through the
      // shading term, needs no shadow ray.
      if (dot(ngFacing, l) <= 0.f) continue;
      const Color contribution = blinnPhong(m, n, l, v, radiance);
      if (contribution.x <= 0.f && contribution.y <= 0.f && contribution.z <= 0.f) continue;
      Ray shadow = spawn(sp, l, RayKind::Shadow);
      // The shadow ray ends at the light itself (lights are not geometry).
      shadow.tfar = distance;
      counts.add(shadow.kind);
      if (!accel_.occluded(shadow)) sum += contribution;
    }
    return sum;
  }

  const Scene& scene_;
  const Accel& accel_;
  const Features& features_;
};

}  // namespace lumina
