// resolveFrameLanes and branchDirections (frame_lanes.h) in AVX-512: one register holds
// a packet's 16 lanes. Each arithmetic step is the AVX2 form's (frame_lanes.cpp), in its
// order, with its comparisons: IEEE sums, products, quotients and square roots give
// the same bits at any width, and -ffp-contract=off keeps every product out of a fused
// addition, so every lane gets the scalar's bits (tests/render/frame_lanes_test.cpp).
// Its 64-byte stores are what the AVX-512 shadow test loads back at once: the AVX2
// form's 32-byte halves could not be forwarded to those loads. Only where
// cpuHasAvx512f() (util/cpu.h).
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "render/frame_lanes.h"
#include "render/light_lanes.h"
#include "render/wave_lanes.h"
#include "util/avx512.h"

namespace lumina {

namespace {

using namespace avx512;
using V = __m512;
using M = __mmask16;

// offsetRayOriginUnit for every lane of `f` and the directions (x, y, z): p + o (d.o >= 0
// ? eps : -eps), f.eps being its spawnOffsetSize.
[[gnu::target("avx512f"), gnu::always_inline]] inline void spawnOrigins16(const FrameLanes& f, V x, V y, V z,
                                                                          float* outX, float* outY, float* outZ) {
  const V ox = load(f.ox), oy = load(f.oy), oz = load(f.oz), eps = load(f.eps);
  const V e = pick(_mm512_cmp_ps_mask(dot3(x, y, z, ox, oy, oz), _mm512_setzero_ps(), _CMP_GE_OQ), eps, neg(eps));
  _mm512_store_ps(outX, add(load(f.px), mul(ox, e)));
  _mm512_store_ps(outY, add(load(f.py), mul(oy, e)));
  _mm512_store_ps(outZ, add(load(f.pz), mul(oz, e)));
}

}  // namespace

namespace {

// What resolveArithmetic16 reads of the scene per lane, in registers: LaneGather's
// fields (frame_lanes.h), gathered by resolveLanes16 straight from the scene's arrays.
struct Gathered16 {
  V cx, cy, cz;                          // sphere lanes: the centre
  V fx, fy, fz;                          // triangle lanes: the unit face normal
  V ax, ay, az, bx, by, bz, qx, qy, qz;  // smooth triangle lanes: the corners' normals
  V t;                                   // the hit distance, 0 without a hit
  M sphere, smooth;
};

// The AVX2 form's arithmetic (resolveArithmetic8, frame_lanes.cpp) on all 16 lanes, each
// operation in its order, from registers.
[[gnu::target("avx512f"), gnu::always_inline]] inline void resolveArithmetic16(const RayPacket& __restrict r,
                                                                               const Gathered16& g,
                                                                               FrameLanes& __restrict f) {
  const V zero = _mm512_setzero_ps();
  const V t = g.t, dx = load(r.dirX), dy = load(r.dirY), dz = load(r.dirZ);
  const V ox = load(r.orgX), oy = load(r.orgY), oz = load(r.orgZ);
  const V px = add(ox, mul(dx, t)), py = add(oy, mul(dy, t)), pz = add(oz, mul(dz, t));
  const V dl = sqrt(dot3(dx, dy, dz, dx, dy, dz));
  const V pm = max(abs(px), max(abs(py), abs(pz)));
  const V om = max(abs(ox), max(abs(oy), abs(oz)));
  const V es = max(pm, max(om, mul(t, dl)));
  const V sx = sub(px, g.cx), sy = sub(py, g.cy), sz = sub(pz, g.cz);
  const V sl = sqrt(dot3(sx, sy, sz, sx, sy, sz));
  const V ngx = pick(g.sphere, div(sx, sl), g.fx);
  const V ngy = pick(g.sphere, div(sy, sl), g.fy);
  const V ngz = pick(g.sphere, div(sz, sl), g.fz);
  const V u = load(r.u), v = load(r.v), w = sub(sub(splat(1.f), u), v);
  const V ix = add(add(mul(g.ax, w), mul(g.bx, u)), mul(g.qx, v));
  const V iy = add(add(mul(g.ay, w), mul(g.by, u)), mul(g.qy, v));
  const V iz = add(add(mul(g.az, w), mul(g.bz, u)), mul(g.qz, v));
  const V il = sqrt(dot3(ix, iy, iz, ix, iy, iz));
  const M smooth =
      M(g.smooth & _mm512_cmp_ps_mask(il, zero, _CMP_GT_OQ) & _mm512_cmp_ps_mask(il, splat(FLT_MAX), _CMP_LE_OQ));
  const M sameSide = _mm512_cmp_ps_mask(dot3(ix, iy, iz, ngx, ngy, ngz), zero, _CMP_GE_OQ);
  const V jx = div(ix, il), jy = div(iy, il), jz = div(iz, il);
  const V snx = pick(smooth, pick(sameSide, jx, neg(jx)), ngx);
  const V sny = pick(smooth, pick(sameSide, jy, neg(jy)), ngy);
  const V snz = pick(smooth, pick(sameSide, jz, neg(jz)), ngz);
  const V ux = div(dx, dl), uy = div(dy, dl), uz = div(dz, dl);
  const M entering = _mm512_cmp_ps_mask(dot3(ux, uy, uz, ngx, ngy, ngz), zero, _CMP_LT_OQ);
  _mm512_store_ps(f.px, px), _mm512_store_ps(f.py, py), _mm512_store_ps(f.pz, pz);
  _mm512_store_ps(f.ox, ngx), _mm512_store_ps(f.oy, ngy), _mm512_store_ps(f.oz, ngz);
  _mm512_store_ps(f.gx, pick(entering, ngx, neg(ngx))), _mm512_store_ps(f.gy, pick(entering, ngy, neg(ngy))),
      _mm512_store_ps(f.gz, pick(entering, ngz, neg(ngz)));
  _mm512_store_ps(f.nx, pick(entering, snx, neg(snx))), _mm512_store_ps(f.ny, pick(entering, sny, neg(sny))),
      _mm512_store_ps(f.nz, pick(entering, snz, neg(snz)));
  _mm512_store_ps(f.vx, neg(ux)), _mm512_store_ps(f.vy, neg(uy)), _mm512_store_ps(f.vz, neg(uz));
  _mm512_store_ps(f.errorScale, es);
  _mm512_store_ps(f.eps, add(mul(splat(SpawnOffset::kRelative), es), splat(SpawnOffset::kAbsolute)));
  storeMask(f.entering, entering);
}

// index times k, lane by lane: gather indices into arrays of k-float elements.
[[gnu::target("avx512f"), gnu::always_inline]] inline __m512i times(__m512i index, int k) {
  return _mm512_mullo_epi32(index, _mm512_set1_epi32(k));
}
// Float `field` of element index[k] of an array of `stride`-float elements starting at
// `base`, in lanes `m`; `src` elsewhere.
[[gnu::target("avx512f"), gnu::always_inline]] inline V gatherField(V src, M m, __m512i scaled, int field,
                                                                    const float* base) {
  return _mm512_mask_i32gather_ps(src, m, _mm512_add_epi32(scaled, _mm512_set1_epi32(field)), base, 4);
}
// gatherField for an array of ints (indices), 0 outside lanes `m`.
[[gnu::target("avx512f"), gnu::always_inline]] inline __m512i gatherInt(M m, __m512i scaled, int field,
                                                                        const int* base) {
  return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, _mm512_add_epi32(scaled, _mm512_set1_epi32(field)),
                                     base, 4);
}
// The lanes among the first n whose ray hit something (`geom`: the packet's geometry ids).
[[gnu::target("avx512f"), gnu::always_inline]] inline M hitLanes16(__m512i geom, int n) {
  return M(_mm512_cmplt_epi32_mask(laneIndices(), _mm512_set1_epi32(n)) &
           _mm512_cmpneq_epu32_mask(geom, _mm512_set1_epi32(-1)));
}
// The next of the distinct values `v` holds in lanes `left` (a packet's lanes hit one to
// three meshes or materials, so the kernels loop over those instead of over lanes): the
// value of left's first lane, with `same` the lanes of `left` that hold it, taken out of
// `left`.
[[gnu::target("avx512f"), gnu::always_inline]] inline uint32_t takeDistinct(M& left, __m512i v, M& same) {
  const uint32_t value = uint32_t(_mm_cvtsi128_si32(_mm512_castsi512_si128(_mm512_maskz_compress_epi32(left, v))));
  same = M(left & _mm512_cmpeq_epi32_mask(v, _mm512_set1_epi32(int(value))));
  left = M(left & ~same);
  return value;
}

}  // namespace

// The lanes' scene data are gathered with AVX-512 gathers, a mesh at a time (a packet's
// lanes mostly hit one or two), into registers: lane by lane, each value went through a
// scalar store that the arithmetic's wide loads then waited for (the store buffer
// drained first: a third of the arithmetic's samples sat on its first load). The
// materials' values are set a material at a time, by broadcast.
[[gnu::target("avx512f")]] bool resolveLanes16(const Scene& scene, const FaceNormals* faces, const RayPacket& rays,
                                               int n, FrameLanes& out, ResolvedLanes& lanes) {
  const __m512i geom = _mm512_load_si512(rays.geomId), prim = _mm512_load_si512(rays.primId);
  const M hit = hitLanes16(geom, n);
  lanes.hit = hit;
  lanes.left = 0;
  if (!hit) {  // a packet of misses (most of a bare OBJ's sky): nothing to gather or work out
    _mm512_store_si512(out.lit, _mm512_setzero_si512());
    return true;
  }
  const __m512i sphereGeom = _mm512_set1_epi32(int(scene.sphereGeom()));
  const M sphere = M(hit & _mm512_cmpeq_epi32_mask(geom, sphereGeom));
  const M instance = M(hit & _mm512_cmpgt_epu32_mask(geom, sphereGeom));  // left to the caller
  lanes.left = instance;
  const V zero = _mm512_setzero_ps();
  Gathered16 g{zero,   zero, zero, zero, zero, zero, zero, zero,
               zero,   zero, zero, zero, zero, zero, zero, _mm512_maskz_mov_ps(hit, load(rays.tfar)),
               sphere, 0};
  __m512i material = _mm512_setzero_si512();
  if (sphere) {
    static_assert(sizeof(Sphere) % sizeof(float) == 0);
    const float* base = &scene.spheres[0].center.x;
    const __m512i at = times(prim, int(sizeof(Sphere) / sizeof(float)));
    g.cx = gatherField(zero, sphere, at, 0, base);
    g.cy = gatherField(zero, sphere, at, 1, base);
    g.cz = gatherField(zero, sphere, at, 2, base);
    const int* materials = reinterpret_cast<const int*>(&scene.spheres[0].material);
    material = _mm512_mask_i32gather_epi32(material, sphere, at, materials, 4);
  }
  for (M left = M(hit & ~sphere & ~instance); left;) {
    M same;
    const uint32_t id = takeDistinct(left, geom, same);
    const Mesh& mesh = scene.meshes[id];
    // A gather's indices are 32-bit: 3 x a triangle's or a vertex's index must fit.
    constexpr size_t kGatherable = size_t(INT32_MAX) / 3;
    if (mesh.triangleCount() > kGatherable || mesh.normals.size() > kGatherable) return false;
    const __m512i at3 = times(prim, 3);
    // The cached unit face normals; lanes without one (no cache, or a triangle without a
    // normal of its own, a zero entry) take unitFaceNormal's, lane by lane.
    M uncached = same;
    if (const Vec3f* cache = faces ? faces->ofMesh(id) : nullptr) {
      g.fx = gatherField(g.fx, same, at3, 0, &cache->x);
      g.fy = gatherField(g.fy, same, at3, 1, &cache->x);
      g.fz = gatherField(g.fz, same, at3, 2, &cache->x);
      uncached = M(same & _mm512_cmp_ps_mask(g.fx, zero, _CMP_EQ_OQ) & _mm512_cmp_ps_mask(g.fy, zero, _CMP_EQ_OQ) &
                   _mm512_cmp_ps_mask(g.fz, zero, _CMP_EQ_OQ));
    }
    for (M m = uncached; m; m = M(m & (m - 1))) {
      const int k = __builtin_ctz(m);
      const Vec3f ng = unitFaceNormal(scene, nullptr, id, rays.primId[k], Vec3f(rays.ngX[k], rays.ngY[k], rays.ngZ[k]),
                                      Vec3f(rays.dirX[k], rays.dirY[k], rays.dirZ[k]));
      const M lane = M(1u << k);
      g.fx = _mm512_mask_mov_ps(g.fx, lane, splat(ng.x));
      g.fy = _mm512_mask_mov_ps(g.fy, lane, splat(ng.y));
      g.fz = _mm512_mask_mov_ps(g.fz, lane, splat(ng.z));
    }
    if (!mesh.normals.empty()) {
      const int* indices = reinterpret_cast<const int*>(mesh.indices.data());
      const float* normals = &mesh.normals[0].x;
      const __m512i a = times(gatherInt(same, at3, 0, indices), 3), b = times(gatherInt(same, at3, 1, indices), 3),
                    q = times(gatherInt(same, at3, 2, indices), 3);
      g.ax = gatherField(g.ax, same, a, 0, normals), g.ay = gatherField(g.ay, same, a, 1, normals);
      g.az = gatherField(g.az, same, a, 2, normals);
      g.bx = gatherField(g.bx, same, b, 0, normals), g.by = gatherField(g.by, same, b, 1, normals);
      g.bz = gatherField(g.bz, same, b, 2, normals);
      g.qx = gatherField(g.qx, same, q, 0, normals), g.qy = gatherField(g.qy, same, q, 1, normals);
      g.qz = gatherField(g.qz, same, q, 2, normals);
      g.smooth = M(g.smooth | same);
    }
    material = mesh.triangleMaterials.empty()
                   ? _mm512_mask_mov_epi32(material, same, _mm512_set1_epi32(int(mesh.material)))
                   : _mm512_mask_i32gather_epi32(material, same, prim,
                                                 reinterpret_cast<const int*>(mesh.triangleMaterials.data()), 4);
  }
  // FrameLanes::setMaterial, a material at a time.
  V kdR = zero, kdG = zero, kdB = zero, ksR = zero, ksG = zero, ksB = zero, shininess = zero;
  M lit = 0;
  for (M left = M(hit & ~instance); left;) {
    M same;
    const Material& m = scene.materials[takeDistinct(left, material, same)];
    kdR = _mm512_mask_mov_ps(kdR, same, splat(m.diffuse.x)), kdG = _mm512_mask_mov_ps(kdG, same, splat(m.diffuse.y));
    kdB = _mm512_mask_mov_ps(kdB, same, splat(m.diffuse.z));
    ksR = _mm512_mask_mov_ps(ksR, same, splat(m.specular.x)), ksG = _mm512_mask_mov_ps(ksG, same, splat(m.specular.y));
    ksB = _mm512_mask_mov_ps(ksB, same, splat(m.specular.z));
    shininess = _mm512_mask_mov_ps(shininess, same, splat(m.shininess));
    if (!m.unlit) lit = M(lit | same);
  }
  _mm512_store_ps(out.kdR, kdR), _mm512_store_ps(out.kdG, kdG), _mm512_store_ps(out.kdB, kdB);
  _mm512_store_ps(out.ksR, ksR), _mm512_store_ps(out.ksG, ksG), _mm512_store_ps(out.ksB, ksB);
  _mm512_store_ps(out.shininess, shininess);
  storeMask(out.lit, lit);
  _mm512_store_si512(out.material, material);
  resolveArithmetic16(rays, g, out);
  return true;
}

[[gnu::target("avx512f")]] void branchDirections16(const FrameLanes& __restrict f, const float* __restrict ior,
                                                   BranchLanes& __restrict out) {
  const V one = splat(1.f), two = splat(2.f);
  const V dx = neg(load(f.vx)), dy = neg(load(f.vy)), dz = neg(load(f.vz));
  const V nx = load(f.nx), ny = load(f.ny), nz = load(f.nz);
  // reflect: d - n (2 (d.n)), then normalize.
  const V dn = dot3(dx, dy, dz, nx, ny, nz);
  const V twice = mul(two, dn);
  const V mx = sub(dx, mul(nx, twice)), my = sub(dy, mul(ny, twice)), mz = sub(dz, mul(nz, twice));
  const V ml = sqrt(dot3(mx, my, mz, mx, my, mz));
  const V rx = div(mx, ml), ry = div(my, ml), rz = div(mz, ml);
  // refract: eta = from / to, cos_i = -d.n, k = 1 - eta^2 (1 - cos_i^2),
  // t = normalize(d eta + n (eta cos_i - sqrt(k))), total where k < 0.
  const M entering = nonZero(f.entering);
  const V index = _mm512_loadu_ps(ior);
  const V eta = div(pick(entering, one, index), pick(entering, index, one));
  const V cosI = neg(dn);
  const V k = sub(one, mul(mul(eta, eta), sub(one, mul(cosI, cosI))));
  const M total = _mm512_cmp_ps_mask(k, _mm512_setzero_ps(), _CMP_LT_OS);
  const V c = sub(mul(eta, cosI), sqrt(k));
  const V qx = add(mul(dx, eta), mul(nx, c)), qy = add(mul(dy, eta), mul(ny, c)), qz = add(mul(dz, eta), mul(nz, c));
  const V ql = sqrt(dot3(qx, qy, qz, qx, qy, qz));
  const V tx = pick(total, rx, div(qx, ql)), ty = pick(total, ry, div(qy, ql)), tz = pick(total, rz, div(qz, ql));
  _mm512_store_ps(out.rx, rx), _mm512_store_ps(out.ry, ry), _mm512_store_ps(out.rz, rz);
  _mm512_store_ps(out.tx, tx), _mm512_store_ps(out.ty, ty), _mm512_store_ps(out.tz, tz);
  storeMask(out.total, total);
  spawnOrigins16(f, rx, ry, rz, out.rox, out.roy, out.roz);
  spawnOrigins16(f, tx, ty, tz, out.tox, out.toy, out.toz);
}

[[gnu::target("avx512f")]] uint32_t branchLanes16(const BranchMaterial* materials, const RayPacket& rays, int n,
                                                  const FrameLanes& f, BranchLanes& out) {
  const M hits = hitLanes16(_mm512_load_si512(rays.geomId), n);
  const __m512i material = _mm512_load_si512(f.material);
  V ior = splat(1.f);
  M branching = 0;
  for (M left = hits; left;) {
    M same;
    const BranchMaterial& m = materials[takeDistinct(left, material, same)];
    if (!m.mayBranch) continue;
    branching = M(branching | same);
    ior = _mm512_mask_mov_ps(ior, same, splat(m.ior));
  }
  if (branching) {
    alignas(64) float iors[kPacketLanes];
    _mm512_store_ps(iors, ior);
    branchDirections16(f, iors, out);
  }
  return branching;
}

[[gnu::target("avx512f")]] void surfaceLightLanes16(const Scene& scene, const FrameLanes& f, uint32_t hits,
                                                    const ColorLanes& direct, ColorLanes& out, const float* scaleR,
                                                    const float* scaleG, const float* scaleB) {
  const Color& bg = scene.render.background;
  V r = _mm512_set1_ps(bg.x), g = _mm512_set1_ps(bg.y), b = _mm512_set1_ps(bg.z);
  const __m512i material = _mm512_load_si512(f.material);
  const M entering = nonZero(f.entering);
  const V zero = _mm512_setzero_ps();
  const V dR = load(direct.r), dG = load(direct.g), dB = load(direct.b);
  for (M left = M(hits); left;) {
    M same;
    const Material& m = scene.materials[takeDistinct(left, material, same)];
    // surfaceLight's terms, in its order: emitted (front side only), then either the
    // diffuse colour (unlit) or the ambient term and the traced direct light.
    const M front = M(same & entering);
    const V eR = _mm512_mask_mov_ps(zero, front, splat(m.emission.x));
    const V eG = _mm512_mask_mov_ps(zero, front, splat(m.emission.y));
    const V eB = _mm512_mask_mov_ps(zero, front, splat(m.emission.z));
    if (m.unlit) {
      r = _mm512_mask_mov_ps(r, same, add(splat(m.diffuse.x), eR));
      g = _mm512_mask_mov_ps(g, same, add(splat(m.diffuse.y), eG));
      b = _mm512_mask_mov_ps(b, same, add(splat(m.diffuse.z), eB));
      continue;
    }
    r = _mm512_mask_mov_ps(r, same, add(add(eR, splat(m.ambient.x * scene.ambient.x)), dR));
    g = _mm512_mask_mov_ps(g, same, add(add(eG, splat(m.ambient.y * scene.ambient.y)), dG));
    b = _mm512_mask_mov_ps(b, same, add(add(eB, splat(m.ambient.z * scene.ambient.z)), dB));
  }
  if (scaleR) r = mul(r, load(scaleR)), g = mul(g, load(scaleG)), b = mul(b, load(scaleB));
  _mm512_store_ps(out.r, r), _mm512_store_ps(out.g, g), _mm512_store_ps(out.b, b);
}

namespace {

// schlick() (integrator.h) on 16 lanes: std::clamp's comparisons, so that NaN passes as there.
[[gnu::target("avx512f"), gnu::always_inline]] inline V schlick16(float f0, V cosi) {
  const V zero = _mm512_setzero_ps(), one = splat(1.f);
  V m = sub(one, cosi);
  m = _mm512_mask_mov_ps(m, _mm512_cmp_ps_mask(m, zero, _CMP_LT_OQ), zero);
  m = _mm512_mask_mov_ps(m, _mm512_cmp_ps_mask(one, m, _CMP_LT_OQ), one);
  const V m2 = mul(m, m);
  return add(splat(f0), mul(mul(mul(splat(1.f - f0), m2), m2), m));
}

}  // namespace

[[gnu::target("avx512f")]] void branchChildren16(const Scene& scene, const FrameLanes& f, uint32_t branching,
                                                 bool reflection, bool refraction, const float* weight,
                                                 const float* scaleR, const float* scaleG, const float* scaleB,
                                                 ChildLanes& out) {
  const V zero = _mm512_setzero_ps(), one = splat(1.f), cut = splat(kMinBranchWeight);
  const __m512i material = _mm512_load_si512(f.material);
  const V w = weight ? load(weight) : one;
  const V sR = scaleR ? load(scaleR) : one, sG = scaleG ? load(scaleG) : one, sB = scaleB ? load(scaleB) : one;
  V rR = zero, rG = zero, rB = zero, rW = zero, tR = zero, tG = zero, tB = zero, tW = zero;
  M reflect = 0, refract = 0;
  for (M left = M(branching); left;) {
    M same;
    const Material& m = scene.materials[takeDistinct(left, material, same)];
    // branches()' terms, in its order: the weights shared out, then Schlick's factor.
    const float share = std::max(1.f, m.reflect + m.transmit);
    V rw = mul(w, splat(m.reflect)), tw = mul(w, splat(m.transmit));
    if (share > 1.f) rw = div(rw, splat(share)), tw = div(tw, splat(share));
    V kr = splat(m.reflect), kt = splat(m.transmit);
    if (m.fresnelF0 >= 0.f) {
      // -dot(directionOf, facingNormalOf), the direction being -v.
      const V cosi = neg(dot3(neg(load(f.vx)), neg(load(f.vy)), neg(load(f.vz)), load(f.nx), load(f.ny), load(f.nz)));
      const V fr = schlick16(m.fresnelF0, cosi), rest = sub(one, fr);
      kr = mul(kr, fr), kt = mul(kt, rest), rw = mul(rw, fr), tw = mul(tw, rest);
    }
    if (reflection && m.reflect > 0.f) {
      const M on = M(same & _mm512_cmp_ps_mask(rw, cut, _CMP_GE_OQ));
      reflect = M(reflect | on);
      rR = _mm512_mask_mov_ps(rR, on, mul(sR, kr)), rG = _mm512_mask_mov_ps(rG, on, mul(sG, kr));
      rB = _mm512_mask_mov_ps(rB, on, mul(sB, kr)), rW = _mm512_mask_mov_ps(rW, on, rw);
    }
    if (refraction && m.transmit > 0.f) {  // the coefficient m.filter * kt, then the scale times it
      const M on = M(same & _mm512_cmp_ps_mask(tw, cut, _CMP_GE_OQ));
      refract = M(refract | on);
      tR = _mm512_mask_mov_ps(tR, on, mul(sR, mul(splat(m.filter.x), kt)));
      tG = _mm512_mask_mov_ps(tG, on, mul(sG, mul(splat(m.filter.y), kt)));
      tB = _mm512_mask_mov_ps(tB, on, mul(sB, mul(splat(m.filter.z), kt)));
      tW = _mm512_mask_mov_ps(tW, on, tw);
    }
  }
  _mm512_store_ps(out.reflectR, rR), _mm512_store_ps(out.reflectG, rG), _mm512_store_ps(out.reflectB, rB);
  _mm512_store_ps(out.reflectWeight, rW);
  _mm512_store_ps(out.refractR, tR), _mm512_store_ps(out.refractG, tG), _mm512_store_ps(out.refractB, tB);
  _mm512_store_ps(out.refractWeight, tW);
  out.reflect = reflect;
  out.refract = refract;
}

namespace {

// Lanes `m` of 16 floats at `from`, packed to the front, stored at `to` (16 lanes: the
// rest zero). A compress into a register, then a plain store: a compress straight to
// memory is microcoded on AMD's cores.
[[gnu::target("avx512f"), gnu::always_inline]] inline void packInto(float* to, M m, V from) {
  _mm512_storeu_ps(to, _mm512_maskz_compress_ps(m, from));
}

// The children of lanes `m`, each with its origin (ox, oy, oz), direction (dx, dy, dz),
// worth (r, g, b) and weight w, appended to `list` at `at`.
[[gnu::target("avx512f"), gnu::always_inline]] inline void appendTo(WaveList& list, int& at, M m, const float* ox,
                                                                    const float* oy, const float* oz, const float* dx,
                                                                    const float* dy, const float* dz, const float* r,
                                                                    const float* g, const float* b, const float* w,
                                                                    __m512i lane) {
  if (!m) return;
  const int j = at;
  packInto(list.orgX + j, m, load(ox)), packInto(list.orgY + j, m, load(oy)), packInto(list.orgZ + j, m, load(oz));
  packInto(list.dirX + j, m, load(dx)), packInto(list.dirY + j, m, load(dy)), packInto(list.dirZ + j, m, load(dz));
  _mm512_storeu_ps(list.tnear + j, _mm512_setzero_ps());  // spawnedAt's span: 0 to infinity
  _mm512_storeu_ps(list.tfar + j, splat(INFINITY));
  packInto(list.scaleR + j, m, load(r)), packInto(list.scaleG + j, m, load(g)), packInto(list.scaleB + j, m, load(b));
  packInto(list.weight + j, m, load(w));
  _mm512_storeu_si512(list.lane + j, _mm512_maskz_compress_epi32(m, lane));
  _mm512_storeu_si512(list.seed + j, _mm512_setzero_si512());
  at += __builtin_popcount(m);
}

}  // namespace

[[gnu::target("avx512f")]] void appendChildren16(const BranchLanes& d, const ChildLanes& c, uint32_t reflect,
                                                 uint32_t refract, const int32_t* lane, WaveList& reflections,
                                                 int& reflected, WaveList& refractions, int& refracted) {
  const __m512i lanes = _mm512_loadu_si512(lane);
  appendTo(reflections, reflected, M(reflect), d.rox, d.roy, d.roz, d.rx, d.ry, d.rz, c.reflectR, c.reflectG,
           c.reflectB, c.reflectWeight, lanes);
  appendTo(refractions, refracted, M(refract), d.tox, d.toy, d.toz, d.tx, d.ty, d.tz, c.refractR, c.refractG,
           c.refractB, c.refractWeight, lanes);
}

}  // namespace lumina
