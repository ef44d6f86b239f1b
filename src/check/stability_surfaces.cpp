// Stability cases 1 to 3: watertightness on shared edges and vertices, grazing rays, degenerate triangles.
#include <array>
#include <cstring>
#include <map>

#include "check/stability_harness.h"
#include "math/transform.h"
#include "render/sampler.h"

namespace lumina::stability_detail {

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
      targets.push_back({unique[e.first] + (unique[e.second] - unique[e.first]) * f,
                         normalize(n),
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
  c.kind = StabilityCaseKind::Watertight;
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
  forEachIntersector(scene, true, [&](StabilityIntersector name, const auto& accel, const auto& all) {
    c.rows.push_back(tallyRows(c.name, name, StabilityProbe::Watertight, rays.size(),
                               [&](size_t i, Tally& t, std::vector<Hit>& hits) {
                                 Hit h;
                                 if (!traceAimed(accel, rays[i], t, h)) return;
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
  c.kind = StabilityCaseKind::Grazing;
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
    forEachIntersector(scene, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
      StabilityRow row = aimedRays(c.name + " " + g.label, name, StabilityProbe::Grazing, accel, rays, truth);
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
  c.kind = StabilityCaseKind::Degenerate;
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
  forEachIntersector(zeroScene, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
    StabilityRow row =
        tallyRows("degenerate: zero-area", name, StabilityProbe::ZeroArea, rays.size(), [&](size_t i, Tally& t, auto&) {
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
    slivers.positions.insert(slivers.positions.end(), {{0, 0, z}, {1, 0, z}, {0.5f, float(1.0 / aspects[k]), z}});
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
  forEachIntersector(sliverScene, false, [&](StabilityIntersector name, const auto& accel, const auto&) {
    StabilityRow row = aimedRays("degenerate: slivers 1e2..1e6", name, StabilityProbe::Slivers, accel, sr, truth);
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

}  // namespace lumina::stability_detail
