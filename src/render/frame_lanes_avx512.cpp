// resolveFrameLanes' arithmetic and branchDirections (frame_lanes.h) in AVX-512: one
// register holds a packet's 16 lanes. Each step is the AVX2 form's (frame_lanes.cpp), in
// its order, with its comparisons: IEEE sums, products, quotients and square roots give
// the same bits at any width, and -ffp-contract=off keeps every product out of a fused
// addition, so every lane gets the scalar's bits (tests/render/frame_lanes_test.cpp).
// Its 64-byte stores are what the AVX-512 shadow test loads back at once: the AVX2
// form's 32-byte halves could not be forwarded to those loads. Only where
// cpuHasAvx512f() (util/cpu.h).
#include <cfloat>

#include "render/frame_lanes.h"
#include "util/avx512.h"

namespace lumina {

namespace {

using namespace avx512;
using V = __m512;
using M = __mmask16;

#define LUMINA_AVX512 [[gnu::target("avx512f"), gnu::always_inline]] inline
LUMINA_AVX512 V load(const float* p) {
  return _mm512_load_ps(p);
}
LUMINA_AVX512 V splat(float x) {
  return _mm512_set1_ps(x);
}
LUMINA_AVX512 V root(V a) {
  return _mm512_sqrt_ps(a);
}
// -a, the sign bit flipped (AVX-512F has no float xor).
LUMINA_AVX512 V neg(V a) {
  return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MIN)));
}
LUMINA_AVX512 V magnitude(V a) {  // std::fabs
  return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MAX)));
}
// std::max(a, b), which is (a < b ? b : a): VMAXPS(b, a) for every input, NaN included.
LUMINA_AVX512 V greater(V a, V b) {
  return _mm512_max_ps(b, a);
}
// where ? a : b, lane by lane.
LUMINA_AVX512 V pick(M where, V a, V b) {
  return _mm512_mask_blend_ps(where, b, a);
}
// The lanes whose int is non-zero.
LUMINA_AVX512 M nonZero(const int32_t* p) {
  const __m512i m = _mm512_load_si512(p);
  return _mm512_test_epi32_mask(m, m);
}
// -1 where `m` holds, 0 elsewhere, into an int lane array.
LUMINA_AVX512 void storeMask(int32_t* to, M m) {
  _mm512_store_si512(to, _mm512_maskz_mov_epi32(m, _mm512_set1_epi32(-1)));
}
#undef LUMINA_AVX512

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

[[gnu::target("avx512f")]] void resolveArithmetic16(const RayPacket& __restrict r, const LaneGather& __restrict g,
                                                    FrameLanes& __restrict f) {
  const V zero = _mm512_setzero_ps();
  const V t = load(g.t), dx = load(r.dirX), dy = load(r.dirY), dz = load(r.dirZ);
  const V ox = load(r.orgX), oy = load(r.orgY), oz = load(r.orgZ);
  const V px = add(ox, mul(dx, t)), py = add(oy, mul(dy, t)), pz = add(oz, mul(dz, t));
  const V dl = root(dot3(dx, dy, dz, dx, dy, dz));
  const V pm = greater(magnitude(px), greater(magnitude(py), magnitude(pz)));
  const V om = greater(magnitude(ox), greater(magnitude(oy), magnitude(oz)));
  const V es = greater(pm, greater(om, mul(t, dl)));
  const V sx = sub(px, load(g.cx)), sy = sub(py, load(g.cy)), sz = sub(pz, load(g.cz));
  const V sl = root(dot3(sx, sy, sz, sx, sy, sz));
  const M sphere = nonZero(g.sphere);
  const V ngx = pick(sphere, div(sx, sl), load(g.fx));
  const V ngy = pick(sphere, div(sy, sl), load(g.fy));
  const V ngz = pick(sphere, div(sz, sl), load(g.fz));
  const V u = load(r.u), v = load(r.v), w = sub(sub(splat(1.f), u), v);
  const V ix = add(add(mul(load(g.ax), w), mul(load(g.bx), u)), mul(load(g.qx), v));
  const V iy = add(add(mul(load(g.ay), w), mul(load(g.by), u)), mul(load(g.qy), v));
  const V iz = add(add(mul(load(g.az), w), mul(load(g.bz), u)), mul(load(g.qz), v));
  const V il = root(dot3(ix, iy, iz, ix, iy, iz));
  const M smooth = M(nonZero(g.smooth) & _mm512_cmp_ps_mask(il, zero, _CMP_GT_OQ) &
                     _mm512_cmp_ps_mask(il, splat(FLT_MAX), _CMP_LE_OQ));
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

[[gnu::target("avx512f")]] void branchDirections16(const FrameLanes& __restrict f, const float* __restrict ior,
                                                   BranchLanes& __restrict out) {
  const V one = splat(1.f), two = splat(2.f);
  const V dx = neg(load(f.vx)), dy = neg(load(f.vy)), dz = neg(load(f.vz));
  const V nx = load(f.nx), ny = load(f.ny), nz = load(f.nz);
  // reflect: d - n (2 (d.n)), then normalize.
  const V dn = dot3(dx, dy, dz, nx, ny, nz);
  const V twice = mul(two, dn);
  const V mx = sub(dx, mul(nx, twice)), my = sub(dy, mul(ny, twice)), mz = sub(dz, mul(nz, twice));
  const V ml = root(dot3(mx, my, mz, mx, my, mz));
  const V rx = div(mx, ml), ry = div(my, ml), rz = div(mz, ml);
  // refract: eta = from / to, cos_i = -d.n, k = 1 - eta^2 (1 - cos_i^2),
  // t = normalize(d eta + n (eta cos_i - sqrt(k))), total where k < 0.
  const M entering = nonZero(f.entering);
  const V index = _mm512_loadu_ps(ior);
  const V eta = div(pick(entering, one, index), pick(entering, index, one));
  const V cosI = neg(dn);
  const V k = sub(one, mul(mul(eta, eta), sub(one, mul(cosI, cosI))));
  const M total = _mm512_cmp_ps_mask(k, _mm512_setzero_ps(), _CMP_LT_OS);
  const V c = sub(mul(eta, cosI), root(k));
  const V qx = add(mul(dx, eta), mul(nx, c)), qy = add(mul(dy, eta), mul(ny, c)), qz = add(mul(dz, eta), mul(nz, c));
  const V ql = root(dot3(qx, qy, qz, qx, qy, qz));
  const V tx = pick(total, rx, div(qx, ql)), ty = pick(total, ry, div(qy, ql)), tz = pick(total, rz, div(qz, ql));
  _mm512_store_ps(out.rx, rx), _mm512_store_ps(out.ry, ry), _mm512_store_ps(out.rz, rz);
  _mm512_store_ps(out.tx, tx), _mm512_store_ps(out.ty, ty), _mm512_store_ps(out.tz, tz);
  storeMask(out.total, total);
  spawnOrigins16(f, rx, ry, rz, out.rox, out.roy, out.roz);
  spawnOrigins16(f, tx, ty, tz, out.tox, out.toy, out.toz);
}

}  // namespace lumina
