#include "render/face_normals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace lumina {

FaceNormals::FaceNormals(const Scene& scene, size_t cameraSamples) {
  size_t triangles = 0;
  for (const Mesh& m : scene.meshes) triangles += m.triangleCount();
  if (triangles == 0 || triangles > kMaxTriangles || triangles > cameraSamples) return;
  perMesh_.resize(scene.meshes.size());
  for (size_t g = 0; g < scene.meshes.size(); ++g) {
    std::vector<Vec3f>& normals = perMesh_[g];
    normals.assign(scene.meshes[g].triangleCount(), Vec3f(0.f));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, normals.size(), 4096), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t t = r.begin(); t != r.end(); ++t) {
        Vec3f v[3];
        scene.triangle(uint32_t(g), uint32_t(t), v);
        if (!unitTriangleNormal(v, normals[t])) normals[t] = Vec3f(0.f);
      }
    });
  }
}

}  // namespace lumina
