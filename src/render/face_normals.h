#pragma once
// The unit geometric normals of a scene's triangles, once per render instead of once per
// hit. resolveSurfaceInto computes a triangle's normal in double (so that a sliver whose
// float cross product rounds to zero still has one); its square root and division were a
// third of resolving a hit on the showcase. The cache computes the same arithmetic
// (unitTriangleNormal), so the normals and the image are the same bits.
#include <cstdint>
#include <vector>

#include "math/vec.h"
#include "scene/scene.h"

namespace lumina {

// The unit normal of triangle v (by its winding), in double, rounded to float; false when
// it has none (collinear vertices, or a cross product that overflows).
inline bool unitTriangleNormal(const Vec3f v[3], Vec3f& out) {
  const Vec3d ngD = cross(Vec3d(v[1]) - Vec3d(v[0]), Vec3d(v[2]) - Vec3d(v[0]));
  const double ngLen = length(ngD);
  if (!(ngLen > 0) || !std::isfinite(ngLen)) return false;
  out = Vec3f(ngD * (1.0 / ngLen));
  return true;
}

class FaceNormals {
 public:
  // Scenes' own meshes (not instances: their placed triangles differ per instance) when
  // the cache pays: at most kMaxTriangles, and no more triangles than camera samples (a
  // frame that hits few of its triangles would compute mostly unused normals).
  static constexpr size_t kMaxTriangles = 2000000;
  FaceNormals() = default;
  FaceNormals(const Scene& scene, size_t cameraSamples);

  // The cached normal of mesh triangle (geomId, primId), or null when it is not cached:
  // not a mesh of the scene's own, no cache, or a triangle without a normal of its own.
  const Vec3f* of(uint32_t geomId, uint32_t primId) const {
    const Vec3f* mesh = ofMesh(geomId);
    return mesh ? cached(mesh[primId]) : nullptr;
  }
  // Mesh geomId's entries, one per triangle (null when it has none), for callers that
  // look up many triangles of one mesh; an entry's normal is cached(entry).
  const Vec3f* ofMesh(uint32_t geomId) const {
    return geomId < perMesh_.size() && !perMesh_[geomId].empty() ? perMesh_[geomId].data() : nullptr;
  }
  static const Vec3f* cached(const Vec3f& entry) {
    return entry.x == 0.f && entry.y == 0.f && entry.z == 0.f ? nullptr : &entry;
  }

 private:
  std::vector<std::vector<Vec3f>> perMesh_;  // empty: no cache; a zero entry: no normal
};

}  // namespace lumina
