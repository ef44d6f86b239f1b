#pragma once
// Cryptomatte (Friedman & Jones, Psyop 2015; specification in Psyop/Cryptomatte): ids made
// from names by MurmurHash3_32, stored as floats, and the ranking pixel filter that keeps
// each pixel's ids ordered by how much of it they cover.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lumina {

// MurmurHash3_x86_32 (Austin Appleby's public-domain reference), seed 0 as the
// specification uses.
uint32_t murmurHash3_32(std::string_view data, uint32_t seed = 0);

// The specification's uint32_to_float32: the hash's bits as a float, the exponent
// clamped to [1, 254] so that no id is a denormal, an infinity or a NaN.
float cryptoIdOfHash(uint32_t hash);
inline float cryptoId(std::string_view name) {
  return cryptoIdOfHash(murmurHash3_32(name));
}
// The id's bits as 8 lowercase hex digits, as manifests write them.
std::string cryptoHex(float id);

// The metadata key of a layer: the first 7 hex digits of its name's hash (stable from
// frame to frame, as the specification asks).
std::string cryptoKey(std::string_view layerName);
// The manifest: a JSON object from each name to its id's hex digits, names sorted.
std::string cryptoManifest(std::vector<std::string> names);

// One pixel's ids and their sample weights, for the ranking filter. Holds up to kCapacity
// distinct ids: a pixel seen by more than that drops the later ones' samples (documented;
// only the first few ranks are written anyway).
struct CryptoTally {
  static constexpr int kCapacity = 32;
  float ids[kCapacity];
  float weights[kCapacity];
  int count = 0;

  void clear() { count = 0; }
  void add(float id, float weight) {
    for (int k = 0; k < count; ++k)
      if (ids[k] == id) {
        weights[k] += weight;
        return;
      }
    if (count == kCapacity) return;
    ids[count] = id;
    weights[count++] = weight;
  }
  // Writes the `ranks` ids of largest weight as (id, weight / total) pairs, ties broken by
  // the id's bits so that the order never depends on the samples' order; unused ranks
  // are (0, 0).
  void store(float* out, int ranks, float total) const;
};

}  // namespace lumina
