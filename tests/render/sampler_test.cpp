#include "render/sampler.h"

#include <gtest/gtest.h>

#include <set>

namespace lumina {
namespace {

TEST(PixelSampler, OneSampleIsThePixelCentre) {
  PixelSampler s(3, 7, 1);
  const PixelSample p = s.sample(0);
  EXPECT_EQ(p.dx, 0.5f);
  EXPECT_EQ(p.dy, 0.5f);
}

TEST(PixelSampler, SquareCountsPutOneSampleInEachCell) {
  const int n = 16, g = 4;
  PixelSampler s(10, 20, n);
  std::set<int> cells;
  for (int i = 0; i < n; ++i) {
    const PixelSample p = s.sample(i);
    ASSERT_GE(p.dx, 0.f);
    ASSERT_LT(p.dx, 1.f);
    cells.insert(int(p.dx * g) + g * int(p.dy * g));
  }
  EXPECT_EQ(cells.size(), size_t(n));
}

// Sample i of a g x g grid lies in column i % g and row i / g, jittered by the pixel's
// generator, for grids whose reciprocal is inexact (3, 7, 255) and large ones.
TEST(PixelSampler, SquareCountsTakeCellIModGridAndIOverGrid) {
  for (const int g : {2, 3, 7, 16, 255, 1000}) {
    const int x = 17, y = 4;
    PixelSampler s(x, y, g * g, 5u);
    Pcg32 rng((uint64_t(y) << 32) | uint64_t(x), 5u);  // the sampler's own stream
    const float inv = 1.f / float(g);
    for (int i = 0; i < g * g; ++i) {
      const PixelSample p = s.sample(i);
      const float u0 = rng.uniform(), u1 = rng.uniform();
      ASSERT_EQ(p.dx, (float(i % g) + u0) * inv) << "grid " << g << ", sample " << i;
      ASSERT_EQ(p.dy, (float(i / g) + u1) * inv) << "grid " << g << ", sample " << i;
    }
  }
}

TEST(PixelSampler, OtherCountsAreLatinHypercubeStratified) {
  const int n = 7;
  PixelSampler s(1, 2, n);
  std::set<int> rows, cols;
  for (int i = 0; i < n; ++i) {
    const PixelSample p = s.sample(i);
    cols.insert(int(p.dx * n));
    rows.insert(int(p.dy * n));
  }
  EXPECT_EQ(cols.size(), size_t(n));
  EXPECT_EQ(rows.size(), size_t(n));
}

TEST(PixelSampler, DependsOnlyOnThePixel) {
  PixelSampler a(5, 9, 4), b(5, 9, 4), c(6, 9, 4);
  bool anyDifferent = false;
  for (int i = 0; i < 4; ++i) {
    const PixelSample pa = a.sample(i), pb = b.sample(i), pc = c.sample(i);
    EXPECT_EQ(pa.dx, pb.dx);
    EXPECT_EQ(pa.dy, pb.dy);
    anyDifferent = anyDifferent || pa.dx != pc.dx || pa.dy != pc.dy;
  }
  EXPECT_TRUE(anyDifferent);
}

}  // namespace
}  // namespace lumina
