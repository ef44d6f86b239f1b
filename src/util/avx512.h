#pragma once
// For a file of AVX-512 kernels only (functions marked [[gnu::target("avx512f")]], called
// where cpuHasAvx512f()): the intrinsics, with GCC 12's false warnings about them off for
// the rest of the file. Its AVX-512 intrinsics start from _mm512_undefined_*(), which
// -Wuninitialized and -Wmaybe-uninitialized report at every use (GCC bug 105593, fixed
// in GCC 13).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>

#include <cstdint>
#include <type_traits>

namespace lumina::avx512 {

// Lane-wise IEEE arithmetic on 16 floats (__m512) or 8 doubles (__m512d), and dot()'s
// order for three components, (ax bx + ay by) + az bz: the kernels' building blocks.
template <class V>
constexpr bool kFloats = std::is_same_v<V, __m512>;
template <class V>
[[gnu::target("avx512f"), gnu::always_inline]] inline V add(V a, V b) {
  if constexpr (kFloats<V>)
    return _mm512_add_ps(a, b);
  else
    return _mm512_add_pd(a, b);
}
template <class V>
[[gnu::target("avx512f"), gnu::always_inline]] inline V sub(V a, V b) {
  if constexpr (kFloats<V>)
    return _mm512_sub_ps(a, b);
  else
    return _mm512_sub_pd(a, b);
}
template <class V>
[[gnu::target("avx512f"), gnu::always_inline]] inline V mul(V a, V b) {
  if constexpr (kFloats<V>)
    return _mm512_mul_ps(a, b);
  else
    return _mm512_mul_pd(a, b);
}
template <class V>
[[gnu::target("avx512f"), gnu::always_inline]] inline V div(V a, V b) {
  if constexpr (kFloats<V>)
    return _mm512_div_ps(a, b);
  else
    return _mm512_div_pd(a, b);
}
template <class V>
[[gnu::target("avx512f"), gnu::always_inline]] inline V dot3(V ax, V ay, V az, V bx, V by, V bz) {
  return add(add(mul(ax, bx), mul(ay, by)), mul(az, bz));
}

// Sixteen floats, and the C++ forms the kernels must match bit for bit (as util/avx2.h's).
#define LUMINA_AVX512 [[gnu::target("avx512f"), gnu::always_inline]] inline
LUMINA_AVX512 __m512 load(const float* p) {
  return _mm512_loadu_ps(p);
}
LUMINA_AVX512 __m512 splat(float x) {
  return _mm512_set1_ps(x);
}
LUMINA_AVX512 __m512 sqrt(__m512 a) {
  return _mm512_sqrt_ps(a);
}
// -a, the sign bit flipped (AVX-512F has no float xor).
LUMINA_AVX512 __m512 neg(__m512 a) {
  return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MIN)));
}
LUMINA_AVX512 __m512 abs(__m512 a) {  // std::fabs
  return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(INT32_MAX)));
}
// std::max(a, b), which is (a < b ? b : a): VMAXPS(b, a) for every input, NaN included.
LUMINA_AVX512 __m512 max(__m512 a, __m512 b) {
  return _mm512_max_ps(b, a);
}
// where ? a : b, lane by lane.
LUMINA_AVX512 __m512 pick(__mmask16 where, __m512 a, __m512 b) {
  return _mm512_mask_blend_ps(where, b, a);
}
// The lanes whose int is non-zero.
LUMINA_AVX512 __mmask16 nonZero(const int32_t* p) {
  const __m512i m = _mm512_loadu_si512(p);
  return _mm512_test_epi32_mask(m, m);
}
// -1 where `m` holds, 0 elsewhere, into 16 ints.
LUMINA_AVX512 void storeMask(int32_t* to, __mmask16 m) {
  _mm512_storeu_si512(to, _mm512_maskz_mov_epi32(m, _mm512_set1_epi32(-1)));
}
// Each lane's index, 0 to 15.
LUMINA_AVX512 __m512i laneIndices() {
  return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}
// Two halves of 8 floats as one register of 16, `lo` in lanes 0-7 (AVX-512F has no
// 256-bit float insert of its own).
LUMINA_AVX512 __m512 joinHalves(__m256 lo, __m256 hi) {
  return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(lo)), _mm256_castps_pd(hi), 1));
}
#undef LUMINA_AVX512

}  // namespace lumina::avx512
