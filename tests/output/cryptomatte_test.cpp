// Cryptomatte's ids and ranking filter, against the specification's own figures.
#include "output/cryptomatte.h"

#include <gtest/gtest.h>

#include <cstring>

namespace lumina {
namespace {

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

TEST(Cryptomatte, MurmurHashMatchesPublishedVectors) {
  // MurmurHash3_x86_32 reference vectors (seed 0, and one with a seed), covering every
  // tail length: 0, 1, 2, 3 bytes after the 4-byte blocks.
  EXPECT_EQ(murmurHash3_32(""), 0u);
  EXPECT_EQ(murmurHash3_32("", 1), 0x514e28b7u);
  EXPECT_EQ(murmurHash3_32("hello"), 0x248bfa47u);
  EXPECT_EQ(murmurHash3_32("The quick brown fox jumps over the lazy dog"), 0x2e4ff723u);
  EXPECT_EQ(murmurHash3_32("aaaa", 0x9747b28c), 0x5a97808au);
  EXPECT_EQ(murmurHash3_32("abc", 0), 0xb3dd93fau);
  EXPECT_EQ(murmurHash3_32("ab", 0x9747b28c), 0x74875592u);
}

TEST(Cryptomatte, IdsMatchTheSpecificationsManifests) {
  // The specification's example manifests: the hex of each name's float id.
  EXPECT_EQ(cryptoHex(cryptoId("bunny")), "13851a76");
  EXPECT_EQ(cryptoHex(cryptoId("default")), "42c9679f");
  EXPECT_EQ(cryptoHex(cryptoId("bunny_porcelain_mat")), "b24b26d4");
}

TEST(Cryptomatte, ConversionClampsTheExponentAndKeepsSignAndMantissa) {
  EXPECT_EQ(bits(cryptoIdOfHash(0x00000001u)), 0x00800001u);  // exponent 0 -> 1: no denormal
  EXPECT_EQ(bits(cryptoIdOfHash(0x7f800000u)), 0x7f000000u);  // 255 -> 254: no infinity
  EXPECT_EQ(bits(cryptoIdOfHash(0xffc00001u)), 0xff400001u);  // no NaN, sign kept
  EXPECT_EQ(bits(cryptoIdOfHash(0x3f8abcdeu)), 0x3f8abcdeu);  // in range: the bits as they are
}

TEST(Cryptomatte, ManifestListsEachNameOnceSorted) {
  EXPECT_EQ(cryptoManifest({"default", "bunny", "bunny"}), R"({"bunny":"13851a76","default":"42c9679f"})");
}

TEST(Cryptomatte, TallyRanksByCoverageWithTiesByIdBits) {
  CryptoTally t;
  const float a = cryptoId("a"), b = cryptoId("b"), c = cryptoId("c");
  for (int i = 0; i < 3; ++i) t.add(b, 1.f);
  t.add(c, 1.f);
  t.add(a, 1.f);
  float out[8];
  t.store(out, 4, 8.f);  // 3 of 8 samples missed
  EXPECT_EQ(out[0], b);
  EXPECT_EQ(out[1], 3.f / 8.f);
  // a and c tie: the smaller bit pattern first, whatever order they came in.
  const float first = bits(a) < bits(c) ? a : c, second = bits(a) < bits(c) ? c : a;
  EXPECT_EQ(out[2], first);
  EXPECT_EQ(out[3], 1.f / 8.f);
  EXPECT_EQ(out[4], second);
  EXPECT_EQ(out[6], 0.f);  // unused rank
  EXPECT_EQ(out[7], 0.f);
}

}  // namespace
}  // namespace lumina
