#pragma once
// Pinhole camera: pixel coordinates (x right, y down from the top row) to world rays.
#include <cmath>

#include "math/ray.h"
#include "scene/scene.h"

namespace lumina {

class PinholeCamera {
 public:
  explicit PinholeCamera(const Camera& c) : origin_(c.position), width_(c.width), height_(c.height) {
    const Vec3f forward = normalize(c.lookAt - c.position);
    const Vec3f right = normalize(cross(forward, c.up));
    const Vec3f up = cross(right, forward);
    const float halfHeight = std::tan(0.5f * c.fovDegrees * float(M_PI) / 180.f);
    const float halfWidth = halfHeight * float(c.width) / float(c.height);
    forward_ = forward;
    right_ = right * halfWidth;
    up_ = up * halfHeight;
  }

  // (px, py) in pixels, continuous: the centre of pixel (i, j) is (i + 0.5, j + 0.5).
  Ray generate(float px, float py) const {
    Ray r;
    generate(px, py, r);
    return r;
  }
  // The same, written in place (the tile loop fills arrays of 16).
  void generate(float px, float py, Ray& r) const {
    const float sx = 2.f * px / float(width_) - 1.f;
    const float sy = 1.f - 2.f * py / float(height_);
    r.org = origin_;
    r.dir = normalize(forward_ + right_ * sx + up_ * sy);
    r.tnear = 0.f;
    r.tfar = INFINITY;
    r.kind = RayKind::Primary;
  }

  const Vec3f& forward() const { return forward_; }

 private:
  Vec3f origin_, forward_, right_, up_;
  int width_, height_;
};

}  // namespace lumina
