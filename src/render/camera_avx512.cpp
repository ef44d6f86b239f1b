// A block's camera sample in AVX-512: BlockSampler::sample's jitter (pcg_avx512.h's
// generator), the pixel positions traceSample adds it to, and cameraDirections8's
// directions, 16 lanes to a register with no arrays between them. Each step is the
// scalar's, in its order (-ffp-contract=off), so the same bits as the three apart.
#include "util/avx512.h"  // first of the intrinsics: GCC 12's false warnings off
#include "render/camera.h"
#include "render/pcg_avx512.h"

namespace lumina {

[[gnu::target("avx512f")]] void cameraSampleDirections16(PcgLanes& rng, const BlockCells& cells, int first, int count,
                                                         const int* xs, const int* ys, int n, const Vec3f& f,
                                                         const Vec3f& r, const Vec3f& u, float width, float height,
                                                         CameraDirections16* out) {
  using namespace avx512;
  using V = __m512;
  const PcgConstants c = pcgConstants(rng.inc);
  __m512i low = _mm512_load_si512(rng.state), high = _mm512_load_si512(rng.state + 8);
  // Lanes n..15 take lane n - 1's pixel, as generatePrimed's clamp (their generators
  // are lane n - 1's, so their jitter is too).
  const __m512i lane = _mm512_min_epi32(laneIndices(), _mm512_set1_epi32(n - 1));
  const __mmask16 filled = __mmask16(n >= 16 ? 0xffffu : (1u << n) - 1u);
  const V x0 = _mm512_cvtepi32_ps(_mm512_permutexvar_epi32(lane, _mm512_maskz_loadu_epi32(filled, xs)));
  const V y0 = _mm512_cvtepi32_ps(_mm512_permutexvar_epi32(lane, _mm512_maskz_loadu_epi32(filled, ys)));
  const V two = splat(2.f), one = splat(1.f), cell = splat(cells.size);
  // The samples' chains are independent but for the generators' steps, so the
  // divisions and square roots of one overlap the next's (one sample at a time, each
  // waited on its own chain's latency).
  for (int j = 0; j < count; ++j) {
    const int i = first + j;
    // Each lane's two uniforms in order, as PcgLanes::uniformPairs: u1, then u2.
    const __m256 u1Low = pcgUniform8(low, c), u2Low = pcgUniform8(low, c);
    const __m256 u1High = pcgUniform8(high, c), u2High = pcgUniform8(high, c);
    const V dx = mul(add(splat(float(i % cells.grid)), joinHalves(u1Low, u1High)), cell);
    const V dy = mul(add(splat(float(i / cells.grid)), joinHalves(u2Low, u2High)), cell);
    const V sx = sub(div(mul(two, add(x0, dx)), splat(width)), one);
    const V sy = sub(one, div(mul(two, add(y0, dy)), splat(height)));
    const V x = add(add(splat(f.x), mul(splat(r.x), sx)), mul(splat(u.x), sy));
    const V y = add(add(splat(f.y), mul(splat(r.y), sx)), mul(splat(u.y), sy));
    const V z = add(add(splat(f.z), mul(splat(r.z), sx)), mul(splat(u.z), sy));
    const V len = sqrt(dot3(x, y, z, x, y, z));
    _mm512_store_ps(out[j].x, div(x, len));
    _mm512_store_ps(out[j].y, div(y, len));
    _mm512_store_ps(out[j].z, div(z, len));
  }
  _mm512_store_si512(rng.state, low);
  _mm512_store_si512(rng.state + 8, high);
}

}  // namespace lumina
