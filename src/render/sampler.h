#pragma once
// Per-pixel deterministic sampling: each pixel's generator is seeded from its
// coordinates alone, so the image does not depend on thread count or tile order.
#include <cstdint>
#include <utility>

namespace lumina {

// PCG32 (O'Neill 2014): small state, good statistics, cheap to seed per pixel.
class Pcg32 {
 public:
  static constexpr uint64_t kMultiplier = 6364136223846793005ULL;
  Pcg32(uint64_t seed, uint64_t stream) {
    inc_ = (stream << 1u) | 1u;
    next();
    state_ += seed;
    next();
  }
  uint32_t next() { return step(state_, inc_); }
  // Uniform in [0, 1).
  float uniform() { return toUniform(next()); }

  // The generator's step and its float, for PcgLanes to run on states of its own.
  static uint32_t step(uint64_t& state, uint64_t inc) {
    const uint64_t old = state;
    state = old * kMultiplier + inc;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  static float toUniform(uint32_t bits) { return float(bits >> 8) * (1.f / 16777216.f); }
  uint64_t state() const { return state_; }
  uint64_t increment() const { return inc_; }

 private:
  uint64_t state_ = 0, inc_ = 0;
};

struct PixelSample {
  float dx, dy;  // offset inside the pixel, in [0, 1)
};

// The largest g with g * g <= spp: the stratified samplers' grid (spp is a perfect
// square when g * g == spp).
inline int squareGrid(int spp) {
  int grid = 1;
  while ((grid + 1) * (grid + 1) <= spp) ++grid;
  return grid;
}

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
  // What sample() divides by, worked out once: 1 / spp (Latin) or 1 / grid (square), and
  // grid's 64-bit reciprocal for i / grid (Lemire, Kaser and Kurz 2019: exact for every
  // 32-bit i), where an integer division per sample was a tenth of the tile loop.
  float inv_ = 1.f;
  uint64_t gridReciprocal_ = 0;
  Pcg32 rng_;
  uint16_t perm_[256];  // column permutation for the Latin hypercube path (spp <= 256)
  bool useLatin_;
};

inline PixelSampler::PixelSampler(int x, int y, int spp, uint32_t seed)
    : spp_(spp), grid_(squareGrid(spp)), rng_((uint64_t(uint32_t(y)) << 32) | uint32_t(x), seed), useLatin_(false) {
  gridReciprocal_ = UINT64_MAX / uint64_t(grid_) + 1;
  inv_ = 1.f / float(grid_ * grid_ == spp ? grid_ : spp);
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
  if (useLatin_) return {(float(i) + rng_.uniform()) * inv_, (float(perm_[i]) + rng_.uniform()) * inv_};
  if (grid_ * grid_ == spp_) {
    const uint32_t row = uint32_t((unsigned __int128)gridReciprocal_ * uint32_t(i) >> 64);
    const uint32_t column = uint32_t(i) - row * uint32_t(grid_);
    return {(float(column) + rng_.uniform()) * inv_, (float(row) + rng_.uniform()) * inv_};
  }
  return {rng_.uniform(), rng_.uniform()};  // large non-square counts: plain jitter
}

// PCG32 for the 16 lanes of a block of pixels at once: lane k's outputs are exactly those
// of Pcg32((y[k] << 32) | x[k], stream). The AVX2 form (sampler_avx2.cpp) runs 4 lanes to a
// register, the AVX-512 form (sampler_avx512.cpp) 8; the plain loop is the form for CPUs
// without them and what they are held to.
struct PcgLanes {
  static constexpr int N = 16;
  alignas(64) uint64_t state[N];
  uint64_t inc = 1;

  // Each lane's generator as Pcg32 seeds it for its pixel; lanes n..15 repeat the last.
  void seed(const int* xs, const int* ys, int n, uint64_t stream) {
    for (int k = 0; k < N; ++k) {
      const int j = k < n ? k : n - 1;
      const Pcg32 pixel((uint64_t(uint32_t(ys[j])) << 32) | uint32_t(xs[j]), stream);
      state[k] = pixel.state();
      inc = pixel.increment();
    }
  }
  // Two Pcg32::uniform() of every lane, in order: the first into u1, the second into u2.
  void uniformPairs(float* u1, float* u2) {
    for (int k = 0; k < N; ++k) {
      u1[k] = Pcg32::toUniform(Pcg32::step(state[k], inc));
      u2[k] = Pcg32::toUniform(Pcg32::step(state[k], inc));
    }
  }
};

// PcgLanes::uniformPairs in AVX2 (sampler_avx2.cpp), the same bits; only where cpuHasAvx2().
void pcgUniformPairs16(PcgLanes& lanes, float* u1, float* u2);
// The same in AVX-512 Foundation (sampler_avx512.cpp); only where cpuHasAvx512f().
void pcgUniformPairs16Avx512(PcgLanes& lanes, float* u1, float* u2);

// A square grid of strata in a pixel: grid x grid cells of side `size` (1 / grid).
struct BlockCells {
  int grid;
  float size;
};

// The samples of a block of pixels whose sample count is a perfect square above 1 (grid x
// grid strata), all lanes at once: lane k's sample i is exactly
// PixelSampler(xs[k], ys[k], spp, seed).sample(i). Samples must be taken in order, i = 0,
// 1, ..., as the stream is shared by the lanes' cells. One PixelSampler per pixel, stepped
// lane by lane, took the showcase 1.03-1.04 times as long (this layout alone: 1.025).
class BlockSampler {
 public:
  static bool handles(int spp) {
    const int grid = squareGrid(spp);
    return spp > 1 && grid * grid == spp;
  }
  // `avx2`, `avx512`: the generator's form (only where util/cpu.h says the CPU has it).
  BlockSampler(const int* xs, const int* ys, int n, int spp, uint32_t seed, bool avx2, bool avx512 = false)
      : grid_(squareGrid(spp)), inv_(1.f / float(grid_)), avx2_(avx2), avx512_(avx512) {
    rng_.seed(xs, ys, n, seed);
  }
  // Sample i of every lane: offsets dx[k], dy[k] inside lane k's pixel.
  void sample(int i, float* dx, float* dy) {
    alignas(32) float u1[PcgLanes::N], u2[PcgLanes::N];
    if (avx512_)
      pcgUniformPairs16Avx512(rng_, u1, u2);
    else if (avx2_)
      pcgUniformPairs16(rng_, u1, u2);
    else
      rng_.uniformPairs(u1, u2);
    const float column = float(i % grid_), row = float(i / grid_);
    for (int k = 0; k < PcgLanes::N; ++k) {
      dx[k] = (column + u1[k]) * inv_;
      dy[k] = (row + u2[k]) * inv_;
    }
  }
  // What the samples are made of, for a kernel that draws them itself
  // (PinholeCamera::blockSampleDirections): the lanes' generators, stepped twice per
  // sample as sample() steps them, and the strata: sample i's offsets are (i % grid +
  // u1) size, (i / grid + u2) size.
  PcgLanes& generators() { return rng_; }
  BlockCells cells() const { return {grid_, inv_}; }

 private:
  PcgLanes rng_;
  int grid_;
  float inv_;
  bool avx2_, avx512_;
};

// Adaptive and progressive sampling (docs/adaptive.md) need a sequence whose every prefix
// is stratified, since a pixel does not know in advance how many samples it will take:
// the first two dimensions of Sobol's sequence, a (0, 2)-sequence in base 2, so that each
// aligned run of 2^m samples ([k 2^m, (k + 1) 2^m)) puts one sample in every elementary
// interval of area 2^-m (every cell of a 2^a x 2^b grid, a + b = m). Each pixel's copy is
// shifted by a random digital XOR from its coordinates, which keeps that property and
// decorrelates neighbouring pixels.
class ProgressiveSampler {
 public:
  ProgressiveSampler() = default;
  ProgressiveSampler(int x, int y, uint32_t seed) {
    Pcg32 rng((uint64_t(uint32_t(y)) << 32) | uint32_t(x), uint64_t(seed) + 0x9e3779b9u);
    shiftX_ = rng.next();
    shiftY_ = rng.next();
  }
  PixelSample sample(uint32_t i) const {
    // 24 bits: the float's resolution in [0, 1).
    return {float((vanDerCorput(i) ^ shiftX_) >> 8) * (1.f / 16777216.f),
            float((sobol2(i) ^ shiftY_) >> 8) * (1.f / 16777216.f)};
  }

  // The radical inverse of i in base 2 (its bits reversed): Sobol's first dimension.
  static uint32_t vanDerCorput(uint32_t i) {
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    return ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
  }
  // Sobol's second dimension: the generator matrix is Pascal's triangle mod 2.
  static uint32_t sobol2(uint32_t i) {
    uint32_t r = 0;
    for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
      if (i & 1u) r ^= v;
    return r;
  }

 private:
  uint32_t shiftX_ = 0, shiftY_ = 0;
};

}  // namespace lumina
