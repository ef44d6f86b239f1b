#pragma once
// Analytic ray/sphere, shared by the reference intersector (in float or double) and the
// Embree user geometry (in double).
#include <emmintrin.h>

#include <cmath>

#include "math/vec.h"

namespace lumina {

// Nearest root t of |o + t d - c| = r with t in [tnear, tfar], or NaN.
// r^2 - |oc - (b/a) d|^2 is the discriminant over a, computed without subtracting two
// large, nearly equal terms (Ray Tracing Gems, ch. 7); the second root comes from
// Vieta's formula (t0 t1 = c/a) so neither root suffers cancellation.
template <typename T>
T sphereHitT(const Vec3<T>& center, T radius, const Vec3<T>& o, const Vec3<T>& d, T tnear, T tfar) {
  const Vec3<T> oc = o - center;
  const T a = dot(d, d);
  const T b = dot(oc, d);
  const Vec3<T> perp = oc - d * (b / a);
  const T disc = a * (radius * radius - dot(perp, perp));
  if (disc < T(0)) return T(NAN);
  const T c = dot(oc, oc) - radius * radius;
  const T q = -b - std::copysign(std::sqrt(disc), b);
  T t0 = q / a, t1 = (q != T(0)) ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 >= tnear && t0 <= tfar) return t0;
  if (t1 >= tnear && t1 <= tfar) return t1;
  return T(NAN);
}

// sphereHitT<double> for two rays at once (lane k: o*[k], d*[k], ...) in SSE2, with its
// order of operations and its NaN cases, so each lane is the same bits (tested): the
// Embree callbacks' chain of two divisions and a square root, at half the cost per ray.
inline void sphereHitTPair(const Vec3d& center, double radius, const double* ox, const double* oy, const double* oz,
                           const double* dx, const double* dy, const double* dz, const double* tnear,
                           const double* tfar, double* t) {
  const auto dot3 = [](__m128d ax, __m128d ay, __m128d az, __m128d bx, __m128d by, __m128d bz) {
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(ax, bx), _mm_mul_pd(ay, by)), _mm_mul_pd(az, bz));
  };
  const auto select = [](__m128d mask, __m128d a, __m128d b) {
    return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
  };
  const __m128d sign = _mm_set1_pd(-0.0), zero = _mm_setzero_pd(), rr = _mm_set1_pd(radius * radius);
  const __m128d ocx = _mm_sub_pd(_mm_loadu_pd(ox), _mm_set1_pd(center.x));
  const __m128d ocy = _mm_sub_pd(_mm_loadu_pd(oy), _mm_set1_pd(center.y));
  const __m128d ocz = _mm_sub_pd(_mm_loadu_pd(oz), _mm_set1_pd(center.z));
  const __m128d ddx = _mm_loadu_pd(dx), ddy = _mm_loadu_pd(dy), ddz = _mm_loadu_pd(dz);
  const __m128d a = dot3(ddx, ddy, ddz, ddx, ddy, ddz);
  const __m128d b = dot3(ocx, ocy, ocz, ddx, ddy, ddz);
  const __m128d ba = _mm_div_pd(b, a);
  const __m128d px = _mm_sub_pd(ocx, _mm_mul_pd(ddx, ba)), py = _mm_sub_pd(ocy, _mm_mul_pd(ddy, ba)),
                pz = _mm_sub_pd(ocz, _mm_mul_pd(ddz, ba));
  const __m128d disc = _mm_mul_pd(a, _mm_sub_pd(rr, dot3(px, py, pz, px, py, pz)));
  const __m128d miss = _mm_cmplt_pd(disc, zero);
  const __m128d nan = _mm_set1_pd(NAN);
  if (_mm_movemask_pd(miss) == 3) {  // both pass the sphere by: no roots to find
    _mm_storeu_pd(t, nan);
    return;
  }
  const __m128d c = _mm_sub_pd(dot3(ocx, ocy, ocz, ocx, ocy, ocz), rr);
  const __m128d root = _mm_or_pd(_mm_andnot_pd(sign, _mm_sqrt_pd(disc)), _mm_and_pd(sign, b));  // copysign
  const __m128d q = _mm_sub_pd(_mm_xor_pd(b, sign), root);
  const __m128d q0 = _mm_div_pd(q, a);
  const __m128d q1 = select(_mm_cmpneq_pd(q, zero), _mm_div_pd(c, q), q0);
  const __m128d swap = _mm_cmpgt_pd(q0, q1);
  const __m128d t0 = select(swap, q1, q0), t1 = select(swap, q0, q1);
  const __m128d lo = _mm_loadu_pd(tnear), hi = _mm_loadu_pd(tfar);
  const __m128d in0 = _mm_and_pd(_mm_cmpge_pd(t0, lo), _mm_cmple_pd(t0, hi));
  const __m128d in1 = _mm_and_pd(_mm_cmpge_pd(t1, lo), _mm_cmple_pd(t1, hi));
  _mm_storeu_pd(t, select(miss, nan, select(in0, t0, select(in1, t1, nan))));
}

// sphereHitT<double> for 16 rays given in float (lane k: ox[k], ...), as Embree's packet
// callbacks hold them, in AVX-512 (sphere_avx512.cpp), 8 lanes to a register: the pair
// form's operations in its order, so each lane is sphereHitT<double>'s bits (tested).
// Every lane is computed; t[k] is NaN for a miss. Only where cpuHasAvx512f() (util/cpu.h).
void sphereHitT16(const Vec3d& center, double radius, const float* ox, const float* oy, const float* oz,
                  const float* dx, const float* dy, const float* dz, const float* tnear, const float* tfar, double* t);

}  // namespace lumina
