#include "accel/reference_accel.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "accel/cramer.h"
#include "accel/sphere_math.h"

namespace lumina {

namespace {

Bounds3<double> triangleBounds(const Mesh& m, uint32_t tri) {
  Bounds3<double> b;
  for (int k = 0; k < 3; ++k) b.extend(Vec3d(m.positions[m.indices[3 * size_t(tri) + k]]));
  return b;
}

// Conservative slab test in double: the far distance is grown by 2 gamma(3) (pbrt-v4,
// sec. 6.8.2), which covers the rounding of the subtraction and the multiplication,
// so a box the ray truly touches is never culled.
bool slabsOverlap(const Bounds3<double>& b, const Vec3d& org, const Vec3d& invDir, double tnear, double tfar) {
  constexpr double eps = std::numeric_limits<double>::epsilon() * 0.5;
  constexpr double grow = 1.0 + 2.0 * (3.0 * eps / (1.0 - 3.0 * eps));
  double t0 = tnear, t1 = tfar;
  for (int a = 0; a < 3; ++a) {
    double tn = (b.lo[a] - org[a]) * invDir[a];
    double tf = (b.hi[a] - org[a]) * invDir[a];
    if (tn > tf) std::swap(tn, tf);
    tf *= grow;
    // NaN (0 * inf, a ray in a slab's plane) leaves the interval unchanged.
    t0 = tn > t0 ? tn : t0;
    t1 = tf < t1 ? tf : t1;
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

template <typename T>
struct ReferenceAccel<T>::PreparedRay {
  Vec3<T> org, dir;
  Vec3d orgD, dirD, invDirD;
  T tnear;
};

template <typename T>
ReferenceAccel<T>::ReferenceAccel(const Scene& scene, const ReferenceOptions& options)
    : scene_(scene), options_(options), sphereGeom_(uint32_t(scene.meshes.size())) {
  if (options.cutout)
    for (const Mesh& m : scene.meshes) meshCuts_.push_back(scene.meshCuts(m));
  std::vector<Bounds3<double>> bounds;
  std::vector<Vec3d> centroids;
  for (uint32_t g = 0; g < scene.meshes.size(); ++g)
    for (uint32_t t = 0; t < scene.meshes[g].triangleCount(); ++t) {
      prims_.push_back({g, t});
      bounds.push_back(triangleBounds(scene.meshes[g], t));
    }
  for (uint32_t s = 0; s < scene.spheres.size(); ++s) {
    prims_.push_back({sphereGeom_, s});
    const Sphere& sp = scene.spheres[s];
    Bounds3<double> b;
    b.extend(Vec3d(sp.center) - Vec3d(sp.radius));
    b.extend(Vec3d(sp.center) + Vec3d(sp.radius));
    bounds.push_back(b);
  }
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    prims_.push_back({scene.instanceGeom(i), 0});
    Bounds3<double> local, world;
    for (const Vec3f& v : scene.prototypes[inst.prototype].positions) local.extend(Vec3d(v));
    for (int c = 0; c < 8; ++c)
      world.extend(inst.toWorld.point(
          {c & 1 ? local.hi.x : local.lo.x, c & 2 ? local.hi.y : local.lo.y, c & 4 ? local.hi.z : local.lo.z}));
    bounds.push_back(world);
    toObject_.push_back(inst.toWorld.inverse());
  }
  prototypeScenes_.reserve(scene.prototypes.size());
  for (const Mesh& proto : scene.prototypes) {
    Scene one;
    one.materials = scene.materials;  // the cut-out test reads the prototype's materials
    one.meshes = {proto};
    prototypeScenes_.push_back(std::move(one));
  }
  for (const Scene& one : prototypeScenes_) prototypes_.push_back(std::make_unique<ReferenceAccel<T>>(one, options_));
  for (const auto& b : bounds) centroids.push_back(b.center());
  if (!options_.bruteForce && !prims_.empty()) {
    nodes_.reserve(2 * prims_.size() / std::max<size_t>(1, options_.maxLeafSize) + 1);
    build(bounds, centroids, 0, uint32_t(prims_.size()));
  }
}

// Median split on the longest axis of the centroids' bounds: easy to read and check,
// and good enough to render 100k triangles in minutes.
template <typename T>
uint32_t ReferenceAccel<T>::build(std::vector<Bounds3<double>>& primBounds, std::vector<Vec3d>& centroids,
                                  uint32_t begin, uint32_t end) {
  const uint32_t index = uint32_t(nodes_.size());
  nodes_.push_back({});
  Bounds3<double> bounds, centroidBounds;
  for (uint32_t i = begin; i < end; ++i) {
    bounds.extend(primBounds[i]);
    centroidBounds.extend(centroids[i]);
  }
  const Vec3d extent = centroidBounds.diagonal();
  const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : (extent.y >= extent.z ? 1 : 2);
  if (end - begin <= options_.maxLeafSize || extent[axis] <= 0.0) {
    nodes_[index] = {bounds, begin, end - begin, 0};
    return index;
  }
  const uint32_t mid = begin + (end - begin) / 2;
  // Sort the three parallel arrays together through an index permutation.
  std::vector<uint32_t> order(end - begin);
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = begin + i;
  std::nth_element(order.begin(), order.begin() + (mid - begin), order.end(),
                   [&](uint32_t x, uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
  std::vector<Prim> p;
  std::vector<Bounds3<double>> b;
  std::vector<Vec3d> c;
  for (uint32_t i : order) {
    p.push_back(prims_[i]);
    b.push_back(primBounds[i]);
    c.push_back(centroids[i]);
  }
  std::copy(p.begin(), p.end(), prims_.begin() + begin);
  std::copy(b.begin(), b.end(), primBounds.begin() + begin);
  std::copy(c.begin(), c.end(), centroids.begin() + begin);
  build(primBounds, centroids, begin, mid);
  const uint32_t second = build(primBounds, centroids, mid, end);
  nodes_[index] = {bounds, second, 0, uint8_t(axis)};
  return index;
}

template <typename T>
bool ReferenceAccel<T>::testPrim(const Prim& p, const PreparedRay& r, T& tfar, Hit* hit) const {
  if (p.geomId > sphereGeom_) {
    // An instance: the same ray parameter t in object space, since the direction is
    // transformed (in double) without normalizing.
    const size_t i = p.geomId - sphereGeom_ - 1;
    const Transform& inv = toObject_[i];
    const PreparedRay local = prepare(inv.point(r.orgD), inv.vector(r.dirD), double(r.tnear));
    Hit h;
    if (!prototypes_[scene_.instances[i].prototype]->template traversePrepared<Query::Closest>(local, tfar, &h,
                                                                                               nullptr))
      return false;
    tfar = T(h.t);
    if (hit) {
      *hit = h;
      hit->geomId = p.geomId;
      hit->ng = Vec3f(scene_.instances[i].toWorld.normal(Vec3d(h.ng)));
    }
    return true;
  }
  if (p.geomId == sphereGeom_) {
    const Sphere& s = scene_.spheres[p.primId];
    const Vec3<T> c(s.center);
    const T t = sphereHitT(c, T(s.radius), r.org, r.dir, r.tnear, tfar);
    if (std::isnan(t)) return false;
    tfar = t;
    if (hit) {
      const Vec3<T> ng = r.org + r.dir * t - c;
      *hit = {float(t), Vec3f(ng), 0.f, 0.f, p.geomId, p.primId};
    }
    return true;
  }
  const Mesh& m = scene_.meshes[p.geomId];
  const uint32_t* idx = &m.indices[3 * size_t(p.primId)];
  const Vec3<T> a(m.positions[idx[0]]), b(m.positions[idx[1]]), c(m.positions[idx[2]]);
  TriangleHit<T> th;
  if (!intersectTriangleCramer(r.org, r.dir, a, b, c, r.tnear, tfar, th)) return false;
  if (!meshCuts_.empty() && meshCuts_[p.geomId] &&
      options_.cutout.hole(options_.cutout.context, m, p.primId, float(th.beta), float(th.gamma)))
    return false;  // a hole: the ray goes on as if the triangle were not there
  tfar = th.t;
  if (hit) *hit = {float(th.t), Vec3f(cross(b - a, c - a)), float(th.beta), float(th.gamma), p.geomId, p.primId};
  return true;
}

template <typename T>
typename ReferenceAccel<T>::PreparedRay ReferenceAccel<T>::prepare(const Vec3d& org, const Vec3d& dir, double tnear) {
  PreparedRay r;
  r.org = Vec3<T>(org);
  r.dir = Vec3<T>(dir);
  r.orgD = org;
  r.dirD = dir;
  r.invDirD = Vec3d(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
  r.tnear = T(tnear);
  return r;
}

template <typename T>
template <typename ReferenceAccel<T>::Query Q>
bool ReferenceAccel<T>::traverse(const Ray& ray, Hit* hit, std::vector<Hit>* all) const {
  return traversePrepared<Q>(prepare(Vec3d(ray.org), Vec3d(ray.dir), double(ray.tnear)), T(ray.tfar), hit, all);
}

template <typename T>
template <typename ReferenceAccel<T>::Query Q>
bool ReferenceAccel<T>::traversePrepared(const PreparedRay& r, T tfar, Hit* hit, std::vector<Hit>* all) const {
  const T tfarStart = tfar;
  bool found = false;
  // Returns true when the search is over.
  auto visit = [&](const Prim& p) {
    if (Q == Query::All) {
      T limit = tfarStart;  // every hit counts, so the interval never narrows
      Hit h;
      if (testPrim(p, r, limit, &h)) {
        all->push_back(h);
        found = true;
      }
      return false;
    }
    if (!testPrim(p, r, tfar, hit)) return false;
    found = true;
    return Q == Query::Any;
  };
  if (options_.bruteForce) {
    for (const Prim& p : prims_)
      if (visit(p)) return true;
    return found;
  }
  if (nodes_.empty()) return false;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!slabsOverlap(node.bounds, r.orgD, r.invDirD, double(r.tnear), double(tfar))) continue;
    if (node.count > 0) {
      for (uint32_t i = node.first; i < node.first + node.count; ++i)
        if (visit(prims_[i])) return true;
      continue;
    }
    const uint32_t firstChild = uint32_t(&node - nodes_.data()) + 1;
    // Push the farther child first so the nearer one is visited next.
    if (r.dirD[node.axis] < 0) {
      stack[top++] = firstChild;
      stack[top++] = node.first;
    } else {
      stack[top++] = node.first;
      stack[top++] = firstChild;
    }
  }
  return found;
}

template <typename T>
bool ReferenceAccel<T>::intersect(const Ray& ray, Hit& hit) const {
  return traverse<Query::Closest>(ray, &hit);
}

template <typename T>
bool ReferenceAccel<T>::occluded(const Ray& ray) const {
  return traverse<Query::Any>(ray, nullptr);
}

template <typename T>
void ReferenceAccel<T>::intersect(const Ray* rays, Hit* hits, size_t n) const {
  for (size_t i = 0; i < n; ++i)
    if (!intersect(rays[i], hits[i])) hits[i] = Hit{};
}

template <typename T>
void ReferenceAccel<T>::occluded(const Ray* rays, bool* blocked, size_t n) const {
  for (size_t i = 0; i < n; ++i) blocked[i] = occluded(rays[i]);
}

template <typename T>
void ReferenceAccel<T>::allHits(const Ray& ray, std::vector<Hit>& hits) const {
  hits.clear();
  traverse<Query::All>(ray, nullptr, &hits);
}

template class ReferenceAccel<float>;
template class ReferenceAccel<double>;

}  // namespace lumina
