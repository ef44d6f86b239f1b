#pragma once
// Ray/triangle by Cramer's rule, exactly as in Shirley & Marschner, "Fundamentals of
// Computer Graphics", sec. 4.4.2: solve e + t d = a + beta (b - a) + gamma (c - a) as the
// 3x3 linear system
//     | xa-xb  xa-xc  xd | | beta  |   | xa-xe |
//     | ya-yb  ya-yc  yd | | gamma | = | ya-ye |
//     | za-zb  za-zc  zd | |   t   |   | za-ze |
// and accept iff beta > 0, gamma > 0, beta + gamma < 1 and t in [tnear, tfar].
// Deliberately not watertight: a ray through an edge can miss both triangles. That is
// what the stability report measures against Embree.
#include "math/vec.h"

namespace lumina {

template <typename T>
struct TriangleHit {
  T t, beta, gamma;
};

template <typename T>
bool intersectTriangleCramer(const Vec3<T>& e, const Vec3<T>& dir, const Vec3<T>& va, const Vec3<T>& vb,
                             const Vec3<T>& vc, T tnear, T tfar, TriangleHit<T>& out) {
  const T a = va.x - vb.x, b = va.y - vb.y, c = va.z - vb.z;
  const T d = va.x - vc.x, e_ = va.y - vc.y, f = va.z - vc.z;
  const T g = dir.x, h = dir.y, i = dir.z;
  const T j = va.x - e.x, k = va.y - e.y, l = va.z - e.z;

  const T eiMinusHf = e_ * i - h * f;
  const T gfMinusDi = g * f - d * i;
  const T dhMinusEg = d * h - e_ * g;
  const T M = a * eiMinusHf + b * gfMinusDi + c * dhMinusEg;
  if (M == T(0)) return false;  // ray parallel to the plane, or a degenerate triangle

  const T akMinusJb = a * k - j * b;
  const T jcMinusAl = j * c - a * l;
  const T blMinusKc = b * l - k * c;
  const T t = -(f * akMinusJb + e_ * jcMinusAl + d * blMinusKc) / M;
  if (!(t >= tnear && t <= tfar)) return false;  // also rejects NaN
  const T gamma = (i * akMinusJb + h * jcMinusAl + g * blMinusKc) / M;
  if (!(gamma > T(0) && gamma < T(1))) return false;
  const T beta = (j * eiMinusHf + k * gfMinusDi + l * dhMinusEg) / M;
  if (!(beta > T(0) && beta + gamma < T(1))) return false;
  out = {t, beta, gamma};
  return true;
}

}  // namespace lumina
