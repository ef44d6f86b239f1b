// The pieces of the zip write that are Lumina's own: OpenEXR's ZIP preprocessing, held to
// a plain transcription of the format's definition, and the float-to-half narrowing,
// held to Imath's. (That the files read back exactly, through OpenImageIO, is
// ImageWriterTest.EveryCompressionIsWrittenAsNamedAndLosslessOnesAreExact.)
#include "output/exr_deflate.h"

#include <gtest/gtest.h>
#include <half.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "render/sampler.h"

namespace lumina {
namespace {

// OpenEXR's definition: bytes at even offsets to the first (n + 1) / 2 places, odd ones
// after them; then each byte but the first becomes (byte - previous byte + 128) mod 256,
// previous taken before it changed.
std::vector<unsigned char> referencePredict(const std::vector<unsigned char>& raw) {
  std::vector<unsigned char> t(raw.size());
  size_t a = 0, b = (raw.size() + 1) / 2;
  for (size_t i = 0; i < raw.size(); ++i) t[i % 2 == 0 ? a++ : b++] = raw[i];
  std::vector<unsigned char> out = t;
  for (size_t i = 1; i < t.size(); ++i) out[i] = static_cast<unsigned char>((int(t[i]) - int(t[i - 1]) + 384) & 255);
  return out;
}

TEST(ExrDeflate, ZipPredictionIsOpenExrsByteSplitAndDelta) {
  Pcg32 rng(1, 2);
  long sizes = 0;
  // Every size to 300 (the SIMD blocks of 32 and 16 and their scalar tails), and a block's.
  std::vector<size_t> ns;
  for (size_t n = 0; n <= 300; ++n) ns.push_back(n);
  ns.push_back(16 * 800 * 8);
  for (size_t n : ns) {
    std::vector<unsigned char> raw(n);
    for (auto& c : raw) c = static_cast<unsigned char>(rng.next());
    std::vector<unsigned char> out(n + 1, 0xAB);  // one guard byte past the end
    zipPredict(raw.data(), n, out.data());
    EXPECT_EQ(out[n], 0xAB) << "wrote past " << n;
    out.resize(n);
    EXPECT_EQ(out, referencePredict(raw)) << "n " << n;
    ++sizes;
  }
  EXPECT_EQ(sizes, 302);
}

TEST(ExrDeflate, HalvesAreImathsBitsForEveryFloatButNanPayloads) {
  std::vector<float> v = {0.f,
                          -0.f,
                          1.f,
                          -1.f,
                          65504.f,
                          65519.99f,
                          65520.f,
                          -65520.f,
                          1e-8f,
                          6e-8f,
                          3e-8f,
                          2.98023224e-8f,
                          5.96046448e-8f,
                          6.1035156e-5f,
                          INFINITY,
                          -INFINITY,
                          std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::denorm_min()};
  // Ties between two halves (round to even), and random bit patterns over every exponent.
  for (int m = 0; m < 1024; ++m) v.push_back(float(1024 + m) + 0.5f);
  Pcg32 rng(9, 4);
  for (int k = 0; k < 2000000; ++k) {
    uint32_t bits = rng.next();
    float f;
    std::memcpy(&f, &bits, 4);
    if (!std::isnan(f)) v.push_back(f);
  }
  for (size_t stride : {size_t(1), size_t(3)}) {
    const size_t n = v.size() / stride;
    std::vector<unsigned char> out(2 * n);
    floatsToHalves(v.data(), stride, n, out.data());
    long differ = 0;
    for (size_t i = 0; i < n; ++i) {
      uint16_t got;
      std::memcpy(&got, &out[2 * i], 2);
      differ += got != half(v[i * stride]).bits();
    }
    EXPECT_EQ(differ, 0) << "stride " << stride << " of " << n;
  }
  // NaN stays NaN.
  const float nan[5] = {NAN, -NAN, 1.f, NAN, 2.f};
  unsigned char out[10];
  floatsToHalves(nan, 1, 5, out);
  for (int i : {0, 1, 3}) {
    half h;
    uint16_t bits;
    std::memcpy(&bits, out + 2 * i, 2);
    h.setBits(bits);
    EXPECT_TRUE(h.isNan()) << i;
  }
}

}  // namespace
}  // namespace lumina
