// sphereHitT16 (sphere_math.h): the ray/sphere roots of 16 rays in AVX-512 double, 8 to a
// register. Each step is sphereHitTPair's, in its order, with its comparisons' NaN
// behaviour; IEEE arithmetic gives the same bits at any width, and CMake builds Lumina
// with -ffp-contract=off, so no product is fused into an addition. Only the functions
// marked for AVX-512 use it, and the caller checks cpuHasAvx512f().
#include <cstdint>

#include "accel/sphere_math.h"
#include "util/avx512.h"

namespace lumina {

namespace {

using namespace avx512;
using D = __m512d;
using M = __mmask8;

// 8 floats from p, in double (exactly).
[[gnu::target("avx512f"), gnu::always_inline]] inline D widen(const float* p) {
  return _mm512_cvtps_pd(_mm256_loadu_ps(p));
}
[[gnu::target("avx512f"), gnu::always_inline]] inline D signBits(D a, __m512i sign) {
  return _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(a), sign));
}

// Lanes 0..7 of the pointers' arrays.
[[gnu::target("avx512f")]] void roots8(const Vec3d& center, double radius, const float* ox, const float* oy,
                                       const float* oz, const float* dx, const float* dy, const float* dz,
                                       const float* tnear, const float* tfar, double* t) {
  const __m512i sign = _mm512_set1_epi64(INT64_MIN);
  const D zero = _mm512_setzero_pd(), rr = _mm512_set1_pd(radius * radius), nan = _mm512_set1_pd(NAN);
  const D ocx = sub(widen(ox), _mm512_set1_pd(center.x));
  const D ocy = sub(widen(oy), _mm512_set1_pd(center.y));
  const D ocz = sub(widen(oz), _mm512_set1_pd(center.z));
  const D ddx = widen(dx), ddy = widen(dy), ddz = widen(dz);
  const D a = dot3(ddx, ddy, ddz, ddx, ddy, ddz);
  const D b = dot3(ocx, ocy, ocz, ddx, ddy, ddz);
  const D ba = div(b, a);
  const D px = sub(ocx, mul(ddx, ba)), py = sub(ocy, mul(ddy, ba)), pz = sub(ocz, mul(ddz, ba));
  const D disc = mul(a, sub(rr, dot3(px, py, pz, px, py, pz)));
  const M miss = _mm512_cmp_pd_mask(disc, zero, _CMP_LT_OS);
  if (miss == 0xff) {  // all eight pass the sphere by: no roots to find
    _mm512_storeu_pd(t, nan);
    return;
  }
  const D c = sub(dot3(ocx, ocy, ocz, ocx, ocy, ocz), rr);
  // copysign(sqrt(disc), b), and -b: sign bits moved by integer masks (exact).
  const D root = _mm512_castsi512_pd(_mm512_or_si512(
      _mm512_andnot_si512(sign, _mm512_castpd_si512(_mm512_sqrt_pd(disc))), _mm512_castpd_si512(signBits(b, sign))));
  const D minusB = _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(b), sign));
  const D q = sub(minusB, root);
  const D q0 = div(q, a);
  const D q1 = _mm512_mask_mov_pd(q0, _mm512_cmp_pd_mask(q, zero, _CMP_NEQ_UQ), div(c, q));
  const M swap = _mm512_cmp_pd_mask(q0, q1, _CMP_GT_OS);
  const D t0 = _mm512_mask_mov_pd(q0, swap, q1), t1 = _mm512_mask_mov_pd(q1, swap, q0);
  const D lo = widen(tnear), hi = widen(tfar);
  const M in0 = _mm512_cmp_pd_mask(t0, lo, _CMP_GE_OS) & _mm512_cmp_pd_mask(t0, hi, _CMP_LE_OS);
  const M in1 = _mm512_cmp_pd_mask(t1, lo, _CMP_GE_OS) & _mm512_cmp_pd_mask(t1, hi, _CMP_LE_OS);
  const D picked = _mm512_mask_mov_pd(_mm512_mask_mov_pd(nan, in1, t1), in0, t0);
  _mm512_storeu_pd(t, _mm512_mask_mov_pd(picked, miss, nan));
}

}  // namespace

[[gnu::target("avx512f")]] void sphereHitT16(const Vec3d& center, double radius, const float* ox, const float* oy,
                                             const float* oz, const float* dx, const float* dy, const float* dz,
                                             const float* tnear, const float* tfar, double* t) {
  for (int h = 0; h < 16; h += 8)
    roots8(center, radius, ox + h, oy + h, oz + h, dx + h, dy + h, dz + h, tnear + h, tfar + h, t + h);
}

}  // namespace lumina
