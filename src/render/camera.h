#pragma once
// Pinhole camera: pixel coordinates (x right, y down from the top row) to world rays.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "accel/ray_packet.h"
#include "math/ray.h"
#include "output/exr_file.h"
#include "render/sampler.h"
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

// The unit directions forward + right sx + up sy through 16 pixel positions (px[i],
// py[i]), in AVX2, 8 lanes to a register (camera_avx2.cpp; only where cpuHasAvx2()): each
// operation of PinholeCamera::generate's in its order, so the same bits.
void cameraDirections8(const Vec3f& forward, const Vec3f& right, const Vec3f& up, float width, float height,
                       const float* px, const float* py, float* dx, float* dy, float* dz);

// Camera ray directions of 16 lanes, for one sample.
struct alignas(64) CameraDirections16 {
  float x[kPacketLanes], y[kPacketLanes], z[kPacketLanes];
};

// Samples first .. first + count - 1 of a BlockSampler's 16 lanes (its generators `rng`,
// its strata `cells`) as the directions through the pixels (xs[k], ys[k]), into out[0 ..
// count - 1], in AVX-512 (camera_avx512.cpp; only where cpuHasAvx512f()):
// BlockSampler::sample, then generatePrimed through xs[k] + dx[k], ys[k] + dy[k], in
// one kernel, the same bits. Lanes n..15 repeat the last.
void cameraSampleDirections16(PcgLanes& rng, const BlockCells& cells, int first, int count, const int* xs,
                              const int* ys, int n, const Vec3f& forward, const Vec3f& right, const Vec3f& up,
                              float width, float height, CameraDirections16* out);

class PinholeCamera {
 public:
  // `avx2`: packets' directions by cameraDirections8.
  explicit PinholeCamera(const Camera& c, bool avx2 = false)
      : origin_(c.position), width_(c.width), height_(c.height), avx2_(avx2) {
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

  // The rays through (px[i], py[i]) for lanes 0..n-1 of a packet (lanes n..15 repeat
  // the last), computed in lanes the compiler vectorizes: sqrt and divide are correctly
  // rounded in SIMD as in scalar, so each ray is exactly the one generate(px[i], py[i])
  // gives.
  void generate(const float* px, const float* py, int n, RayPacket& out) const {
    prime(out);
    generatePrimed(px, py, n, out);
  }
  // What every camera ray shares (origin, tnear, kind), written once for a packet that
  // then carries camera rays only: generatePrimed writes the rest. Intersectors leave
  // these fields alone.
  void prime(RayPacket& out) const {
    for (int i = 0; i < kPacketLanes; ++i) {
      out.orgX[i] = origin_.x;
      out.orgY[i] = origin_.y;
      out.orgZ[i] = origin_.z;
      out.tnear[i] = 0.f;
      out.kind[i] = RayKind::Primary;
    }
  }
  // generate() into a packet prime() has written: directions and tfar only.
  void generatePrimed(const float* px, const float* py, int n, RayPacket& out) const {
    const auto same = [](int i) { return i; };
    const auto clamped = [n](int i) { return std::min(i, n - 1); };
    if (avx2_) {  // straight into the packet, with the 32-byte stores Embree's loads forward from
      alignas(32) float x[kPacketLanes], y[kPacketLanes];
      for (int i = 0; i < kPacketLanes; ++i) {
        x[i] = px[clamped(i)];
        y[i] = py[clamped(i)];
      }
      cameraDirections8(forward_, right_, up_, float(width_), float(height_), x, y, out.dirX, out.dirY, out.dirZ);
    } else {
      float dx[kPacketLanes], dy[kPacketLanes], dz[kPacketLanes];  // locals: no aliasing, so the loop vectorizes
      if (n == kPacketLanes)  // nearly every packet: straight loads, no lane clamp to gather through
        directions(px, py, same, dx, dy, dz);
      else
        directions(px, py, clamped, dx, dy, dz);
      for (int i = 0; i < kPacketLanes; ++i) {
        out.dirX[i] = dx[i];
        out.dirY[i] = dy[i];
        out.dirZ[i] = dz[i];
      }
    }
    for (int i = 0; i < kPacketLanes; ++i) out.tfar[i] = INFINITY;
  }

  // Samples first .. first + count - 1 of `block` through its pixels (xs[k], ys[k]), in
  // order (cameraSampleDirections16; only where cpuHasAvx512f()); a sample's
  // directions go into a packet prime() has written by primeDirections.
  void blockSampleDirections(BlockSampler& block, int first, int count, const int* xs, const int* ys, int n,
                             CameraDirections16* out) const {
    cameraSampleDirections16(block.generators(), block.cells(), first, count, xs, ys, n, forward_, right_, up_,
                             float(width_), float(height_), out);
  }
  // What generatePrimed writes, from directions worked out ahead: the directions and tfar.
  static void primeDirections(const CameraDirections16& d, RayPacket& out) {
    std::memcpy(out.dirX, d.x, sizeof d.x);
    std::memcpy(out.dirY, d.y, sizeof d.y);
    std::memcpy(out.dirZ, d.z, sizeof d.z);
    for (int i = 0; i < kPacketLanes; ++i) out.tfar[i] = INFINITY;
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
  // generate's unit directions for all 16 lanes, lane i through pixel position lane(i).
  template <class Lane>
  [[gnu::always_inline]] void directions(const float* px, const float* py, Lane lane, float* dx, float* dy,
                                         float* dz) const {
    for (int i = 0; i < kPacketLanes; ++i) {  // all 16 lanes: a fixed count vectorizes cleanly
      const float sx = 2.f * px[lane(i)] / float(width_) - 1.f;
      const float sy = 1.f - 2.f * py[lane(i)] / float(height_);
      const float x = forward_.x + right_.x * sx + up_.x * sy;
      const float y = forward_.y + right_.y * sx + up_.y * sy;
      const float z = forward_.z + right_.z * sx + up_.z * sy;
      const float len = std::sqrt(x * x + y * y + z * z);
      dx[i] = x / len;
      dy[i] = y / len;
      dz[i] = z / len;
    }
  }

  Vec3f origin_, forward_, right_, up_;
  int width_, height_;
  bool avx2_;
};

// OpenEXR's standard camera attributes for this camera, whose render space starts at
// world position `origin` (Scene::origin): worldToCamera (left-handed camera space: x
// right, y up, z the viewing direction, the origin at the camera) and worldToNDC ((0, 0)
// the display window's top-left corner, (1, 1) its bottom-right, after the homogeneous
// divide; z is to be discarded). Computed in double from the camera's own float axes;
// rounded to float only at the end, as the M44f attributes hold them.
struct CameraMatrices {
  Matrix44f worldToCamera, worldToNDC;
};

inline CameraMatrices cameraMatrices(const Camera& c, const Vec3d& origin) {
  const Vec3d forward(normalize(c.lookAt - c.position));
  const Vec3d right(normalize(cross(Vec3f(forward), c.up)));
  const Vec3d up = cross(right, forward);
  const double halfHeight = double(std::tan(0.5f * c.fovDegrees * float(M_PI) / 180.f));
  const double halfWidth = halfHeight * double(c.width) / double(c.height);
  const Vec3d eye = origin + Vec3d(c.position);
  const double w2c[4][4] = {{right.x, up.x, forward.x, 0},
                            {right.y, up.y, forward.y, 0},
                            {right.z, up.z, forward.z, 0},
                            {-dot(eye, right), -dot(eye, up), -dot(eye, forward), 1}};
  // Camera to NDC, row vectors: X = x / (2 halfWidth) + z / 2, Y = -y / (2 halfHeight) + z / 2,
  // W = z; so X / W and Y / W are the image fractions. Z = 1 keeps the matrix invertible.
  const double c2n[4][4] = {{0.5 / halfWidth, 0, 0, 0}, {0, -0.5 / halfHeight, 0, 0}, {0.5, 0.5, 0, 1}, {0, 0, 1, 0}};
  CameraMatrices out;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) {
      double sum = 0;
      for (int j = 0; j < 4; ++j) sum += w2c[r][j] * c2n[j][k];
      out.worldToCamera.m[r][k] = float(w2c[r][k]);
      out.worldToNDC.m[r][k] = float(sum);
    }
  return out;
}

}  // namespace lumina
