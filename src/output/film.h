#pragma once
// The image being rendered: colour and coverage always, AOV planes only when asked for.
// The film does not know how its pixels were computed.
//
// A film holds a data window (PixelBounds) of a frame that may be larger: a crop for a
// render farm, one tile for a distributed render, or the whole frame. Pixel coordinates
// are always the frame's, so a pixel's value does not depend on which window holds it.
#include <cstdint>
#include <type_traits>
#include <vector>

#include "math/vec.h"

namespace lumina {

struct AovSet {
  bool depth = false, normal = false, albedo = false, object = false;
  bool any() const { return depth || normal || albedo || object; }
};

// Pixels [x0, x1) x [y0, y1) of a frame, as pbrt's pixel bounds and EXR's data window
// (whose max corner is inclusive; the writer converts).
struct PixelBounds {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
  size_t area() const { return empty() ? 0 : size_t(width()) * size_t(height()); }
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  bool contains(const PixelBounds& o) const { return o.x0 >= x0 && o.x1 <= x1 && o.y0 >= y0 && o.y1 <= y1; }
  bool overlaps(const PixelBounds& o) const { return o.x0 < x1 && x0 < o.x1 && o.y0 < y1 && y0 < o.y1; }
  bool operator==(const PixelBounds& o) const { return x0 == o.x0 && x1 == o.x1 && y0 == o.y0 && y1 == o.y1; }
};

// A crop window in fractions of the frame, as pbrt's: pixel edges are rounded up at both
// ends, so crops that share a fraction share the pixel edge and tile the frame exactly.
// Throws InputError (naming `what`) for fractions outside [0, 1], reversed ranges, or a
// window with no pixels.
PixelBounds cropWindowToPixels(double x0, double x1, double y0, double y1, int frameWidth, int frameHeight,
                               const char* what);
// Checks pixel bounds given by the user against the frame; throws InputError naming `what`.
void validatePixelBounds(const PixelBounds& b, int frameWidth, int frameHeight, const char* what);

// Z written for pixels where no sample hit anything: the largest finite float, so that
// depth-based compositing treats them as infinitely far without putting Inf in the file.
constexpr float kBackgroundDepth = 3.402823466e+38f;

class Film {
 public:
  // The whole frame.
  Film(int width, int height, const AovSet& aovs);
  // Only `window` of a frameWidth x frameHeight frame.
  Film(int frameWidth, int frameHeight, const PixelBounds& window, const AovSet& aovs);

  // The data window's size: what the pixel vectors hold.
  int width() const { return window_.width(); }
  int height() const { return window_.height(); }
  int frameWidth() const { return frameWidth_; }
  int frameHeight() const { return frameHeight_; }
  const PixelBounds& window() const { return window_; }
  const AovSet& aovs() const { return aovs_; }
  // Index of frame pixel (x, y), which must lie inside the window.
  size_t index(int x, int y) const {
    return size_t(y - window_.y0) * size_t(window_.width()) + size_t(x - window_.x0);
  }

  // Every plane as floats (colour as 3 per pixel, normal 3, albedo 3, the rest 1), in a
  // fixed order: for serializing tiles and copying windows plane by plane.
  template <class F>
  void forEachPlane(F&& f) { planesOf(*this, f); }
  template <class F>
  void forEachPlane(F&& f) const { planesOf(*this, f); }
  // Floats per pixel over all planes.
  size_t floatsPerPixel() const { return floatsPerPixelFor(aovs_); }
  static size_t floatsPerPixelFor(const AovSet& aovs);

  // A copy of `part` of this film's window.
  Film extract(const PixelBounds& part) const;
  // Copies `part` (same frame and AOVs, window inside this one's) into place.
  void paste(const Film& part);

  std::vector<Color> color;
  std::vector<float> alpha;
  std::vector<float> depth;    // empty unless aovs.depth
  std::vector<Vec3f> normal;   // empty unless aovs.normal
  std::vector<Color> albedo;   // empty unless aovs.albedo
  std::vector<float> objectId; // empty unless aovs.object

 private:
  template <class Self, class F>
  static void planesOf(Self& film, F& f) {
    using P = std::conditional_t<std::is_const_v<Self>, const float*, float*>;
    f(reinterpret_cast<P>(film.color.data()), size_t(3));
    f(film.alpha.data(), size_t(1));
    if (film.aovs_.depth) f(film.depth.data(), size_t(1));
    if (film.aovs_.normal) f(reinterpret_cast<P>(film.normal.data()), size_t(3));
    if (film.aovs_.albedo) f(reinterpret_cast<P>(film.albedo.data()), size_t(3));
    if (film.aovs_.object) f(film.objectId.data(), size_t(1));
  }

  int frameWidth_, frameHeight_;
  PixelBounds window_;
  AovSet aovs_;
};

}  // namespace lumina
