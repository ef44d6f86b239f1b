#pragma once
// For a file of AVX2 kernels only (functions marked [[gnu::target("avx2")]], called where
// cpuHasAvx2()): lane-wise IEEE arithmetic on 8 floats, and the C++ forms the kernels
// must match bit for bit (dot()'s order, std::max, unary minus, the ternary).
#include <immintrin.h>

namespace lumina::avx2 {

using V = __m256;

#define LUMINA_AVX2 [[gnu::target("avx2"), gnu::always_inline]] inline
LUMINA_AVX2 V load(const float* p) {
  return _mm256_load_ps(p);
}
LUMINA_AVX2 V splat(float x) {
  return _mm256_set1_ps(x);
}
LUMINA_AVX2 V add(V a, V b) {
  return _mm256_add_ps(a, b);
}
LUMINA_AVX2 V sub(V a, V b) {
  return _mm256_sub_ps(a, b);
}
LUMINA_AVX2 V mul(V a, V b) {
  return _mm256_mul_ps(a, b);
}
LUMINA_AVX2 V div(V a, V b) {
  return _mm256_div_ps(a, b);
}
LUMINA_AVX2 V sqrt(V a) {
  return _mm256_sqrt_ps(a);
}
LUMINA_AVX2 V dot3(V ax, V ay, V az, V bx, V by, V bz) {
  return add(add(mul(ax, bx), mul(ay, by)), mul(az, bz));
}
LUMINA_AVX2 V neg(V a) {
  return _mm256_xor_ps(a, splat(-0.f));
}  // -a: the sign bit flipped
LUMINA_AVX2 V abs(V a) {
  return _mm256_andnot_ps(splat(-0.f), a);
}  // std::fabs
// std::max(a, b), which is (a < b ? b : a): MAXPS(b, a) for every input, NaN included.
LUMINA_AVX2 V max(V a, V b) {
  return _mm256_max_ps(b, a);
}
// where ? a : b, lane by lane (`where` all ones or all zeros per lane).
LUMINA_AVX2 V pick(V where, V a, V b) {
  return _mm256_blendv_ps(b, a, where);
}
// All ones where the int lane is non-zero.
LUMINA_AVX2 V nonZero(const int* p) {
  const __m256i m = _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
  const __m256i z = _mm256_setzero_si256();
  return _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_cmpeq_epi32(m, z), z));
}
#undef LUMINA_AVX2

}  // namespace lumina::avx2
