#pragma once
// Pcg32's step and float over 8 lanes of 64-bit state, in AVX-512 Foundation, for the
// AVX-512 kernel files that run PcgLanes (sampler_avx512.cpp, camera_avx512.cpp):
// sampler_avx2.cpp's arithmetic (the 64-bit product from 32-bit halves, the 24-bit
// outputs through a double), twice as wide, so the same bits as Pcg32. For files built
// for the baseline whose functions are marked for AVX-512 (it brings util/avx512.h first).
#include "util/avx512.h"  // first of the intrinsics: GCC 12's false warnings off
#include "render/sampler.h"

namespace lumina::avx512 {

// The multiplier's 32-bit halves, each in every 64-bit lane, as pcgTimes takes them, and
// the generators' increment.
struct PcgConstants {
  __m512i low, high, inc;
};
[[gnu::target("avx512f"), gnu::always_inline]] inline PcgConstants pcgConstants(uint64_t inc) {
  return {_mm512_set1_epi64(int64_t(Pcg32::kMultiplier & 0xffffffffu)),
          _mm512_set1_epi64(int64_t(Pcg32::kMultiplier >> 32)), _mm512_set1_epi64(int64_t(inc))};
}

// a times the multiplier, modulo 2^64.
[[gnu::target("avx512f"), gnu::always_inline]] inline __m512i pcgTimes(__m512i a, const PcgConstants& c) {
  const __m512i product = _mm512_mul_epu32(a, c.low);
  const __m512i cross =
      _mm512_add_epi64(_mm512_mul_epu32(_mm512_srli_epi64(a, 32), c.low), _mm512_mul_epu32(a, c.high));
  return _mm512_add_epi64(product, _mm512_slli_epi64(cross, 32));
}

// One Pcg32::uniform() of 8 lanes: advances `state`, returns the 8 floats.
[[gnu::target("avx512f"), gnu::always_inline]] inline __m256 pcgUniform8(__m512i& state, const PcgConstants& c) {
  const __m512i old = state;
  state = _mm512_add_epi64(pcgTimes(old, c), c.inc);
  const __m512i mask32 = _mm512_set1_epi64(0xffffffffLL);
  const __m512i xorshifted =
      _mm512_and_si512(_mm512_srli_epi64(_mm512_xor_si512(_mm512_srli_epi64(old, 18), old), 27), mask32);
  const __m512i rot = _mm512_srli_epi64(old, 59);
  const __m512i left = _mm512_and_si512(_mm512_sub_epi64(_mm512_set1_epi64(32), rot), _mm512_set1_epi64(31));
  const __m512i rotated = _mm512_and_si512(
      _mm512_or_si512(_mm512_srlv_epi64(xorshifted, rot), _mm512_sllv_epi64(xorshifted, left)), mask32);
  // (x >> 8) as a double: its bits ORed into 2^52's mantissa, less 2^52.
  const __m512i magic = _mm512_set1_epi64(0x4330000000000000LL);
  const __m512d wide = _mm512_sub_pd(_mm512_castsi512_pd(_mm512_or_si512(_mm512_srli_epi64(rotated, 8), magic)),
                                     _mm512_castsi512_pd(magic));
  return _mm256_mul_ps(_mm512_cvtpd_ps(wide), _mm256_set1_ps(1.f / 16777216.f));
}

}  // namespace lumina::avx512
