#pragma once
// A secondary wave's rays in structure-of-arrays form, with what each carries to its
// pixel, and the AVX-512 kernels that work a packet's children out 16 lanes at a time and
// append them to the next wave by compress stores (frame_lanes_avx512.cpp): what the
// tile loop's traceWaves did item by item, through an Item and a Ray per branch, at about
// 40 cycles an item (docs/benchmarks.md, round 16).
#include <cstdint>

#include "accel/ray_packet.h"
#include "output/film.h"
#include "render/frame_lanes.h"
#include "render/integrator.h"

namespace lumina {

// One list of a wave (its reflection rays or its refraction rays): each ray in the form of
// a packet's first fields (RayPacket's org, tnear, dir, tfar), so that a packet copies 16
// lanes of a field with one vector move, then what the ray is worth to its pixel. Room for
// a 16-lane store at any place below kCapacity: the compress stores write whole vectors.
struct alignas(64) WaveList {
  static constexpr int kCapacity = 4 * kPacketLanes, kRoom = kCapacity + kPacketLanes;
  float orgX[kRoom], orgY[kRoom], orgZ[kRoom], tnear[kRoom];
  float dirX[kRoom], dirY[kRoom], dirZ[kRoom], tfar[kRoom];
  float scaleR[kRoom], scaleG[kRoom], scaleB[kRoom];  // the product of the coefficients from the camera down
  float weight[kRoom];                                // the cutoff weight the ray carries (kMinBranchWeight)
  int32_t lane[kRoom];                                // its pixel's lane
  uint32_t seed[kRoom];                               // the parent hit's emitter-sample seed (LocalFrame::seed)
  Pass pass[kRoom];                                   // the light pass its light adds to (light passes only)

  // Every place a finite ray worth nothing (a packet copies all 16 lanes, its unused
  // ones included, and the lane kernels read them, masked).
  WaveList() {
    for (int j = 0; j < kRoom; ++j) {
      setRay(j, Ray{{0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, 0.f, 0.f});
      scaleR[j] = scaleG[j] = scaleB[j] = weight[j] = 0.f;
      lane[j] = 0;
      seed[j] = 0;
      pass[j] = Pass::Count;
    }
  }
  void setRay(int j, const Ray& r) {
    orgX[j] = r.org.x, orgY[j] = r.org.y, orgZ[j] = r.org.z, tnear[j] = r.tnear;
    dirX[j] = r.dir.x, dirY[j] = r.dir.y, dirZ[j] = r.dir.z, tfar[j] = r.tfar;
  }
  Color scale(int j) const { return {scaleR[j], scaleG[j], scaleB[j]}; }
  // Calls f(to, from) with each ray field of `to` and `from` (a WaveList or a RayPacket,
  // whose first fields have the same names).
  template <class To, class From, class F>
  [[gnu::always_inline]] static void eachRayField(To& to, const From& from, F&& f) {
    f(to.orgX, from.orgX), f(to.orgY, from.orgY), f(to.orgZ, from.orgZ), f(to.tnear, from.tnear);
    f(to.dirX, from.dirX), f(to.dirY, from.dirY), f(to.dirZ, from.dirZ), f(to.tfar, from.tfar);
  }
};

// Lane k holds k: a packet's lanes as their pixels' lanes (camera packets).
alignas(64) inline constexpr int32_t kLaneOrder[kPacketLanes] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

// A packet's children, worked out in lanes (branchChildren16): for each lane, its
// reflected and its transmitted ray's worth to the pixel (the parent's scale times the
// branch's coefficient) and cutoff weight, where WhittedIntegrator::branches would spawn
// them. Their directions and origins are the packet's BranchLanes.
struct alignas(64) ChildLanes {
  static constexpr int N = kPacketLanes;
  float reflectR[N], reflectG[N], reflectB[N], reflectWeight[N];
  float refractR[N], refractG[N], refractB[N], refractWeight[N];
  uint32_t reflect = 0, refract = 0;  // the lanes with such a child, bit k for lane k
};

// WhittedIntegrator::branches()'s cut-off weights and coefficients for the lanes of
// `branching` (hits whose material may branch, at a depth below the scene's maximum),
// reached with cutoff weights weight[k] and worth (scaleR, scaleG, scaleB)[k] to their
// pixels (null: 1, the camera's rays), the same bits, 16 lanes at a time, a material at
// a time. `reflection`, `refraction`: the scene's features. Only where cpuHasAvx512f().
void branchChildren16(const Scene& scene, const FrameLanes& f, uint32_t branching, bool reflection, bool refraction,
                      const float* weight, const float* scaleR, const float* scaleG, const float* scaleB,
                      ChildLanes& out);

// The children of lanes `reflect` and `refract` (subsets of c's) appended to the ends of
// `reflections` (at place `reflected`, which moves on) and `refractions` (at `refracted`), in lane
// order, each with its ray (from `dirs`), its worth, its weight and its pixel's lane
// (lane[k]). No seed, no pass: packets in lanes carry neither. Only where cpuHasAvx512f().
void appendChildren16(const BranchLanes& dirs, const ChildLanes& c, uint32_t reflect, uint32_t refract,
                      const int32_t* lane, WaveList& reflections, int& reflected, WaveList& refractions,
                      int& refracted);

}  // namespace lumina
