#pragma once
// Mirror reflection and Snell refraction, written as the formulas read.
#include <cmath>

#include "math/vec.h"

namespace lumina {

// r = d - 2 (d.n) n, for unit n (d need not be unit; |r| = |d|).
inline Vec3f reflect(const Vec3f& d, const Vec3f& n) {
  return d - n * (2.f * dot(d, n));
}

struct Refraction {
  bool total;  // total internal reflection: no transmitted ray exists
  Vec3f dir;   // transmitted direction (unit), valid when !total
};

// Refracts unit direction d at a surface with unit normal n facing against d
// (dot(d, n) < 0), from index etaFrom into etaTo, by Snell's law:
// t = eta d + (eta cos_i - cos_t) n, with eta = etaFrom/etaTo, cos_i = -d.n and
// cos_t = sqrt(1 - eta^2 (1 - cos_i^2)); TIR when the radicand is negative.
inline Refraction refract(const Vec3f& d, const Vec3f& n, float etaFrom, float etaTo) {
  const float eta = etaFrom / etaTo;
  const float cosI = -dot(d, n);
  const float k = 1.f - eta * eta * (1.f - cosI * cosI);
  if (k < 0.f) return {true, Vec3f()};
  return {false, normalize(d * eta + n * (eta * cosI - std::sqrt(k)))};
}

}  // namespace lumina
