// shadowTestLanes (light_lanes.h) in AVX2, 8 lanes to a register: each step is the SSE2
// form's, in its order, with its comparisons' NaN behaviour (SSE2's cmpnle is
// _CMP_NLE_US; the quiet _CMP_NLE_UQ gives the same mask), so
// every live lane gets the same bits (tests/render/light_lanes_test.cpp). Only where
// cpuHasAvx2() (util/cpu.h).
#include <cstdint>

#include "render/light_lanes.h"
#include "util/avx2.h"

namespace lumina {

namespace {

// specularPower16's rule (light_lanes_avx512.cpp) over 8 lanes, one exponent at a time:
// lanes that share a whole exponent squared together in double, 4 lanes to a register,
// wholePower's products in its order; lanes of any other exponent one by one through
// specularPower (lane for lane the same bits either way).
[[gnu::target("avx2")]] void specularPower8(const float* nh, const float* shininess, const int* ok, float* power) {
  using namespace avx2;
  const V x = load(nh), exponents = load(shininess);
  const __m256d base0[2] = {_mm256_cvtps_pd(_mm256_castps256_ps128(x)), _mm256_cvtps_pd(_mm256_extractf128_ps(x, 1))};
  V out = _mm256_setzero_ps();
  int slow = 0;
  for (int left = _mm256_movemask_ps(nonZero(ok)); left;) {
    const int first = __builtin_ctz(unsigned(left));
    const float s = shininess[first];
    // The first lane always, so that a NaN exponent (equal to nothing) still leaves.
    const V sameLanes = _mm256_cmp_ps(exponents, splat(s), _CMP_EQ_OQ);
    const int same = (_mm256_movemask_ps(sameLanes) & left) | (1 << first);
    left &= ~same;
    if (!wholeExponent(s)) {
      slow |= same;
      continue;
    }
    // specularPower's cut, in float as there, first: where it takes every lane of this
    // exponent, no squaring (specularPower16's rule).
    const V cut = _mm256_cmp_ps(mul(splat(s), sub(splat(1.f), x)), splat(kSpecularExponentCut), _CMP_GT_OS);
    if ((same & ~_mm256_movemask_ps(cut)) == 0) continue;
    __m256d base[2] = {base0[0], base0[1]};
    __m256d result[2] = {_mm256_set1_pd(1.0), _mm256_set1_pd(1.0)};
    for (uint32_t n = uint32_t(s);;) {
      if (n & 1) {
        result[0] = _mm256_mul_pd(result[0], base[0]);
        result[1] = _mm256_mul_pd(result[1], base[1]);
      }
      n >>= 1;
      if (n == 0) break;
      base[0] = _mm256_mul_pd(base[0], base[0]);
      base[1] = _mm256_mul_pd(base[1], base[1]);
    }
    const V p = _mm256_set_m128(_mm256_cvtpd_ps(result[1]), _mm256_cvtpd_ps(result[0]));
    // The lanes of this exponent take p, but where the cut takes them.
    const V mine = _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_and_si256(_mm256_set1_epi32(same), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)),
                           _mm256_setzero_si256()));
    out = _mm256_blendv_ps(out, _mm256_andnot_ps(cut, p), mine);
  }
  _mm256_storeu_ps(power, out);
  for (int m = slow; m; m &= m - 1) {
    const int k = __builtin_ctz(unsigned(m));
    power[k] = specularPower(nh[k], shininess[k]);
  }
}

}  // namespace

[[gnu::target("avx2")]] int shadowTestLanes8(const FrameLanes& __restrict f, const Light& light,
                                             RayPacket& __restrict rays, ColorLanes& __restrict contribution,
                                             LightTerms* __restrict terms, int* __restrict live) {
  using namespace avx2;
  constexpr int N = FrameLanes::N;
  const bool point = light.type != LightType::Directional;
  const Color base = light.radiance();
  const V zero = _mm256_setzero_ps();
  LaneTerms v;
  alignas(32) float nh[N];
  alignas(32) int ok[N];
  for (int h = 0; h < N; h += 8) {
    const V lit = nonZero(f.lit + h);
    if (_mm256_movemask_ps(lit) == 0) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(ok + h), _mm256_setzero_si256());
      continue;
    }
    const V px = load(f.px + h), py = load(f.py + h), pz = load(f.pz + h);
    V x, y, z, d, r = splat(base.x), gG = splat(base.y), gB = splat(base.z), valid = lit;
    if (point) {
      x = sub(splat(light.position.x), px);
      y = sub(splat(light.position.y), py);
      z = sub(splat(light.position.z), pz);
      d = sqrt(dot3(x, y, z, x, y, z));
      x = div(x, d);
      y = div(y, d);
      z = div(z, d);
      const V att = div(splat(1.f), add(add(splat(light.falloff.x), mul(splat(light.falloff.y), d)),
                                        mul(mul(splat(light.falloff.z), d), d)));
      r = mul(r, att);
      gG = mul(gG, att);
      gB = mul(gB, att);
      valid = _mm256_and_ps(valid, _mm256_cmp_ps(d, zero, _CMP_GT_OS));
    } else {
      x = splat(-light.direction.x);
      y = splat(-light.direction.y);
      z = splat(-light.direction.z);
      d = splat(INFINITY);
    }
    const V nx = load(f.nx + h), ny = load(f.ny + h), nz = load(f.nz + h);
    const V facing = dot3(load(f.gx + h), load(f.gy + h), load(f.gz + h), x, y, z);
    const V cosine = dot3(nx, ny, nz, x, y, z);
    const V hx = add(x, load(f.vx + h)), hy = add(y, load(f.vy + h)), hz = add(z, load(f.vz + h));
    const V hl = sqrt(dot3(hx, hy, hz, hx, hy, hz));
    const V c = dot3(nx, ny, nz, div(hx, hl), div(hy, hl), div(hz, hl));
    // shadowTest's rejections, negated (not-less-or-equal), so that NaN lanes go the same way.
    valid = _mm256_and_ps(
        valid, _mm256_and_ps(_mm256_cmp_ps(facing, zero, _CMP_NLE_UQ), _mm256_cmp_ps(cosine, zero, _CMP_NLE_UQ)));
    _mm256_store_ps(v.nl + h, cosine);
    _mm256_store_ps(nh + h, _mm256_and_ps(_mm256_cmp_ps(zero, c, _CMP_LT_OS), c));  // std::max(0.f, c)
    _mm256_store_ps(v.rR + h, r);
    _mm256_store_ps(v.rG + h, gG);
    _mm256_store_ps(v.rB + h, gB);
    _mm256_store_ps(reinterpret_cast<float*>(ok + h), valid);
    // The shadow ray, as spawnRayInto: offset along sp.ng toward the light's side.
    const V ox = load(f.ox + h), oy = load(f.oy + h), oz = load(f.oz + h), eps = load(f.eps + h);
    const V e = pick(_mm256_cmp_ps(dot3(x, y, z, ox, oy, oz), zero, _CMP_GE_OS), eps, neg(eps));
    _mm256_store_ps(rays.orgX + h, add(px, mul(ox, e)));
    _mm256_store_ps(rays.orgY + h, add(py, mul(oy, e)));
    _mm256_store_ps(rays.orgZ + h, add(pz, mul(oz, e)));
    _mm256_store_ps(rays.dirX + h, x);
    _mm256_store_ps(rays.dirY + h, y);
    _mm256_store_ps(rays.dirZ + h, z);
    _mm256_store_ps(rays.tnear + h, zero);
    _mm256_store_ps(rays.tfar + h, d);
  }
  for (int h = 0; h < N; h += 8) specularPower8(nh + h, f.shininess + h, ok + h, v.power + h);
  int count = 0;
  for (int h = 0; h < N; h += 8) {
    const V valid = load(reinterpret_cast<const float*>(ok + h));
    if (_mm256_movemask_ps(valid) == 0) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(live + h), _mm256_setzero_si256());
      continue;
    }
    const V n = load(v.nl + h), s = load(v.power + h);
    const V tR = mul(add(mul(load(f.kdR + h), n), mul(load(f.ksR + h), s)), load(v.rR + h));
    const V tG = mul(add(mul(load(f.kdG + h), n), mul(load(f.ksG + h), s)), load(v.rG + h));
    const V tB = mul(add(mul(load(f.kdB + h), n), mul(load(f.ksB + h), s)), load(v.rB + h));
    _mm256_store_ps(contribution.r + h, tR);
    _mm256_store_ps(contribution.g + h, tG);
    _mm256_store_ps(contribution.b + h, tB);
    const V on = _mm256_and_ps(
        valid, _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(tR, zero, _CMP_NLE_UQ), _mm256_cmp_ps(tG, zero, _CMP_NLE_UQ)),
                            _mm256_cmp_ps(tB, zero, _CMP_NLE_UQ)));
    _mm256_storeu_ps(reinterpret_cast<float*>(live + h), on);
    count += __builtin_popcount(unsigned(_mm256_movemask_ps(on)));
  }
  if (terms) splitTerms(f, v, live, terms);
  return count;
}

}  // namespace lumina
