#include "check/stability.h"

#include <tbb/combinable.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "check/compare_rays.h"
#include "math/transform.h"
#include "render/optics.h"
#include "render/sampler.h"
#include "render/tile_renderer.h"
#include "scene/load_scene.h"
#include "scene/scene_json.h"

namespace lumina {

namespace {

// ---------------------------------------------------------------- the intersectors

// Calls fn(name, accel, allHitsAccel) for each of the four intersectors on `scene`.
template <class Fn>
void forEachIntersector(const Scene& scene, bool needAllHits, Fn&& fn) {
  {
    const ReferenceAccel<float> f(scene);
    fn("reference-float", f, f);
  }
  {
    const ReferenceAccel<double> d(scene);
    fn("reference", d, d);
  }
  for (bool robust : {false, true}) {
    AccelOptions o;
    o.robust = robust;
    const EmbreeAccel plain(scene, o);
    if (needAllHits) {
      o.allHits = true;
      const EmbreeAccel all(scene, o);
      fn(robust ? "embree-robust" : "embree", plain, all);
    } else {
      fn(robust ? "embree-robust" : "embree", plain, plain);
    }
  }
}

bool finiteHit(const Hit& h) { return std::isfinite(h.t) && std::isfinite(h.u) && std::isfinite(h.v); }

// Per-thread tallies for one (case, intersector) row.
struct Tally {
  size_t rays = 0, hits = 0, leaks = 0, doubleHits = 0, acne = 0, nanHits = 0;
  std::vector<double> rel;
};

template <class Body>
StabilityRow tallyRows(const std::string& caseName, const std::string& intersector, size_t n, Body&& body) {
  tbb::combinable<Tally> tallies;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 256), [&](const tbb::blocked_range<size_t>& r) {
    Tally& t = tallies.local();
    std::vector<Hit> scratch;
    for (size_t i = r.begin(); i != r.end(); ++i) body(i, t, scratch);
  });
  StabilityRow row;
  row.caseName = caseName;
  row.intersector = intersector;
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

size_t scaled(double effort, size_t n) { return std::max<size_t>(16, size_t(double(n) * effort)); }

Scene meshScene(Mesh mesh) {
  Scene s;
  s.materials.push_back(defaultMaterial());
  mesh.objectId = 1;
  mesh.positions.reserve(mesh.positions.size() + 1);
  s.meshes.push_back(std::move(mesh));
  return s;
}

// A unit vector from two uniform numbers.
Vec3d uniformSphere(float u1, float u2) {
  const double z = 2.0 * u1 - 1.0, phi = 2.0 * M_PI * u2;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Embree (as Lumina renders) against the double reference on a case's rays.
CrossCheckReport embreeAgainstReference(const Scene& scene, const std::vector<Ray>& rays) {
  const EmbreeAccel e(scene);
  const ReferenceAccel<double> d(scene);
  return compareRays(scene, e, d, rays, CheckTolerances{});
}

// Rays aimed at a point of a surface with a known exact distance: a miss is a leak, a
// hit's distance error is measured against the truth.
template <class Accel>
StabilityRow aimedRays(const std::string& caseName, const char* intersector, const Accel& accel,
                       const std::vector<Ray>& rays, const std::vector<double>& truth) {
  return tallyRows(caseName, intersector, rays.size(), [&](size_t i, Tally& t, auto&) {
    ++t.rays;
    Hit h;
    if (!accel.intersect(rays[i], h)) {
      ++t.leaks;
      return;
    }
    ++t.hits;
    t.nanHits += !finiteHit(h);
    t.rel.push_back(std::abs(double(h.t) - truth[i]) / truth[i]);
  });
}

// ---------------------------------------------------------------- 1. watertightness

struct Target {
  Vec3f point;
  Vec3f outside;               // average normal of the faces that share the point
  std::vector<Vec3f> normals;  // of each face that shares it
};

// Points exactly on edges shared by two triangles (at 1/4, 1/2, 3/4) and on vertices
// shared by three or more. Adjacency is by position, not index: loaders split vertices
// whose normals differ, and those are still one point of the surface.
std::vector<Target> sharedTargets(const Mesh& m) {
  auto key = [](const Vec3f& p) {
    uint32_t b[3];
    std::memcpy(b, &p, sizeof b);
    return std::array<uint32_t, 3>{b[0], b[1], b[2]};
  };
  std::map<std::array<uint32_t, 3>, uint32_t> ids;
  std::vector<uint32_t> vid(m.positions.size());
  std::vector<Vec3f> unique;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    auto [it, inserted] = ids.emplace(key(m.positions[i]), uint32_t(unique.size()));
    if (inserted) unique.push_back(m.positions[i]);
    vid[i] = it->second;
  }
  std::map<std::pair<uint32_t, uint32_t>, std::vector<uint32_t>> edges;
  std::vector<Vec3f> vertexNormal(unique.size(), Vec3f(0.f));
  std::vector<int> vertexFaces(unique.size(), 0);
  std::vector<std::vector<uint32_t>> facesOf(unique.size());
  std::vector<Vec3f> faceNormal(m.triangleCount());
  for (uint32_t t = 0; t < m.triangleCount(); ++t) {
    const uint32_t v[3] = {vid[m.indices[3 * t]], vid[m.indices[3 * t + 1]], vid[m.indices[3 * t + 2]]};
    faceNormal[t] = normalize(cross(unique[v[1]] - unique[v[0]], unique[v[2]] - unique[v[0]]));
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = v[k], b = v[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back(t);
      vertexNormal[a] += faceNormal[t];
      ++vertexFaces[a];
      facesOf[a].push_back(t);
    }
  }
  std::vector<Target> targets;
  for (const auto& [e, faces] : edges) {
    if (faces.size() != 2) continue;
    const Vec3f n = faceNormal[faces[0]] + faceNormal[faces[1]];
    if (dot(n, n) < 1e-12f) continue;  // a knife edge: no outside to come from
    for (float f : {0.25f, 0.5f, 0.75f})
      targets.push_back({unique[e.first] + (unique[e.second] - unique[e.first]) * f, normalize(n),
                         {faceNormal[faces[0]], faceNormal[faces[1]]}});
  }
  // Only interior vertices: on an open boundary a ray an ulp off the vertex may pass
  // through the hole beside it, which is no leak.
  std::vector<uint8_t> onBoundary(unique.size(), 0);
  for (const auto& [e, faces] : edges)
    if (faces.size() != 2) onBoundary[e.first] = onBoundary[e.second] = 1;
  for (size_t v = 0; v < unique.size(); ++v)
    if (!onBoundary[v] && vertexFaces[v] >= 3 && dot(vertexNormal[v], vertexNormal[v]) > 1e-12f) {
      Target t{unique[v], normalize(vertexNormal[v]), {}};
      for (uint32_t f : facesOf[v]) t.normals.push_back(faceNormal[f]);
      targets.push_back(std::move(t));
    }
  return targets;
}

StabilityCase watertightCase(const std::string& name, const Mesh& mesh, const StabilityOptions& opt) {
  StabilityCase c;
  c.name = "watertight: " + name;
  const Scene scene = meshScene(mesh);
  std::vector<Target> targets = sharedTargets(scene.meshes[0]);
  const size_t want = scaled(opt.effort, 30000);
  if (targets.size() > want) {  // an even subset, deterministic
    std::vector<Target> subset;
    for (size_t i = 0; i < want; ++i) subset.push_back(targets[i * targets.size() / want]);
    targets.swap(subset);
  }
  const Bounds3f b = scene.bounds();
  const float delta = 0.01f * length(b.diagonal());
  std::vector<Ray> rays;
  Pcg32 rng(11, 2);
  for (const Target& target : targets) {
    // From outside, against every face that meets at the point (cos > 0.2 with each
    // outward normal): such a ray enters the solid there, so an ulp of rounding in its
    // origin cannot carry it past the surface, and a miss is a true leak. Points where
    // no such direction turns up (sharp folds) are skipped.
    for (int attempt = 0; attempt < 32; ++attempt) {
      const Vec3f w = normalize(target.outside + Vec3f(uniformSphere(rng.uniform(), rng.uniform())) * 0.8f);
      bool againstAll = true;
      for (const Vec3f& n : target.normals) againstAll = againstAll && dot(w, n) > 0.2f;
      if (!againstAll) continue;
      Ray r;
      r.org = target.point + w * delta;
      r.dir = normalize(target.point - r.org);
      r.tfar = 2.f * delta;
      rays.push_back(r);
      break;
    }
  }
  forEachIntersector(scene, true, [&](const char* name, const auto& accel, const auto& all) {
    c.rows.push_back(tallyRows(c.name, name, rays.size(), [&](size_t i, Tally& t, std::vector<Hit>& hits) {
      ++t.rays;
      Hit h;
      if (!accel.intersect(rays[i], h)) {
        ++t.leaks;
        return;
      }
      ++t.hits;
      t.nanHits += !finiteHit(h);
      all.allHits(rays[i], hits);
      size_t atTarget = 0;
      for (const Hit& x : hits) atTarget += std::abs(x.t - delta) <= 1e-3f * delta;
      t.doubleHits += atTarget >= 2;
    }));
  });
  c.rows.back().note = std::to_string(rays.size()) + " of " + std::to_string(targets.size()) +
                       " points on shared edges and interior vertices (the rest lie on folds too sharp to enter)";
  c.hasCrossCheck = true;
  c.crossCheck = embreeAgainstReference(scene, rays);
  return c;
}

// ---------------------------------------------------------------- 2. grazing rays

StabilityCase grazingCase(const StabilityOptions& opt) {
  StabilityCase c;
  c.name = "grazing";
  // A triangle in a tilted plane, so that no coordinate makes the arithmetic exact.
  const Transform tilt = Transform::rotate({0.3, 1, 0.2}, 37) * Transform::translate({0.1, 0.2, 0.3});
  Mesh tri;
  for (Vec3d p : {Vec3d(-1, -1, 0), Vec3d(1, -1, 0), Vec3d(0, 1, 0)}) tri.positions.push_back(Vec3f(tilt.point(p)));
  tri.indices = {0, 1, 2};
  const Scene scene = meshScene(tri);
  const Vec3d a(tri.positions[0]), b(tri.positions[1]), c3(tri.positions[2]);
  const Vec3d normal = normalize(cross(b - a, c3 - a));
  const Vec3d target = (a + b + c3) / 3.0;
  // An orthonormal frame of the plane, for directions at a given angle to it.
  const Vec3d e1 = normalize(b - a), e2 = cross(normal, e1);
  struct Group {
    const char* label;
    int fromExp, toExp;
  };
  const Group groups[] = {{"1e-1..1e-3 rad", 1, 3}, {"1e-4..1e-5 rad", 4, 5}, {"1e-6..1e-7 rad", 6, 7}};
  std::vector<Ray> allRays;
  for (const Group& g : groups) {
    std::vector<Ray> rays;
    std::vector<double> truth;
    Pcg32 rng(5, uint64_t(g.fromExp));
    const size_t per = scaled(opt.effort, 4000);
    for (int e = g.fromExp; e <= g.toExp; ++e) {
      const double theta = std::pow(10.0, -e);
      for (size_t i = 0; i < per; ++i) {
        const double phi = 2.0 * M_PI * rng.uniform();
        const Vec3d d = (e1 * std::cos(phi) + e2 * std::sin(phi)) * std::cos(theta) - normal * std::sin(theta);
        Ray r;
        r.org = Vec3f(target - d * 0.5);
        r.dir = Vec3f(d);
        rays.push_back(r);
        // Exact answer for the float ray and float vertices as given, in long double.
        using L = long double;
        const L ax = a.x, ay = a.y, az = a.z;
        const L ux = L(b.x) - ax, uy = L(b.y) - ay, uz = L(b.z) - az, vx = L(c3.x) - ax, vy = L(c3.y) - ay,
                vz = L(c3.z) - az;
        const L nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        const L num = nx * (ax - L(r.org.x)) + ny * (ay - L(r.org.y)) + nz * (az - L(r.org.z));
        const L den = nx * L(r.dir.x) + ny * L(r.dir.y) + nz * L(r.dir.z);
        truth.push_back(double(num / den));
      }
    }
    forEachIntersector(scene, false, [&](const char* name, const auto& accel, const auto&) {
      StabilityRow row = aimedRays(c.name + " " + g.label, name, accel, rays, truth);
      c.rows.push_back(row);
    });
    allRays.insert(allRays.end(), rays.begin(), rays.end());
  }
  c.hasCrossCheck = true;
  c.crossCheck = embreeAgainstReference(scene, allRays);
  return c;
}

// ---------------------------------------------------------------- 3. degenerate input

StabilityCase degenerateCase(const StabilityOptions& opt) {
  StabilityCase c;
  c.name = "degenerate";
  // Deliberately not cleaned by removeDegenerateTriangles: the intersectors must cope.
  Mesh zero;
  zero.positions = {{0, 0, 0}, {1, 1, 0}, {2, 2, 0},   // collinear
                    {3, 0, 0}, {3, 0, 0}, {4, 0, 0},   // duplicate vertex
                    {5, 1, 0}, {5, 1, 0}, {5, 1, 0}};  // a point
  zero.indices = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  const Scene zeroScene = meshScene(zero);
  std::vector<Ray> rays;
  Pcg32 rng(9, 9);
  const size_t n = scaled(opt.effort, 20000);
  for (size_t i = 0; i < n; ++i) {
    Ray r;
    const Vec3f aim(6.f * rng.uniform() - 0.5f, 2.5f * rng.uniform() - 0.25f, 0.f);
    r.org = aim + Vec3f(uniformSphere(rng.uniform(), rng.uniform()) * 0.5 + Vec3d(0, 0, 1));
    r.dir = normalize(aim - r.org);
    rays.push_back(r);
  }
  forEachIntersector(zeroScene, false, [&](const char* name, const auto& accel, const auto&) {
    StabilityRow row = tallyRows("degenerate: zero-area", name, rays.size(), [&](size_t i, Tally& t, auto&) {
      ++t.rays;
      Hit h;
      if (!accel.intersect(rays[i], h)) return;
      ++t.hits;  // any hit on a zero-area triangle is noted; NaN is the failure
      t.nanHits += !finiteHit(h);
    });
    row.note = "collinear, duplicate-vertex and point triangles; hits should be 0";
    c.rows.push_back(row);
  });

  // Slivers: base 1, height 1/aspect, each in its own plane z = k.
  Mesh slivers;
  const double aspects[] = {1e2, 1e3, 1e4, 1e5, 1e6};
  for (size_t k = 0; k < std::size(aspects); ++k) {
    const float z = float(k);
    const uint32_t base = uint32_t(slivers.positions.size());
    slivers.positions.insert(slivers.positions.end(),
                             {{0, 0, z}, {1, 0, z}, {0.5f, float(1.0 / aspects[k]), z}});
    slivers.indices.insert(slivers.indices.end(), {base, base + 1, base + 2});
  }
  const Scene sliverScene = meshScene(slivers);
  std::vector<Ray> sr;
  std::vector<double> truth;
  for (size_t i = 0; i < n; ++i) {
    const size_t k = i % std::size(aspects);
    const double h = 1.0 / aspects[k];
    // Aim inside the sliver: x in the middle half, y at a third of the local height.
    const double x = 0.375 + 0.25 * rng.uniform();
    const double y = (h * (1.0 - std::abs(2.0 * x - 1.0))) / 3.0;
    Ray r;
    const Vec3d aim(x, y, double(k));
    const Vec3d d = normalize(Vec3d(0.3 * (rng.uniform() - 0.5), 0.3 * (rng.uniform() - 0.5), -1.0));
    r.org = Vec3f(aim - d * 0.5);
    r.dir = Vec3f(d);
    r.tfar = 0.9f;  // before the next sliver's plane
    sr.push_back(r);
    truth.push_back((double(k) - double(r.org.z)) / double(r.dir.z));
  }
  forEachIntersector(sliverScene, false, [&](const char* name, const auto& accel, const auto&) {
    StabilityRow row = aimedRays("degenerate: slivers 1e2..1e6", name, accel, sr, truth);
    row.note = "rays aimed inside slivers of aspect ratio 1e2..1e6; a miss counts as a leak";
    c.rows.push_back(row);
  });
  c.hasCrossCheck = true;
  c.crossCheck = embreeAgainstReference(zeroScene, rays);
  const CrossCheckReport r2 = embreeAgainstReference(sliverScene, sr);
  c.crossCheck.rays += r2.rays;
  c.crossCheck.hitAgree += r2.hitAgree;
  c.crossCheck.primAgree += r2.primAgree;
  for (size_t i = 0; i < r2.causes.size(); ++i) c.crossCheck.causes[i] += r2.causes[i];
  c.crossCheck.distanceRel.p999 = std::max(c.crossCheck.distanceRel.p999, r2.distanceRel.p999);
  c.crossCheck.distanceRel.max = std::max(c.crossCheck.distanceRel.max, r2.distanceRel.max);
  return c;
}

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

template <class Accel>
Film renderWith(const Scene& s, const Accel& accel) {
  RenderOptions ro;
  RenderResult r{Film(s.camera.width, s.camera.height, {}), {}, analyzeFeatures(s, {})};
  renderTiles(s, accel, ro, r);
  return std::move(r.film);
}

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
      if (!isSphere) ++t.acne;
      else if (h.t * length(in.dir) < 1e-3f * s.spheres[hit.primId].radius) ++t.acne;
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
  acne.name = "self-intersection";
  std::map<std::string, Film> base;
  for (const Placement& p : kPlacements) {
    Scene s = scaleTestScene(p.scale, p.offset, 160, 120);
    if (p.rebase) rebaseNearCamera(s);
    forEachIntersector(s, false, [&](const char* name, const auto& accel, const auto&) {
      const Film f = renderWith(s, accel);
      StabilityRow row;
      row.caseName = std::string("image: ") + p.label;
      row.intersector = name;
      row.rays = f.color.size();
      for (const Color& c : f.color) row.nanHits += !isFinite(c);
      const std::string key = std::string(name) + (p.rebase ? "/rebased" : "/raw");
      if (p.scale == 1.0 && p.offset == Vec3d(0.0)) base.emplace(key, f);
      const auto it = base.find(key);
      row.psnr = std::min(200.0, compareFilms(f, it->second).psnr);
      row.note = "PSNR against the same intersector's scale-1 render in the same space";
      img.rows.push_back(row);

      if (p.rebase && p.scale == 1.0 && p.offset == Vec3d(0.0)) {
        // The far, inexact copies, compared with this render: loaded from JSON in double,
        // and, for contrast, rounded to float before the camera shift (how every loader
        // read coordinates before).
        auto compare = [&](const Scene& far, const std::string& label, const char* note) {
          forEachIntersector(far, false, [&](const char* other, const auto& farAccel, const auto&) {
            if (std::strcmp(other, name) != 0) return;
            const Film g = renderWith(far, farAccel);
            StabilityRow lr;
            lr.caseName = "image: " + label;
            lr.intersector = name;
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
          compare(loaded, lp.label, "PSNR against the same intersector's scale-1 camera-relative render");
          Scene rounded = scaleTestScene(1.0, lp.offset, 160, 120);
          rebaseNearCamera(rounded);
          compare(rounded, std::string(lp.label) + ", read in float first",
                  "the comparison: coordinates rounded to float, then made camera-relative");
        }
      }

      Tally t;
      countAcne(s, accel, scaled(opt.effort, 20000), t);
      StabilityRow a;
      a.caseName = std::string("acne: ") + p.label;
      a.intersector = name;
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
  term.intersector = "reference";
  term.rays = lit;
  term.acne = dark;
  term.note = "points lit by the shading normal but facing away by the geometric normal: drawn unlit";
  acne.rows.push_back(term);
  return {img, acne};
}

// ---------------------------------------------------------------- 6. refraction

StabilityCase refractionCase(const StabilityOptions& opt) {
  StabilityCase c;
  c.name = "refraction";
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
  forEachIntersector(s, false, [&](const char* name, const auto& accel, const auto&) {
    StabilityRow row = aimedRays("refraction: rays starting inside a sphere", name, accel, rays, truth);
    c.rows.push_back(row);
  });

  // Exactly at, just below and just above the critical angle, glass to air.
  StabilityRow crit;
  crit.caseName = "refraction: critical angle";
  crit.intersector = "(optics)";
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
  forEachIntersector(nested, false, [&](const char* name, const auto& accel, const auto&) {
    const Film f = renderWith(nested, accel);
    StabilityRow row;
    row.caseName = "refraction: nested and touching glass spheres (render)";
    row.intersector = name;
    row.rays = f.color.size();
    for (const Color& col : f.color) row.nanHits += !isFinite(col);
    c.rows.push_back(row);
  });
  c.hasCrossCheck = true;
  c.crossCheck = embreeAgainstReference(s, rays);
  return c;
}

}  // namespace

// ---------------------------------------------------------------- generators

Mesh icosphere(int subdivisions, float radius, bool smoothNormals) {
  const float t = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Vec3f> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<uint32_t> f = {0, 11, 5, 0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                             4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3,
                             6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (Vec3f& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize((v[a] + v[b]) * 0.5f));
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<uint32_t> next;
    for (size_t i = 0; i < f.size(); i += 3) {
      const uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f.swap(next);
  }
  Mesh m;
  m.name = "icosphere";
  for (const Vec3f& p : v) m.positions.push_back(p * radius);
  if (smoothNormals) m.normals = v;
  m.indices = f;
  return m;
}

Mesh cube(float h) {
  Mesh m;
  m.name = "cube";
  m.positions = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h}, {-h, -h, h}, {h, -h, h}, {h, h, h}, {-h, h, h}};
  m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
  return m;
}

Scene scaleTestScene(double scale, const Vec3d& offset, int width, int height) {
  // Every coordinate is a multiple of 1/16, so the moved copies are exactly representable
  // in float up to 2^20: any difference in their images comes from the renderer.
  auto place = [&](Vec3d p) { return Vec3f(p * scale + offset); };
  Scene s;
  s.materials.push_back(defaultMaterial());
  Material mirror;
  mirror.diffuse = Color(0.05f);
  mirror.specular = Color(0.5f);
  mirror.shininess = 200;
  mirror.reflect = 0.7f;
  s.materials.push_back(mirror);
  Material glass;
  glass.diffuse = Color(0.f);
  glass.specular = Color(0.3f);
  glass.shininess = 200;
  glass.transmit = 0.9f;
  glass.ior = 1.5f;
  s.materials.push_back(glass);
  Mesh ground;
  ground.positions = {place({-4, 0, -4}), place({-4, 0, 4}), place({4, 0, 4}), place({4, 0, -4}),
                      place({-0.5, 0, 1.5}), place({0.5, 0, 1.5}), place({0, 1.25, 1.5})};
  ground.indices = {0, 1, 2, 0, 2, 3, 4, 5, 6};
  ground.objectId = 1;
  ground.positions.reserve(ground.positions.size() + 1);
  s.meshes.push_back(ground);
  Sphere a, b;
  a.center = place({-1, 1, 0});
  a.radius = float(scale);
  a.material = 1;
  a.objectId = 2;
  b.center = place({1.25, 0.625, 0.3125});
  b.radius = float(0.625 * scale);
  b.material = 2;
  b.objectId = 3;
  s.spheres = {a, b};
  Light l1, l2;
  l1.position = place({3, 5, 4});
  l1.intensity = 0.8f;
  l2.position = place({-4, 3, 3});
  l2.intensity = 0.4f;
  s.lights = {l1, l2};
  s.ambient = Color(0.1f);
  s.camera.position = place({0, 1.75, 6});
  s.camera.lookAt = place({0, 0.6875, 0});
  s.camera.width = width;
  s.camera.height = height;
  s.render.maxDepth = 5;
  return s;
}

std::string scaleTestSceneJson(double scale, const Vec3d& offset, int width, int height) {
  std::ostringstream j;
  j.precision(17);
  auto at = [&](Vec3d p) {
    const Vec3d q = p * scale + offset;
    std::ostringstream v;
    v.precision(17);
    v << "[" << q.x << "," << q.y << "," << q.z << "]";
    return v.str();
  };
  j << "{\"camera\":{\"position\":" << at({0, 1.75, 6}) << ",\"look_at\":" << at({0, 0.6875, 0})
    << ",\"width\":" << width << ",\"height\":" << height << "},"
    << "\"render\":{\"max_depth\":5},\"ambient\":[0.1,0.1,0.1],"
    << "\"lights\":[{\"position\":" << at({3, 5, 4}) << ",\"intensity\":0.8},{\"position\":" << at({-4, 3, 3})
    << ",\"intensity\":0.4}],"
    << "\"materials\":{\"mirror\":{\"ambient\":[0,0,0],\"diffuse\":[0.05,0.05,0.05],\"specular\":[0.5,0.5,0.5],"
    << "\"shininess\":200,\"reflect\":0.7},\"glass\":{\"ambient\":[0,0,0],\"diffuse\":[0,0,0],"
    << "\"specular\":[0.3,0.3,0.3],\"shininess\":200,\"transmit\":0.9,\"ior\":1.5}},"
    << "\"objects\":[{\"type\":\"quad\",\"vertices\":[" << at({-4, 0, -4}) << "," << at({-4, 0, 4}) << ","
    << at({4, 0, 4}) << "," << at({4, 0, -4}) << "]},"
    << "{\"type\":\"triangle\",\"vertices\":[" << at({-0.5, 0, 1.5}) << "," << at({0.5, 0, 1.5}) << ","
    << at({0, 1.25, 1.5}) << "]},"
    << "{\"type\":\"sphere\",\"center\":" << at({-1, 1, 0}) << ",\"radius\":" << scale
    << ",\"material\":\"mirror\"},"
    << "{\"type\":\"sphere\",\"center\":" << at({1.25, 0.625, 0.3125}) << ",\"radius\":" << 0.625 * scale
    << ",\"material\":\"glass\"}]}";
  return j.str();
}

std::vector<StabilityCase> runStabilitySuite(const StabilityOptions& opt) {
  const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  std::vector<StabilityCase> cases;
  cases.push_back(watertightCase("icosphere (5120 triangles)", icosphere(4, 1.f, false), opt));
  cases.push_back(watertightCase("cube (12 triangles)", cube(1.f), opt));
  for (const char* model : {"bunny.obj", "teapot.obj", "suzanne.obj"}) {
    const std::string path = opt.modelsDir + "/" + model;
    if (!std::filesystem::exists(path)) continue;
    Warnings w;
    Scene s = loadScene(path, w);
    cases.push_back(watertightCase(model, s.meshes[0], opt));
  }
  cases.push_back(grazingCase(opt));
  cases.push_back(degenerateCase(opt));
  for (StabilityCase& c : scaleCases(opt)) cases.push_back(std::move(c));
  cases.push_back(refractionCase(opt));
  return cases;
}

std::string stabilityMarkdown(const std::vector<StabilityCase>& cases, const std::string& date,
                              const std::string& machine) {
  std::ostringstream s;
  s << "# Numerical stability report\n\n"
    << "Generated by `tools/stability-report` on " << date << ", " << machine << ".\n"
    << "Each hard case is generated in code (src/check/stability.cpp) and run through four intersectors: "
       "`reference-float` and `reference` (Cramer's rule in float and double), `embree` (Lumina's default) and "
       "`embree-robust` (RTC_SCENE_FLAG_ROBUST). The tests (tests/check/stability_test.cpp) hold the bounds on "
       "every run.\n\n"
    << "Columns: **rays** traced; **hits**; **leaks** (rays aimed at a point of a surface that found no "
       "surface); **double hits** (rays through one edge or vertex point that hit two or more triangles "
       "there); **acne** (spawned rays that hit the surface they left; for the terminator row, points drawn "
       "unlit); **NaN**; **dist err** (relative distance error against the exact answer the case is built on: "
       "99.9th percentile / max); **PSNR** (image against the same intersector's untransformed render).\n\n"
    << "| case | intersector | rays | hits | leaks | double hits | acne | NaN | dist err p99.9 / max | PSNR dB | note |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---|---:|---|\n";
  char buf[512];
  for (const StabilityCase& c : cases)
    for (const StabilityRow& r : c.rows) {
      std::string dist = r.distanceRel.count ? "" : "-";
      if (r.distanceRel.count) {
        std::snprintf(buf, sizeof buf, "%.2e / %.2e", r.distanceRel.p999, r.distanceRel.max);
        dist = buf;
      }
      std::string psnr = "-";
      if (r.psnr >= 0) {
        std::snprintf(buf, sizeof buf, "%.1f", r.psnr);
        psnr = r.psnr >= 200 ? "identical" : buf;
      }
      std::snprintf(buf, sizeof buf, "| %s | %s | %zu | %zu | %zu | %zu | %zu | %zu | %s | %s | %s |\n",
                    r.caseName.c_str(), r.intersector.c_str(), r.rays, r.hits, r.leaks, r.doubleHits, r.acne,
                    r.nanHits, dist.c_str(), psnr.c_str(), r.note.c_str());
      s << buf;
    }
  s << "\n## The cases\n\n"
    << "1. **Watertight**: rays from outside aimed exactly at points on edges shared by two triangles (1/4, 1/2, "
       "3/4 along) and at interior vertices, from a direction against every face that meets there (so the ray "
       "enters the surface at that point and no rounding of its origin can carry it past), stopping just beyond. "
       "A miss is a leak. Double hits count rays that found two or more triangles at that point: a watertight "
       "intersector reports both sides of an edge it hits exactly.\n"
    << "2. **Grazing**: rays at 1e-1 down to 1e-7 rad to a tilted triangle, aimed at its centroid; the exact "
       "distance is solved in long double from the same float ray and vertices. Float distance error grows as "
       "1/sin(angle): no float intersector can be accurate at 1e-7 rad, and the rows show how each degrades.\n"
    << "3. **Degenerate**: collinear, duplicate-vertex and point triangles (never hit, never NaN), and slivers "
       "of aspect ratio 1e2 to 1e6 (always hit when aimed inside).\n"
    << "4. **Scale**: a small scene (ground, mirror and glass spheres, a triangle, two point lights) scaled by "
       "1e-4 and 1e5 and moved 1e2, 1e4 and 1e6 along every axis, camera and lights with it, in raw world "
       "coordinates and camera-relative (what Lumina's loaders do). Its coordinates are multiples of 1/16, so "
       "the moved copies are exactly the same scene: camera-relative they render identically; in raw float "
       "coordinates they lose precision with distance. The same scene moved by offsets float cannot hold "
       "(123456.789 and 4e6 + 0.1) is written as JSON in full double precision and read by the scene loader, "
       "which subtracts the camera in double before storing float: it must render within 40 dB of the original "
       "for every intersector. The rows \"read in float first\" are the comparison: the same offsets rounded "
       "to float, then made camera-relative (how coordinates were read before); at 4e6 float's spacing is 0.25 "
       "and the scene is lost, while 123456.789's spacing (1/128) divides the scene's 1/16 grid.\n"
    << "5. **Self-intersection**: reflection, shadow and refraction rays spawned, with Lumina's offset rule "
       "(src/math/spawn.h), from camera-ray hits on the flat and curved surfaces of every scene in case 4; acne "
       "is a spawned ray that finds the primitive it left (outward rays from a flat or convex surface cannot; an "
       "inward ray through a sphere must cross its chord). The terminator row counts points on a smooth-shaded "
       "80-face sphere that the shading normal would light but whose face points away from the light: Lumina "
       "casts no shadow ray below the geometric surface, so they are drawn unlit, the faceted terminator.\n"
    << "6. **Refraction**: rays starting inside a sphere (exact far root in long double), the critical angle "
       "+-5e-5 rad, and a render of nested and touching glass spheres.\n\n"
    << "Bounds held by the tests: no NaN anywhere; zero leaks for Lumina's default (embree-robust) on the "
       "icosphere, cube and the three real meshes; zero acne at every scale for every intersector; camera-relative "
       "images at least 100 dB from the untransformed one (moved copies identical); Embree against the double "
       "reference with no unexplained disagreement on any case, and at least 99.99% agreement with p99.9 "
       "relative distance error under 1e-5 on the cases whose rays have one right answer (not those aimed "
       "exactly at edges, nor grazing ones).\n";
  s << "\n## Embree (default) against the double reference, per case\n\n"
    << "| case | rays | hit agreement | prim agreement | rel. distance p99.9 | edge | grazing | endpoint | "
       "coincident | unexplained |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const StabilityCase& c : cases) {
    if (!c.hasCrossCheck) continue;
    const CrossCheckReport& r = c.crossCheck;
    std::snprintf(buf, sizeof buf, "| %s | %zu | %.6f%% | %.6f%% | %.2e | %zu | %zu | %zu | %zu | %zu |\n",
                  c.name.c_str(), r.rays, 100 * r.hitAgreement(), 100 * r.primAgreement(), r.distanceRel.p999,
                  r.causes[size_t(Cause::Edge)], r.causes[size_t(Cause::Grazing)], r.causes[size_t(Cause::Endpoint)],
                  r.causes[size_t(Cause::Coincident)], r.unexplained());
    s << buf;
  }
  return s.str();
}

}  // namespace lumina
