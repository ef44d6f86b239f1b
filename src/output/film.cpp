#include "output/film.h"

namespace lumina {

Film::Film(int width, int height, const AovSet& aovs) : width_(width), height_(height), aovs_(aovs) {
  const size_t n = size_t(width) * size_t(height);
  color.assign(n, Color(0.f));
  alpha.assign(n, 0.f);
  if (aovs.depth) depth.assign(n, kBackgroundDepth);
  if (aovs.normal) normal.assign(n, Vec3f(0.f));
  if (aovs.albedo) albedo.assign(n, Color(0.f));
  if (aovs.object) objectId.assign(n, 0.f);
}

}  // namespace lumina
