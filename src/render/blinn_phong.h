#pragma once
// The Blinn-Phong term of one light: kd max(0, n.l) + ks max(0, n.h)^shininess, times the
// light's radiance, with h the normalized halfway vector of l and v.
#include <emmintrin.h>

#include <cmath>
#include <cstdint>

#include "math/vec.h"
#include "scene/scene.h"

namespace lumina {

// (n.h)^s is skipped, as 0, where it is certainly under kSpecularFloor: since
// ln x <= x - 1, x^s = e^(s ln x) <= e^(-s (1 - x)), so s (1 - x) > 17 gives x^s < 4.2e-8.
// Shiny materials (s in the hundreds) skip the pow for most points. The error is under
// 4.2e-8 * ks * radiance per light: below float's resolution of a pixel value near 1,
// and far below half's (EXR's default).
constexpr float kSpecularExponentCut = 17.f;
constexpr float kSpecularFloor = 4.2e-8f;  // > e^-17

// x^n for a whole n >= 1, by squaring in double. x is a float, so x^2 is exact in double
// and every later product carries a relative error of at most 2^-53; the at most 32
// products of an n below 2^16 leave the result within 2^-48 of x^n before it is rounded
// to float, so it is the correctly rounded x^n except within 2^-48 of a rounding tie
// (none in 12M samples against powl; glibc's powf, whose error bound is 0.82 ulp, is
// off by one ulp on 0.07% to 0.5% of them). In a throughput loop it takes 0.4 (s = 8) to
// 0.94 (s = 300) of powf's time.
inline float wholePower(float x, uint32_t n) {
  double base = x, result = 1.0;
  for (;;) {
    if (n & 1) result *= base;
    n >>= 1;
    if (n == 0) return float(result);
    base *= base;
  }
}
constexpr float kMaxWholeShininess = 65536.f;

// Whether wholePower takes exponent s: a whole number in (0, kMaxWholeShininess] (the
// bound comes first, so the conversion never overflows).
inline bool wholeExponent(float s) {
  return s > 0.f && s <= kMaxWholeShininess && float(uint32_t(s)) == s;
}

[[gnu::always_inline]] inline float specularPower(float nh, float shininess) {
  if (!(shininess > 0.f)) return 1.f;
  if (shininess * (1.f - nh) > kSpecularExponentCut) return 0.f;
  // Exponents are whole numbers in nearly every scene (MTL Ns, JSON shininess).
  if (wholeExponent(shininess)) return wholePower(nh, uint32_t(shininess));
  return std::pow(nh, shininess);
}

// specularPower for 4 lanes (nh[k], shininess[k]) where ok[k] is non-zero, 0 elsewhere.
// Where the lanes share one whole exponent (one material: the common case), the squaring
// runs on all four at once in SSE2 double, the scalar's products in the scalar's order,
// so each lane is wholePower's bits; other lanes go one by one through specularPower.
[[gnu::always_inline]] inline void specularPower4(const float* nh, const float* shininess, const int* ok,
                                                  float* power) {
  int first = -1;
  bool shared = true;
  for (int k = 0; k < 4; ++k) {
    if (!ok[k]) continue;
    if (first < 0) first = k;
    shared = shared && shininess[k] == shininess[first];
  }
  if (first < 0) {
    for (int k = 0; k < 4; ++k) power[k] = 0.f;
    return;
  }
  const float s = shininess[first];
  if (!shared || !wholeExponent(s)) {
    for (int k = 0; k < 4; ++k) power[k] = ok[k] ? specularPower(nh[k], shininess[k]) : 0.f;
    return;
  }
  const __m128 x = _mm_loadu_ps(nh);
  __m128d base[2] = {_mm_cvtps_pd(x), _mm_cvtps_pd(_mm_movehl_ps(x, x))},
          result[2] = {_mm_set1_pd(1.0), _mm_set1_pd(1.0)};
  for (uint32_t n = uint32_t(s);;) {
    if (n & 1) {
      result[0] = _mm_mul_pd(result[0], base[0]);
      result[1] = _mm_mul_pd(result[1], base[1]);
    }
    n >>= 1;
    if (n == 0) break;
    base[0] = _mm_mul_pd(base[0], base[0]);
    base[1] = _mm_mul_pd(base[1], base[1]);
  }
  const __m128 p = _mm_movelh_ps(_mm_cvtpd_ps(result[0]), _mm_cvtpd_ps(result[1]));
  // specularPower's cut, in float as there; lanes not asked for are 0.
  const __m128 cut =
      _mm_cmpgt_ps(_mm_mul_ps(_mm_set1_ps(s), _mm_sub_ps(_mm_set1_ps(1.f), x)), _mm_set1_ps(kSpecularExponentCut));
  const __m128 asked = _mm_castsi128_ps(
      _mm_cmpeq_epi32(_mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(ok)), _mm_setzero_si128()),
                      _mm_setzero_si128()));
  _mm_storeu_ps(power, _mm_andnot_ps(cut, _mm_and_ps(asked, p)));
}

// A light's term split in two, for the light passes (film.h's Pass).
struct LightTerms {
  Color diffuse, specular;
};

// n, l, v unit; l points toward the light, v toward the viewer. With `terms`, also the
// diffuse and specular parts apart (their sum is the result to float rounding; the
// result itself is computed as without them, so the beauty does not change).
[[gnu::always_inline]] inline Color blinnPhong(const ShadingValues& m, const Vec3f& n, const Vec3f& l, const Vec3f& v,
                                               const Color& radiance, LightTerms* terms = nullptr) {
  const float nl = dot(n, l);
  if (nl <= 0.f) return Color(0.f);
  const Vec3f h = normalize(l + v);
  const float nh = std::max(0.f, dot(n, h));
  const float power = specularPower(nh, m.shininess);
  if (terms) {
    terms->diffuse = m.diffuse * nl * radiance;
    terms->specular = m.specular * power * radiance;
  }
  return (m.diffuse * nl + m.specular * power) * radiance;
}

}  // namespace lumina
