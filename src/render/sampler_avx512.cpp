// PcgLanes::uniformPairs in AVX-512 Foundation: 8 lanes of 64-bit state to a register,
// with sampler_avx2.cpp's arithmetic (the 64-bit product from 32-bit halves, the 24-bit
// outputs through a double), twice as wide. The same bits as the plain loop.
#include "render/sampler.h"
#include "util/avx512.h"  // first of the intrinsics: GCC 12's false warnings off

namespace lumina {

namespace {

using U = __m512i;

[[gnu::target("avx512f"), gnu::always_inline]] inline U times(U a, U low, U high) {
  const U product = _mm512_mul_epu32(a, low);
  const U cross = _mm512_add_epi64(_mm512_mul_epu32(_mm512_srli_epi64(a, 32), low), _mm512_mul_epu32(a, high));
  return _mm512_add_epi64(product, _mm512_slli_epi64(cross, 32));
}

// One Pcg32::uniform() of 8 lanes: advances `state`, returns the 8 floats.
[[gnu::target("avx512f"), gnu::always_inline]] inline __m256 uniform8(U& state, U inc, U low, U high) {
  const U old = state;
  state = _mm512_add_epi64(times(old, low, high), inc);
  const U mask32 = _mm512_set1_epi64(0xffffffffLL);
  const U xorshifted =
      _mm512_and_si512(_mm512_srli_epi64(_mm512_xor_si512(_mm512_srli_epi64(old, 18), old), 27), mask32);
  const U rot = _mm512_srli_epi64(old, 59);
  const U left = _mm512_and_si512(_mm512_sub_epi64(_mm512_set1_epi64(32), rot), _mm512_set1_epi64(31));
  const U rotated = _mm512_and_si512(
      _mm512_or_si512(_mm512_srlv_epi64(xorshifted, rot), _mm512_sllv_epi64(xorshifted, left)), mask32);
  // (x >> 8) as a double: its bits ORed into 2^52's mantissa, less 2^52.
  const U magic = _mm512_set1_epi64(0x4330000000000000LL);
  const __m512d wide = _mm512_sub_pd(_mm512_castsi512_pd(_mm512_or_si512(_mm512_srli_epi64(rotated, 8), magic)),
                                     _mm512_castsi512_pd(magic));
  return _mm256_mul_ps(_mm512_cvtpd_ps(wide), _mm256_set1_ps(1.f / 16777216.f));
}

}  // namespace

[[gnu::target("avx512f")]] void pcgUniformPairs16Avx512(PcgLanes& lanes, float* u1, float* u2) {
  const U low = _mm512_set1_epi64(int64_t(Pcg32::kMultiplier & 0xffffffffu));
  const U high = _mm512_set1_epi64(int64_t(Pcg32::kMultiplier >> 32));
  const U inc = _mm512_set1_epi64(int64_t(lanes.inc));
  for (int k = 0; k < PcgLanes::N; k += 8) {
    U state = _mm512_load_si512(lanes.state + k);
    _mm256_storeu_ps(u1 + k, uniform8(state, inc, low, high));
    _mm256_storeu_ps(u2 + k, uniform8(state, inc, low, high));
    _mm512_store_si512(lanes.state + k, state);
  }
}

}  // namespace lumina
