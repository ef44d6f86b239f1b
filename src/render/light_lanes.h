#pragma once
// The shadow tests of a packet's 16 shading points toward one point or directional
// light, 16 lanes at a time: WhittedIntegrator::shadowTest's arithmetic in structure-of-
// arrays form, in SIMD. The square roots and divisions that dominate it (a distance, a
// direction, a falloff and a halfway vector per light) are correctly rounded in SIMD as
// in scalar, and every expression keeps the scalar code's order of operations, so each
// lane's contribution and shadow ray are the same bits as shadowTest's
// (tests/render/light_lanes_test.cpp holds them to it).
#include <emmintrin.h>

#include <cstdint>

#include "accel/ray_packet.h"
#include "math/spawn.h"
#include "render/blinn_phong.h"
#include "render/frame_lanes.h"
#include "render/integrator.h"

namespace lumina {

// Sixteen lanes' colours in structure-of-arrays form: the shadow tests' contributions
// and a packet's direct light, which are added lane by lane without a branch per lane
// (whether a lane is lit and unblocked is data, and as branches it mispredicted).
struct alignas(64) ColorLanes {
  static constexpr int N = kPacketLanes;
  float r[N], g[N], b[N];

  Color at(int k) const { return {r[k], g[k], b[k]}; }
  void set(int k, const Color& c) { r[k] = c.x, g[k] = c.y, b[k] = c.z; }
  void add(int k, const Color& c) { r[k] += c.x, g[k] += c.y, b[k] += c.z; }  // Color's +=, lane k
  // In SSE2 stores: GCC made the loop a rep stos, whose start-up cost every packet's
  // direct light more than the stores themselves.
  void clear() {
    for (int k = 0; k < N; k += 4) {
      _mm_store_ps(r + k, _mm_setzero_ps());
      _mm_store_ps(g + k, _mm_setzero_ps());
      _mm_store_ps(b + k, _mm_setzero_ps());
    }
  }
  // Lane k += add's lane k where on[k] is all ones (-1), else 0; the other lanes keep
  // their bits. In SSE2 selects: GCC left the plain loop scalar, a branch per lane and
  // colour, as it will not compute a sum that one side of a ternary may not need.
  void addWhere(const int32_t* on, const ColorLanes& add) {
    for (int k = 0; k < N; k += 4) {
      const __m128 mask = _mm_castsi128_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(on + k)));
      const auto blend = [mask](float* to, const float* from) {
        const __m128 x = _mm_load_ps(to);
        _mm_store_ps(to, _mm_or_ps(_mm_and_ps(mask, _mm_add_ps(x, _mm_load_ps(from))), _mm_andnot_ps(mask, x)));
      };
      blend(r + k, add.r + k);
      blend(g + k, add.g + k);
      blend(b + k, add.b + k);
    }
  }
};

// The lanes that are live (non-zero) and whose shadow ray was not blocked (tfar < 0,
// RayPacket::blocked): -1 there, 0 elsewhere, 4 lanes at a time.
inline void litLanes(const int32_t* live, const RayPacket& shadow, int32_t* lit) {
  for (int k = 0; k < kPacketLanes; k += 4) {
    const __m128i on = _mm_loadu_si128(reinterpret_cast<const __m128i*>(live + k));
    const __m128i off = _mm_cmpeq_epi32(on, _mm_setzero_si128());
    const __m128i blocked = _mm_castps_si128(_mm_cmplt_ps(_mm_load_ps(shadow.tfar + k), _mm_setzero_ps()));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(lit + k),
                     _mm_andnot_si128(_mm_or_si128(off, blocked), _mm_set1_epi32(-1)));
  }
}

// What the SIMD part of a shadow test leaves per lane besides the contribution, for
// the light passes' split (splitTerms).
struct alignas(64) LaneTerms {
  static constexpr int N = kPacketLanes;
  float nl[N], power[N];      // n.l and the specular power
  float rR[N], rG[N], rB[N];  // the light's radiance at the point
};

// The live lanes' contributions split into their diffuse and specular parts.
inline void splitTerms(const FrameLanes& __restrict f, const LaneTerms& __restrict v, const int* __restrict live,
                       LightTerms* __restrict terms) {
  for (int k = 0; k < FrameLanes::N; ++k) {
    if (!live[k]) continue;
    const Color radiance(v.rR[k], v.rG[k], v.rB[k]);
    terms[k].diffuse = Color(f.kdR[k], f.kdG[k], f.kdB[k]) * v.nl[k] * radiance;
    terms[k].specular = Color(f.ksR[k], f.ksG[k], f.ksB[k]) * v.power[k] * radiance;
  }
}

// Light `light`'s term at every lit lane of `f` (contribution, and with `terms` its
// diffuse and specular parts) and the shadow ray that decides it, written into `rays`;
// live[k] is -1 where lane k has a shadow ray to trace, 0 where the light cannot
// contribute (below the geometric surface, a zero term, an unlit material), as
// shadowTest decides. Only live lanes' outputs are written; the rays' kind is not (the
// caller's packet carries shadow rays only). Returns the live count.
// SSE2 four lanes at a time, written out: with the light type and NaN-exact rejections
// in it, GCC 12 left the loop scalar.
inline int shadowTestLanes(const FrameLanes& __restrict f, const Light& light, RayPacket& __restrict rays,
                           ColorLanes& __restrict contribution, LightTerms* __restrict terms, int* __restrict live) {
  constexpr int N = FrameLanes::N;
  const bool point = light.type != LightType::Directional;
  const Color base = light.radiance();
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f), sign = _mm_set1_ps(-0.f);
  const __m128 k0 = _mm_set1_ps(light.falloff.x), k1 = _mm_set1_ps(light.falloff.y), k2 = _mm_set1_ps(light.falloff.z);
  const __m128 bR = _mm_set1_ps(base.x), bG = _mm_set1_ps(base.y), bB = _mm_set1_ps(base.z);
  const auto dot3 = [](__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)), _mm_mul_ps(az, bz));  // dot()'s order
  };
  LaneTerms v;
  alignas(16) float nh[N];
  alignas(16) int ok[N];
  for (int g = 0; g < N; g += 4) {
    const __m128 lit = _mm_load_ps(reinterpret_cast<const float*>(f.lit + g));
    if (_mm_movemask_ps(lit) == 0) {
      _mm_store_si128(reinterpret_cast<__m128i*>(ok + g), _mm_setzero_si128());
      continue;
    }
    const __m128 px = _mm_load_ps(f.px + g), py = _mm_load_ps(f.py + g), pz = _mm_load_ps(f.pz + g);
    __m128 x, y, z, d, r = bR, gG = bG, gB = bB, valid = lit;
    if (point) {
      x = _mm_sub_ps(_mm_set1_ps(light.position.x), px);
      y = _mm_sub_ps(_mm_set1_ps(light.position.y), py);
      z = _mm_sub_ps(_mm_set1_ps(light.position.z), pz);
      d = _mm_sqrt_ps(dot3(x, y, z, x, y, z));
      x = _mm_div_ps(x, d);
      y = _mm_div_ps(y, d);
      z = _mm_div_ps(z, d);
      const __m128 att =
          _mm_div_ps(one, _mm_add_ps(_mm_add_ps(k0, _mm_mul_ps(k1, d)), _mm_mul_ps(_mm_mul_ps(k2, d), d)));
      r = _mm_mul_ps(bR, att);
      gG = _mm_mul_ps(bG, att);
      gB = _mm_mul_ps(bB, att);
      valid = _mm_and_ps(valid, _mm_cmpgt_ps(d, zero));
    } else {
      x = _mm_set1_ps(-light.direction.x);
      y = _mm_set1_ps(-light.direction.y);
      z = _mm_set1_ps(-light.direction.z);
      d = _mm_set1_ps(INFINITY);
    }
    const __m128 nx = _mm_load_ps(f.nx + g), ny = _mm_load_ps(f.ny + g), nz = _mm_load_ps(f.nz + g);
    const __m128 facing = dot3(_mm_load_ps(f.gx + g), _mm_load_ps(f.gy + g), _mm_load_ps(f.gz + g), x, y, z);
    const __m128 cosine = dot3(nx, ny, nz, x, y, z);
    const __m128 hx = _mm_add_ps(x, _mm_load_ps(f.vx + g)), hy = _mm_add_ps(y, _mm_load_ps(f.vy + g)),
                 hz = _mm_add_ps(z, _mm_load_ps(f.vz + g));
    const __m128 hl = _mm_sqrt_ps(dot3(hx, hy, hz, hx, hy, hz));
    const __m128 c = dot3(nx, ny, nz, _mm_div_ps(hx, hl), _mm_div_ps(hy, hl), _mm_div_ps(hz, hl));
    // shadowTest's rejections, negated (cmpnle), so that NaN lanes go the same way.
    valid = _mm_and_ps(valid, _mm_and_ps(_mm_cmpnle_ps(facing, zero), _mm_cmpnle_ps(cosine, zero)));
    _mm_store_ps(v.nl + g, cosine);
    _mm_store_ps(nh + g, _mm_and_ps(_mm_cmplt_ps(zero, c), c));  // std::max(0.f, c)
    _mm_store_ps(v.rR + g, r);
    _mm_store_ps(v.rG + g, gG);
    _mm_store_ps(v.rB + g, gB);
    _mm_store_si128(reinterpret_cast<__m128i*>(ok + g), _mm_castps_si128(valid));
    // The shadow ray, as spawnRayInto: offset along sp.ng toward the light's side.
    const __m128 ox = _mm_load_ps(f.ox + g), oy = _mm_load_ps(f.oy + g), oz = _mm_load_ps(f.oz + g);
    const __m128 eps = _mm_load_ps(f.eps + g);
    const __m128 up = _mm_cmpge_ps(dot3(x, y, z, ox, oy, oz), zero);
    const __m128 e = _mm_or_ps(_mm_and_ps(up, eps), _mm_andnot_ps(up, _mm_xor_ps(eps, sign)));
    _mm_store_ps(rays.orgX + g, _mm_add_ps(px, _mm_mul_ps(ox, e)));
    _mm_store_ps(rays.orgY + g, _mm_add_ps(py, _mm_mul_ps(oy, e)));
    _mm_store_ps(rays.orgZ + g, _mm_add_ps(pz, _mm_mul_ps(oz, e)));
    _mm_store_ps(rays.dirX + g, x);
    _mm_store_ps(rays.dirY + g, y);
    _mm_store_ps(rays.dirZ + g, z);
    _mm_store_ps(rays.tnear + g, zero);
    _mm_store_ps(rays.tfar + g, d);
  }
  for (int g = 0; g < N; g += 4) specularPower4(nh + g, f.shininess + g, ok + g, v.power + g);
  for (int g = 0; g < N; g += 4) {
    const __m128 valid = _mm_load_ps(reinterpret_cast<const float*>(ok + g));
    if (_mm_movemask_ps(valid) == 0) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(live + g), _mm_setzero_si128());
      continue;
    }
    const __m128 n = _mm_load_ps(v.nl + g), s = _mm_load_ps(v.power + g);
    const auto term = [&](const float* kd, const float* ks, const float* rad, float* out) {
      const __m128 c = _mm_mul_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(kd + g), n), _mm_mul_ps(_mm_load_ps(ks + g), s)),
                                  _mm_load_ps(rad + g));
      _mm_store_ps(out + g, c);
      return _mm_cmpnle_ps(c, zero);
    };
    const __m128 on = _mm_and_ps(
        valid, _mm_or_ps(_mm_or_ps(term(f.kdR, f.ksR, v.rR, contribution.r), term(f.kdG, f.ksG, v.rG, contribution.g)),
                         term(f.kdB, f.ksB, v.rB, contribution.b)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(live + g), _mm_castps_si128(on));
  }
  if (terms) splitTerms(f, v, live, terms);
  int count = 0;
  for (int k = 0; k < N; ++k) count += live[k] != 0;
  return count;
}

// What the hits of a packet resolved in lanes give themselves (WhittedIntegrator::
// localOf for every lane of `hits`, bit k for lane k, with `direct` its traced direct
// light), and the scene's background elsewhere, into `out`: the same bits, 16 lanes at a
// time, a material at a time (frame_lanes_avx512.cpp; only where cpuHasAvx512f()).
// With `scaleR` (and G, B), each lane's colour times (scaleR, scaleG, scaleB)[k]: what a
// wave's ray adds to its pixel.
void surfaceLightLanes16(const Scene& scene, const FrameLanes& f, uint32_t hits, const ColorLanes& direct,
                         ColorLanes& out, const float* scaleR = nullptr, const float* scaleG = nullptr,
                         const float* scaleB = nullptr);

// shadowTestLanes in AVX-512 (light_lanes_avx512.cpp): all 16 lanes in one register,
// every operation of the SSE2 form in its order (no fused multiply-adds), so the same
// bits in every live lane (tests/render/light_lanes_test.cpp). Only where
// cpuHasAvx512f() (util/cpu.h).
int shadowTestLanes512(const FrameLanes& f, const Light& light, RayPacket& rays, ColorLanes& contribution,
                       LightTerms* terms, int* live);

// shadowTestLanes in AVX2 (light_lanes_avx2.cpp), 8 lanes to a register, the same bits
// in every live lane. Only where cpuHasAvx2() (util/cpu.h).
int shadowTestLanes8(const FrameLanes& f, const Light& light, RayPacket& rays, ColorLanes& contribution,
                     LightTerms* terms, int* live);

}  // namespace lumina
