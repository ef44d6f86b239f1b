// The camera: its 16-lane generator must give the very rays the scalar one does, since
// the tile loop uses one and the checks and stability suite the other; also into a
// packet primed once and reused (the tile loop's), after hits were written into it.
#include "render/camera.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "util/cpu.h"

namespace lumina {
namespace {

// The showcase's view, off centre, at width x height.
Camera testCamera(int width, int height) {
  Camera c;
  c.position = {0.3f, 1.7f, 5.6f};
  c.lookAt = {0.f, 0.75f, 0.f};
  c.fovDegrees = 38.f;
  c.width = width;
  c.height = height;
  return c;
}

// Both packet forms: the SSE2 loop, and cameraDirections8 where the CPU has AVX2.
void expectPacketsGiveTheScalarRays(bool avx2) {
  const Camera c = testCamera(1024, 768);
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

// The AVX-512 block samples (blockSampleDirections): BlockSampler::sample's jitter, the
// pixel positions and the directions in one kernel, several samples at once, against
// the three apart, for every sample of blocks across the frame, full and partial (lanes
// n..15 repeat the last), at 4 and 9 spp (runs of 4 and one of 1, so the generators must
// also be left as sample() leaves them).
TEST(Camera, Avx512BlockSamplesGiveTheSamplerAndCameraRaysBitForBit) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "no AVX-512 on this CPU";
  const Camera c = testCamera(1021, 767);
  const PinholeCamera camera(c, true);
  long differ = 0, lanes = 0;
  RayPacket fused, apart;
  camera.prime(fused);
  camera.prime(apart);
  for (int spp : {4, 9})
    for (int n : {16, 7, 1})
      for (int by = 0; by < c.height; by += 52)
        for (int bx = 0; bx < c.width; bx += 36) {
          int xs[16], ys[16];
          for (int k = 0; k < n; ++k) {
            xs[k] = std::min(bx + k % 4, c.width - 1);
            ys[k] = std::min(by + k / 4, c.height - 1);
          }
          BlockSampler one(xs, ys, n, spp, 7u, false, false), other(xs, ys, n, spp, 7u, false, true);
          // Ahead in runs of 4, then the rest (5 of 9 spp: 4 and 1), as the tile loop does.
          CameraDirections16 ahead[4];
          for (int s = 0; s < spp; ++s) {
            float dx[16], dy[16], px[16], py[16];
            one.sample(s, dx, dy);
            for (int k = 0; k < n; ++k) {
              px[k] = float(xs[k]) + dx[k];
              py[k] = float(ys[k]) + dy[k];
            }
            camera.generatePrimed(px, py, n, apart);
            if (s % 4 == 0) camera.blockSampleDirections(other, s, std::min(4, spp - s), xs, ys, n, ahead);
            for (int k = 0; k < kPacketLanes; ++k) fused.tfar[k] = 0.5f;  // as a hit leaves it
            PinholeCamera::primeDirections(ahead[s % 4], fused);
            for (int k = 0; k < kPacketLanes; ++k, ++lanes) {
              const Ray a = apart.ray(k), b = fused.ray(k);
              differ += std::memcmp(&a.org, &b.org, sizeof a.org) != 0 ||
                        std::memcmp(&a.dir, &b.dir, sizeof a.dir) != 0 || a.tnear != b.tnear || a.tfar != b.tfar;
            }
          }
        }
  EXPECT_EQ(differ, 0) << "of " << lanes;
  EXPECT_GT(lanes, 10000);
}

}  // namespace
}  // namespace lumina
