#include "render/memory_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "util/error.h"

namespace lumina {

namespace {

template <class V>
uint64_t bytesOf(const V& v) {
  return uint64_t(v.capacity()) * sizeof(typename V::value_type);
}

uint64_t meshBytes(const Mesh& m) {
  return bytesOf(m.positions) + bytesOf(m.normals) + bytesOf(m.indices) + bytesOf(m.triangleMaterials);
}

// A number from a one-line file (cgroup limits), or 0 when it is absent or "max".
uint64_t readNumber(const char* path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return 0;
  try {
    return std::stoull(s);
  } catch (...) {
    return 0;
  }
}

}  // namespace

std::string formatBytes(uint64_t b) {
  char buf[32];
  if (b >= 1000000000)
    std::snprintf(buf, sizeof buf, "%.2f GB", double(b) / 1e9);
  else
    std::snprintf(buf, sizeof buf, "%.1f MB", double(b) / 1e6);
  return buf;
}

std::string MemoryEstimate::describe() const {
  return formatBytes(total()) + " (geometry " + formatBytes(geometry) + ", BVH " + formatBytes(bvh) +
         ", film and AOVs " + formatBytes(film) + ")";
}

MemoryEstimate estimateMemory(const Scene& scene, const AovSet& aovs, const PixelBounds& window,
                              const AccelOptions& accel, uint64_t tilePixels) {
  MemoryEstimate e;
  size_t triangles = 0;
  for (const Mesh& m : scene.meshes) {
    e.geometry += meshBytes(m);
    triangles += m.triangleCount();
  }
  for (const Mesh& m : scene.prototypes) {
    e.geometry += meshBytes(m);
    triangles += m.triangleCount();
  }
  e.geometry += bytesOf(scene.spheres) + bytesOf(scene.instances);
  const bool compact = accel.compact || scene.triangleCount() >= AccelOptions::kCompactTriangles;
  const bool low = accel.quality == AccelOptions::Quality::Low;
  const uint64_t perTriangle = low ? (compact ? kCompactLowBvhBytesPerTriangle : kLowBvhBytesPerTriangle)
                                   : (compact ? kCompactBvhBytesPerTriangle : kBvhBytesPerTriangle);
  e.bvh =
      uint64_t(triangles) * perTriangle + uint64_t(scene.instances.size()) * 256 + uint64_t(scene.spheres.size()) * 64;
  const uint64_t perPixel = Film::floatsPerPixelFor(aovs) * sizeof(float);
  // The film, and the interleaved scanline copy the EXR writer builds from it; each
  // thread's tile film (render/tile_renderer.h) while tiles render.
  e.film = uint64_t(window.area()) * perPixel * 2 + std::min<uint64_t>(tilePixels, window.area()) * perPixel;
  return e;
}

uint64_t availableMemoryBytes() {
  uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kb;
  std::string unit;
  while (meminfo >> key >> kb >> unit)
    if (key == "MemAvailable:") available = kb * 1024;
  // cgroup v2, then v1: the job's own limit less what it already uses.
  uint64_t limit = readNumber("/sys/fs/cgroup/memory.max"), used = readNumber("/sys/fs/cgroup/memory.current");
  if (!limit) {
    limit = readNumber("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    used = readNumber("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  }
  // v1 reports "no limit" as a huge number.
  if (limit && limit < (uint64_t(1) << 60)) {
    const uint64_t left = limit > used ? limit - used : 0;
    if (!available || left < available) available = left;
  }
  return available;
}

uint64_t parseByteSize(const std::string& text, const char* what) {
  size_t end = 0;
  double v = 0;
  try {
    v = std::stod(text, &end);
  } catch (...) {
    end = 0;
  }
  const std::string suffix = text.substr(end);
  double scale = 0;
  if (suffix.empty() || suffix == "B")
    scale = 1;
  else if (suffix == "K" || suffix == "KB" || suffix == "KiB")
    scale = 1024.0;
  else if (suffix == "M" || suffix == "MB" || suffix == "MiB")
    scale = 1024.0 * 1024;
  else if (suffix == "G" || suffix == "GB" || suffix == "GiB")
    scale = 1024.0 * 1024 * 1024;
  else if (suffix == "T" || suffix == "TB" || suffix == "TiB")
    scale = 1024.0 * 1024 * 1024 * 1024;
  if (end == 0 || scale == 0 || !(v >= 0) || !std::isfinite(v * scale) || v * scale > 1.8e19)
    throw InputError(what, "\"" + text + "\" is not a size (bytes, or a number with K, M, G or T)");
  return uint64_t(v * scale);
}

}  // namespace lumina
