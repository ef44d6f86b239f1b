// Stability case 6: refraction (rays starting inside a sphere, the critical angle, nested glass).
#include "check/stability_harness.h"
#include "render/optics.h"
#include "render/sampler.h"

namespace lumina::stability_detail {

// ---------------------------------------------------------------- 6. refraction

StabilityCase refractionCase(const StabilityOptions& opt) {
  StabilityCase c;
  c.name = "refraction";
  c.kind = StabilityCaseKind::Refraction;
  Scene s;
  s.materials.push_back(defaultMaterial());
  Sphere sp;
  sp.radius = 1.f;
  sp.objectId = 1;
  s.spheres.push_back(sp);
  std::vector<Ray> rays;
  std::vector<double> truth;
  Pcg32 rng(17, 1);
  for (size_t i = 0; i < scaled(opt.effort, 20000); ++i) {
    Ray r;
    r.org = Vec3f(uniformSphere(rng.uniform(), rng.uniform()) * (0.999 * std::cbrt(rng.uniform())));
    r.dir = Vec3f(uniformSphere(rng.uniform(), rng.uniform()));
    rays.push_back(r);
    // Exact far root for the float ray, in long double.
    const long double ox = r.org.x, oy = r.org.y, oz = r.org.z, dx = r.dir.x, dy = r.dir.y, dz = r.dir.z;
    const long double a = dx * dx + dy * dy + dz * dz, b = ox * dx + oy * dy + oz * dz;
    const long double cc = ox * ox + oy * oy + oz * oz - 1.0L;
    truth.push_back(double((-b + std::sqrt(b * b - a * cc)) / a));
  }
  forEachIntersector(s, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
    StabilityRow row =
        aimedRays("refraction: rays starting inside a sphere", name, StabilityProbe::InsideSphere, accel, rays, truth);
    c.rows.push_back(row);
  });

  // Exactly at, just below and just above the critical angle, glass to air.
  StabilityRow crit;
  crit.caseName = "refraction: critical angle";
  crit.intersector = StabilityIntersector::Optics;
  crit.probe = StabilityProbe::CriticalAngle;
  size_t total = 0, transmitted = 0;
  const float critical = std::asin(1.f / 1.5f);
  for (int k = -500; k <= 500; ++k) {
    const float th = critical + float(k) * 1e-7f;
    const Refraction r = refract({std::sin(th), -std::cos(th), 0}, {0, 1, 0}, 1.5f, 1.f);
    ++crit.rays;
    if (!r.total) {
      ++transmitted;
      crit.nanHits += !isFinite(r.dir);
    }
    ++total;
  }
  crit.hits = transmitted;
  crit.note = "1001 angles within 5e-5 rad of critical; transmitted ones must be finite, the rest TIR";
  c.rows.push_back(crit);

  // Nested and touching glass spheres, rendered: no NaN may reach a pixel.
  Scene nested;
  nested.materials.push_back(defaultMaterial());
  Material glass;
  glass.diffuse = Color(0.f);
  glass.specular = Color(0.3f);
  glass.shininess = 100;
  glass.transmit = 0.9f;
  glass.reflect = 0.1f;
  glass.ior = 1.5f;
  nested.materials.push_back(glass);
  for (auto [cx, r] : {std::pair<float, float>{0.f, 1.f}, {0.f, 0.5f}, {2.f, 1.f}, {-2.f, 1.f}}) {
    Sphere g;
    g.center = {cx, 0, 0};
    g.radius = r;
    g.material = 1;
    g.objectId = uint32_t(nested.spheres.size() + 1);
    nested.spheres.push_back(g);
  }
  nested.camera.position = {0, 0.5f, 6};
  nested.camera.width = 160;
  nested.camera.height = 120;
  nested.render.maxDepth = 12;
  nested.render.background = {0.2f, 0.3f, 0.8f};
  Light key;
  key.position = {3, 4, 5};
  nested.lights.push_back(key);
  forEachIntersector(nested, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
    const Film f = renderWith(nested, accel);
    StabilityRow row;
    row.caseName = "refraction: nested and touching glass spheres (render)";
    row.intersector = name;
    row.probe = StabilityProbe::NestedGlass;
    row.rays = f.color.size();
    for (const Color& col : f.color) row.nanHits += !isFinite(col);
    c.rows.push_back(row);
  });
  c.hasCrossCheck = true;
  c.crossCheck = embreeAgainstReference(s, rays);
  return c;
}

}  // namespace lumina::stability_detail
