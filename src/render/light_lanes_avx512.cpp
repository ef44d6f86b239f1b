// shadowTestLanes (light_lanes.h) in AVX-512: one register holds all 16 lanes. Each
// step is the SSE2 form's, in its order: IEEE additions, products, quotients and square
// roots give the same bits at any width, and CMake builds Lumina with
// -ffp-contract=off, so no product is fused into an addition here either. Only the
// functions marked for AVX-512 use it; everything they call is built for the baseline,
// so no AVX-512 code reaches a CPU without it (the caller checks cpuHasAvx512f()).
#include <cstdint>

#include "render/light_lanes.h"
#include "util/avx512.h"

namespace lumina {

namespace {

using namespace avx512;
using V = __m512;
using M = __mmask16;

// specularPower's rule over 16 lanes, one exponent at a time: the lanes that share a
// whole exponent are squared together in double, 8 lanes to a register, wholePower's
// products in its order; lanes of any other exponent go one by one through
// specularPower (lane for lane the same bits either way). A packet mixes exponents where
// it straddles materials (the ground and the bunny, a sphere's rim, reflection packets);
// the whole packet went four lanes at a time to specularPower4 then. Measured neutral on
// the showcase (0.985 of the time, inside the noise), kept as the one rule for any mix.
[[gnu::target("avx512f")]] void specularPower16(const float* nh, const float* shininess, M ask, float* power) {
  const V x = load(nh), exponents = load(shininess);
  const __m512d base0[2] = {_mm512_cvtps_pd(_mm512_castps512_ps256(x)),
                            _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(x), 1)))};
  V out = _mm512_setzero_ps();
  M slow = 0;
  for (M left = ask; left;) {
    const int first = __builtin_ctz(unsigned(left));
    const float s = shininess[first];
    // The first lane always, so that a NaN exponent (equal to nothing) still leaves.
    const M same = M((_mm512_cmp_ps_mask(exponents, splat(s), _CMP_EQ_OQ) & left) | (1u << first));
    left &= M(~same);
    if (!wholeExponent(s)) {
      slow |= same;
      continue;
    }
    // specularPower's cut, in float as there, first: shiny materials' lanes mostly fall
    // under it, and where all of them do, the squaring is skipped.
    const M cut = _mm512_cmp_ps_mask(mul(splat(s), sub(splat(1.f), x)), splat(kSpecularExponentCut), _CMP_GT_OS);
    if (!(same & ~cut)) continue;
    __m512d base[2] = {base0[0], base0[1]};
    __m512d result[2] = {_mm512_set1_pd(1.0), _mm512_set1_pd(1.0)};
    for (uint32_t n = uint32_t(s);;) {
      if (n & 1) {
        result[0] = _mm512_mul_pd(result[0], base[0]);
        result[1] = _mm512_mul_pd(result[1], base[1]);
      }
      n >>= 1;
      if (n == 0) break;
      base[0] = _mm512_mul_pd(base[0], base[0]);
      base[1] = _mm512_mul_pd(base[1], base[1]);
    }
    const __m256 lo = _mm512_cvtpd_ps(result[0]), hi = _mm512_cvtpd_ps(result[1]);
    out = _mm512_mask_mov_ps(out, M(same & ~cut), joinHalves(lo, hi));
  }
  _mm512_storeu_ps(power, out);
  for (M m = slow; m; m &= M(m - 1)) {
    const int k = __builtin_ctz(unsigned(m));
    power[k] = specularPower(nh[k], shininess[k]);
  }
}

}  // namespace

[[gnu::target("avx512f")]] int shadowTestLanes512(const FrameLanes& __restrict f, const Light& light,
                                                  RayPacket& __restrict rays, ColorLanes& __restrict contribution,
                                                  LightTerms* __restrict terms, int* __restrict live) {
  const __m512i litBits = _mm512_loadu_si512(f.lit);
  const M lit = _mm512_test_epi32_mask(litBits, litBits);
  if (!lit) {
    _mm512_storeu_si512(live, _mm512_setzero_si512());
    return 0;
  }
  const V zero = _mm512_setzero_ps();
  const Color base = light.radiance();
  const V px = load(f.px), py = load(f.py), pz = load(f.pz);
  V x, y, z, d, r = splat(base.x), gG = splat(base.y), gB = splat(base.z);
  M valid = lit;
  if (light.type != LightType::Directional) {
    x = sub(splat(light.position.x), px);
    y = sub(splat(light.position.y), py);
    z = sub(splat(light.position.z), pz);
    d = _mm512_sqrt_ps(dot3(x, y, z, x, y, z));
    x = div(x, d);
    y = div(y, d);
    z = div(z, d);
    // Without falloff (the default {1, 0, 0}) the attenuation 1 / (1 + 0 d + 0 d d) is
    // exactly 1 wherever d is finite, so its division is left out. Where d is not, the
    // formula's NaN never shows: an infinite d makes the direction 0 and n.l 0, so no
    // shadow ray (tests/render/light_lanes_test.cpp holds such a lane to shadowTest); a
    // NaN d makes n.l and the term NaN whatever the attenuation.
    const bool none = light.falloff.x == 1.f && light.falloff.y == 0.f && light.falloff.z == 0.f;
    if (!none) {
      const V att = div(splat(1.f), add(add(splat(light.falloff.x), mul(splat(light.falloff.y), d)),
                                        mul(mul(splat(light.falloff.z), d), d)));
      r = mul(r, att);
      gG = mul(gG, att);
      gB = mul(gB, att);
    }
    valid &= _mm512_cmp_ps_mask(d, zero, _CMP_GT_OS);
  } else {
    x = splat(-light.direction.x);
    y = splat(-light.direction.y);
    z = splat(-light.direction.z);
    d = splat(INFINITY);
  }
  const V nx = load(f.nx), ny = load(f.ny), nz = load(f.nz);
  const V facing = dot3(load(f.gx), load(f.gy), load(f.gz), x, y, z);
  const V cosine = dot3(nx, ny, nz, x, y, z);
  const V hx = add(x, load(f.vx)), hy = add(y, load(f.vy)), hz = add(z, load(f.vz));
  const V hl = _mm512_sqrt_ps(dot3(hx, hy, hz, hx, hy, hz));
  const V c = dot3(nx, ny, nz, div(hx, hl), div(hy, hl), div(hz, hl));
  // shadowTest's rejections, negated (not-less-or-equal), so that NaN lanes go the same way.
  valid &= _mm512_cmp_ps_mask(facing, zero, _CMP_NLE_US) & _mm512_cmp_ps_mask(cosine, zero, _CMP_NLE_US);
  LaneTerms v;
  _mm512_store_ps(v.nl, cosine);
  _mm512_store_ps(v.rR, r);
  _mm512_store_ps(v.rG, gG);
  _mm512_store_ps(v.rB, gB);
  alignas(64) float nh[kPacketLanes];
  _mm512_store_ps(nh, _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(zero, c, _CMP_LT_OS), c));  // std::max(0.f, c)
  // The shadow ray, as spawnRayInto: offset along sp.ng toward the light's side.
  const V ox = load(f.ox), oy = load(f.oy), oz = load(f.oz), eps = load(f.eps);
  const M up = _mm512_cmp_ps_mask(dot3(x, y, z, ox, oy, oz), zero, _CMP_GE_OS);
  const V e = pick(up, eps, neg(eps));
  _mm512_store_ps(rays.orgX, add(px, mul(ox, e)));
  _mm512_store_ps(rays.orgY, add(py, mul(oy, e)));
  _mm512_store_ps(rays.orgZ, add(pz, mul(oz, e)));
  _mm512_store_ps(rays.dirX, x);
  _mm512_store_ps(rays.dirY, y);
  _mm512_store_ps(rays.dirZ, z);
  _mm512_store_ps(rays.tnear, zero);
  _mm512_store_ps(rays.tfar, d);
  specularPower16(nh, f.shininess, valid, v.power);
  // The term per channel, (kd n.l + ks power) radiance; a lane is live where some
  // channel is above zero (or NaN, as in shadowTest).
  const V n = load(v.nl), s = load(v.power);
  const V tR = mul(add(mul(load(f.kdR), n), mul(load(f.ksR), s)), r);
  const V tG = mul(add(mul(load(f.kdG), n), mul(load(f.ksG), s)), gG);
  const V tB = mul(add(mul(load(f.kdB), n), mul(load(f.ksB), s)), gB);
  _mm512_store_ps(contribution.r, tR);
  _mm512_store_ps(contribution.g, tG);
  _mm512_store_ps(contribution.b, tB);
  const M on = valid & (_mm512_cmp_ps_mask(tR, zero, _CMP_NLE_US) | _mm512_cmp_ps_mask(tG, zero, _CMP_NLE_US) |
                        _mm512_cmp_ps_mask(tB, zero, _CMP_NLE_US));
  _mm512_storeu_si512(live, _mm512_maskz_mov_epi32(on, _mm512_set1_epi32(-1)));
  if (terms) splitTerms(f, v, live, terms);
  return __builtin_popcount(unsigned(on));
}

}  // namespace lumina
