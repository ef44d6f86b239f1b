#include "math/transform.h"

#include <gtest/gtest.h>

namespace lumina {
namespace {

TEST(Transform, AppliesScaleThenRotateThenTranslate) {
  const Transform t = Transform::translate({1, 2, 3}) * Transform::rotate({0, 0, 1}, 90) * Transform::scale({2, 2, 2});
  const Vec3d p = t.point({1, 0, 0});
  // scale -> (2,0,0); rotate +90 degrees about z -> (0,2,0); translate -> (1,4,3).
  // cos(90 deg) in double is 6.1e-17, so the error is that times 2.
  EXPECT_NEAR(p.x, 1.0, 1e-15);
  EXPECT_NEAR(p.y, 4.0, 1e-15);
  EXPECT_NEAR(p.z, 3.0, 1e-15);
}

TEST(Transform, VectorsIgnoreTranslation) {
  const Vec3d v = Transform::translate({5, 6, 7}).vector({1, 2, 3});
  EXPECT_EQ(v, Vec3d(1, 2, 3));
}

TEST(Transform, NormalsUseInverseTransposeUnderNonUniformScale) {
  // The plane x + y = 0 has normal (1,1,0)/sqrt2. Scaling x by 2 maps it to x/2 + y = 0,
  // whose normal is (1,2,0)/sqrt5, not the scaled normal (2,1,0).
  const Vec3d n = Transform::scale({2, 1, 1}).normal({1, 1, 0});
  EXPECT_NEAR(n.x, 1 / std::sqrt(5.0), 1e-15);
  EXPECT_NEAR(n.y, 2 / std::sqrt(5.0), 1e-15);
  EXPECT_EQ(n.z, 0.0);
}

TEST(Transform, MirroringKeepsNormalsOnTheMirroredSide) {
  // Mirroring in x: the normal (1,0,0) of the plane x = 1 becomes that of x = -1 facing -x.
  const Vec3d n = Transform::scale({-1, 1, 1}).normal({1, 0, 0});
  EXPECT_EQ(n, Vec3d(-1, 0, 0));
  EXPECT_LT(Transform::scale({-1, 1, 1}).determinant(), 0);
}

TEST(Transform, RotationAboutArbitraryAxisPreservesLengthAndAxis) {
  const Transform r = Transform::rotate({1, 1, 1}, 120);
  // 120 degrees about (1,1,1) cycles the axes: x -> y.
  const Vec3d p = r.point({1, 0, 0});
  EXPECT_NEAR(p.x, 0, 1e-15);
  EXPECT_NEAR(p.y, 1, 1e-15);
  EXPECT_NEAR(p.z, 0, 1e-15);
  const Vec3d a = r.point({1, 1, 1});
  EXPECT_NEAR(a.x, 1, 1e-15);
}

}  // namespace
}  // namespace lumina
