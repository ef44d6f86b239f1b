#pragma once
// Analytic ray/sphere, shared by the reference intersector (in float or double) and the
// Embree user geometry (in double).
#include <cmath>

#include "math/vec.h"

namespace lumina {

// Nearest root t of |o + t d - c| = r with t in [tnear, tfar], or NaN.
// r^2 - |oc - (b/a) d|^2 is the discriminant over a, computed without subtracting two
// large, nearly equal terms (Ray Tracing Gems, ch. 7); the second root comes from
// Vieta's formula (t0 t1 = c/a) so neither root suffers cancellation.
template <typename T>
T sphereHitT(const Vec3<T>& center, T radius, const Vec3<T>& o, const Vec3<T>& d, T tnear, T tfar) {
  const Vec3<T> oc = o - center;
  const T a = dot(d, d);
  const T b = dot(oc, d);
  const Vec3<T> perp = oc - d * (b / a);
  const T disc = a * (radius * radius - dot(perp, perp));
  if (disc < T(0)) return T(NAN);
  const T c = dot(oc, oc) - radius * radius;
  const T q = -b - std::copysign(std::sqrt(disc), b);
  T t0 = q / a, t1 = (q != T(0)) ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 >= tnear && t0 <= tfar) return t0;
  if (t1 >= tnear && t1 <= tfar) return t1;
  return T(NAN);
}

}  // namespace lumina
