#pragma once
// The image being rendered: colour and coverage always, AOV planes only when asked for.
// The film does not know how its pixels were computed.
#include <cstdint>
#include <vector>

#include "math/vec.h"

namespace lumina {

struct AovSet {
  bool depth = false, normal = false, albedo = false, object = false;
  bool any() const { return depth || normal || albedo || object; }
};

// Z written for pixels where no sample hit anything: the largest finite float, so that
// depth-based compositing treats them as infinitely far without putting Inf in the file.
constexpr float kBackgroundDepth = 3.402823466e+38f;

class Film {
 public:
  Film(int width, int height, const AovSet& aovs);

  int width() const { return width_; }
  int height() const { return height_; }
  const AovSet& aovs() const { return aovs_; }
  size_t index(int x, int y) const { return size_t(y) * size_t(width_) + size_t(x); }

  std::vector<Color> color;
  std::vector<float> alpha;
  std::vector<float> depth;    // empty unless aovs.depth
  std::vector<Vec3f> normal;   // empty unless aovs.normal
  std::vector<Color> albedo;   // empty unless aovs.albedo
  std::vector<float> objectId; // empty unless aovs.object

 private:
  int width_, height_;
  AovSet aovs_;
};

}  // namespace lumina
