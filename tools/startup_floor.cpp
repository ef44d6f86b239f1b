// tools/startup-floor: the least a process can do that counts as "a render": create an
// Embree device, build one triangle, trace 16x16 rays in a TBB loop, write a 16x16 half
// RGBA EXR through OpenEXR. Its wall time is the floor for Lumina's start-up figure
// (tools/bench's startup_ratio): what loading Embree, TBB and OpenEXR and touching each
// once costs on this machine. It links nothing else, on purpose.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfRgba.h>
#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <cstdio>
#include <vector>

int main(int argc, char** argv) {
  const char* path = argc > 1 ? argv[1] : "startup-floor.exr";
  constexpr int kSize = 16;
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  RTCGeometry tri = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(tri, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3));
  const float verts[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  for (int i = 0; i < 9; ++i) v[i] = verts[i];
  auto* idx = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(tri, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 1));
  idx[0] = 0, idx[1] = 1, idx[2] = 2;
  rtcCommitGeometry(tri);
  rtcAttachGeometry(scene, tri);
  rtcReleaseGeometry(tri);
  rtcCommitScene(scene);

  std::vector<Imf::Rgba> px(kSize * kSize);
  tbb::parallel_for(0, kSize, [&](int y) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int x = 0; x < kSize; ++x) {
      RTCRayHit rh{};
      rh.ray.org_x = -1 + 2 * (x + 0.5f) / kSize;
      rh.ray.org_y = 1 - 2 * (y + 0.5f) / kSize;
      rh.ray.org_z = -1;
      rh.ray.dir_z = 1;
      rh.ray.tfar = 1e30f;
      rh.ray.mask = ~0u;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      const float c = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? 0.f : 1.f;
      px[size_t(y * kSize + x)] = Imf::Rgba(c, c, c, c);
    }
  });

  Imf::Header header(kSize, kSize);
  for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, Imf::Channel(Imf::HALF));
  Imf::FrameBuffer fb;
  const size_t xs = sizeof(Imf::Rgba), ys = xs * kSize;
  char* base = reinterpret_cast<char*>(px.data());
  fb.insert("R", Imf::Slice(Imf::HALF, base + offsetof(Imf::Rgba, r), xs, ys));
  fb.insert("G", Imf::Slice(Imf::HALF, base + offsetof(Imf::Rgba, g), xs, ys));
  fb.insert("B", Imf::Slice(Imf::HALF, base + offsetof(Imf::Rgba, b), xs, ys));
  fb.insert("A", Imf::Slice(Imf::HALF, base + offsetof(Imf::Rgba, a), xs, ys));
  Imf::OutputFile out(path, header);
  out.setFrameBuffer(fb);
  out.writePixels(kSize);

  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return 0;
}
