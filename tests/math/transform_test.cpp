#include "math/transform.h"

#include <gtest/gtest.h>

namespace lumina {
TEST(Transform, ScaleThenRotateThenTranslate) {
  const Transform t = Transform::translate({1, 2, 3}) * Transform::rotate({0, 0, 1}, 90) * Transform::scale({2, 2, 2});
  const Vec3d p = t.point({1, 0, 0});
  // scale -> (2,0,0); rotate 90 about z -> (0,2,0); translate -> (1,4,3)
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  EXPECT_NEAR(p.y, 4.0, 1e-15);
  EXPECT_NEAR(p.z, 3.0, 1e-15);
}
}  // namespace lumina
