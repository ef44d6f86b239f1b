#pragma once
// Sixteen rays and their hits in structure-of-arrays form. The first part is laid out
// exactly as Embree's RTCRayHit16 (embree_accel.cpp asserts it), so a packet goes to
// rtcIntersect16 / rtcOccluded16 where it lies: the camera and the shadow tests write
// their rays into it and shading reads the hits from it, with no conversion on the way.
//
// Intersectors may trace packets natively (intersectPacket / occludedPacket members);
// for the others, the free functions below trace the active lanes through the batch
// calls of accel/intersector.h, so every intersector sees the same rays.
#include <cstdint>
#include <type_traits>
#include <utility>

#include "accel/intersector.h"

namespace lumina {

constexpr int kPacketLanes = 16;

struct alignas(64) RayPacket {
  // RTCRay16
  float orgX[kPacketLanes], orgY[kPacketLanes], orgZ[kPacketLanes], tnear[kPacketLanes];
  float dirX[kPacketLanes], dirY[kPacketLanes], dirZ[kPacketLanes], time[kPacketLanes];
  float tfar[kPacketLanes];
  uint32_t mask[kPacketLanes], id[kPacketLanes], flags[kPacketLanes];
  // RTCHit16 (one instance level)
  float ngX[kPacketLanes], ngY[kPacketLanes], ngZ[kPacketLanes], u[kPacketLanes], v[kPacketLanes];
  uint32_t primId[kPacketLanes], geomId[kPacketLanes], instId[kPacketLanes];
  // Lumina's own: bookkeeping that intersectors ignore.
  RayKind kind[kPacketLanes];

  // Lanes take their fixed fields (time, mask, id, flags) once, here, and a finite ray,
  // so that lanes no call has made active never hold garbage (Embree's SIMD code reads
  // inactive lanes, masked).
  RayPacket() {
    for (int k = 0; k < kPacketLanes; ++k) {
      orgX[k] = orgY[k] = orgZ[k] = dirX[k] = dirY[k] = 0.f;
      dirZ[k] = 1.f;
      tnear[k] = 0.f;
      tfar[k] = 0.f;
      kind[k] = RayKind::Primary;
      time[k] = 0.f;
      mask[k] = UINT32_MAX;
      id[k] = uint32_t(k);
      flags[k] = 0;
      geomId[k] = UINT32_MAX;
    }
  }

  [[gnu::always_inline]] void setRay(int k, const Ray& r) {
    orgX[k] = r.org.x;
    orgY[k] = r.org.y;
    orgZ[k] = r.org.z;
    dirX[k] = r.dir.x;
    dirY[k] = r.dir.y;
    dirZ[k] = r.dir.z;
    tnear[k] = r.tnear;
    tfar[k] = r.tfar;
    kind[k] = r.kind;
  }
  Ray ray(int k) const {
    Ray r;
    r.org = {orgX[k], orgY[k], orgZ[k]};
    r.dir = {dirX[k], dirY[k], dirZ[k]};
    r.tnear = tnear[k];
    r.tfar = tfar[k];
    r.kind = kind[k];
    return r;
  }

  // After an intersect: whether lane k hit anything, and what (Hit's conventions).
  bool hit(int k) const { return geomId[k] != UINT32_MAX; }
  Hit hitOf(int k) const {
    Hit h;
    if (!hit(k)) return h;
    h.t = tfar[k];
    h.ng = {ngX[k], ngY[k], ngZ[k]};
    h.u = u[k];
    h.v = v[k];
    h.geomId = geomId[k];
    h.primId = primId[k];
    return h;
  }
  void setHit(int k, const Hit& h) {
    geomId[k] = h.geomId;
    if (h.geomId == UINT32_MAX) return;
    tfar[k] = h.t;
    ngX[k] = h.ng.x;
    ngY[k] = h.ng.y;
    ngZ[k] = h.ng.z;
    u[k] = h.u;
    v[k] = h.v;
    primId[k] = h.primId;
  }
  // After an occlusion test: whether lane k's segment is blocked (Embree's mark).
  bool blocked(int k) const { return tfar[k] < 0.f; }
  void setBlocked(int k, bool b) {
    if (b) tfar[k] = -INFINITY;
  }
};

// Which lanes a call traces: -1 active, 0 not (Embree's convention).
using LaneMask = int[kPacketLanes];

namespace detail {
template <class A, class = void>
struct TracesPackets : std::false_type {};
template <class A>
struct TracesPackets<A, std::void_t<decltype(std::declval<const A&>().intersectPacket(
                            std::declval<RayPacket&>(), std::declval<const int*>()))>> : std::true_type {};

// The active lanes' rays, packed, and their lanes; returns how many.
inline int activeRays(const RayPacket& p, const int* valid, Ray* rays, int* lane) {
  int n = 0;
  for (int k = 0; k < kPacketLanes; ++k)
    if (valid[k]) {
      rays[n] = p.ray(k);
      lane[n++] = k;
    }
  return n;
}
}  // namespace detail

// Closest hits for the active lanes, into the packet's hit fields (the others are left
// as they were).
template <class Accel>
void intersectPacket(const Accel& accel, RayPacket& p, const int* valid) {
  if constexpr (detail::TracesPackets<Accel>::value) {
    accel.intersectPacket(p, valid);
  } else {
    Ray rays[kPacketLanes];
    Hit hits[kPacketLanes];
    int lane[kPacketLanes];
    const int n = detail::activeRays(p, valid, rays, lane);
    if (n == 0) return;
    accel.intersect(rays, hits, size_t(n));
    for (int i = 0; i < n; ++i) p.setHit(lane[i], hits[i]);
  }
}

// Occlusion for the active lanes: blocked lanes get Embree's mark (RayPacket::blocked).
template <class Accel>
void occludedPacket(const Accel& accel, RayPacket& p, const int* valid) {
  if constexpr (detail::TracesPackets<Accel>::value) {
    accel.occludedPacket(p, valid);
  } else {
    Ray rays[kPacketLanes];
    bool blocked[kPacketLanes];
    int lane[kPacketLanes];
    const int n = detail::activeRays(p, valid, rays, lane);
    if (n == 0) return;
    accel.occluded(rays, blocked, size_t(n));
    for (int i = 0; i < n; ++i) p.setBlocked(lane[i], blocked[i]);
  }
}

}  // namespace lumina
