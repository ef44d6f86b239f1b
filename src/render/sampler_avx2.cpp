// PcgLanes::uniformPairs in AVX2: 4 lanes of 64-bit state to a register. AVX2 has no
// 64-bit product, so state * multiplier is put together from 32-bit halves (the low
// half's full product plus the cross terms shifted up, modulo 2^64 as uint64_t's). The
// 24-bit outputs become floats through a double (exact below 2^52), then times 2^-24 in
// float, as Pcg32::uniform computes them.
#include <immintrin.h>

#include "render/sampler.h"

namespace lumina {

namespace {

using U = __m256i;

[[gnu::target("avx2"), gnu::always_inline]] inline U times(U a, U low, U high) {
  const U product = _mm256_mul_epu32(a, low);
  const U cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), low), _mm256_mul_epu32(a, high));
  return _mm256_add_epi64(product, _mm256_slli_epi64(cross, 32));
}

// One Pcg32::uniform() of 4 lanes: advances `state`, returns the 4 floats.
[[gnu::target("avx2"), gnu::always_inline]] inline __m128 uniform4(U& state, U inc, U low, U high) {
  const U old = state;
  state = _mm256_add_epi64(times(old, low, high), inc);
  const U mask32 = _mm256_set1_epi64x(0xffffffffLL);
  const U xorshifted =
      _mm256_and_si256(_mm256_srli_epi64(_mm256_xor_si256(_mm256_srli_epi64(old, 18), old), 27), mask32);
  const U rot = _mm256_srli_epi64(old, 59);
  const U left = _mm256_and_si256(_mm256_sub_epi64(_mm256_set1_epi64x(32), rot), _mm256_set1_epi64x(31));
  const U rotated = _mm256_and_si256(
      _mm256_or_si256(_mm256_srlv_epi64(xorshifted, rot), _mm256_sllv_epi64(xorshifted, left)), mask32);
  // (x >> 8) as a double: its bits ORed into 2^52's mantissa, less 2^52.
  const U magic = _mm256_set1_epi64x(0x4330000000000000LL);
  const __m256d wide = _mm256_sub_pd(_mm256_castsi256_pd(_mm256_or_si256(_mm256_srli_epi64(rotated, 8), magic)),
                                     _mm256_castsi256_pd(magic));
  return _mm_mul_ps(_mm256_cvtpd_ps(wide), _mm_set1_ps(1.f / 16777216.f));
}

}  // namespace

[[gnu::target("avx2")]] void pcgUniformPairs16(PcgLanes& lanes, float* u1, float* u2) {
  const U low = _mm256_set1_epi64x(int64_t(Pcg32::kMultiplier & 0xffffffffu));
  const U high = _mm256_set1_epi64x(int64_t(Pcg32::kMultiplier >> 32));
  const U inc = _mm256_set1_epi64x(int64_t(lanes.inc));
  for (int k = 0; k < PcgLanes::N; k += 4) {
    U state = _mm256_load_si256(reinterpret_cast<const U*>(lanes.state + k));
    _mm_storeu_ps(u1 + k, uniform4(state, inc, low, high));
    _mm_storeu_ps(u2 + k, uniform4(state, inc, low, high));
    _mm256_store_si256(reinterpret_cast<U*>(lanes.state + k), state);
  }
}

}  // namespace lumina
