#include "render/sampler.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>

#include "util/cpu.h"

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

TEST(BlockSampler, HandlesExactlyThePerfectSquaresAboveOne) {
  for (int spp : {4, 9, 16, 25, 64, 256, 1024, 4096}) EXPECT_TRUE(BlockSampler::handles(spp)) << spp;
  for (int spp : {1, 2, 3, 5, 8, 15, 17, 1023, 4095}) EXPECT_FALSE(BlockSampler::handles(spp)) << spp;
}

// Every lane of a block, in the plain form, AVX2 and AVX-512, takes exactly the samples its
// pixel's own PixelSampler gives, bit for bit: pixels far apart (coordinates past 2^16, so
// that the seed's high word matters), blocks of 1 to 16 lanes, several streams (seeds), and
// counts up to 4096 samples (the 64-bit state wraps many times).
TEST(BlockSampler, EveryLaneIsItsPixelsSamplerBitForBit) {
  std::mt19937 gen(11);
  std::uniform_int_distribution<int> coordinate(0, 200000), lanes(1, 16);
  enum class Form { Plain, Avx2, Avx512 };
  std::vector<Form> forms = {Form::Plain};
  if (cpuHasAvx2()) forms.push_back(Form::Avx2);
  if (cpuHasAvx512f()) forms.push_back(Form::Avx512);
  int compared = 0;
  for (const Form form : forms)
    for (const int spp : {4, 9, 64, 4096})
      for (const uint32_t seed : {0u, 12345u, 0xffffffffu})
        for (int block = 0; block < (spp > 64 ? 3 : 40); ++block) {
          const int n = lanes(gen);
          int xs[16], ys[16];
          for (int k = 0; k < n; ++k) {
            xs[k] = coordinate(gen);
            ys[k] = coordinate(gen);
          }
          BlockSampler lanesSampler(xs, ys, n, spp, seed, form == Form::Avx2, form == Form::Avx512);
          std::vector<PixelSampler> own;
          for (int k = 0; k < n; ++k) own.emplace_back(xs[k], ys[k], spp, seed);
          for (int i = 0; i < spp; ++i) {
            alignas(32) float dx[16], dy[16];
            lanesSampler.sample(i, dx, dy);
            for (int k = 0; k < n; ++k) {
              const PixelSample want = own[size_t(k)].sample(i);
              ASSERT_EQ(std::memcmp(&dx[k], &want.dx, sizeof(float)), 0)
                  << "form " << int(form) << " spp " << spp << " seed " << seed << " lane " << k << " sample " << i;
              ASSERT_EQ(std::memcmp(&dy[k], &want.dy, sizeof(float)), 0)
                  << "form " << int(form) << " spp " << spp << " seed " << seed << " lane " << k << " sample " << i;
              ++compared;
            }
          }
        }
  EXPECT_GT(compared, 100000);
}

}  // namespace
}  // namespace lumina
