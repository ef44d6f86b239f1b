#include "accel/embree_accel.h"

#include <emmintrin.h>
#include <immintrin.h>

#include <cmath>
#include <cstddef>
#include <cstring>

#include "accel/sphere_math.h"
#include "util/cpu.h"
#include "util/error.h"
#include "util/progress.h"

namespace lumina {

namespace {

// Instance hits: Embree names the instance in instID and the prototype's triangle in
// primID; Lumina's convention folds that into geomId (Scene::instanceGeom).
uint32_t hitGeomId(unsigned geomID, unsigned instID) {
  return instID != RTC_INVALID_GEOMETRY_ID ? instID : geomID;
}

void recordDeviceError(void* userPtr, RTCError /*code*/, const char* message) {
  auto* error = static_cast<std::string*>(userPtr);
  if (error->empty()) error->assign(message ? message : "unknown Embree error");
}

// The sphere's float data promoted to double: every product below is exact or nearly so.
double sphereHitT(const Sphere& s, const Vec3d& o, const Vec3d& d, double tnear, double tfar) {
  return lumina::sphereHitT(Vec3d(s.center), double(s.radius), o, d, tnear, tfar);
}

void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = s.center.x - s.radius;
  b->lower_y = s.center.y - s.radius;
  b->lower_z = s.center.z - s.radius;
  b->upper_x = s.center.x + s.radius;
  b->upper_y = s.center.y + s.radius;
  b->upper_z = s.center.z + s.radius;
}

Vec3d rayOrigin(RTCRayN* ray, unsigned N, unsigned i) {
  return {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
}
Vec3d rayDirection(RTCRayN* ray, unsigned N, unsigned i) {
  return {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
}

// Embree calls the callbacks with at most the widest packet Lumina traces.
constexpr unsigned kMaxPairedLanes = 16;

// The active lanes of a callback's rays in double, two at a time through
// sphereHitTPair (an odd last lane is paired with itself): t[i] for lane[i], NaN for a
// miss. Returns how many lanes were active.
int sphereHitsN(const Sphere& s, RTCRayN* ray, unsigned N, const int* valid, unsigned* lane, double* t) {
  constexpr unsigned kMax = kMaxPairedLanes;
  double ox[kMax + 1], oy[kMax + 1], oz[kMax + 1], dx[kMax + 1], dy[kMax + 1], dz[kMax + 1], tn[kMax + 1], tf[kMax + 1];
  unsigned n = 0;
  for (unsigned i = 0; i < N; ++i) {
    if (valid[i] != -1) continue;
    lane[n] = i;
    ox[n] = RTCRayN_org_x(ray, N, i), oy[n] = RTCRayN_org_y(ray, N, i), oz[n] = RTCRayN_org_z(ray, N, i);
    dx[n] = RTCRayN_dir_x(ray, N, i), dy[n] = RTCRayN_dir_y(ray, N, i), dz[n] = RTCRayN_dir_z(ray, N, i);
    tn[n] = RTCRayN_tnear(ray, N, i), tf[n] = RTCRayN_tfar(ray, N, i);
    ++n;
  }
  if (n % 2) {
    ox[n] = ox[n - 1], oy[n] = oy[n - 1], oz[n] = oz[n - 1], dx[n] = dx[n - 1], dy[n] = dy[n - 1];
    dz[n] = dz[n - 1], tn[n] = tn[n - 1], tf[n] = tf[n - 1];
  }
  const Vec3d c(s.center);
  for (unsigned k = 0; k < n; k += 2)
    sphereHitTPair(c, double(s.radius), ox + k, oy + k, oz + k, dx + k, dy + k, dz + k, tn + k, tf + k, t + k);
  return int(n);
}

// Lane i of the callback's packet hits sphere s at t.
void reportSphereHit(const RTCIntersectFunctionNArguments* args, const Sphere& s, unsigned i, double t) {
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  const Vec3d ng = rayOrigin(ray, args->N, i) + rayDirection(ray, args->N, i) * t - Vec3d(s.center);
  RTCRayN_tfar(ray, args->N, i) = float(t);
  RTCHitN_Ng_x(hit, args->N, i) = float(ng.x);
  RTCHitN_Ng_y(hit, args->N, i) = float(ng.y);
  RTCHitN_Ng_z(hit, args->N, i) = float(ng.z);
  RTCHitN_u(hit, args->N, i) = 0.f;
  RTCHitN_v(hit, args->N, i) = 0.f;
  RTCHitN_primID(hit, args->N, i) = args->primID;
  RTCHitN_geomID(hit, args->N, i) = args->geomID;
  RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
}

void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  if (args->N == 1 || args->N > kMaxPairedLanes) {  // single rays: no partner for a pair
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] != -1) continue;
      const double t = sphereHitT(s, rayOrigin(ray, args->N, i), rayDirection(ray, args->N, i),
                                  RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i));
      if (!std::isnan(t)) reportSphereHit(args, s, i, t);
    }
    return;
  }
  unsigned lane[17];
  double t[17];
  const int n = sphereHitsN(s, ray, args->N, args->valid, lane, t);
  for (int k = 0; k < n; ++k)
    if (!std::isnan(t[k])) reportSphereHit(args, s, lane[k], t[k]);
}

void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  RTCRayN* ray = args->ray;
  if (args->N == 1 || args->N > kMaxPairedLanes) {
    for (unsigned i = 0; i < args->N; ++i)
      if (args->valid[i] == -1 &&
          !std::isnan(sphereHitT(s, rayOrigin(ray, args->N, i), rayDirection(ray, args->N, i),
                                 RTCRayN_tnear(ray, args->N, i), RTCRayN_tfar(ray, args->N, i))))
        RTCRayN_tfar(ray, args->N, i) = -INFINITY;  // Embree's "occluded" mark
    return;
  }
  unsigned lane[17];
  double t[17];
  const int n = sphereHitsN(s, ray, args->N, args->valid, lane, t);
  for (int k = 0; k < n; ++k)
    if (!std::isnan(t[k])) RTCRayN_tfar(ray, args->N, lane[k]) = -INFINITY;
}

// The roots of all 16 lanes of a packet in AVX-512 (sphereHitT16: the same bits).
void sphereHits16(const Sphere& s, RTCRayN* ray, double* t) {
  constexpr unsigned N = 16;
  sphereHitT16(Vec3d(s.center), double(s.radius), &RTCRayN_org_x(ray, N, 0), &RTCRayN_org_y(ray, N, 0),
               &RTCRayN_org_z(ray, N, 0), &RTCRayN_dir_x(ray, N, 0), &RTCRayN_dir_y(ray, N, 0),
               &RTCRayN_dir_z(ray, N, 0), &RTCRayN_tnear(ray, N, 0), &RTCRayN_tfar(ray, N, 0), t);
}

// The callbacks where the CPU has AVX-512: packets of 16 (all Lumina traces but single
// rays) at once, other widths as above.
void sphereIntersect512(const RTCIntersectFunctionNArguments* args) {
  if (args->N != 16) return sphereIntersect(args);
  const Sphere& s = static_cast<const Scene*>(args->geometryUserPtr)->spheres[args->primID];
  double t[16];
  sphereHits16(s, RTCRayHitN_RayN(args->rayhit, 16), t);
  for (unsigned i = 0; i < 16; ++i)
    if (args->valid[i] == -1 && !std::isnan(t[i])) reportSphereHit(args, s, i, t[i]);
}

void sphereOccluded512(const RTCOccludedFunctionNArguments* args) {
  if (args->N != 16) return sphereOccluded(args);
  const Sphere& s = static_cast<const Scene*>(args->geometryUserPtr)->spheres[args->primID];
  double t[16];
  sphereHits16(s, args->ray, t);
  for (unsigned i = 0; i < 16; ++i)
    if (args->valid[i] == -1 && !std::isnan(t[i])) RTCRayN_tfar(args->ray, 16, i) = -INFINITY;
}

// The context carries the output list to the filter, which records each hit and
// rejects it so that traversal goes on to the next.
struct CollectContext {
  RTCIntersectContext base;  // first member: Embree passes &base back to the filter
  std::vector<Hit>* hits;
};

void collectFilter(const RTCFilterFunctionNArguments* args) {
  auto* ctx = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    Hit h;
    h.t = RTCRayN_tfar(args->ray, args->N, i);
    h.ng = {RTCHitN_Ng_x(args->hit, args->N, i), RTCHitN_Ng_y(args->hit, args->N, i),
            RTCHitN_Ng_z(args->hit, args->N, i)};
    h.u = RTCHitN_u(args->hit, args->N, i);
    h.v = RTCHitN_v(args->hit, args->N, i);
    h.geomId = hitGeomId(RTCHitN_geomID(args->hit, args->N, i), RTCHitN_instID(args->hit, args->N, i, 0));
    h.primId = RTCHitN_primID(args->hit, args->N, i);
    // A primitive referenced from several BVH leaves can be reported more than once.
    bool seen = false;
    for (const Hit& o : *ctx->hits) seen = seen || (o.geomId == h.geomId && o.primId == h.primId);
    if (!seen) ctx->hits->push_back(h);
    args->valid[i] = 0;
  }
}

// Cut-outs: a hit the test calls a hole is rejected, and traversal goes on as if the
// triangle were not there (for closest hits and occlusion alike).
void cutoutFilter(const RTCFilterFunctionNArguments* args) {
  const auto* b = static_cast<const EmbreeCutout*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
    if (b->test.hole(b->test.context, *b->mesh, RTCHitN_primID(args->hit, args->N, i), u, v)) args->valid[i] = 0;
  }
}

}  // namespace

// A NaN or infinite origin or direction is traced as a miss: Embree's robust traversal
// does not terminate on such rays (seen here with 3.13.5).
static bool finiteRay(const Ray& r) {
  return isFinite(r.org) && isFinite(r.dir) && (r.dir.x != 0.f || r.dir.y != 0.f || r.dir.z != 0.f);
}

namespace {

RTCRay toRtc(const Ray& r) {
  RTCRay out;
  out.org_x = r.org.x;
  out.org_y = r.org.y;
  out.org_z = r.org.z;
  out.dir_x = r.dir.x;
  out.dir_y = r.dir.y;
  out.dir_z = r.dir.z;
  out.tnear = r.tnear;
  out.tfar = r.tfar;
  out.time = 0.f;
  out.mask = UINT32_MAX;
  out.id = 0;
  out.flags = 0;
  return out;
}

}  // namespace

EmbreeAccel::EmbreeAccel(const Scene& scene, const AccelOptions& options) : scene_(scene), cutout_(options.cutout) {
  // Embree's large blocks (the BVH's nodes and primitives) in transparent huge pages: on
  // the VMs Lumina is measured on, a 4 KB page costs a hypervisor fault on its first
  // write (util/memory.h), and the 10M-triangle OBJ's build took 0.62-0.69 s with them
  // against 0.44-0.45 s (alternated processes); renders trace as fast either way.
  device_ = rtcNewDevice("hugepages=1");
  if (!device_) throw std::runtime_error("Embree: cannot create device");
  rtcSetDeviceErrorFunction(device_, recordDeviceError, &deviceError_);
  rtcScene_ = rtcNewScene(device_);
  allHitsEnabled_ = options.allHits;
  int flags = options.robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE;
  if (options.allHits) flags |= RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
  const bool compact = options.compact || scene.triangleCount() >= AccelOptions::kCompactTriangles;
  if (compact) flags |= RTC_SCENE_FLAG_COMPACT;
  // Seen here with Debian's Embree 3.13.5: packet queries on a robust scene that is
  // compact, or that holds instances, can fail to return. Such scenes trace their
  // packets one ray at a time.
  packets_ = !(options.robust && (compact || !scene.instances.empty()));
  halves_ = options.packetHalves && !rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) &&
            rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED);
  rtcSetSceneFlags(rtcScene_, RTCSceneFlags(flags));
  const RTCBuildQuality quality = options.quality == AccelOptions::Quality::Low    ? RTC_BUILD_QUALITY_LOW
                                  : options.quality == AccelOptions::Quality::High ? RTC_BUILD_QUALITY_HIGH
                                                                                   : RTC_BUILD_QUALITY_MEDIUM;
  rtcSetSceneBuildQuality(rtcScene_, quality);

  for (size_t m = 0; m < scene.meshes.size(); ++m) attachMesh(rtcScene_, scene.meshes[m], unsigned(m), quality);
  sphereGeomId_ = uint32_t(scene.meshes.size());
  if (!scene.spheres.empty()) {
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(geom, unsigned(scene.spheres.size()));
    rtcSetGeometryUserData(geom, const_cast<Scene*>(&scene));
    rtcSetGeometryBoundsFunction(geom, sphereBounds, nullptr);
    const bool wide = options.avx512 && cpuHasAvx512f();
    rtcSetGeometryIntersectFunction(geom, wide ? sphereIntersect512 : sphereIntersect);
    rtcSetGeometryOccludedFunction(geom, wide ? sphereOccluded512 : sphereOccluded);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(rtcScene_, geom, sphereGeomId_);
    rtcReleaseGeometry(geom);
  }
  // Each prototype is its own BVH, built once; each instance is a transform onto it,
  // so a thousand copies cost a thousand small records, not a thousand meshes.
  for (const Mesh& proto : scene.prototypes) {
    RTCScene ps = rtcNewScene(device_);
    rtcSetSceneFlags(ps, RTCSceneFlags(flags & ~RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
    rtcSetSceneBuildQuality(ps, quality);
    attachMesh(ps, proto, 0, quality);
    rtcCommitScene(ps);
    prototypeScenes_.push_back(ps);
  }
  for (size_t i = 0; i < scene.instances.size(); ++i) {
    const Instance& inst = scene.instances[i];
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(geom, prototypeScenes_[inst.prototype]);
    float xf[12];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) xf[4 * r + c] = float(inst.toWorld.m[r][c]);
    rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xf);
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(rtcScene_, geom, scene.instanceGeom(i));
    rtcReleaseGeometry(geom);
  }
  // Embree reports the build's progress as a fraction; the bar shows it in thousandths.
  ProgressBar bar("build ", 1000, options.progress);
  if (options.progress)
    rtcSetSceneProgressMonitorFunction(
        rtcScene_,
        [](void* ptr, double done) {
          static_cast<ProgressBar*>(ptr)->raiseTo(size_t(done * 1000.0));
          return true;
        },
        &bar);
  rtcCommitScene(rtcScene_);
  bar.finish();
  if (!deviceError_.empty()) throw std::runtime_error("Embree: " + deviceError_);
}

// Embree reports an instanced triangle's Ng in the prototype's object space.
void EmbreeAccel::toWorldNormal(Hit& h) const {
  if (scene_.isInstance(h.geomId) && (h.ng.x != 0.f || h.ng.y != 0.f || h.ng.z != 0.f))
    h.ng = Vec3f(scene_.instanceOf(h.geomId).toWorld.normal(Vec3d(h.ng)));
}

void EmbreeAccel::attachMesh(RTCScene target, const Mesh& mesh, unsigned id, RTCBuildQuality quality) {
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads vertices with 16-byte loads, so the buffer must extend 4 bytes past
  // the last vertex; loaders leave spare capacity, and only meshes without it are copied.
  const Vec3f* vertices = mesh.positions.data();
  if (mesh.positions.capacity() == mesh.positions.size()) {
    paddedVertices_.emplace_back();
    paddedVertices_.back().reserve(mesh.positions.size() + 1);
    paddedVertices_.back().assign(mesh.positions.begin(), mesh.positions.end());
    vertices = paddedVertices_.back().data();
  }
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices, 0, sizeof(Vec3f),
                             mesh.positions.size());
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                             3 * sizeof(uint32_t), mesh.triangleCount());
  rtcSetGeometryBuildQuality(geom, quality);
  if (cutout_ && scene_.meshCuts(mesh)) {  // only meshes that cut pay for the filter
    cutouts_.push_back(std::make_unique<EmbreeCutout>(EmbreeCutout{cutout_, &mesh}));
    rtcSetGeometryUserData(geom, cutouts_.back().get());
    rtcSetGeometryIntersectFilterFunction(geom, cutoutFilter);
    rtcSetGeometryOccludedFilterFunction(geom, cutoutFilter);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(target, geom, id);
  rtcReleaseGeometry(geom);
}

EmbreeAccel::~EmbreeAccel() {
  if (rtcScene_) rtcReleaseScene(rtcScene_);
  for (RTCScene s : prototypeScenes_) rtcReleaseScene(s);
  if (device_) rtcReleaseDevice(device_);
}

bool EmbreeAccel::intersect(const Ray& ray, Hit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray = toRtc(ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  if (!finiteRay(ray)) return false;
  rtcIntersect1(rtcScene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.geomId = hitGeomId(rh.hit.geomID, rh.hit.instID[0]);
  hit.primId = rh.hit.primID;
  toWorldNormal(hit);
  return true;
}

bool EmbreeAccel::occluded(const Ray& ray) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  if (!finiteRay(ray)) return false;
  RTCRay r = toRtc(ray);
  rtcOccluded1(rtcScene_, &context, &r);
  return r.tfar < 0.f;
}

void EmbreeAccel::allHits(const Ray& ray, std::vector<Hit>& hits) const {
  hits.clear();
  if (!allHitsEnabled_) throw std::logic_error("EmbreeAccel::allHits needs AccelOptions::allHits");
  CollectContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.base.filter = collectFilter;
  ctx.hits = &hits;
  RTCRayHit rh;
  rh.ray = toRtc(ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rtcScene_, &ctx.base, &rh);
}

// The lanes of `valid` whose rays Embree can trace (finiteRay), 4 lanes at a time on
// the SoA copy (x - x is 0 exactly when x is finite): a branch per lane cost as much as
// the copy. Lanes from `count` on are never live.
static void liveLanes(const RTCRay16& ray, const int* valid, int count, int* live) {
  const __m128 zero = _mm_setzero_ps();
  const __m128i n = _mm_set1_epi32(count);
  for (int i = 0; i < 16; i += 4) {
    const __m128 ox = _mm_load_ps(ray.org_x + i), oy = _mm_load_ps(ray.org_y + i), oz = _mm_load_ps(ray.org_z + i);
    const __m128 dx = _mm_load_ps(ray.dir_x + i), dy = _mm_load_ps(ray.dir_y + i), dz = _mm_load_ps(ray.dir_z + i);
    const __m128 sum = _mm_add_ps(_mm_add_ps(_mm_add_ps(_mm_sub_ps(ox, ox), _mm_sub_ps(oy, oy)), _mm_sub_ps(oz, oz)),
                                  _mm_add_ps(_mm_add_ps(_mm_sub_ps(dx, dx), _mm_sub_ps(dy, dy)), _mm_sub_ps(dz, dz)));
    const __m128 finite = _mm_cmpeq_ps(sum, zero);
    const __m128 nonZero =
        _mm_or_ps(_mm_cmpneq_ps(dx, zero), _mm_or_ps(_mm_cmpneq_ps(dy, zero), _mm_cmpneq_ps(dz, zero)));
    const __m128i inRange = _mm_cmplt_epi32(_mm_setr_epi32(i, i + 1, i + 2, i + 3), n);
    const __m128i asked = valid ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(valid + i)) : _mm_set1_epi32(-1);
    _mm_store_si128(reinterpret_cast<__m128i*>(live + i),
                    _mm_and_si128(_mm_and_si128(_mm_castps_si128(_mm_and_ps(finite, nonZero)), inRange), asked));
  }
}

// Lanes m..15 repeat the last ray, so invalid lanes hold sane values.
static void fillRay16(const Ray* rays, size_t m, RTCRay16& ray, int* valid) {
  for (size_t i = 0; i < 16; ++i) {
    const Ray& r = rays[i < m ? i : m - 1];
    ray.org_x[i] = r.org.x;
    ray.org_y[i] = r.org.y;
    ray.org_z[i] = r.org.z;
    ray.dir_x[i] = r.dir.x;
    ray.dir_y[i] = r.dir.y;
    ray.dir_z[i] = r.dir.z;
    ray.tnear[i] = r.tnear;
    ray.tfar[i] = r.tfar;
  }
  for (size_t i = 0; i < 16; ++i) {
    ray.time[i] = 0.f;
    ray.mask[i] = UINT32_MAX;
    ray.id[i] = unsigned(i);
    ray.flags[i] = 0;
  }
  liveLanes(ray, nullptr, int(m), valid);
}

// RayPacket is RTCRayHit16 with Lumina's bookkeeping after it.
static_assert(offsetof(RayPacket, orgX) == offsetof(RTCRayHit16, ray.org_x));
static_assert(offsetof(RayPacket, tfar) == offsetof(RTCRayHit16, ray.tfar));
static_assert(offsetof(RayPacket, flags) == offsetof(RTCRayHit16, ray.flags));
static_assert(offsetof(RayPacket, ngX) == offsetof(RTCRayHit16, hit.Ng_x));
static_assert(offsetof(RayPacket, primId) == offsetof(RTCRayHit16, hit.primID));
static_assert(offsetof(RayPacket, geomId) == offsetof(RTCRayHit16, hit.geomID));
static_assert(offsetof(RayPacket, instId) == offsetof(RTCRayHit16, hit.instID));
static_assert(offsetof(RayPacket, kind) >= sizeof(RTCRayHit16) && alignof(RayPacket) >= alignof(RTCRayHit16));

// Packets as two 8-wide halves (AccelOptions::packetHalves): on an AVX2 EPYC, about 5% of the
// showcase's time against rtcIntersect16's emulation, the copies included. A half is
// copied field by field (Embree's 16- and 8-wide layouts are the same fields, 16 or 8
// lanes each), and only what Embree writes comes back: tfar, and the hit.
static bool anyLive(const int* live) {
  int any = 0;
  for (int k = 0; k < 8; ++k) any |= live[k];
  return any != 0;
}
// Lanes h..h+7 of the `fields` 16-lane fields at `wide` to or from the 8-lane fields at
// `narrow`, a field to one 32-byte move: Embree reads the half back with 32-byte loads,
// which narrower stores would not forward to. (Halves are only used where Embree has
// native 8-wide packets, which it runs on AVX.)
enum class Direction { ToHalf, FromHalf };
[[gnu::target("avx")]] static void copyLanes(Direction d, void* wide, int h, void* narrow, size_t fields) {
  for (size_t f = 0; f < fields; ++f) {
    float* w = reinterpret_cast<float*>(static_cast<char*>(wide) + f * 16 * sizeof(float)) + h;
    float* n = reinterpret_cast<float*>(static_cast<char*>(narrow) + f * 8 * sizeof(float));
    if (d == Direction::ToHalf)
      _mm256_store_ps(n, _mm256_load_ps(w));
    else
      _mm256_store_ps(w, _mm256_load_ps(n));
  }
}
constexpr size_t kRayFields = sizeof(RTCRay8) / (8 * sizeof(float)), kHitFields = sizeof(RTCHit8) / (8 * sizeof(float));
static_assert(sizeof(RTCRay16) == 2 * sizeof(RTCRay8) && sizeof(RTCHit16) == 2 * sizeof(RTCHit8));

static void intersectHalves(RTCScene scene, RTCIntersectContext& context, const int* live, RTCRayHit16& rh) {
  for (int h = 0; h < 16; h += 8) {
    if (!anyLive(live + h)) continue;
    alignas(32) RTCRayHit8 half;
    copyLanes(Direction::ToHalf, &rh.ray, h, &half.ray, kRayFields);
    copyLanes(Direction::ToHalf, &rh.hit, h, &half.hit, kHitFields);
    rtcIntersect8(live + h, scene, &context, &half);
    copyLanes(Direction::FromHalf, rh.ray.tfar, h, half.ray.tfar, 1);
    copyLanes(Direction::FromHalf, &rh.hit, h, &half.hit, kHitFields);
  }
}

static void occludedHalves(RTCScene scene, RTCIntersectContext& context, const int* live, RTCRay16& ray) {
  for (int h = 0; h < 16; h += 8) {
    if (!anyLive(live + h)) continue;
    alignas(32) RTCRay8 half;
    copyLanes(Direction::ToHalf, &ray, h, &half, kRayFields);
    rtcOccluded8(live + h, scene, &context, &half);
    copyLanes(Direction::FromHalf, ray.tfar, h, half.tfar, 1);
  }
}

void EmbreeAccel::intersectPacket(RayPacket& p, const int* valid) const {
  for (int k = 0; k < 16; ++k) p.geomId[k] = p.primId[k] = p.instId[k] = RTC_INVALID_GEOMETRY_ID;
  if (!packets_) {
    Hit h;
    for (int k = 0; k < 16; ++k)
      if (valid[k] && intersect(p.ray(k), h)) p.setHit(k, h);
    return;
  }
  auto& rh = *reinterpret_cast<RTCRayHit16*>(&p);
  alignas(64) int live[16];  // Embree reads it with 64-byte loads
  liveLanes(rh.ray, valid, 16, live);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if (halves_)
    intersectHalves(rtcScene_, context, live, rh);
  else
    rtcIntersect16(live, rtcScene_, &context, &rh);
  if (scene_.instances.empty()) return;
  for (int k = 0; k < 16; ++k) {
    if (p.geomId[k] == RTC_INVALID_GEOMETRY_ID) continue;
    Hit h = p.hitOf(k);
    h.geomId = hitGeomId(p.geomId[k], p.instId[k]);
    toWorldNormal(h);
    p.setHit(k, h);
  }
}

void EmbreeAccel::occludedPacket(RayPacket& p, const int* valid) const {
  if (!packets_) {
    for (int k = 0; k < 16; ++k)
      if (valid[k]) p.setBlocked(k, occluded(p.ray(k)));
    return;
  }
  auto& ray = *reinterpret_cast<RTCRay16*>(&p);
  alignas(64) int live[16];  // Embree reads it with 64-byte loads
  liveLanes(ray, valid, 16, live);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if (halves_)
    occludedHalves(rtcScene_, context, live, ray);
  else
    rtcOccluded16(live, rtcScene_, &context, &ray);
}

// Batches go through rtcIntersect16/rtcOccluded16 as coherent packets: callers pass
// rays that travel together (the camera's 4x4 pixel blocks), for which Embree's packet
// traversal is much faster than sixteen single rays.
void EmbreeAccel::intersect(const Ray* rays, Hit* hits, size_t n) const {
  if (!packets_) {
    for (size_t i = 0; i < n; ++i)
      if (!intersect(rays[i], hits[i])) hits[i] = Hit{};
    return;
  }
  for (size_t base = 0; base < n; base += 16) {
    const size_t m = std::min<size_t>(16, n - base);
    alignas(64) int valid[16];
    alignas(64) RTCRayHit16 rh;
    fillRay16(rays + base, m, rh.ray, valid);
    for (size_t i = 0; i < 16; ++i) {
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    if (halves_)
      intersectHalves(rtcScene_, context, valid, rh);
    else
      rtcIntersect16(valid, rtcScene_, &context, &rh);
    for (size_t i = 0; i < m; ++i) {
      Hit& h = hits[base + i];
      if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
        h = Hit{};
        continue;
      }
      h.t = rh.ray.tfar[i];
      h.ng = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
      h.u = rh.hit.u[i];
      h.v = rh.hit.v[i];
      h.geomId = hitGeomId(rh.hit.geomID[i], rh.hit.instID[0][i]);
      h.primId = rh.hit.primID[i];
      toWorldNormal(h);
    }
  }
}

void EmbreeAccel::occluded(const Ray* rays, bool* blocked, size_t n) const {
  if (!packets_) {
    for (size_t i = 0; i < n; ++i) blocked[i] = occluded(rays[i]);
    return;
  }
  for (size_t base = 0; base < n; base += 16) {
    const size_t m = std::min<size_t>(16, n - base);
    alignas(64) int valid[16];
    alignas(64) RTCRay16 ray;
    fillRay16(rays + base, m, ray, valid);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    if (halves_)
      occludedHalves(rtcScene_, context, valid, ray);
    else
      rtcOccluded16(valid, rtcScene_, &context, &ray);
    for (size_t i = 0; i < m; ++i) blocked[base + i] = ray.tfar[i] < 0.f;
  }
}

}  // namespace lumina
