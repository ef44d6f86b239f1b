#include "render/camera.h"
#include "util/avx2.h"

namespace lumina {

// PinholeCamera::directions, 8 lanes to a register: sx = 2 px / width - 1,
// sy = 1 - 2 py / height, then forward + right sx + up sy over its length, each sum and
// product in the scalar's order (-ffp-contract=off keeps them apart).
[[gnu::target("avx2")]] void cameraDirections8(const Vec3f& f, const Vec3f& r, const Vec3f& u, float width,
                                               float height, const float* px, const float* py, float* dx, float* dy,
                                               float* dz) {
  using namespace avx2;
  const V two = splat(2.f), one = splat(1.f), w = splat(width), h = splat(height);
  for (int i = 0; i < kPacketLanes; i += 8) {
    const V sx = sub(div(mul(two, load(px + i)), w), one);
    const V sy = sub(one, div(mul(two, load(py + i)), h));
    const V x = add(add(splat(f.x), mul(splat(r.x), sx)), mul(splat(u.x), sy));
    const V y = add(add(splat(f.y), mul(splat(r.y), sx)), mul(splat(u.y), sy));
    const V z = add(add(splat(f.z), mul(splat(r.z), sx)), mul(splat(u.z), sy));
    const V len = sqrt(dot3(x, y, z, x, y, z));
    _mm256_store_ps(dx + i, div(x, len));
    _mm256_store_ps(dy + i, div(y, len));
    _mm256_store_ps(dz + i, div(z, len));
  }
}

}  // namespace lumina
