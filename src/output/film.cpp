#include "output/film.h"

#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <string>

#include "util/error.h"
#include "util/memory.h"

namespace lumina {

static_assert(sizeof(Color) == 3 * sizeof(float) && sizeof(Vec3f) == 3 * sizeof(float),
              "forEachPlane views colour and normal vectors as packed floats");

Film::Film(int width, int height, const AovSet& aovs) : Film(width, height, {0, width, 0, height}, aovs) {}

Film::Film(int frameWidth, int frameHeight, const PixelBounds& window, const AovSet& aovs)
    : frameWidth_(frameWidth), frameHeight_(frameHeight), window_(window), aovs_(aovs) {
  clearPlanes();
}

void Film::reset(const PixelBounds& window) {
  window_ = window;
  clearPlanes();
}

void Film::clearPlanes() {
  const size_t n = window_.area();
  const auto fill = [](auto& plane, size_t count, const auto& value) {
    reservePopulated(plane, count);
    plane.assign(count, value);
  };
  const AovSet& a = aovs_;
  fill(color, n, Color(0.f));
  fill(alpha, n, 0.f);
  if (a.depth) fill(depth, n, kBackgroundDepth);
  if (a.normal) fill(normal, n, Vec3f(0.f));
  if (a.albedo) fill(albedo, n, Color(0.f));
  if (a.object) fill(objectId, n, 0.f);
  if (a.position) fill(position, n, Vec3f(0.f));
  if (a.passes)
    for (auto& pass : passes) fill(pass, n, Color(0.f));
  if (a.cryptoRanks > 0) {
    fill(cryptoObject, n * size_t(2 * a.cryptoRanks), 0.f);
    fill(cryptoMaterial, n * size_t(2 * a.cryptoRanks), 0.f);
  }
  if (a.samples) fill(samples, n, 0.f);
}

const char* passName(Pass p) {
  static constexpr const char* kNames[kPasses] = {"ambient",    "diffuse",    "specular",  "emission",
                                                  "reflection", "refraction", "background"};
  return kNames[size_t(p)];
}

PixelBounds cropWindowToPixels(double x0, double x1, double y0, double y1, int frameWidth, int frameHeight,
                               const char* what) {
  for (double f : {x0, x1, y0, y1})
    if (!(f >= 0.0 && f <= 1.0)) throw InputError(what, "fractions must lie in [0, 1], got " + std::to_string(f));
  if (!(x0 < x1) || !(y0 < y1)) throw InputError(what, "needs X0 < X1 and Y0 < Y1");
  const PixelBounds b{int(std::ceil(frameWidth * x0)), int(std::ceil(frameWidth * x1)),
                      int(std::ceil(frameHeight * y0)), int(std::ceil(frameHeight * y1))};
  if (b.empty())
    throw InputError(
        what, "covers no pixel of the " + std::to_string(frameWidth) + "x" + std::to_string(frameHeight) + " frame");
  return b;
}

void validatePixelBounds(const PixelBounds& b, int frameWidth, int frameHeight, const char* what) {
  if (b.x0 < 0 || b.y0 < 0 || b.x1 > frameWidth || b.y1 > frameHeight || b.empty())
    throw InputError(what, "[" + std::to_string(b.x0) + ", " + std::to_string(b.x1) + ") x [" + std::to_string(b.y0) +
                               ", " + std::to_string(b.y1) + ") is empty or outside the " + std::to_string(frameWidth) +
                               "x" + std::to_string(frameHeight) + " frame (X0 X1 Y0 Y1, half-open)");
}

size_t Film::floatsPerPixelFor(const AovSet& a) {
  return 4 + (a.depth ? 1 : 0) + (a.normal ? 3 : 0) + (a.albedo ? 3 : 0) + (a.object ? 1 : 0) + (a.position ? 3 : 0) +
         (a.passes ? 3 * kPasses : 0) + size_t(4 * std::max(0, a.cryptoRanks)) + (a.samples ? 1 : 0);
}

namespace {
// n floats from `from` to `to` with non-temporal stores: a pasted tile's lines are not
// read again until the frame is written, and ordinary stores first read every line of
// the frame's film into the cache (12 MB at 1024x768) only to overwrite it.
void streamFloats(const float* from, size_t n, float* to) {
  size_t i = 0;
  for (; i < n && (reinterpret_cast<uintptr_t>(to + i) & 15) != 0; ++i) to[i] = from[i];
  for (; i + 4 <= n; i += 4) _mm_stream_ps(to + i, _mm_loadu_ps(from + i));
  for (; i < n; ++i) to[i] = from[i];
}

// Copies window `w` (inside both films' windows) from `src` to `dst`, plane by plane;
// `stream`: with non-temporal stores (see streamFloats).
void copyPixels(const Film& src, Film& dst, const PixelBounds& w, bool stream) {
  std::array<const float*, Film::kMaxPlanes> from;  // no allocation: it runs once per tile
  size_t planes = 0;
  src.forEachPlane([&](const float* p, size_t) { from[planes++] = p; });
  size_t plane = 0;
  dst.forEachPlane([&](float* to, size_t k) {
    const float* p = from[plane++];
    for (int y = w.y0; y < w.y1; ++y) {
      const float* line = p + src.index(w.x0, y) * k;
      const size_t n = size_t(w.width()) * k;
      float* out = to + dst.index(w.x0, y) * k;
      if (stream)
        streamFloats(line, n, out);
      else
        std::copy_n(line, n, out);
    }
  });
  // Non-temporal stores are weakly ordered: fenced before the tile is reported done.
  if (stream) _mm_sfence();
}
}  // namespace

Film Film::extract(const PixelBounds& part) const {
  assert(window_.contains(part));
  Film out(frameWidth_, frameHeight_, part, aovs_);
  copyPixels(*this, out, part, false);
  return out;
}

void Film::paste(const Film& part) {
  assert(window_.contains(part.window()));
  copyPixels(part, *this, part.window(), true);
}

}  // namespace lumina
