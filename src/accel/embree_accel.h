#pragma once
// Scene -> Embree 3 BVH. Triangle meshes share the scene's vertex and index buffers;
// spheres are one user geometry (analytic, double-precision hit, reports hits from inside
// as refraction needs).
#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <vector>

#include "accel/intersector.h"
#include "accel/ray_packet.h"
#include "scene/scene.h"

namespace lumina {

// A mesh's cut-out filter's user data.
struct EmbreeCutout {
  CutoutTest test;
  const Mesh* mesh;
};

class EmbreeAccel {
 public:
  EmbreeAccel(const Scene& scene, const AccelOptions& options = {});
  ~EmbreeAccel();
  EmbreeAccel(const EmbreeAccel&) = delete;
  EmbreeAccel& operator=(const EmbreeAccel&) = delete;

  bool intersect(const Ray& ray, Hit& hit) const;
  bool occluded(const Ray& ray) const;
  void intersect(const Ray* rays, Hit* hits, size_t n) const;
  void occluded(const Ray* rays, bool* blocked, size_t n) const;
  // Packets where they lie (accel/ray_packet.h), as rtcIntersect16 / rtcOccluded16.
  void intersectPacket(RayPacket& p, const int* valid) const;
  void occludedPacket(RayPacket& p, const int* valid) const;

  // Every triangle the ray crosses in [tnear, tfar], each once, unsorted (a sphere
  // reports its nearest root and stops the search beyond it). Needs
  // AccelOptions::allHits (used by the watertightness checks, not by rendering).
  void allHits(const Ray& ray, std::vector<Hit>& hits) const;

  uint32_t sphereGeomId() const { return sphereGeomId_; }
  // Whether packets go to Embree as 8-wide halves (AccelOptions::packetHalves).
  bool packetHalves() const { return halves_; }

 private:
  void attachMesh(RTCScene target, const Mesh& mesh, unsigned id, RTCBuildQuality quality);
  void toWorldNormal(Hit& h) const;

  const Scene& scene_;
  RTCDevice device_ = nullptr;
  RTCScene rtcScene_ = nullptr;
  uint32_t sphereGeomId_;
  std::vector<std::vector<Vec3f>> paddedVertices_;
  std::vector<RTCScene> prototypeScenes_;  // only for meshes lacking SIMD padding
  // What the cut-out filter of each mesh that has one reads (stable addresses).
  std::vector<std::unique_ptr<struct EmbreeCutout>> cutouts_;
  CutoutTest cutout_;
  std::string deviceError_;
  bool allHitsEnabled_ = false;
  bool packets_ = true;
  bool halves_ = false;  // AccelOptions::packetHalves, where Embree's packets are 8 wide
};

}  // namespace lumina
