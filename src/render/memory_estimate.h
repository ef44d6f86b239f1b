#pragma once
// What a render will need in memory, estimated before the big allocations (BVH build,
// film) so that a scene too large for the machine is refused with a message instead of
// being killed by the kernel part-way.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "accel/intersector.h"
#include "output/film.h"
#include "scene/scene.h"

namespace lumina {

struct MemoryEstimate {
  uint64_t geometry = 0;  // meshes, prototypes, spheres (already loaded)
  uint64_t bvh = 0;       // the acceleration structure about to be built
  uint64_t film = 0;      // film planes, the tile films, and the interleaved copy the EXR writer makes
  uint64_t total() const { return geometry + bvh + film; }
  std::string describe() const;  // "2.31 GB (geometry 102.0 MB, BVH 204.0 MB, film and AOVs 2.01 GB)"
};

// "12.3 MB" below a gigabyte, "4.56 GB" from there (decimal units).
std::string formatBytes(uint64_t bytes);

// BVH bytes per triangle, measured on this project's meshes with Embree 3.13 (robust,
// medium quality): about 100 in the normal layout, 40 with RTC_SCENE_FLAG_COMPACT. The
// reference BVH stores a little less; the same figure serves as its bound.
constexpr uint64_t kBvhBytesPerTriangle = 100, kCompactBvhBytesPerTriangle = 40;
// The same at low quality (Embree's Morton build), its temporary arrays included:
// measured 96 and 48-50 (a 1M-triangle OBJ, and 3M and 10M with the compact layout).
constexpr uint64_t kLowBvhBytesPerTriangle = 130, kCompactLowBvhBytesPerTriangle = 60;

// `tilePixels`: what the threads' tile films hold at once (threads x the tile's area).
MemoryEstimate estimateMemory(const Scene& scene, const AovSet& aovs, const PixelBounds& window,
                              const AccelOptions& accel, uint64_t tilePixels = 0);

// Memory this process may still take: the kernel's MemAvailable, or less where a cgroup
// (a container, a batch job) sets a lower limit. 0 if unknown.
uint64_t availableMemoryBytes();

// "512M", "2G", "1.5T", "1000000" (bytes); K/M/G/T are powers of 1024. Throws InputError
// naming `what` for anything else.
uint64_t parseByteSize(const std::string& text, const char* what);

// Thrown when a render would need more memory than it may use; the CLI exits 3 for it,
// as for running out of memory.
class MemoryLimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace lumina
