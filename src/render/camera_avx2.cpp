#include "render/camera.h"
#include "util/avx2.h"

namespace lumina {

// PinholeCamera::directions, 8 lanes to a register: sx = 2 px / width - 1,
// sy = 1 - 2 py / height, then forward + right sx + up sy over its length, each sum and
// product in the scalar's order (-ffp-contract=off keeps them apart).
[[gnu::target("avx2")]] void cameraDirections8(const CameraBasis& b, const float* px, const float* py, float* dx,
                                               float* dy, float* dz) {
  using namespace avx2;
  const V two = splat(2.f), one = splat(1.f), w = splat(b.width), h = splat(b.height);
  for (int i = 0; i < kPacketLanes; i += 8) {
    const V sx = sub(div(mul(two, load(px + i)), w), one);
    const V sy = sub(one, div(mul(two, load(py + i)), h));
    const V x = add(add(splat(b.fx), mul(splat(b.rx), sx)), mul(splat(b.ux), sy));
    const V y = add(add(splat(b.fy), mul(splat(b.ry), sx)), mul(splat(b.uy), sy));
    const V z = add(add(splat(b.fz), mul(splat(b.rz), sx)), mul(splat(b.uz), sy));
    const V len = sqrt(dot3(x, y, z, x, y, z));
    _mm256_store_ps(dx + i, div(x, len));
    _mm256_store_ps(dy + i, div(y, len));
    _mm256_store_ps(dz + i, div(z, len));
  }
}

}  // namespace lumina
