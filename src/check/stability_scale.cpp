// Stability cases 4 and 5: the scene scaled and moved (raw, camera-relative, loaded from JSON in double), and
// self-intersection of spawned rays.
#include <map>

#include "check/image_compare.h"
#include "check/stability_harness.h"
#include "check/stability_scenes.h"
#include "render/optics.h"
#include "render/sampler.h"
#include "scene/scene_json.h"

namespace lumina::stability_detail {

// ---------------------------------------------------------------- 4 and 5. scale, acne

struct Placement {
  const char* label;
  double scale;
  Vec3d offset;
  bool rebase;
};

// "raw" keeps world coordinates; "camera-relative" is what Lumina's loaders do.
const Placement kPlacements[] = {
    {"scale 1 (raw)", 1.0, {0, 0, 0}, false},
    {"scale 1e-4 (raw)", 1e-4, {0, 0, 0}, false},
    {"scale 1e+5 (raw)", 1e5, {0, 0, 0}, false},
    {"moved 1e+2 (raw)", 1.0, {1e2, 1e2, 1e2}, false},
    {"moved 1e+4 (raw)", 1.0, {1e4, -1e4, 1e4}, false},
    {"moved 1e+6 (raw)", 1.0, {1e6, 1e6, -1e6}, false},
    {"scale 1 (camera-relative)", 1.0, {0, 0, 0}, true},
    {"scale 1e-4 (camera-relative)", 1e-4, {0, 0, 0}, true},
    {"scale 1e+5 (camera-relative)", 1e5, {0, 0, 0}, true},
    {"moved 1e+2 (camera-relative)", 1.0, {1e2, 1e2, 1e2}, true},
    {"moved 1e+4 (camera-relative)", 1.0, {1e4, -1e4, 1e4}, true},
    {"moved 1e+6 (camera-relative)", 1.0, {1e6, 1e6, -1e6}, true},
};

// Hit points from camera rays, then the spawned rays Lumina would trace from them;
// acne = a spawned ray that finds the primitive it left (where it cannot legitimately).
template <class Accel>
void countAcne(const Scene& s, const Accel& accel, size_t n, Tally& t) {
  const PinholeCamera cam(s.camera);
  Pcg32 rng(21, 4);
  const uint32_t sphereGeom = uint32_t(s.meshes.size());
  for (size_t i = 0; i < n; ++i) {
    const Ray primary = cam.generate(rng.uniform() * float(s.camera.width), rng.uniform() * float(s.camera.height));
    Hit hit;
    if (!accel.intersect(primary, hit)) continue;
    const SurfacePoint sp = resolveSurface(s, primary, hit);
    const Vec3f d = normalize(primary.dir);
    const bool entering = dot(d, sp.ng) < 0.f;
    const Vec3f nf = entering ? sp.n : -sp.n;
    const bool isSphere = hit.geomId == sphereGeom;
    auto same = [&](const Hit& h) { return h.geomId == hit.geomId && h.primId == hit.primId; };
    // Reflection and shadow rays leave the surface outward: neither a flat triangle nor
    // a convex sphere can be met again.
    std::vector<Ray> outward = {spawnRay(sp, normalize(reflect(d, nf)), RayKind::Reflection)};
    for (const Light& l : s.lights) {
      if (l.type != LightType::Point) continue;
      const Vec3f toLight = l.position - sp.p;
      const Vec3f dir = normalize(toLight);
      if (dot(dir, entering ? sp.ng : -sp.ng) <= 0.f) continue;
      Ray r = spawnRay(sp, dir, RayKind::Shadow);
      r.tfar = length(toLight);
      outward.push_back(r);
    }
    for (const Ray& r : outward) {
      ++t.rays;
      Hit h;
      if (accel.intersect(r, h) && same(h)) ++t.acne;
    }
    // Refraction into the surface: through a sphere it must cross the whole chord.
    const Refraction tr = refract(d, nf, 1.f, 1.5f);
    if (tr.total) continue;
    ++t.rays;
    const Ray in = spawnRay(sp, tr.dir, RayKind::Refraction);
    Hit h;
    if (accel.intersect(in, h) && same(h)) {
      if (!isSphere)
        ++t.acne;
      else if (h.t * length(in.dir) < 1e-3f * s.spheres[hit.primId].radius)
        ++t.acne;
    }
  }
}

// Offsets that float cannot hold exactly (123456.789 is 123456.7890625 in float, and
// 4e6 + 0.1 rounds to 4e6 + 0): the scene is written as JSON in double and read by the
// scene loader, which subtracts the camera in double before storing float (the raw float
// copy of the same scene is the comparison).
struct LoadedPlacement {
  const char* label;
  Vec3d offset;
};
const LoadedPlacement kLoadedPlacements[] = {
    {"moved 123456.789 (loaded from JSON)", {123456.789, 123456.789, -123456.789}},
    {"moved 4e6 + 0.1 (loaded from JSON)", {4e6 + 0.1, 4e6 + 0.1, 4e6 + 0.1}},
};

std::vector<StabilityCase> scaleCases(const StabilityOptions& opt) {
  StabilityCase img, acne;
  img.name = "scale and translation";
  img.kind = StabilityCaseKind::Scale;
  acne.name = "self-intersection";
  acne.kind = StabilityCaseKind::SelfIntersection;
  std::map<std::string, Film> base;
  auto largest = [](const Vec3d& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); };
  for (const Placement& p : kPlacements) {
    const StabilityPlacement placement = p.rebase ? StabilityPlacement::CameraRelative : StabilityPlacement::Raw;
    Scene s = scaleTestScene(p.scale, p.offset, 160, 120);
    if (p.rebase) rebaseNearCamera(s);
    forEachIntersector(s, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
      const Film f = renderWith(s, accel);
      // A row of this placement's scene.
      auto placedRow = [&](const char* kind, StabilityProbe probe) {
        StabilityRow r;
        r.caseName = kind + std::string(p.label);
        r.intersector = name;
        r.probe = probe;
        r.placement = placement;
        r.offset = largest(p.offset);
        return r;
      };
      StabilityRow row = placedRow("image: ", StabilityProbe::Image);
      row.rays = f.color.size();
      for (const Color& c : f.color) row.nanHits += !isFinite(c);
      const std::string key = std::string(intersectorName(name)) + (p.rebase ? "/rebased" : "/raw");
      if (p.scale == 1.0 && p.offset == Vec3d(0.0)) base.emplace(key, f);
      const auto it = base.find(key);
      row.psnr = std::min(200.0, compareFilms(f, it->second).psnr);
      row.note = "PSNR against the same intersector's scale-1 render in the same space";
      img.rows.push_back(row);

      if (p.rebase && p.scale == 1.0 && p.offset == Vec3d(0.0)) {
        // The far, inexact copies, compared with this render: loaded from JSON in double,
        // and, for contrast, rounded to float before the camera shift (how every loader
        // read coordinates before).
        auto compare = [&](const Scene& far, const std::string& label, StabilityPlacement how, const Vec3d& offset,
                           const char* note) {
          forEachIntersector(far, false, [&](StabilityIntersector other, const auto& farAccel, const auto&) {
            if (other != name) return;
            const Film g = renderWith(far, farAccel);
            StabilityRow lr;
            lr.caseName = "image: " + label;
            lr.intersector = name;
            lr.probe = StabilityProbe::Image;
            lr.placement = how;
            lr.offset = largest(offset);
            lr.rays = g.color.size();
            for (const Color& c : g.color) lr.nanHits += !isFinite(c);
            lr.psnr = std::min(200.0, compareFilms(g, f).psnr);
            lr.note = note;
            img.rows.push_back(lr);
          });
        };
        for (const LoadedPlacement& lp : kLoadedPlacements) {
          Warnings w;
          Scene loaded = parseSceneJson(scaleTestSceneJson(1.0, lp.offset, 160, 120), "moved.json", w);
          rebaseNearCamera(loaded);
          compare(loaded, lp.label, StabilityPlacement::LoadedFromJson, lp.offset,
                  "PSNR against the same intersector's scale-1 camera-relative render");
          Scene rounded = scaleTestScene(1.0, lp.offset, 160, 120);
          rebaseNearCamera(rounded);
          compare(rounded, std::string(lp.label) + ", read in float first", StabilityPlacement::FloatFirst, lp.offset,
                  "the comparison: coordinates rounded to float, then made camera-relative");
        }
      }

      Tally t;
      countAcne(s, accel, scaled(opt.effort, 20000), t);
      StabilityRow a = placedRow("acne: ", StabilityProbe::Acne);
      a.rays = t.rays;
      a.acne = t.acne;
      a.note = "reflection, shadow and refraction rays spawned from primary hits";
      acne.rows.push_back(a);
    });
  }

  // Shadow terminator on a smooth-shaded low-poly sphere: points whose shading normal
  // faces the light while their face does not are shaded as unlit (Lumina sends no
  // shadow ray below the geometric surface), a hard faceted terminator line.
  Scene ico = meshScene(icosphere(1, 1.f, true));
  const Vec3f l = normalize(Vec3f(1, 1, 0.3f));
  const ReferenceAccel<double> d(ico);
  size_t lit = 0, dark = 0;
  Pcg32 rng(3, 3);
  for (size_t i = 0; i < scaled(opt.effort, 20000); ++i) {
    Ray r;
    r.org = Vec3f(uniformSphere(rng.uniform(), rng.uniform()) * 3.0);
    r.dir = normalize(Vec3f(uniformSphere(rng.uniform(), rng.uniform()) * 0.5) - r.org);
    Hit h;
    if (!d.intersect(r, h)) continue;
    const SurfacePoint sp = resolveSurface(ico, r, h);
    if (dot(sp.n, l) <= 0.f) continue;
    ++lit;
    dark += dot(sp.ng, l) <= 0.f;
  }
  StabilityRow term;
  term.caseName = "shadow terminator (icosphere, 80 faces, smooth normals)";
  term.intersector = StabilityIntersector::Reference;
  term.probe = StabilityProbe::Terminator;
  term.rays = lit;
  term.acne = dark;
  term.note = "points lit by the shading normal but facing away by the geometric normal: drawn unlit";
  acne.rows.push_back(term);
  return {img, acne};
}

}  // namespace lumina::stability_detail
