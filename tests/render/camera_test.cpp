// The camera: its 16-lane generator must give the very rays the scalar one does, since
// the tile loop uses one and the checks and stability suite the other; also into a
// packet primed once and reused (the tile loop's), after hits were written into it.
#include "render/camera.h"

#include <gtest/gtest.h>

#include <cstring>

#include "util/cpu.h"

namespace lumina {
namespace {

// Both packet forms: the SSE2 loop, and cameraDirections8 where the CPU has AVX2.
void expectPacketsGiveTheScalarRays(bool avx2) {
  Camera c;
  c.position = {0.3f, 1.7f, 5.6f};
  c.lookAt = {0.f, 0.75f, 0.f};
  c.fovDegrees = 38.f;
  c.width = 1024;
  c.height = 768;
  const PinholeCamera camera(c, avx2);
  long differ = 0, lanes = 0;
  // The tile loop's packet: primed once, then given directions packet after packet.
  RayPacket reused;
  camera.prime(reused);
  // Full blocks and partial ones (n < 16 repeats the last lane), over the whole frame with
  // jittered positions, so that every rounding of the divide and the sqrt is compared.
  for (int n : {16, 7, 1}) {
    for (int y = 0; y < c.height; y += 13) {
      float px[16], py[16];
      for (int i = 0; i < n; ++i) {
        px[i] = float((y * 31 + i * 67) % c.width) + 0.1234567f * float(i % 8);
        py[i] = float(y) + 0.7654321f * float(i % 5) / 5.f;
      }
      RayPacket packet;
      camera.generate(px, py, n, packet);
      camera.generatePrimed(px, py, n, reused);
      for (int i = 0; i < n; ++i, ++lanes) {
        const Ray one = camera.generate(px[i], py[i]);
        for (const RayPacket* p : {&packet, &reused}) {
          const Ray lane = p->ray(i);
          differ += std::memcmp(&one.org, &lane.org, sizeof one.org) != 0 ||
                    std::memcmp(&one.dir, &lane.dir, sizeof one.dir) != 0 || one.tnear != lane.tnear ||
                    one.tfar != lane.tfar || one.kind != lane.kind;
        }
      }
      for (int i = 0; i < kPacketLanes; ++i) {  // what an intersect writes back, as a hit
        reused.tfar[i] = 0.25f * float(i);
        reused.geomId[i] = reused.primId[i] = uint32_t(i);
      }
    }
  }
  EXPECT_EQ(differ, 0) << "of " << lanes;
}

TEST(Camera, SixteenLanesGiveTheScalarRaysBitForBit) {
  expectPacketsGiveTheScalarRays(false);
}

TEST(Camera, AndSoDoTheAvx2Lanes) {
  if (!cpuHasAvx2()) GTEST_SKIP() << "no AVX2 on this CPU";
  expectPacketsGiveTheScalarRays(true);
}

}  // namespace
}  // namespace lumina
