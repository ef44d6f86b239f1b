#pragma once
// Per-pixel deterministic sampling: each pixel's generator is seeded from its
// coordinates alone, so the image does not depend on thread count or tile order.
#include <cstdint>
#include <utility>

namespace lumina {

// PCG32 (O'Neill 2014): small state, good statistics, cheap to seed per pixel.
class Pcg32 {
 public:
  Pcg32(uint64_t seed, uint64_t stream) {
    inc_ = (stream << 1u) | 1u;
    next();
    state_ += seed;
    next();
  }
  uint32_t next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, 1).
  float uniform() { return float(next() >> 8) * (1.f / 16777216.f); }

 private:
  uint64_t state_ = 0, inc_ = 0;
};

struct PixelSample {
  float dx, dy;  // offset inside the pixel, in [0, 1)
};

// Stratified jitter for sample i of n in pixel (x, y). A perfect square n uses an
// sqrt(n) x sqrt(n) grid with one jittered sample per cell; any other n uses Latin
// hypercube strata (one sample per row and per column of an n x n grid, columns
// shuffled per pixel). n == 1 samples the pixel centre, so 1-spp renders are exact.
class PixelSampler {
 public:
  PixelSampler(int x, int y, int spp, uint32_t seed = 0);
  PixelSample sample(int i);

 private:
  int spp_, grid_;
  Pcg32 rng_;
  uint16_t perm_[256];  // column permutation for the Latin hypercube path (spp <= 256)
  bool useLatin_;
};

inline PixelSampler::PixelSampler(int x, int y, int spp, uint32_t seed)
    : spp_(spp), grid_(1), rng_((uint64_t(uint32_t(y)) << 32) | uint32_t(x), seed), useLatin_(false) {
  while ((grid_ + 1) * (grid_ + 1) <= spp) ++grid_;
  if (grid_ * grid_ != spp && spp <= 256) {
    useLatin_ = true;
    for (int i = 0; i < spp; ++i) perm_[i] = uint16_t(i);
    for (int i = spp - 1; i > 0; --i) {  // Fisher-Yates
      const int j = int(rng_.next() % uint32_t(i + 1));
      std::swap(perm_[i], perm_[j]);
    }
  }
}

inline PixelSample PixelSampler::sample(int i) {
  if (spp_ == 1) return {0.5f, 0.5f};
  if (useLatin_) {
    const float inv = 1.f / float(spp_);
    return {(float(i) + rng_.uniform()) * inv, (float(perm_[i]) + rng_.uniform()) * inv};
  }
  if (grid_ * grid_ == spp_) {
    const float inv = 1.f / float(grid_);
    return {(float(i % grid_) + rng_.uniform()) * inv, (float(i / grid_) + rng_.uniform()) * inv};
  }
  return {rng_.uniform(), rng_.uniform()};  // large non-square counts: plain jitter
}

}  // namespace lumina
