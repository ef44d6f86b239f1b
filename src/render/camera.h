#pragma once
// Pinhole camera: pixel coordinates (x right, y down from the top row) to world rays.
#include <algorithm>
#include <cmath>

#include "math/ray.h"
#include "scene/scene.h"

namespace lumina {

// How a camera ray's direction changes from one pixel to the next (for texture
// filtering): the unnormalized direction forward + x right + y up is linear in the pixel,
// so its steps are constant. Lookups take the footprint of one sample of spp (scaled as
// pbrt does, by 1 / sqrt(spp), at least 1/8 of a pixel).
struct PixelSteps {
  Vec3f dDdx, dDdy;
  Vec3f forward;
  float scale = 1.f;
};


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

  // n rays through (px[i], py[i]), in lanes the compiler can vectorize: sqrt and
  // divide are correctly rounded in SIMD as in scalar, so each ray is exactly the one
  // generate(px[i], py[i]) gives.
  void generate(const float* px, const float* py, int n, Ray* out) const {
    constexpr int kMax = 16;
    float dx[kMax], dy[kMax], dz[kMax];
    for (int i = 0; i < kMax; ++i) {  // all 16 lanes: a fixed count vectorizes cleanly
      const float sx = 2.f * px[std::min(i, n - 1)] / float(width_) - 1.f;
      const float sy = 1.f - 2.f * py[std::min(i, n - 1)] / float(height_);
      const float x = forward_.x + right_.x * sx + up_.x * sy;
      const float y = forward_.y + right_.y * sx + up_.y * sy;
      const float z = forward_.z + right_.z * sx + up_.z * sy;
      const float len = std::sqrt(x * x + y * y + z * z);
      dx[i] = x / len;
      dy[i] = y / len;
      dz[i] = z / len;
    }
    for (int i = 0; i < n; ++i) {
      Ray& r = out[i];
      r.org = origin_;
      r.dir = {dx[i], dy[i], dz[i]};
      r.tnear = 0.f;
      r.tfar = INFINITY;
      r.kind = RayKind::Primary;
    }
  }

  const Vec3f& forward() const { return forward_; }

  // The unnormalized direction forward + sx right + sy up changes by these per pixel
  // (sx grows 2/width per pixel, sy falls 2/height); see PixelSteps.
  PixelSteps pixelSteps(int spp) const {
    PixelSteps s;
    s.dDdx = right_ * (2.f / float(width_));
    s.dDdy = up_ * (-2.f / float(height_));
    s.forward = forward_;
    s.scale = std::max(0.125f, 1.f / std::sqrt(float(std::max(1, spp))));
    return s;
  }

 private:
  Vec3f origin_, forward_, right_, up_;
  int width_, height_;
};

}  // namespace lumina
