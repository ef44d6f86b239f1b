#pragma once
// A packet's shading points in structure-of-arrays form, one lane per ray: what the
// shadow tests (render/light_lanes.h), the local term and the secondary rays read of
// them. resolveFrameLanes fills it from a packet's hits with the arithmetic of
// WhittedIntegrator::frame done 16 lanes at a time, so the square roots and divisions
// of the hit points' normals and directions go through SIMD instead of one lane after
// another (docs/benchmarks.md, round 8).
#include <cstdint>
#include <cstring>

#include "accel/ray_packet.h"
#include "math/spawn.h"
#include "render/face_normals.h"
#include "render/integrator.h"

namespace lumina {

struct alignas(64) FrameLanes {
  static constexpr int N = kPacketLanes;
  float px[N], py[N], pz[N];  // the point
  float gx[N], gy[N], gz[N];  // geometric normal facing the ray's side (ngFacing)
  float nx[N], ny[N], nz[N];  // shading normal, same side (nFacing)
  float vx[N], vy[N], vz[N];  // toward the viewer (-d)
  float ox[N], oy[N], oz[N];  // the unit geometric normal the spawn offset follows (sp.ng)
  float eps[N];               // the spawn offset's size (offsetRayOriginUnit)
  float kdR[N], kdG[N], kdB[N], ksR[N], ksG[N], ksB[N], shininess[N];
  int32_t lit[N];  // -1: a hit whose material takes lights (not MTL illum 0); 0: none
  float errorScale[N];
  int32_t entering[N];   // -1: the ray met the surface's front
  uint32_t material[N];  // the scene's material index

  // Lane k from frame f; lanes without a frame must be cleared.
  void set(int k, const LocalFrame& f) {
    px[k] = f.sp.p.x, py[k] = f.sp.p.y, pz[k] = f.sp.p.z;
    gx[k] = f.ngFacing.x, gy[k] = f.ngFacing.y, gz[k] = f.ngFacing.z;
    nx[k] = f.nFacing.x, ny[k] = f.nFacing.y, nz[k] = f.nFacing.z;
    vx[k] = -f.d.x, vy[k] = -f.d.y, vz[k] = -f.d.z;
    ox[k] = f.sp.ng.x, oy[k] = f.sp.ng.y, oz[k] = f.sp.ng.z;
    eps[k] = spawnOffsetSize(f.sp.errorScale);
    errorScale[k] = f.sp.errorScale;
    entering[k] = f.entering ? -1 : 0;
    setMaterial(k, f.sp.materialIndex, *f.sp.material, f.sp.values());
  }
  // Lane k's material (scene index `index`), shading with `m` (its textured values or its own).
  void setMaterial(int k, uint32_t index, const Material& mat, const ShadingValues& m) {
    kdR[k] = m.diffuse.x, kdG[k] = m.diffuse.y, kdB[k] = m.diffuse.z;
    ksR[k] = m.specular.x, ksG[k] = m.specular.y, ksB[k] = m.specular.z;
    shininess[k] = m.shininess;
    lit[k] = mat.unlit ? 0 : -1;
    material[k] = index;
  }
  // Every lane zero and unlit: the SIMD loops read unlit lanes too (masked out), so
  // they must never hold uninitialized memory.
  FrameLanes() {
    for (int k = 0; k < N; ++k) {
      clear(k);
      px[k] = py[k] = pz[k] = gx[k] = gy[k] = gz[k] = nx[k] = ny[k] = nz[k] = 0.f;
      vx[k] = vy[k] = vz[k] = ox[k] = oy[k] = oz[k] = eps[k] = 0.f;
      kdR[k] = kdG[k] = kdB[k] = ksR[k] = ksG[k] = ksB[k] = shininess[k] = 0.f;
      errorScale[k] = 0.f;
      entering[k] = 0;
      material[k] = 0;
    }
  }
  // Lane k has nothing to light (its other values stay from an earlier frame, unread).
  void clear(int k) { lit[k] = 0; }
};

// What each lane's hit brings from the scene, gathered lane by lane before the arithmetic
// runs on all lanes at once: resolveFrameLanes' scratch. Zeroed once, then kept from
// packet to packet: each lane writes its flags and its hit distance, and the fields its
// kind uses; the others keep an earlier lane's values, finite and selected away, so that
// no packet pays for clearing 1 KB (its rep stos was a tenth of the resolve).
struct alignas(64) LaneGather {
  static constexpr int N = kPacketLanes;
  float cx[N], cy[N], cz[N];  // sphere lanes: the centre
  float fx[N], fy[N], fz[N];  // triangle lanes: the unit face normal
  float ax[N], ay[N], az[N];  // smooth triangle lanes: the corners' normals
  float bx[N], by[N], bz[N];
  float qx[N], qy[N], qz[N];
  int32_t sphere[N], smooth[N];  // -1 where the lane is a sphere, has vertex normals
  // The hit distance; 0 on lanes without a hit, so that their points stay finite: the
  // shadow tests compute rays for every lane of a lit group, and Embree's packet code
  // asserts on rays it is not asked to trace when they hold NaN.
  float t[N];
  LaneGather() { std::memset(static_cast<void*>(this), 0, sizeof *this); }
};

// Which lanes of a packet resolveFrameLanes resolved, and which it left: bit k for lane k.
struct ResolvedLanes {
  uint32_t hit = 0;   // the lanes among the first n whose ray hit something
  uint32_t left = 0;  // hits it did not resolve (instances): the caller's to frame
};

// Resolves the hits among the first n lanes of `rays` (after an intersect) into `out`,
// as WhittedIntegrator::frame resolves the hit of an untextured scene, and to the same
// bits (tests/render/frame_lanes_test.cpp): the same operations in the same order, each
// correctly rounded at any SIMD width. Misses and lanes from n on are cleared, and so
// are the lanes it leaves to the caller. `faces`: the render's cached triangle normals, if
// any; `scratch`: what the lanes gather into, but for the AVX-512 form. `avx512`: in
// AVX-512, all 16 lanes in a register (only where cpuHasAvx512f(), util/cpu.h); else
// `avx2`: in AVX2, 8 lanes to a register (only where cpuHasAvx2()); otherwise lane by
// lane, the same bits.
ResolvedLanes resolveFrameLanes(const Scene& scene, const FaceNormals* faces, const RayPacket& rays, int n,
                                FrameLanes& out, LaneGather& scratch, bool avx2, bool avx512);

// WhittedIntegrator::branches()'s directions for every lane of `f`, 16 at a time: the
// mirror direction and the transmitted one (from air into a material of index ior[k]
// where the lane enters, back out where it leaves), the same bits as optics.h's reflect,
// refract and normalize, and the rays' origins, as spawnRayAt's offsetRayOriginUnit.
// Lanes that do not branch compute values nobody reads; their ior must still be a
// number. `avx2`, `avx512`: as for resolveFrameLanes.
static_assert(BranchLanes::N == kPacketLanes);
void branchDirections(const FrameLanes& f, const float* ior, BranchLanes& out, bool avx2, bool avx512);

// resolveFrameLanes and branchDirections in AVX-512 (frame_lanes_avx512.cpp), the AVX2
// forms' arithmetic in its order. The former gathers the lanes' scene data itself, into
// registers (no LaneGather); it returns false, having written nothing, for a packet that
// hits a mesh too large for 32-bit gather indices (over 715 million triangles or vertices).
bool resolveLanes16(const Scene& scene, const FaceNormals* faces, const RayPacket& rays, int n, FrameLanes& out,
                    ResolvedLanes& lanes);
void branchDirections16(const FrameLanes& f, const float* ior, BranchLanes& out);
// prepareBranches (render/tile_renderer.h) in AVX-512: of the hits among the first n
// lanes of `rays` (resolved into `f`), those whose material may branch (`materials`: by
// scene index), bit k for lane k, and, if any, their directions (branchDirections16 with
// each such lane's index of refraction, 1 elsewhere), a material at a time instead of a
// lookup per lane.
uint32_t branchLanes16(const BranchMaterial* materials, const RayPacket& rays, int n, const FrameLanes& f,
                       BranchLanes& out);

// Lane k of a packet resolved in lanes, as WhittedIntegrator::branches reads a frame
// (integrator.h's shadingOf and the rest): the values set() took from the frame, read
// where they lie, so the same bits without copying a frame back out of the lanes.
struct LaneHit {
  const FrameLanes& f;
  const Scene& scene;
  int k;
};
inline const ShadingValues& shadingOf(const LaneHit& h) {
  return h.scene.materials[h.f.material[h.k]];
}
inline Vec3f directionOf(const LaneHit& h) {
  return {-h.f.vx[h.k], -h.f.vy[h.k], -h.f.vz[h.k]};
}
inline Vec3f facingNormalOf(const LaneHit& h) {
  return {h.f.nx[h.k], h.f.ny[h.k], h.f.nz[h.k]};
}
inline bool enteringOf(const LaneHit& h) {
  return h.f.entering[h.k] != 0;
}
// Packets in lanes carry no emitter samples (shadesInLanes), so no seeds.
inline uint32_t seedOf(const LaneHit&) {
  return 0u;
}
[[gnu::always_inline]] inline void spawnFrom(const LaneHit& h, const Vec3f& dir, RayKind kind, Ray& r) {
  const int k = h.k;
  spawnRayAt({h.f.px[k], h.f.py[k], h.f.pz[k]}, {h.f.ox[k], h.f.oy[k], h.f.oz[k]}, h.f.errorScale[k], dir, kind, r);
}

}  // namespace lumina
