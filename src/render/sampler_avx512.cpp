// PcgLanes::uniformPairs in AVX-512 Foundation (render/pcg_avx512.h's step): 8 lanes of
// 64-bit state to a register. The same bits as the plain loop.
#include "render/pcg_avx512.h"  // first of the intrinsics: GCC 12's false warnings off

namespace lumina {

[[gnu::target("avx512f")]] void pcgUniformPairs16Avx512(PcgLanes& lanes, float* u1, float* u2) {
  const avx512::PcgConstants c = avx512::pcgConstants(lanes.inc);
  for (int k = 0; k < PcgLanes::N; k += 8) {
    __m512i state = _mm512_load_si512(lanes.state + k);
    _mm256_storeu_ps(u1 + k, avx512::pcgUniform8(state, c));
    _mm256_storeu_ps(u2 + k, avx512::pcgUniform8(state, c));
    _mm512_store_si512(lanes.state + k, state);
  }
}

}  // namespace lumina
