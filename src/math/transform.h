#pragma once
#include "math/vec.h"

namespace lumina {

// Affine transform as a 3x4 row-major matrix (linear part m[r][0..2], translation m[r][3]).
struct Transform {
  double m[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

  static Transform scale(const Vec3d& s);
  static Transform rotate(const Vec3d& axis, double degrees);
  static Transform translate(const Vec3d& t);

  // (*this) * o: apply o first, then this.
  Transform operator*(const Transform& o) const;
  Vec3d point(const Vec3d& p) const;
  Vec3d vector(const Vec3d& v) const;
  // Normals transform by the inverse transpose of the linear part.
  Vec3d normal(const Vec3d& n) const;
  double determinant() const;
  Transform inverse() const;
};

}  // namespace lumina
