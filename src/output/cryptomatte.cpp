#include "output/cryptomatte.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace lumina {

namespace {
uint32_t rotl(uint32_t x, int r) {
  return (x << r) | (x >> (32 - r));
}
uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
}  // namespace

uint32_t murmurHash3_32(std::string_view data, uint32_t seed) {
  constexpr uint32_t c1 = 0xcc9e2d51u, c2 = 0x1b873593u;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const size_t blocks = data.size() / 4;
  uint32_t h = seed;
  for (size_t i = 0; i < blocks; ++i) {
    // Little-endian block read, as the reference does on x86.
    uint32_t k = uint32_t(bytes[4 * i]) | uint32_t(bytes[4 * i + 1]) << 8 | uint32_t(bytes[4 * i + 2]) << 16 |
                 uint32_t(bytes[4 * i + 3]) << 24;
    k *= c1;
    k = rotl(k, 15);
    k *= c2;
    h ^= k;
    h = rotl(h, 13);
    h = h * 5 + 0xe6546b64u;
  }
  const unsigned char* tail = bytes + 4 * blocks;
  uint32_t k = 0;
  switch (data.size() & 3) {
    case 3:
      k ^= uint32_t(tail[2]) << 16;
      [[fallthrough]];
    case 2:
      k ^= uint32_t(tail[1]) << 8;
      [[fallthrough]];
    case 1:
      k ^= tail[0];
      k *= c1;
      k = rotl(k, 15);
      k *= c2;
      h ^= k;
  }
  h ^= uint32_t(data.size());
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

float cryptoIdOfHash(uint32_t hash) {
  const uint32_t exponent = std::clamp<uint32_t>((hash >> 23) & 255u, 1u, 254u);
  const uint32_t bits = (hash & 0x807fffffu) | (exponent << 23);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::string cryptoHex(float id) {
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", unsigned(bitsOf(id)));
  return hex;
}

std::string cryptoKey(std::string_view layerName) {
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x", unsigned(murmurHash3_32(layerName)));
  return std::string(hex, 7);
}

std::string cryptoManifest(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  nlohmann::json m = nlohmann::json::object();
  for (const std::string& n : names) m[n] = cryptoHex(cryptoId(n));
  // Names come from files: invalid UTF-8 is replaced rather than refused.
  return m.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void CryptoTally::store(float* out, int ranks, float total) const {
  int order[kCapacity];
  for (int k = 0; k < count; ++k) order[k] = k;
  std::sort(order, order + count, [&](int a, int b) {
    if (weights[a] != weights[b]) return weights[a] > weights[b];
    return bitsOf(ids[a]) < bitsOf(ids[b]);
  });
  const float inv = total > 0.f ? 1.f / total : 0.f;
  for (int r = 0; r < ranks; ++r) {
    const bool used = r < count;
    out[2 * r] = used ? ids[order[r]] : 0.f;
    out[2 * r + 1] = used ? weights[order[r]] * inv : 0.f;
  }
}

}  // namespace lumina
