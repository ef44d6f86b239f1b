#pragma once
// The reference intersector: hand-written and independent of Embree, so that Embree's
// answers can be checked against it. Triangles by Cramer's rule, spheres analytically,
// in float or double (T), over a plain BVH with double-precision bounds (or none at all
// in brute-force mode, to check the BVH itself).
#include <cstdint>
#include <memory>
#include <vector>

#include "accel/intersector.h"
#include "scene/scene.h"

namespace lumina {

struct ReferenceOptions {
  bool bruteForce = false;  // test every primitive for every ray
  size_t maxLeafSize = 4;
  CutoutTest cutout;  // honoured as Embree honours it (see intersector.h)
};

template <typename T>
class ReferenceAccel {
 public:
  explicit ReferenceAccel(const Scene& scene, const ReferenceOptions& options = {});

  bool intersect(const Ray& ray, Hit& hit) const;
  bool occluded(const Ray& ray) const;
  void intersect(const Ray* rays, Hit* hits, size_t n) const;
  void occluded(const Ray* rays, bool* blocked, size_t n) const;

  // Every hit along the ray in [tnear, tfar], unsorted (for watertightness checks).
  void allHits(const Ray& ray, std::vector<Hit>& hits) const;

  size_t nodeCount() const { return nodes_.size(); }

 private:
  struct Prim {
    uint32_t geomId, primId;
  };
  struct Node {
    Bounds3<double> bounds;
    uint32_t first;  // leaf: first prim index; inner: index of the second child
    uint32_t count;  // leaf: prim count; inner: 0 (the first child follows this node)
    uint8_t axis;    // inner: split axis, to visit the nearer child first
  };
  struct PreparedRay;

  uint32_t build(std::vector<Bounds3<double>>& primBounds, std::vector<Vec3d>& centroids, uint32_t begin, uint32_t end);
  // Tests one primitive; on a hit with t < *tfar, narrows *tfar and fills hit.
  bool testPrim(const Prim& p, const PreparedRay& r, T& tfar, Hit* hit) const;
  enum class Query { Closest, Any, All };
  template <Query Q>
  bool traverse(const Ray& ray, Hit* hit, std::vector<Hit>* all = nullptr) const;
  template <Query Q>
  bool traversePrepared(const PreparedRay& r, T tfar, Hit* hit, std::vector<Hit>* all) const;
  static PreparedRay prepare(const Vec3d& org, const Vec3d& dir, double tnear);

  const Scene& scene_;
  ReferenceOptions options_;
  uint32_t sphereGeom_;
  // Instances: a reference BVH per prototype (over a one-mesh copy of it), and each
  // instance's world-to-object transform; rays are carried into object space.
  std::vector<Scene> prototypeScenes_;
  std::vector<std::unique_ptr<ReferenceAccel<T>>> prototypes_;
  std::vector<Transform> toObject_;
  std::vector<uint8_t> meshCuts_;  // per mesh: hits go through options_.cutout
  std::vector<Prim> prims_;
  std::vector<Node> nodes_;
};

extern template class ReferenceAccel<float>;
extern template class ReferenceAccel<double>;

}  // namespace lumina
