#include "math/transform.h"

#include <cmath>

namespace lumina {

Transform Transform::scale(const Vec3d& s) {
  Transform t;
  t.m[0][0] = s.x;
  t.m[1][1] = s.y;
  t.m[2][2] = s.z;
  return t;
}

Transform Transform::rotate(const Vec3d& axis, double degrees) {
  // Rodrigues' rotation formula about a unit axis.
  const Vec3d a = normalize(axis);
  const double rad = degrees * M_PI / 180.0;
  const double c = std::cos(rad), s = std::sin(rad), k = 1.0 - c;
  Transform t;
  t.m[0][0] = c + a.x * a.x * k;
  t.m[0][1] = a.x * a.y * k - a.z * s;
  t.m[0][2] = a.x * a.z * k + a.y * s;
  t.m[1][0] = a.y * a.x * k + a.z * s;
  t.m[1][1] = c + a.y * a.y * k;
  t.m[1][2] = a.y * a.z * k - a.x * s;
  t.m[2][0] = a.z * a.x * k - a.y * s;
  t.m[2][1] = a.z * a.y * k + a.x * s;
  t.m[2][2] = c + a.z * a.z * k;
  return t;
}

Transform Transform::translate(const Vec3d& v) {
  Transform t;
  t.m[0][3] = v.x;
  t.m[1][3] = v.y;
  t.m[2][3] = v.z;
  return t;
}

Transform Transform::operator*(const Transform& o) const {
  Transform r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double v = (j == 3) ? m[i][3] : 0.0;
      for (int k = 0; k < 3; ++k) v += m[i][k] * o.m[k][j];
      r.m[i][j] = v;
    }
  }
  return r;
}

Vec3d Transform::point(const Vec3d& p) const {
  return vector(p) + Vec3d(m[0][3], m[1][3], m[2][3]);
}

Vec3d Transform::vector(const Vec3d& v) const {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Vec3d Transform::normal(const Vec3d& n) const {
  const Vec3d c0(m[0][0], m[1][0], m[2][0]);
  const Vec3d c1(m[0][1], m[1][1], m[2][1]);
  const Vec3d c2(m[0][2], m[1][2], m[2][2]);
  // Rows of det * M^-1 are these crosses, so (M^-1)^T n is their n-weighted sum over det;
  // only the sign of det survives the normalization (it matters for mirroring scales).
  const Vec3d r0 = cross(c1, c2), r1 = cross(c2, c0), r2 = cross(c0, c1);
  const Vec3d v = r0 * n.x + r1 * n.y + r2 * n.z;
  return normalize(determinant() < 0 ? -v : v);
}

double Transform::determinant() const {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

Transform Transform::inverse() const {
  const double det = determinant();
  Transform r;
  // The linear part's inverse is its adjugate over the determinant.
  r.m[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  r.m[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  r.m[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  r.m[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
  r.m[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  r.m[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  r.m[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
  r.m[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  r.m[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  const Vec3d t = r.vector({m[0][3], m[1][3], m[2][3]});
  r.m[0][3] = -t.x;
  r.m[1][3] = -t.y;
  r.m[2][3] = -t.z;
  return r;
}

}  // namespace lumina
