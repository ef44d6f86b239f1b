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

// The light passes: one RGB group per term of the shading model. Summed, they give the
// beauty (R, G, B) to float rounding.
// - ambient, diffuse, specular: the terms at the surface the camera sees (emitters'
//   light included in diffuse and specular);
// - emission: what that surface emits (Ke), and the colour of an unlit (MTL illum 0) one;
// - reflection, refraction: everything that arrives through the first mirror or glass
//   bounce, whatever it met further on;
// - background: camera rays that hit nothing.
enum class Pass : uint8_t { Ambient, Diffuse, Specular, Emission, Reflection, Refraction, Background, Count };
constexpr size_t kPasses = size_t(Pass::Count);
const char* passName(Pass p);  // "diffuse", ...: the EXR group's name

// Cryptomatte's default rank depth (the specification's suggestion): 6 ids per pixel
// and layer, in 3 RGBA groups.
constexpr int kDefaultCryptoRanks = 6;

struct AovSet {
  bool depth = false, normal = false, albedo = false, object = false;
  bool position = false;  // P.X/P.Y/P.Z: world position of the first hit
  bool passes = false;    // the light passes (Pass)
  int cryptoRanks = 0;    // Cryptomatte ids per pixel and layer; 0: no Cryptomatte
  bool samples = false;   // the camera samples each pixel took (adaptive sampling)
  bool any() const { return depth || normal || albedo || object || position || passes || cryptoRanks > 0 || samples; }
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
  size_t index(int x, int y) const { return size_t(y - window_.y0) * size_t(window_.width()) + size_t(x - window_.x0); }

  // Every plane as floats (colour as 3 per pixel, normal 3, albedo 3, the rest 1), in a
  // fixed order: for serializing tiles and copying windows plane by plane.
  template <class F>
  void forEachPlane(F&& f) {
    planesOf(*this, f);
  }
  template <class F>
  void forEachPlane(F&& f) const {
    planesOf(*this, f);
  }
  // The most planes forEachPlane visits: colour, alpha, 5 AOVs, the passes, 2 Cryptomatte
  // layers and the sample counts.
  static constexpr size_t kMaxPlanes = 2 + 5 + kPasses + 2 + 1;
  // Floats per pixel over all planes.
  size_t floatsPerPixel() const { return floatsPerPixelFor(aovs_); }
  // The bytes of all planes over the window.
  size_t planeBytes() const { return window_.area() * floatsPerPixel() * sizeof(float); }
  static size_t floatsPerPixelFor(const AovSet& aovs);

  // Moves the film to `window` of the same frame, every pixel as a new film's: a scratch
  // film reused tile after tile keeps its storage.
  void reset(const PixelBounds& window);

  // A copy of `part` of this film's window.
  Film extract(const PixelBounds& part) const;
  // Copies `part` (same frame and AOVs, window inside this one's) into place.
  void paste(const Film& part);

  std::vector<Color> color;
  std::vector<float> alpha;
  std::vector<float> depth;            // empty unless aovs.depth
  std::vector<Vec3f> normal;           // empty unless aovs.normal
  std::vector<Color> albedo;           // empty unless aovs.albedo
  std::vector<float> objectId;         // empty unless aovs.object
  std::vector<Vec3f> position;         // empty unless aovs.position
  std::vector<Color> passes[kPasses];  // each empty unless aovs.passes
  // Cryptomatte, 2 * aovs.cryptoRanks floats per pixel (id, coverage; ranked by coverage),
  // for the object names and the material names. Empty unless aovs.cryptoRanks > 0.
  std::vector<float> cryptoObject, cryptoMaterial;
  std::vector<float> samples;  // empty unless aovs.samples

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
    if (film.aovs_.position) f(reinterpret_cast<P>(film.position.data()), size_t(3));
    if (film.aovs_.passes)
      for (auto& pass : film.passes) f(reinterpret_cast<P>(pass.data()), size_t(3));
    if (film.aovs_.cryptoRanks > 0) {
      f(film.cryptoObject.data(), size_t(2 * film.aovs_.cryptoRanks));
      f(film.cryptoMaterial.data(), size_t(2 * film.aovs_.cryptoRanks));
    }
    if (film.aovs_.samples) f(film.samples.data(), size_t(1));
  }

  void clearPlanes();  // every plane sized to the window and set to its empty value

  int frameWidth_, frameHeight_;
  PixelBounds window_;
  AovSet aovs_;
};

}  // namespace lumina
