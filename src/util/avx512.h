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

}  // namespace lumina::avx512
