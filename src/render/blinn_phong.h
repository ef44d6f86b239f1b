#pragma once
// The Blinn-Phong term of one light: kd max(0, n.l) + ks max(0, n.h)^shininess, times the
// light's radiance, with h the normalized halfway vector of l and v.
#include <cmath>

#include "math/vec.h"
#include "scene/scene.h"

namespace lumina {

// n, l, v unit; l points toward the light, v toward the viewer.
inline Color blinnPhong(const Material& m, const Vec3f& n, const Vec3f& l, const Vec3f& v, const Color& radiance) {
  const float nl = dot(n, l);
  if (nl <= 0.f) return Color(0.f);
  const Vec3f h = normalize(l + v);
  const float nh = std::max(0.f, dot(n, h));
  const float spec = m.shininess > 0.f ? std::pow(nh, m.shininess) : 1.f;
  return (m.diffuse * nl + m.specular * spec) * radiance;
}

}  // namespace lumina
