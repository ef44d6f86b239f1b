#pragma once
// The ray-by-ray comparison behind `lumina check`, as a template over both intersectors
// so that tests can also hold it against a deliberately wrong one.
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "check/cross_check.h"

namespace lumina {

namespace check_detail {

struct Geometry {
  const Scene& scene;
  uint32_t sphereGeom;

  double magnitude(const Ray& r, const Hit& h) const {
    const Vec3d p = Vec3d(r.org) + Vec3d(r.dir) * double(h.t);
    return std::max(
        {maxComponent(vabs(Vec3d(r.org))), maxComponent(vabs(p)), double(h.t) * length(Vec3d(r.dir)), 1e-30});
  }

  // World distance from the hit to the nearest edge of its triangle, and that distance
  // in units of the triangle's longest edge.
  std::pair<double, double> edgeDistance(const Ray& r, const Hit& h) const {
    Vec3f v[3];
    scene.triangle(h.geomId, h.primId, v);
    const Vec3d a(v[0]), b(v[1]), c(v[2]);
    const Vec3d p = Vec3d(r.org) + Vec3d(r.dir) * double(h.t);
    auto segmentDistance = [](const Vec3d& p, const Vec3d& s0, const Vec3d& s1) {
      const Vec3d e = s1 - s0;
      const double len2 = dot(e, e);
      const double u = len2 > 0 ? std::clamp(dot(p - s0, e) / len2, 0.0, 1.0) : 0.0;
      return length(p - (s0 + e * u));
    };
    const double d = std::min({segmentDistance(p, a, b), segmentDistance(p, b, c), segmentDistance(p, c, a)});
    const double size = std::max({length(b - a), length(c - b), length(a - c), 1e-300});
    return {d, d / size};
  }

  double sineToSurface(const Ray& r, const Hit& h) const {
    Vec3d n;
    if (h.geomId == sphereGeom) {
      const Sphere& s = scene.spheres[h.primId];
      n = Vec3d(r.org) + Vec3d(r.dir) * double(h.t) - Vec3d(s.center);
    } else {
      Vec3f v[3];
      scene.triangle(h.geomId, h.primId, v);
      n = cross(Vec3d(v[1]) - Vec3d(v[0]), Vec3d(v[2]) - Vec3d(v[0]));
    }
    const Vec3d d(r.dir);
    return std::abs(dot(n, d)) / std::max(length(n) * length(d), 1e-300);
  }
};

struct Classification {
  Cause cause;
  double edgeUnits;  // for Edge: distance to the edge in triangle-size units
};

inline Classification classify(const Geometry& g, const Ray& r, const Hit* ha, const Hit* hb,
                               const CheckTolerances& tol) {
  for (const Hit* h : {hb, ha}) {  // the reference's hit first when there is one
    if (!h) continue;
    const double mag = g.magnitude(r, *h);
    const double sine = g.sineToSurface(r, *h);
    if (sine <= tol.grazingSine) return {Cause::Grazing, 0};
    if (h->geomId != g.sphereGeom) {
      // An error e across the plane moves the hit e / sin(angle) within it, so oblique
      // rays earn a proportionally wider band around the edges.
      const auto [d, units] = g.edgeDistance(r, *h);
      if (d <= tol.edge * mag / sine) return {Cause::Edge, units};
    }
    const double dirLen = length(Vec3d(r.dir));
    const double slack = tol.endpoint * mag / dirLen;
    if (std::abs(double(h->t) - double(r.tnear)) <= slack ||
        (std::isfinite(r.tfar) && std::abs(double(h->t) - double(r.tfar)) <= slack))
      return {Cause::Endpoint, 0};
  }
  if (ha && hb && std::abs(double(ha->t) - double(hb->t)) <= tol.edge * g.magnitude(r, *hb))
    return {Cause::Coincident, 0};
  return {Cause::Unexplained, 0};
}

inline std::string describeRay(const Ray& r, const Hit* ha, const Hit* hb) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "org (%.9g %.9g %.9g) dir (%.9g %.9g %.9g) [%g, %g]: embree %s t=%.9g prim %u/%u, "
                "reference %s t=%.9g prim %u/%u",
                r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tnear, r.tfar, ha ? "hit" : "miss",
                ha ? ha->t : 0.f, ha ? ha->geomId : 0, ha ? ha->primId : 0, hb ? "hit" : "miss", hb ? hb->t : 0.f,
                hb ? hb->geomId : 0, hb ? hb->primId : 0);
  return buf;
}

struct Partial {
  CrossCheckReport report;
  std::vector<double> abs, rel, angle;
};

inline void summarize(std::vector<double>& v, ErrorStats& s) {
  s.count = v.size();
  if (v.empty()) return;
  double sum = 0;
  for (double x : v) {
    sum += x;
    s.max = std::max(s.max, x);
  }
  s.mean = sum / double(v.size());
  const size_t k = size_t(0.999 * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  s.p999 = v[k];
}

}  // namespace check_detail

template <class AccelA, class AccelB>
CrossCheckReport compareRays(const Scene& scene, const AccelA& a, const AccelB& b, const std::vector<Ray>& rays,
                             const CheckTolerances& tol) {
  using namespace check_detail;
  const Geometry g{scene, uint32_t(scene.meshes.size())};
  tbb::combinable<Partial> partials;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 4096), [&](const tbb::blocked_range<size_t>& range) {
    Partial& p = partials.local();
    CrossCheckReport& rep = p.report;
    for (size_t i = range.begin(); i != range.end(); ++i) {
      const Ray& r = rays[i];
      Hit ha, hb;
      const bool hitA = a.intersect(r, ha), hitB = b.intersect(r, hb);
      const bool samePrim = hitA && hitB && ha.geomId == hb.geomId && ha.primId == hb.primId;
      const bool hitAgree = hitA == hitB, primAgree = (!hitA && !hitB) || samePrim;
      KindCounts& k = rep.byKind[size_t(r.kind)];
      ++rep.rays;
      ++k.rays;
      rep.hitAgree += hitAgree;
      k.hitAgree += hitAgree;
      rep.primAgree += primAgree;
      k.primAgree += primAgree;
      bool occlusionAgree = true;
      if (r.kind == RayKind::Shadow) {
        occlusionAgree = a.occluded(r) == b.occluded(r);
        ++rep.occlusionRays;
        rep.occlusionAgree += occlusionAgree;
      }
      if (samePrim) {
        const double err = std::abs(double(ha.t) - double(hb.t));
        p.abs.push_back(err);
        p.rel.push_back(err / std::max(double(hb.t), 1e-300));
        const Vec3d na(ha.ng), nb(hb.ng);
        const double c = std::abs(dot(na, nb)) / std::max(length(na) * length(nb), 1e-300);
        p.angle.push_back(std::acos(std::min(1.0, c)));
      }
      if (!primAgree || !occlusionAgree) {
        const Classification cl = classify(g, r, hitA ? &ha : nullptr, hitB ? &hb : nullptr, tol);
        ++rep.causes[size_t(cl.cause)];
        if (cl.cause == Cause::Edge)
          rep.maxEdgeDistanceExplained = std::max(rep.maxEdgeDistanceExplained, cl.edgeUnits);
        if (cl.cause == Cause::Unexplained && rep.unexplainedExamples.size() < 5)
          rep.unexplainedExamples.push_back(describeRay(r, hitA ? &ha : nullptr, hitB ? &hb : nullptr));
      }
    }
  });
  CrossCheckReport total;
  std::vector<double> abs, rel, angle;
  partials.combine_each([&](Partial& p) {
    const CrossCheckReport& r = p.report;
    total.rays += r.rays;
    total.hitAgree += r.hitAgree;
    total.primAgree += r.primAgree;
    total.occlusionRays += r.occlusionRays;
    total.occlusionAgree += r.occlusionAgree;
    for (size_t i = 0; i < total.byKind.size(); ++i) {
      total.byKind[i].rays += r.byKind[i].rays;
      total.byKind[i].hitAgree += r.byKind[i].hitAgree;
      total.byKind[i].primAgree += r.byKind[i].primAgree;
    }
    for (size_t i = 0; i < total.causes.size(); ++i) total.causes[i] += r.causes[i];
    total.maxEdgeDistanceExplained = std::max(total.maxEdgeDistanceExplained, r.maxEdgeDistanceExplained);
    for (const std::string& e : r.unexplainedExamples)
      if (total.unexplainedExamples.size() < 5) total.unexplainedExamples.push_back(e);
    abs.insert(abs.end(), p.abs.begin(), p.abs.end());
    rel.insert(rel.end(), p.rel.begin(), p.rel.end());
    angle.insert(angle.end(), p.angle.begin(), p.angle.end());
  });
  summarize(abs, total.distanceAbs);
  summarize(rel, total.distanceRel);
  summarize(angle, total.normalAngle);
  return total;
}

}  // namespace lumina
