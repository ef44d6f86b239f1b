#include "render/frame_lanes.h"

#include <cfloat>
#include <cmath>
#include <cstring>

#include "render/optics.h"
#include "util/avx2.h"

namespace lumina {

namespace {

constexpr int N = FrameLanes::N;

// What a packet's lanes read of the scene, looked up once per packet, and of the mesh
// last hit once per mesh: the lanes of a packet mostly hit one mesh, and finding the
// mesh, its arrays and its cached normals again for every lane (the vectors' sizes, the
// geometry's kind) was as much of the gather as the lane's own values.
class SceneLookup {
 public:
  SceneLookup(const Scene& scene, const FaceNormals* faces)
      : scene_(scene), faces_(faces), sphereGeom_(scene.sphereGeom()) {}

  // Lane k's scene data (a hit on a sphere or on a mesh of the scene's own), as
  // resolveSurfaceInto reads it. Returns false for an instance.
  [[gnu::always_inline]] bool gather(const RayPacket& rays, int k, LaneGather& g, FrameLanes& out) {
    const uint32_t geom = rays.geomId[k], prim = rays.primId[k];
    uint32_t material;
    if (geom == sphereGeom_) {
      const Sphere& s = scene_.spheres[prim];
      g.sphere[k] = -1;
      g.cx[k] = s.center.x, g.cy[k] = s.center.y, g.cz[k] = s.center.z;
      material = s.material;
    } else {
      if (geom > sphereGeom_) return false;  // an instance (a hit's geomId is never UINT32_MAX)
      if (geom != geom_) select(geom);
      const Vec3f* cachedNormal = faceNormals_ ? FaceNormals::cached(faceNormals_[prim]) : nullptr;
      const Vec3f ng = cachedNormal
                           ? *cachedNormal
                           : unitFaceNormal(scene_, nullptr, geom, prim, Vec3f(rays.ngX[k], rays.ngY[k], rays.ngZ[k]),
                                            Vec3f(rays.dirX[k], rays.dirY[k], rays.dirZ[k]));
      g.fx[k] = ng.x, g.fy[k] = ng.y, g.fz[k] = ng.z;
      if (normals_) {
        const uint32_t* idx = &mesh_->indices[3 * size_t(prim)];
        const Vec3f &a = normals_[idx[0]], &b = normals_[idx[1]], &q = normals_[idx[2]];
        g.smooth[k] = -1;
        g.ax[k] = a.x, g.ay[k] = a.y, g.az[k] = a.z;
        g.bx[k] = b.x, g.by[k] = b.y, g.bz[k] = b.z;
        g.qx[k] = q.x, g.qy[k] = q.y, g.qz[k] = q.z;
      }
      material = mesh_->materialOf(prim);
    }
    const Material& m = scene_.materials[material];
    out.setMaterial(k, material, m, m);
    return true;
  }

 private:
  void select(uint32_t geom) {
    geom_ = geom;
    mesh_ = &scene_.meshes[geom];
    normals_ = mesh_->normals.empty() ? nullptr : mesh_->normals.data();
    faceNormals_ = faces_ ? faces_->ofMesh(geom) : nullptr;
  }

  const Scene& scene_;
  const FaceNormals* faces_;
  const uint32_t sphereGeom_;
  uint32_t geom_ = UINT32_MAX;  // the mesh last looked up
  const Mesh* mesh_ = nullptr;
  const Vec3f* normals_ = nullptr;      // its vertex normals, if any
  const Vec3f* faceNormals_ = nullptr;  // its cached face normals, if any
};

// The arithmetic of resolveSurfaceInto and WhittedIntegrator::frame on every lane, with
// selects for the branches; lanes without a hit (or left to the caller) compute values
// nobody reads. Each line is the scalar expression in the scalar's order (Vec3's operators,
// dot's x + y + z, std::max's comparison), and -ffp-contract=off keeps every product
// apart from its sum, so each lane gets the scalar's bits. This is the form for CPUs
// without AVX2, and what resolveArithmetic8 is held to.
void resolveArithmetic1(const RayPacket& __restrict r, const LaneGather& __restrict g, FrameLanes& __restrict f) {
  for (int k = 0; k < N; ++k) {
    const float t = g.t[k], dx = r.dirX[k], dy = r.dirY[k], dz = r.dirZ[k];
    const float px = r.orgX[k] + dx * t, py = r.orgY[k] + dy * t, pz = r.orgZ[k] + dz * t;
    const float dl = std::sqrt(dx * dx + dy * dy + dz * dz);
    const float pm = std::max(std::fabs(px), std::max(std::fabs(py), std::fabs(pz)));
    const float om = std::max(std::fabs(r.orgX[k]), std::max(std::fabs(r.orgY[k]), std::fabs(r.orgZ[k])));
    const float es = std::max(pm, std::max(om, t * dl));
    // Spheres: normalize(p - centre), both normals.
    const float sx = px - g.cx[k], sy = py - g.cy[k], sz = pz - g.cz[k];
    const float sl = std::sqrt(sx * sx + sy * sy + sz * sz);
    const bool sphere = g.sphere[k] != 0;
    const float ngx = sphere ? sx / sl : g.fx[k], ngy = sphere ? sy / sl : g.fy[k], ngz = sphere ? sz / sl : g.fz[k];
    // Triangles with vertex normals: the interpolated normal, on ng's side, where it has a length.
    const float u = r.u[k], v = r.v[k], w = 1.f - u - v;
    const float ix = g.ax[k] * w + g.bx[k] * u + g.qx[k] * v;
    const float iy = g.ay[k] * w + g.by[k] * u + g.qy[k] * v;
    const float iz = g.az[k] * w + g.bz[k] * u + g.qz[k] * v;
    const float il = std::sqrt(ix * ix + iy * iy + iz * iz);
    float snx = ngx, sny = ngy, snz = ngz;
    if (g.smooth[k] != 0 && il > 0.f && il <= FLT_MAX) {
      const bool sameSide = ix * ngx + iy * ngy + iz * ngz >= 0.f;
      snx = sameSide ? ix / il : -ix / il, sny = sameSide ? iy / il : -iy / il, snz = sameSide ? iz / il : -iz / il;
    }
    // The unit direction, the side the ray arrived from.
    const float ux = dx / dl, uy = dy / dl, uz = dz / dl;
    const bool entering = ux * ngx + uy * ngy + uz * ngz < 0.f;
    f.px[k] = px, f.py[k] = py, f.pz[k] = pz;
    f.ox[k] = ngx, f.oy[k] = ngy, f.oz[k] = ngz;
    f.gx[k] = entering ? ngx : -ngx, f.gy[k] = entering ? ngy : -ngy, f.gz[k] = entering ? ngz : -ngz;
    f.nx[k] = entering ? snx : -snx, f.ny[k] = entering ? sny : -sny, f.nz[k] = entering ? snz : -snz;
    f.vx[k] = -ux, f.vy[k] = -uy, f.vz[k] = -uz;
    f.errorScale[k] = es;
    f.eps[k] = spawnOffsetSize(es);
    f.entering[k] = entering ? -1 : 0;
  }
}

// resolveArithmetic1 in AVX2, 8 lanes to a register: every operation of it in its order,
// the branches as blends. std::max(a, b) is (a < b ? b : a), which is MAXPS(b, a) for
// every input, NaN included; -x flips the sign bit; the comparisons are ordered, as C++'s.
[[gnu::target("avx2")]] void resolveArithmetic8(const RayPacket& __restrict r, const LaneGather& __restrict g,
                                                FrameLanes& __restrict f) {
  using namespace avx2;
  const V zero = _mm256_setzero_ps();
  for (int h = 0; h < N; h += 8) {
    const V t = load(g.t + h), dx = load(r.dirX + h), dy = load(r.dirY + h), dz = load(r.dirZ + h);
    const V ox = load(r.orgX + h), oy = load(r.orgY + h), oz = load(r.orgZ + h);
    const V px = add(ox, mul(dx, t)), py = add(oy, mul(dy, t)), pz = add(oz, mul(dz, t));
    const V dl = sqrt(dot3(dx, dy, dz, dx, dy, dz));
    const V pm = max(abs(px), max(abs(py), abs(pz)));
    const V om = max(abs(ox), max(abs(oy), abs(oz)));
    const V es = max(pm, max(om, mul(t, dl)));
    const V sx = sub(px, load(g.cx + h)), sy = sub(py, load(g.cy + h)), sz = sub(pz, load(g.cz + h));
    const V sl = sqrt(dot3(sx, sy, sz, sx, sy, sz));
    const V sphere = nonZero(g.sphere + h);
    const V ngx = pick(sphere, div(sx, sl), load(g.fx + h));
    const V ngy = pick(sphere, div(sy, sl), load(g.fy + h));
    const V ngz = pick(sphere, div(sz, sl), load(g.fz + h));
    const V u = load(r.u + h), v = load(r.v + h), w = sub(sub(splat(1.f), u), v);
    const V ix = add(add(mul(load(g.ax + h), w), mul(load(g.bx + h), u)), mul(load(g.qx + h), v));
    const V iy = add(add(mul(load(g.ay + h), w), mul(load(g.by + h), u)), mul(load(g.qy + h), v));
    const V iz = add(add(mul(load(g.az + h), w), mul(load(g.bz + h), u)), mul(load(g.qz + h), v));
    const V il = sqrt(dot3(ix, iy, iz, ix, iy, iz));
    const V smooth = _mm256_and_ps(nonZero(g.smooth + h), _mm256_and_ps(_mm256_cmp_ps(il, zero, _CMP_GT_OQ),
                                                                        _mm256_cmp_ps(il, splat(FLT_MAX), _CMP_LE_OQ)));
    const V sameSide = _mm256_cmp_ps(dot3(ix, iy, iz, ngx, ngy, ngz), zero, _CMP_GE_OQ);
    const V jx = div(ix, il), jy = div(iy, il), jz = div(iz, il);
    const V snx = pick(smooth, pick(sameSide, jx, neg(jx)), ngx);
    const V sny = pick(smooth, pick(sameSide, jy, neg(jy)), ngy);
    const V snz = pick(smooth, pick(sameSide, jz, neg(jz)), ngz);
    const V ux = div(dx, dl), uy = div(dy, dl), uz = div(dz, dl);
    const V entering = _mm256_cmp_ps(dot3(ux, uy, uz, ngx, ngy, ngz), zero, _CMP_LT_OQ);
    _mm256_store_ps(f.px + h, px), _mm256_store_ps(f.py + h, py), _mm256_store_ps(f.pz + h, pz);
    _mm256_store_ps(f.ox + h, ngx), _mm256_store_ps(f.oy + h, ngy), _mm256_store_ps(f.oz + h, ngz);
    _mm256_store_ps(f.gx + h, pick(entering, ngx, neg(ngx))), _mm256_store_ps(f.gy + h, pick(entering, ngy, neg(ngy))),
        _mm256_store_ps(f.gz + h, pick(entering, ngz, neg(ngz)));
    _mm256_store_ps(f.nx + h, pick(entering, snx, neg(snx))), _mm256_store_ps(f.ny + h, pick(entering, sny, neg(sny))),
        _mm256_store_ps(f.nz + h, pick(entering, snz, neg(snz)));
    _mm256_store_ps(f.vx + h, neg(ux)), _mm256_store_ps(f.vy + h, neg(uy)), _mm256_store_ps(f.vz + h, neg(uz));
    _mm256_store_ps(f.errorScale + h, es);
    _mm256_store_ps(f.eps + h, add(mul(splat(SpawnOffset::kRelative), es), splat(SpawnOffset::kAbsolute)));
    _mm256_store_ps(reinterpret_cast<float*>(f.entering + h), entering);
  }
}

// branchDirections lane by lane: optics.h's reflect, refract and normalize, inlined, in
// their order. The form for CPUs without AVX2, and what branchDirections8 is held to.
void branchDirections1(const FrameLanes& __restrict f, const float* __restrict ior, BranchLanes& __restrict out) {
  for (int k = 0; k < N; ++k) {
    const Vec3f d(-f.vx[k], -f.vy[k], -f.vz[k]), n(f.nx[k], f.ny[k], f.nz[k]);
    const Vec3f r = normalize(reflect(d, n));
    const bool entering = f.entering[k] != 0;
    const Refraction t = refract(d, n, entering ? 1.f : ior[k], entering ? ior[k] : 1.f);
    const Vec3f dir = t.total ? r : t.dir;
    const Vec3f p(f.px[k], f.py[k], f.pz[k]), o(f.ox[k], f.oy[k], f.oz[k]);
    const Vec3f ro = offsetRayOriginUnit(p, o, r, f.errorScale[k]),
                to = offsetRayOriginUnit(p, o, dir, f.errorScale[k]);
    out.rx[k] = r.x, out.ry[k] = r.y, out.rz[k] = r.z;
    out.tx[k] = dir.x, out.ty[k] = dir.y, out.tz[k] = dir.z;
    out.rox[k] = ro.x, out.roy[k] = ro.y, out.roz[k] = ro.z;
    out.tox[k] = to.x, out.toy[k] = to.y, out.toz[k] = to.z;
    out.total[k] = t.total ? -1 : 0;
  }
}

// offsetRayOriginUnit for lanes h..h+7 of `f` and the directions (x, y, z): p + o (d.o >= 0
// ? eps : -eps), f.eps being its spawnOffsetSize.
[[gnu::target("avx2"), gnu::always_inline]] inline void spawnOrigins8(const FrameLanes& f, int h, __m256 x, __m256 y,
                                                                      __m256 z, float* outX, float* outY, float* outZ) {
  using namespace avx2;
  const V ox = load(f.ox + h), oy = load(f.oy + h), oz = load(f.oz + h), eps = load(f.eps + h);
  const V e = pick(_mm256_cmp_ps(dot3(x, y, z, ox, oy, oz), _mm256_setzero_ps(), _CMP_GE_OQ), eps, neg(eps));
  _mm256_store_ps(outX, add(load(f.px + h), mul(ox, e)));
  _mm256_store_ps(outY, add(load(f.py + h), mul(oy, e)));
  _mm256_store_ps(outZ, add(load(f.pz + h), mul(oz, e)));
}

// branchDirections1 in AVX2, 8 lanes to a register, every operation in its order.
[[gnu::target("avx2")]] void branchDirections8(const FrameLanes& __restrict f, const float* __restrict ior,
                                               BranchLanes& __restrict out) {
  using namespace avx2;
  const V one = splat(1.f), two = splat(2.f);
  for (int h = 0; h < N; h += 8) {
    const V dx = neg(load(f.vx + h)), dy = neg(load(f.vy + h)), dz = neg(load(f.vz + h));
    const V nx = load(f.nx + h), ny = load(f.ny + h), nz = load(f.nz + h);
    // reflect: d - n (2 (d.n)), then normalize.
    const V dn = dot3(dx, dy, dz, nx, ny, nz);
    const V twice = mul(two, dn);
    const V mx = sub(dx, mul(nx, twice)), my = sub(dy, mul(ny, twice)), mz = sub(dz, mul(nz, twice));
    const V ml = sqrt(dot3(mx, my, mz, mx, my, mz));
    const V rx = div(mx, ml), ry = div(my, ml), rz = div(mz, ml);
    // refract: eta = from / to, cos_i = -d.n, k = 1 - eta^2 (1 - cos_i^2),
    // t = normalize(d eta + n (eta cos_i - sqrt(k))), total where k < 0.
    const V entering = nonZero(f.entering + h), index = _mm256_loadu_ps(ior + h);
    const V eta = div(pick(entering, one, index), pick(entering, index, one));
    const V cosI = neg(dn);
    const V k = sub(one, mul(mul(eta, eta), sub(one, mul(cosI, cosI))));
    const V total = _mm256_cmp_ps(k, _mm256_setzero_ps(), _CMP_LT_OS);
    const V c = sub(mul(eta, cosI), sqrt(k));
    const V qx = add(mul(dx, eta), mul(nx, c)), qy = add(mul(dy, eta), mul(ny, c)), qz = add(mul(dz, eta), mul(nz, c));
    const V ql = sqrt(dot3(qx, qy, qz, qx, qy, qz));
    const V tx = pick(total, rx, div(qx, ql)), ty = pick(total, ry, div(qy, ql)), tz = pick(total, rz, div(qz, ql));
    _mm256_store_ps(out.rx + h, rx), _mm256_store_ps(out.ry + h, ry), _mm256_store_ps(out.rz + h, rz);
    _mm256_store_ps(out.tx + h, tx), _mm256_store_ps(out.ty + h, ty), _mm256_store_ps(out.tz + h, tz);
    _mm256_store_ps(reinterpret_cast<float*>(out.total + h), total);
    // The origins: p + o (d.o >= 0 ? eps : -eps), offsetRayOriginUnit's (f.eps is its
    // spawnOffsetSize).
    spawnOrigins8(f, h, rx, ry, rz, out.rox + h, out.roy + h, out.roz + h);
    spawnOrigins8(f, h, tx, ty, tz, out.tox + h, out.toy + h, out.toz + h);
  }
}

}  // namespace

void branchDirections(const FrameLanes& f, const float* ior, BranchLanes& out, bool avx2, bool avx512) {
  if (avx512)
    branchDirections16(f, ior, out);
  else if (avx2)
    branchDirections8(f, ior, out);
  else
    branchDirections1(f, ior, out);
}

ResolvedLanes resolveFrameLanes(const Scene& scene, const FaceNormals* faces, const RayPacket& rays, int n,
                                FrameLanes& out, LaneGather& g, bool avx2, bool avx512) {
  ResolvedLanes lanes;
  if (avx512 && resolveLanes16(scene, faces, rays, n, out, lanes)) return lanes;
  lanes = ResolvedLanes{};
  // All N lanes, a fixed count (n <= N): GCC's sanitizer builds warned of reads past the
  // lanes for the loop to n.
  for (int k = 0; k < N; ++k) lanes.hit |= uint32_t(k < n && rays.geomId[k] != UINT32_MAX) << k;
  if (!lanes.hit) {  // a packet of misses (most of a bare OBJ's sky): nothing to gather or work out
    for (int k = 0; k < N; ++k) out.clear(k);
    return lanes;
  }
  SceneLookup lookup(scene, faces);
  for (int k = 0; k < N; ++k) {
    g.sphere[k] = g.smooth[k] = 0;
    if (!((lanes.hit >> k) & 1)) {
      g.t[k] = 0.f;
      out.clear(k);
      continue;
    }
    g.t[k] = rays.tfar[k];
    if (lookup.gather(rays, k, g, out)) continue;
    lanes.left |= 1u << k;
    out.clear(k);
  }
  if (avx2)
    resolveArithmetic8(rays, g, out);
  else
    resolveArithmetic1(rays, g, out);
  return lanes;
}

}  // namespace lumina
