#pragma once
// The tile loop, as a template over the intersector so that every intersector (and the
// cross-check's recording wrapper) runs the same shading, sampling and tiles.
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <type_traits>
#include <vector>

#include "accel/ray_packet.h"
#include "output/cryptomatte.h"
#include "render/camera.h"
#include "render/cryptomatte_names.h"
#include "render/features.h"
#include "render/frame_lanes.h"
#include "render/integrator.h"
#include "render/light_lanes.h"
#include "render/renderer.h"
#include "render/sampler.h"
#include "render/wave_lanes.h"
#include "util/cpu.h"
#include "util/progress.h"
#include "util/stats.h"
#include "util/ticker.h"

namespace lumina {

namespace detail {

// Runs options.checkpoint every options.checkpointSeconds on a thread of its own for as
// long as it lives.
class Checkpointer {
 public:
  Checkpointer(const RenderOptions& options, const RenderResult& result) {
    if (options.checkpointSeconds <= 0 || !options.checkpoint) return;
    ticker_.emplace(std::chrono::duration<double>(options.checkpointSeconds), [&options, &result] {
      options.checkpoint(result);
      return true;
    });
  }

 private:
  std::optional<Ticker> ticker_;
};

// Adaptive sampling's error estimate (docs/adaptive.md): the standard error of the mean
// of the samples' luminance, relative to that mean, which is floored here: a pixel darker
// than this needs only absolute accuracy kDarkFloor x E.
constexpr double kDarkFloor = 0.02;

// Accumulates one pixel's samples, then stores the averages into the film.
struct PixelAccumulator {
  int samples = 0;
  // What only some renders need, so that the others do not pay for it per sample.
  bool trackError = false;                            // adaptive sampling: the luminance sums below
  bool trackPosition = false;                         // the P AOV: positionSum
  double luminanceSum = 0.0, luminanceSquares = 0.0;  // for the error estimate
  Color color{0.f};
  float coverage = 0.f;
  double depthSum = 0.0;
  int hits = 0;
  Vec3f normalSum{0.f};
  Vec3d positionSum{0.0};
  Color albedoSum{0.f};
  float bestCentreDistance = INFINITY;
  uint32_t objectId = 0;

  // Starts a pixel, field by field: assigning a fresh accumulator went through a zeroed
  // temporary and a copy, whose store-forwarding stalls cost the bare bunny 15%.
  void reset(bool error, bool position) {
    samples = 0;
    trackError = error;
    trackPosition = position;
    luminanceSum = luminanceSquares = 0.0;
    color = Color(0.f);
    coverage = 0.f;
    depthSum = 0.0;
    hits = 0;
    normalSum = Vec3f(0.f);
    positionSum = Vec3d(0.0);
    albedoSum = Color(0.f);
    bestCentreDistance = INFINITY;
    objectId = 0;
  }

  void add(const Color& c, const FirstHit& first, float depth, const PixelSample& s) {
    color += c;
    ++samples;
    if (trackError) {
      const double y = 0.2126 * double(c.x) + 0.7152 * double(c.y) + 0.0722 * double(c.z);
      luminanceSum += y;
      luminanceSquares += y * y;
    }
    if (!first.hit) return;
    coverage += 1.f;
    ++hits;
    depthSum += depth;
    normalSum += first.normal;
    if (trackPosition) positionSum += Vec3d(first.p);
    albedoSum += first.albedo;
    // The object id cannot be averaged: take the hit sample nearest the pixel centre.
    const float dc = (s.dx - 0.5f) * (s.dx - 0.5f) + (s.dy - 0.5f) * (s.dy - 0.5f);
    if (dc < bestCentreDistance) {
      bestCentreDistance = dc;
      objectId = first.objectId;
    }
  }

  // The relative standard error of the luminance mean (infinite under two samples).
  double relativeError() const {
    if (samples < 2) return INFINITY;
    const double mean = luminanceSum / samples;
    const double variance = std::max(0.0, (luminanceSquares - luminanceSum * mean) / (samples - 1));
    return std::sqrt(variance / samples) / std::max(mean, kDarkFloor);
  }

  // `origin`: the world position of render space's origin (P is written in world space).
  void store(Film& film, size_t i, const Vec3d& origin) const {
    const float inv = 1.f / float(samples);
    film.color[i] = color * inv;
    film.alpha[i] = coverage * inv;
    const AovSet& a = film.aovs();
    if (a.depth && hits) film.depth[i] = float(depthSum / hits);
    if (a.normal && hits) {
      const float len = length(normalSum);
      film.normal[i] = len > 0.f ? normalSum / len : Vec3f(0.f);
    }
    if (a.albedo) film.albedo[i] = albedoSum * inv;
    if (a.object) film.objectId[i] = float(objectId);
    if (a.position && hits) film.position[i] = Vec3f(origin + positionSum * (1.0 / hits));
    if (a.samples) film.samples[i] = float(samples);
  }
};

constexpr int kLanes = 16;  // a 4x4 block of pixels, one packet
static_assert(kLanes == kPacketLanes);

// N objects of T left unconstructed: the tile scratch's arrays, each element written
// before it is read. Constructed, their members' default values (16 to 64 frames, hits,
// rays, differentials and textured values per packet or wave) were stored anew for every
// tile: 1.8% of a bare-bunny frame.
template <class T, size_t N>
struct ScratchArray {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);
  union {
    T items[N];
  };
  ScratchArray() {}
  T& operator[](size_t i) { return items[i]; }
  const T& operator[](size_t i) const { return items[i]; }
};

// One packet's rays, what they hit, and the shading frames and direct light of the hits.
// Kept for the life of a tile: as locals, these arrays of 16 were constructed (zeroed)
// for every sample, which cost as much as tracing the camera rays of a mostly empty frame.
struct Packet {
  RayPacket rays;    // the rays, in Embree's layout; after the intersect, their hits
  ScratchArray<Hit, kLanes> hits;  // the hits unpacked for shading (directLight)
  ScratchArray<LocalFrame, kLanes> frames;
  ColorLanes direct;  // the hits' traced direct light
  // Scenes with filtered maps only (WhittedIntegrator::differentials): the rays'
  // differentials (camera rays have none here: the camera gives them) and the hits'.
  bool hasDiff[kLanes];
  ScratchArray<RayDifferential, kLanes> diffs;
  ScratchArray<SurfaceDifferentials, kLanes> surface;
  ScratchArray<ShadingValues, kLanes> textured;  // scenes with maps: the frames' textured values
  ScratchArray<LightTerms, kLanes> terms;        // light passes only: `direct` split (directLight's split)
  // The hits' frames in lanes: what the shadow tests read, and for packets resolved in
  // lanes (`inLanes`, see directLight) all that shading reads: `frames` and `hits` then
  // hold only the lanes left to the scalar frame().
  FrameLanes lanes;
  LaneGather gather;  // resolveFrameLanes' scratch
  bool inLanes = false;
  // Packets in lanes: the hits that may branch (bit k for lane k), and their directions.
  uint32_t branching = 0;
  BranchLanes dirs;
  // Packets of a wave in lanes (see nextWaveInLanes): what each ray adds to its pixel,
  // and its hit's children.
  ColorLanes light;
  ChildLanes children;

  bool missed(int k) const { return rays.geomId[k] == UINT32_MAX; }  // after the intersect
};

// The shadow rays of a packet toward one light, each in its pixel's lane.
struct ShadowPacket {
  RayPacket rays;     // shadow rays only: their kind is set once, here
  LaneMask live;      // the lanes whose point has a shadow ray toward the light
  ColorLanes contribution;
  ScratchArray<LightTerms, kLanes> terms;  // with directLight's split only

  ShadowPacket() { std::fill(std::begin(rays.kind), std::end(rays.kind), RayKind::Shadow); }
};

// Whether any of the first n rays of a traced packet hit something. A packet without
// a hit has nothing to resolve, light or spawn: skipping directLight and the lane loops
// for it took a bare-bunny frame 0.96 of the time, the POV-Ray frame 0.97.
// (Not hitMask below != 0: without its shifts the loop is shorter, and hitMask in its
// place measured 0.5% slower on the showcase, in the noise but on the wrong side of it.)
inline bool anyHit(const Packet& p, int n) {
  uint32_t hits = 0;
  for (int k = 0; k < kLanes; ++k) hits |= uint32_t(k < n && !p.missed(k));  // a fixed 16 lanes, no early exit
  return hits != 0;
}

// The hits among the first n rays of a traced packet, bit k for lane k.
inline uint32_t hitMask(const Packet& p, int n) {
  uint32_t hits = 0;
  for (int k = 0; k < kLanes; ++k) hits |= uint32_t(k < n && !p.missed(k)) << k;
  return hits;
}

// Lanes 0..n-1 of a packet.
inline void firstLanes(int n, LaneMask& mask) {
  for (int k = 0; k < kLanes; ++k) mask[k] = k < n ? -1 : 0;
}

// Resolves the hits of the first n rays of a packet into frames, then traces their direct
// light (misses are left alone): the shadow rays go light by light, as packets too, each
// in its point's lane. With `split`, the direct light's diffuse and specular parts also
// go to p.terms (the light passes). Where the integrator allows it and the caller needs
// no scalar frames (`needFrames`: the AOVs and light passes read them), the hits are
// resolved 16 lanes at a time into p.lanes alone (p.inLanes).
template <class Accel>
void directLight(const WhittedIntegrator<Accel>& integrator, Packet& p, int n, ShadowPacket (&shadows)[2],
                 RayCounts& counts, bool split = false, bool needFrames = true) {
  int hitLanes[kLanes], nh = 0;  // hitLanes: frames path only (what emitter samples and `split` read)
  const bool differentials = integrator.differentials(), textured = integrator.textured();
  p.inLanes = integrator.shadesInLanes() && !split && !needFrames;
  if (p.inLanes) {
    const ResolvedLanes r = resolveFrameLanes(integrator.scene(), integrator.faces(), p.rays, n, p.lanes, p.gather,
                                              integrator.avx2(), integrator.avx512());
    nh = __builtin_popcount(r.hit);
    for (uint32_t left = r.left; left != 0; left &= left - 1) {  // instances
      const int i = __builtin_ctz(left);
      p.hits[i] = p.rays.hitOf(i);
      integrator.frame(p.rays.ray(i), p.hits[i], p.frames[i]);
      p.lanes.set(i, p.frames[i]);
    }
  } else {
    for (int i = n; i < kLanes; ++i) p.lanes.clear(i);
    for (int i = 0; i < n; ++i) {
      p.hits[i] = p.rays.hitOf(i);
      if (p.hits[i].geomId == UINT32_MAX) {
        p.lanes.clear(i);
        continue;
      }
      const Ray ray = p.rays.ray(i);
      if (textured)
        integrator.frame(ray, p.hits[i], p.frames[i], differentials && p.hasDiff[i] ? &p.diffs[i] : nullptr,
                         differentials ? &p.surface[i] : nullptr, &p.textured[i]);
      else
        integrator.frame(ray, p.hits[i], p.frames[i]);
      p.lanes.set(i, p.frames[i]);
      if (split) p.terms[i] = {Color(0.f), Color(0.f)};
      hitLanes[nh++] = i;
    }
  }
  p.direct.clear();
  const Scene& scene = integrator.scene();
  const size_t lights = integrator.lightSlots();
  // A light's shadow packet traced, and its lit lanes' terms added (ns: how many rays it has).
  const auto trace = [&](ShadowPacket& sh, int ns) {
    if (ns == 0) return;
    occludedPacket(integrator.accel(), sh.rays, sh.live);
    counts.add(RayKind::Shadow, uint64_t(ns));
    LaneMask lit;  // live and not blocked
    litLanes(sh.live, sh.rays, lit);
    p.direct.addWhere(lit, sh.contribution);
    if (split)
      for (int k = 0; k < nh; ++k) {
        const int i = hitLanes[k];
        if (!lit[i]) continue;
        p.terms[i].diffuse += sh.terms[i].diffuse;
        p.terms[i].specular += sh.terms[i].specular;
      }
  };
  // Point and directional lights, all lanes at once, two lights' tests before their
  // shadow rays: the second test's divisions and square roots run while the first's
  // chain of them ends (one light at a time, a packet waited on each chain in turn).
  // The terms are still added light by light, in the lights' order.
  size_t l = 0;
  while (l < scene.lights.size() && nh > 0) {
    int ns[2], tested = 0;
    for (; l < scene.lights.size() && tested < 2; ++l) {
      if (!integrator.lightActive(l)) continue;
      ShadowPacket& sh = shadows[tested];
      LightTerms* terms = split ? &sh.terms[0] : nullptr;
      const Light& light = scene.lights[l];
      ns[tested++] = integrator.avx512() ? shadowTestLanes512(p.lanes, light, sh.rays, sh.contribution, terms, sh.live)
                     : integrator.avx2() ? shadowTestLanes8(p.lanes, light, sh.rays, sh.contribution, terms, sh.live)
                                         : shadowTestLanes(p.lanes, light, sh.rays, sh.contribution, terms, sh.live);
    }
    for (int i = 0; i < tested; ++i) trace(shadows[i], ns[i]);
  }
  for (l = scene.lights.size(); l < lights && nh > 0; ++l) {  // emitter samples, lane by lane
    ShadowPacket& sh = shadows[0];
    int ns = 0;
    std::fill(std::begin(sh.live), std::end(sh.live), 0);
    for (int k = 0; k < nh; ++k) {
      const int i = hitLanes[k];
      Ray ray;
      Color c;
      if (!integrator.shadowTest(p.frames[i], l, ray, c, split ? &sh.terms[i] : nullptr)) continue;
      sh.rays.setRay(i, ray);
      sh.contribution.set(i, c);
      sh.live[i] = -1;
      ++ns;
    }
    trace(sh, ns);
  }
}

// The reflection and refraction rays of a block at one depth, traced breadth-first as
// packets (mirror and glass rays of neighbouring pixels stay coherent) instead of one
// recursion per pixel. Each ray carries its pixel (lane) and `scale`, the product of the
// coefficients from the camera down to it, so its surface's light adds to the pixel
// directly. A pixel has at most kPerLane rays in a wave; its further rays are traced by
// the recursion at once. Both the cap and the order in which a pixel's terms are summed
// depend on that pixel's own rays alone, so the image does not depend on which pixels
// share a block.
// The wave's order is that of its lists: its reflection rays, then (joinLists) its
// refraction rays, each list in the order its rays were spawned. Its rays are traced in
// that order, 16 to a packet, reflections apart from refractions (packets that mixed the
// two, most of them on the showcase, sent half their lanes one way through the BVH and
// half the other); their light is added and their branches spawned in that order too.
// With light passes (`passes`, one set per lane), each ray also carries the pass its
// light goes to: reflection or refraction, by the first bounce of its chain.
using LanePasses = Color[kPasses];
struct SecondaryWave {
  static constexpr int kPerLane = 4, kCapacity = kLanes * kPerLane;
  static_assert(kCapacity == WaveList::kCapacity);
  // The reflections (list 0), then, joined after them, the refractions: in place j of
  // `rays` (after joinLists), the ray of place j in the wave's order. Only the places
  // spawned into the refractions are ever read, so they are left unconstructed.
  WaveList rays;
  ScratchArray<WaveList, 1> refractions;
  int listCount[2] = {};
  int count = 0;
  int depth = 0;  // of the surfaces the wave's rays are about to hit: one depth per wave
  int perLane[kLanes] = {};
  // Scenes with filtered maps only: each list's rays' differentials, by place (list 1 at
  // kCapacity on, until joinLists moves it after list 0).
  bool hasDiff[2 * kCapacity];
  ScratchArray<RayDifferential, 2 * kCapacity> diffs;

  void clear() {
    count = 0;
    listCount[0] = listCount[1] = 0;
    std::fill(std::begin(perLane), std::end(perLane), 0);
  }
  WaveList& list(int l) { return l ? refractions[0] : rays; }
  // Moves the refractions after the reflections, in `rays`. `differentials`: theirs too.
  void joinLists(bool differentials) {
    const int m = listCount[0], n = listCount[1];
    if (n == 0) return;
    const WaveList& from = refractions[0];
    const size_t bytes = size_t(n) * sizeof(float);
    const auto move = [&](auto* to, const auto* at) { std::memcpy(to + m, at, size_t(n) * sizeof *at); };
    WaveList::eachRayField(rays, from, [&](float* to, const float* at) { std::memcpy(to + m, at, bytes); });
    move(rays.scaleR, from.scaleR), move(rays.scaleG, from.scaleG), move(rays.scaleB, from.scaleB);
    move(rays.weight, from.weight), move(rays.lane, from.lane), move(rays.seed, from.seed);
    move(rays.pass, from.pass);
    if (differentials) {
      std::memmove(hasDiff + m, hasDiff + kCapacity, size_t(n) * sizeof(bool));
      std::memmove(&diffs[size_t(m)], &diffs[kCapacity], size_t(n) * sizeof(RayDifferential));
    }
  }
  // Places 16 b .. 16 b + 15 of the joined lists into packet `p`, with their kinds.
  void fillPacket(int b, RayPacket& p) const {
    const int base = b * kLanes;
    WaveList::eachRayField(p, rays,
                           [&](float* to, const float* from) { std::memcpy(to, from + base, kLanes * sizeof(float)); });
    for (int k = 0; k < kLanes; ++k) p.kind[k] = base + k < listCount[0] ? RayKind::Reflection : RayKind::Refraction;
  }

  // Queues the branches of a surface at `depth`, reached with cutoff weight `weight` and
  // worth `scale` to pixel `lane`; a branch over the pixel's cap is traced at once.
  // `pass`: the parent ray's light pass (camera hits, depth 0: none, each branch starts its own).
  // `f`: the surface's frame, or its lane (LaneHit) in a packet resolved in lanes.
  template <class Accel, class Frame>
  [[gnu::always_inline]] void spawn(const WhittedIntegrator<Accel>& integrator, const Frame& f, int depth, float weight,
                                    const Color& scale, int lane, ColorLanes& colour, RayCounts& counts,
                                    const SurfaceDifferentials* surface = nullptr, Pass pass = Pass::Count,
                                    LanePasses* passes = nullptr, const BranchDirections* dirs = nullptr) {
    Branch next[2];
    const int n = integrator.branches(f, depth, weight, next, surface, dirs);
    for (int k = 0; k < n; ++k) {
      const Pass branchPass = depth > 0                                 ? pass
                              : next[k].ray.kind == RayKind::Reflection ? Pass::Reflection
                                                                        : Pass::Refraction;
      if (perLane[lane] < kPerLane) {
        ++perLane[lane];
        ++count;
        this->depth = depth + 1;
        const int l = next[k].ray.kind == RayKind::Reflection ? 0 : 1;
        const int j = listCount[l]++;
        if (surface) {
          hasDiff[l * kCapacity + j] = next[k].hasDiff;
          diffs[size_t(l * kCapacity + j)] = next[k].diff;
        }
        // Field by field, where it lies: a ray or a colour built whole on the stack and
        // copied in stalled the wide loads on the narrow stores just made.
        WaveList& to = list(l);
        to.setRay(j, next[k].ray);
        const Color worth = scale * next[k].coefficient;
        to.scaleR[j] = worth.x, to.scaleG[j] = worth.y, to.scaleB[j] = worth.z;
        to.weight[j] = next[k].weight;
        to.lane[j] = lane;
        to.seed[j] = integrator.seeded() ? childSeed(seedOf(f), k) : 0u;
        to.pass[j] = branchPass;
      } else {
        const Color c = integrator.trace(next[k].ray, depth + 1, next[k].weight, counts, nullptr,
                                         next[k].hasDiff ? &next[k].diff : nullptr, childSeed(seedOf(f), k)) *
                        (scale * next[k].coefficient);
        colour.add(lane, c);
        if (passes) passes[lane][size_t(branchPass)] += c;
      }
    }
  }
};

// What the surface hit in lane k of a traced packet gives itself (local()), from its
// lanes or its frame. `first`: the camera hit's AOVs, for packets with frames only.
template <class Accel>
[[gnu::always_inline]] inline Color localLight(const WhittedIntegrator<Accel>& integrator, const Packet& p, int k,
                                               FirstHit* first) {
  if (p.inLanes) return integrator.localOf(p.lanes.material[k], p.lanes.entering[k] != 0, p.direct.at(k));
  return integrator.local(p.frames[k], p.hits[k], first, p.direct.at(k));
}

// For a packet in lanes, after directLight: which of its first n hits (at `depth`) may
// branch, and their directions, 16 lanes at a time. At the scene's maximum depth none do.
template <class Accel>
void prepareBranches(const WhittedIntegrator<Accel>& integrator, Packet& p, int n, int depth) {
  p.branching = 0;
  if (!p.inLanes || depth >= integrator.scene().render.maxDepth) return;
  const BranchMaterial* materials = integrator.branchMaterials();
  if (integrator.avx512()) {
    p.branching = branchLanes16(materials, p.rays, n, p.lanes, p.dirs);
    return;
  }
  float ior[kLanes];
  for (int k = 0; k < kLanes; ++k) {
    ior[k] = 1.f;
    if (k >= n || p.missed(k)) continue;
    const BranchMaterial& m = materials[p.lanes.material[k]];
    if (!m.mayBranch) continue;
    p.branching |= 1u << k;
    ior[k] = m.ior;
  }
  if (p.branching) branchDirections(p.lanes, ior, p.dirs, integrator.avx2(), integrator.avx512());
}

// For a packet in lanes on AVX-512, after prepareBranches: its children, 16 lanes at a
// time, into p.children (see branchChildren16; null weights and scales: 1).
template <class Accel>
void prepareChildren(const WhittedIntegrator<Accel>& integrator, Packet& p, const float* weight = nullptr,
                     const float* scaleR = nullptr, const float* scaleG = nullptr, const float* scaleB = nullptr) {
  p.children.reflect = p.children.refract = 0;
  if (!p.branching) return;
  const Features& features = integrator.features();
  branchChildren16(integrator.scene(), p.lanes, p.branching, features.reflection, features.refraction, weight, scaleR,
                   scaleG, scaleB, p.children);
}

// Queues the branches of the hit in lane k of a traced packet into `wave` (see
// SecondaryWave::spawn for the rest): for a packet in lanes, only where prepareBranches
// marked the lane, from the lane itself (LaneHit) and the directions worked out there;
// otherwise from the lane's frame.
template <class Accel>
[[gnu::always_inline]] inline void spawnBranches(const WhittedIntegrator<Accel>& integrator, const Packet& p, int k,
                                                 SecondaryWave& wave, int depth, float weight, const Color& scale,
                                                 int lane, ColorLanes& colour, RayCounts& counts, bool differentials,
                                                 Pass pass, LanePasses* passes) {
  if (!p.inLanes) {
    wave.spawn(integrator, p.frames[k], depth, weight, scale, lane, colour, counts,
               differentials ? &p.surface[k] : nullptr, pass, passes);
    return;
  }
  if (!((p.branching >> k) & 1)) return;
  const BranchDirections dirs{p.dirs, k};
  // No differentials: packets in lanes have no maps (shadesInLanes).
  wave.spawn(integrator, LaneHit{p.lanes, integrator.scene(), k}, depth, weight, scale, lane, colour, counts, nullptr,
             pass, passes, &dirs);
}

constexpr int kWavePackets = SecondaryWave::kCapacity / kLanes;

// The lanes form of traceWaves' loop over a wave's places (scenes shaded in lanes, on
// AVX-512, without light passes): each packet's light and children were worked out 16
// lanes at a time (p.light, p.children); here, place by place in the wave's order, each
// ray's light goes to its pixel and its children claim their places under the pixel's
// cap (a child over it is traced at once, and its light added, as spawn does), then the
// children are appended to `next` a packet at a time. The same terms in the same order,
// so the same bits, as the loop over frames.
template <class Accel>
void nextWaveInLanes(const WhittedIntegrator<Accel>& integrator, const SecondaryWave& wave, Packet (&ps)[kWavePackets],
                     SecondaryWave& next, ColorLanes& colour, RayCounts& counts) {
  constexpr int kCap = SecondaryWave::kPerLane;
  const WaveList& rays = wave.rays;
  const int count = wave.count, depth = wave.depth;
  for (int s = 0; s < count; ++s) {
    Packet& p = ps[s / kLanes];
    const int k = s % kLanes, lane = rays.lane[s];
    colour.add(lane, p.light.at(k));
    const int children = int((p.children.reflect >> k) & 1) + int((p.children.refract >> k) & 1);
    if (next.perLane[lane] + children <= kCap) {  // all but the deepest glass: no child over the cap
      next.perLane[lane] += children;
      continue;
    }
    int branch = 0;  // the child's index among its parent's branches (childSeed)
    const auto claim = [&](uint32_t& mask, const Vec3f& origin, const Vec3f& dir, RayKind kind, float weight,
                           const Color& worth) {
      if (!((mask >> k) & 1)) return;
      if (next.perLane[lane] < kCap) {
        ++next.perLane[lane];
      } else {
        mask &= ~(1u << k);
        Ray ray;
        spawnedAt(origin, dir, kind, ray);
        colour.add(lane,
                   integrator.trace(ray, depth + 1, weight, counts, nullptr, nullptr, childSeed(0u, branch)) * worth);
      }
      ++branch;
    };
    const BranchLanes& d = p.dirs;
    const ChildLanes& c = p.children;
    claim(p.children.reflect, {d.rox[k], d.roy[k], d.roz[k]}, {d.rx[k], d.ry[k], d.rz[k]}, RayKind::Reflection,
          c.reflectWeight[k], {c.reflectR[k], c.reflectG[k], c.reflectB[k]});
    claim(p.children.refract, {d.tox[k], d.toy[k], d.toz[k]}, {d.tx[k], d.ty[k], d.tz[k]}, RayKind::Refraction,
          c.refractWeight[k], {c.refractR[k], c.refractG[k], c.refractB[k]});
  }
  for (int base = 0; base < count; base += kLanes) {
    const Packet& p = ps[base / kLanes];
    if (p.children.reflect | p.children.refract)
      appendChildren16(p.dirs, p.children, p.children.reflect, p.children.refract, rays.lane + base, next.rays,
                       next.listCount[0], next.refractions[0], next.listCount[1]);
  }
  next.count = next.listCount[0] + next.listCount[1];
  next.depth = depth + 1;
}

// Traces waves[0] and the waves it spawns until none is left, adding to each pixel's
// colour (and, with `passes`, to the pixel's light passes); waves[1], ps and sh are
// scratch. (All live as long as the tile.)
// Only the tracing is grouped: each packet keeps its own hits and frames, and the rays'
// light is added and their branches spawned in the wave's order afterwards.
template <class Accel>
void traceWaves(const WhittedIntegrator<Accel>& integrator, SecondaryWave (&waves)[2], Packet (&ps)[kWavePackets],
                ShadowPacket (&sh)[2], ColorLanes& colour, RayCounts& counts, LanePasses* passes) {
  const Scene& scene = integrator.scene();
  const bool differentials = integrator.differentials(), seeded = integrator.seeded();
  const bool inLanes = integrator.shadesInLanes() && integrator.avx512() && !passes;  // see nextWaveInLanes
  SecondaryWave* wave = &waves[0];
  SecondaryWave* next = &waves[1];
  while (wave->count > 0) {
    next->clear();
    const int count = wave->count, depth = wave->depth;
    wave->joinLists(differentials);
    counts.add(RayKind::Reflection, uint64_t(wave->listCount[0]));
    counts.add(RayKind::Refraction, uint64_t(wave->listCount[1]));
    const WaveList& rays = wave->rays;
    for (int base = 0; base < count; base += kLanes) {
      Packet& p = ps[base / kLanes];
      const int n = std::min(kLanes, count - base);
      wave->fillPacket(base / kLanes, p.rays);
      if (seeded)
        for (int k = 0; k < n; ++k)
          p.frames[k].seed = rays.seed[base + k];  // frame() keeps it: the shadow tests read it
      if (differentials)
        for (int k = 0; k < n; ++k) {
          p.hasDiff[k] = wave->hasDiff[base + k];
          p.diffs[k] = wave->diffs[size_t(base + k)];
        }
      LaneMask valid;
      firstLanes(n, valid);
      intersectPacket(integrator.accel(), p.rays, valid);
      const bool hit = anyHit(p, n);
      if (hit) {  // all sky: nothing to light or spawn (the loops below read only that they missed)
        directLight(integrator, p, n, sh, counts, false, false);
        prepareBranches(integrator, p, n, depth);
      } else {
        p.branching = 0;
      }
      if (!inLanes) continue;
      surfaceLightLanes16(scene, p.lanes, hit ? hitMask(p, n) : 0u, p.direct, p.light, rays.scaleR + base,
                          rays.scaleG + base, rays.scaleB + base);
      prepareChildren(integrator, p, rays.weight + base, rays.scaleR + base, rays.scaleG + base, rays.scaleB + base);
    }
    if (inLanes) {
      nextWaveInLanes(integrator, *wave, ps, *next, colour, counts);
    } else {
      for (int s = 0; s < count; ++s) {
        Packet& p = ps[s / kLanes];
        const int k = s % kLanes, lane = rays.lane[s];
        const Color scale = rays.scale(s);
        const bool miss = p.missed(k);
        const Color c = miss ? scene.render.background * scale : localLight(integrator, p, k, nullptr) * scale;
        colour.add(lane, c);
        if (passes) passes[lane][size_t(rays.pass[s])] += c;
        if (!miss)
          spawnBranches(integrator, p, k, *next, depth, rays.weight[s], scale, lane, colour, counts, differentials,
                        rays.pass[s], passes);
      }
    }
    std::swap(wave, next);
  }
}

// One pixel's running state while it takes samples.
struct PixelState {
  int x = 0, y = 0;
  PixelAccumulator acc;
  Color* passSum = nullptr;                                        // kPasses sums (light passes only)
  CryptoTally *cryptoObject = nullptr, *cryptoMaterial = nullptr;  // Cryptomatte only
  ProgressiveSampler progressive;                                  // adaptive sampling only
};

// What an adaptive tile keeps across its rounds: every pixel's state, and which pixels
// still take samples. One per thread, reused from tile to tile (no allocation once the
// largest tile has been seen).
struct AdaptiveScratch {
  std::vector<PixelState> pixels;
  std::vector<Color> passSums;
  std::vector<CryptoTally> tallies;
  std::vector<uint32_t> live;
};

// Returns false if `cancel` was set part-way (checked between 4x4 blocks, so that a
// signal stops even a render of very slow tiles within a fraction of a second).
// `crypto`: the Cryptomatte ids, when the film has Cryptomatte planes. `adaptive`: the
// calling thread's scratch, for scenes with adaptive sampling.
template <class Accel>
bool renderTile(const PixelBounds& tile, const Scene& scene, const PinholeCamera& camera,
                const WhittedIntegrator<Accel>& integrator, Film& film, RayCounts& counts,
                const std::atomic<bool>* cancel, const CryptoIds* crypto = nullptr, AdaptiveScratch* adaptive = nullptr,
                int sppOverride = 0) {
  // Camera rays go to the intersector 16 pixels at a time (one sample index across them):
  // 4x4 blocks, coherent packets that Embree traverses together. Each pixel still sees
  // only its own samples, so the image does not depend on how pixels are grouped.
  constexpr int kBlock = 4;
  // Camera samples worked out together on AVX-512 (cameraSampleDirections16): all four of
  // a 4-spp block.
  constexpr int kSamplesAhead = 4;
  static_assert(kBlock * kBlock == kLanes);
  const int spp = sppOverride > 0 ? sppOverride : scene.render.spp;
  // Everything a sample needs, made once per tile (see Packet).
  struct Scratch {
    Packet primary, secondary[kWavePackets];
    ShadowPacket shadow[2];
    SecondaryWave waves[2];
    PixelSample ps[kLanes];
    float px[kLanes], py[kLanes];
    CameraDirections16 ahead[kSamplesAhead];  // a block's next samples' camera rays (AVX-512)
    ColorLanes colour;  // this sample's colour per lane
    FirstHit first[kLanes];
    LanePasses passes[kLanes];  // this sample's light passes (light passes only)
    PixelState block[kLanes];   // a 4x4 block's pixels (uniform sampling)
    LanePasses passSum[kLanes];
    CryptoTally cryptoObject[kLanes], cryptoMaterial[kLanes];
  };
  // ~70 KB of stack, no allocation (TBB's workers have megabytes of stack); its large
  // arrays are ScratchArrays, left unconstructed. (One per thread on the heap,
  // enumerable_thread_specific, made a long-running process's memory creep: tools/soak
  // grew by up to 3.6 MB over 850 renders, against 0.2 MB.)
  Scratch t;
  t.colour.clear();  // accumulating sums all 16 lanes (see beautyOnly), the unused ones too
  Packet& p = t.primary;
  camera.prime(p.rays);  // it carries camera rays only
  const bool differentials = integrator.differentials(), seeded = integrator.seeded();
  const bool passes = film.aovs().passes;
  const int ranks = crypto ? film.aovs().cryptoRanks : 0;
  const bool trackError = scene.render.adaptive(), trackPosition = film.aovs().position;
  LanePasses* lanePasses = passes ? t.passes : nullptr;

  // Traces sample s of each of the nl pixels (xs[k], ys[k]) (at position(k) in its
  // pixel), then hands lanes 0..nl-1 to accumulate(nl). With `firstHits`, t.first says
  // what each camera ray hit and t.ps where it went in its pixel (the AOVs and the
  // pixel states need them); without, only whether it hit, p.missed(k) does.
  // traceCamera: the same for camera rays already in p.rays.
  const auto traceCamera = [&](const int* xs, const int* ys, int nl, int s, bool firstHits, auto&& accumulate)
      __attribute__((always_inline)) {
    if (seeded)
      for (int k = 0; k < nl; ++k) p.frames[k].seed = pixelSeed(xs[k], ys[k], s, scene.render.sampleSeed);
    if (differentials) std::fill(p.hasDiff, p.hasDiff + nl, false);  // the camera gives them
    counts.add(RayKind::Primary, uint64_t(nl));
    LaneMask valid;
    firstLanes(nl, valid);
    intersectPacket(integrator.accel(), p.rays, valid);
    if (!firstHits && !passes && !anyHit(p, nl)) {  // all sky (most of a bare OBJ's packets): the background
      for (int k = 0; k < nl; ++k) t.colour.set(k, scene.render.background);
      accumulate(nl);
      return;
    }
    directLight(integrator, p, nl, t.shadow, counts, passes, firstHits);
    prepareBranches(integrator, p, nl, 0);
    if (passes) std::fill(&t.passes[0][0], &t.passes[0][0] + size_t(nl) * kPasses, Color(0.f));
    SecondaryWave& wave = t.waves[0];
    wave.clear();
    // A packet in lanes (nothing reads its frames, light passes neither: see
    // directLight): the local terms and the children 16 lanes at a time on AVX-512, the
    // children appended to the wave in lane order (a pixel has two at most: no cap).
    if (p.inLanes && integrator.avx512()) {
      surfaceLightLanes16(scene, p.lanes, hitMask(p, nl), p.direct, t.colour);
      prepareChildren(integrator, p);
      if (p.children.reflect | p.children.refract) {
        appendChildren16(p.dirs, p.children, p.children.reflect, p.children.refract, kLaneOrder, wave.rays,
                         wave.listCount[0], wave.refractions[0], wave.listCount[1]);
        wave.count = wave.listCount[0] + wave.listCount[1];
        wave.depth = 1;
      }
    } else {
      for (int k = 0; k < nl; ++k) {
        if (firstHits) t.first[k].hit = false;
        if (p.missed(k)) {
          t.colour.set(k, scene.render.background);
          if (passes) t.passes[k][size_t(Pass::Background)] = scene.render.background;
          continue;
        }
        t.colour.set(k, localLight(integrator, p, k, firstHits ? &t.first[k] : nullptr));
        if (passes) integrator.localPasses(p.frames[k], p.terms[k], t.passes[k]);
        spawnBranches(integrator, p, k, wave, 0, 1.f, Color(1.f), k, t.colour, counts, differentials, Pass::Count,
                      lanePasses);
      }
    }
    traceWaves(integrator, t.waves, t.secondary, t.shadow, t.colour, counts, lanePasses);
    accumulate(nl);
  };
  const auto traceSample = [&](const int* xs, const int* ys, int nl, int s, bool firstHits, auto&& position,
                               auto&& accumulate) __attribute__((always_inline)) {
    for (int k = 0; k < nl; ++k) {
      const PixelSample at = position(k);
      if (firstHits) t.ps[k] = at;
      t.px[k] = float(xs[k]) + at.dx;
      t.py[k] = float(ys[k]) + at.dy;
    }
    camera.generatePrimed(t.px, t.py, nl, p.rays);
    traceCamera(xs, ys, nl, s, firstHits, accumulate);
  };
  // Adds lane k's sample to pixel px: colour, coverage, AOVs, passes, Cryptomatte.
  const auto addToPixel = [&](PixelState & px, int k) __attribute__((always_inline)) {
    const FirstHit& first = t.first[k];
    px.acc.add(t.colour.at(k), first,
               first.hit ? first.t * dot(Vec3f(p.rays.dirX[k], p.rays.dirY[k], p.rays.dirZ[k]), camera.forward()) : 0.f,
               t.ps[k]);
    if (passes)
      for (size_t q = 0; q < kPasses; ++q) px.passSum[q] += t.passes[k][q];
    if (ranks > 0 && first.hit) {
      px.cryptoObject->add(crypto->object(scene.nameOf(first.geomId, first.primId)), 1.f);
      px.cryptoMaterial->add(crypto->material(first.materialIndex), 1.f);
    }
  };
  // Adds each lane k's sample to pixel *lanes[k].
  const auto intoPixelStates = [&](PixelState* const* lanes) __attribute__((always_inline)) {
    return [&, lanes ](int nl) __attribute__((always_inline)) {
      for (int k = 0; k < nl; ++k) addToPixel(*lanes[k], k);
    };
  };
  // Samples of the pixels lanes[0..nl), into their states.
  const auto traceIntoStates = [&](PixelState* const* lanes, int nl, int s, auto&& position)
      __attribute__((always_inline)) {
    int xs[kLanes], ys[kLanes];
    for (int k = 0; k < nl; ++k) {
      xs[k] = lanes[k]->x;
      ys[k] = lanes[k]->y;
    }
    traceSample(xs, ys, nl, s, true, position, intoPixelStates(lanes));
  };
  const auto store = [&](const PixelState& px) {
    const size_t at = film.index(px.x, px.y);
    const int n = px.acc.samples;
    px.acc.store(film, at, scene.origin);
    counts.addPixel(uint32_t(n));
    if (passes)
      for (size_t q = 0; q < kPasses; ++q) film.passes[q][at] = px.passSum[q] * (1.f / float(n));
    if (ranks > 0) {
      px.cryptoObject->store(&film.cryptoObject[at * size_t(2 * ranks)], ranks, float(n));
      px.cryptoMaterial->store(&film.cryptoMaterial[at * size_t(2 * ranks)], ranks, float(n));
    }
  };
  // Calls f(x, y) for the tile's pixels block by block.
  const auto forEachPixelByBlock = [&](auto&& f) {
    for (int by = tile.y0; by < tile.y1; by += kBlock)
      for (int bx = tile.x0; bx < tile.x1; bx += kBlock)
        for (int y = by; y < std::min(by + kBlock, tile.y1); ++y)
          for (int x = bx; x < std::min(bx + kBlock, tile.x1); ++x) f(x, y);
  };
  const auto reset = [&](PixelState& px, int x, int y, Color* passSum, CryptoTally* object, CryptoTally* material) {
    px.x = x;
    px.y = y;
    px.acc.reset(trackError, trackPosition);
    px.passSum = passSum;
    if (passes) std::fill(passSum, passSum + kPasses, Color(0.f));
    px.cryptoObject = object;
    px.cryptoMaterial = material;
    if (ranks > 0) {
      object->clear();
      material->clear();
    }
  };

  // Every sample of the n pixels (xs[k], ys[k]), each lane handed to accumulate(k).
  const bool blockStrata = BlockSampler::handles(spp);
  const auto sampleBlock = [&](const int* xs, const int* ys, int n, bool firstHits, auto&& accumulate)
      __attribute__((always_inline)) {
    if (spp == 1) {  // the pixel centre (PixelSampler's one sample), with no sampler to set up
      const auto centre = [](int) { return PixelSample{0.5f, 0.5f}; };
      traceSample(xs, ys, n, 0, firstHits, centre, accumulate);
      return;
    }
    if (blockStrata) {  // square strata: the lanes' generators step together
      BlockSampler block(xs, ys, n, spp, scene.render.sampleSeed, integrator.avx2(), integrator.avx512());
      if (integrator.avx512() && !firstHits) {  // no sample positions kept: the rays in one kernel
        for (int first = 0; first < spp; first += kSamplesAhead) {
          const int count = std::min(kSamplesAhead, spp - first);
          camera.blockSampleDirections(block, first, count, xs, ys, n, t.ahead);
          for (int s = first; s < first + count; ++s) {
            PinholeCamera::primeDirections(t.ahead[s - first], p.rays);
            traceCamera(xs, ys, n, s, false, accumulate);
          }
        }
        return;
      }
      alignas(32) float dx[kLanes], dy[kLanes];
      for (int s = 0; s < spp; ++s) {
        block.sample(s, dx, dy);
        traceSample(
            xs, ys, n, s, firstHits,
            [&](int k) {
              return PixelSample{dx[k], dy[k]};
            },
            accumulate);
      }
      return;
    }
    // Built in place: a sampler carries a 512-byte permutation table, not worth copying.
    // Left unconstructed until then (an array of std::optional was zeroed whole, 8.6 KB
    // per block: 1% of the showcase's samples).
    ScratchArray<PixelSampler, kLanes> samplers;
    for (int k = 0; k < n; ++k) new (&samplers[k]) PixelSampler(xs[k], ys[k], spp, scene.render.sampleSeed);
    for (int s = 0; s < spp; ++s)
      traceSample(
          xs, ys, n, s, firstHits, [&](int k) { return samplers[k].sample(s); }, accumulate);
  };

  if (!scene.render.adaptive() || !adaptive) {
    // A film of colour and alpha alone needs only their sums: kept per lane, with
    // PixelAccumulator's arithmetic (so the same bits), instead of a whole pixel state
    // reset, added to and stored per pixel, which cost a bare-bunny frame 15%.
    const bool beautyOnly = !trackError && !film.aovs().any();
    // Every pixel takes spp samples, a 4x4 block at a time.
    for (int by = tile.y0; by < tile.y1; by += kBlock) {
      for (int bx = tile.x0; bx < tile.x1; bx += kBlock) {
        if (cancel && cancel->load(std::memory_order_relaxed)) return false;
        int xs[kLanes], ys[kLanes], n = 0;
        for (int y = by; y < std::min(by + kBlock, tile.y1); ++y)
          for (int x = bx; x < std::min(bx + kBlock, tile.x1); ++x, ++n) {
            xs[n] = x;
            ys[n] = y;
          }
        if (beautyOnly) {
          // Plain arrays, cleared in a loop that vectorizes (an array of Color was
          // cleared by rep stos, whose start-up stalled the block).
          float r[kLanes], g[kLanes], b[kLanes], cover[kLanes];
          for (int k = 0; k < kLanes; ++k) r[k] = g[k] = b[k] = cover[k] = 0.f;
          // All 16 lanes, a fixed count that vectorizes (only the first n are stored);
          // a hit adds 1 to the coverage, a miss 0, which leaves it as it was.
          const auto add = [&](int) __attribute__((always_inline)) {
            for (int k = 0; k < kLanes; ++k) {
              r[k] += t.colour.r[k];
              g[k] += t.colour.g[k];
              b[k] += t.colour.b[k];
              cover[k] += p.missed(k) ? 0.f : 1.f;
            }
          };
          sampleBlock(xs, ys, n, false, add);
          const float inv = 1.f / float(spp);
          for (int k = 0; k < n; ++k) {
            const size_t at = film.index(xs[k], ys[k]);
            film.color[at] = Color(r[k] * inv, g[k] * inv, b[k] * inv);
            film.alpha[at] = cover[k] * inv;
          }
          counts.addPixels(uint32_t(n), uint32_t(spp));
          continue;
        }
        PixelState* lanes[kLanes];
        for (int k = 0; k < n; ++k) {
          reset(t.block[k], xs[k], ys[k], t.passSum[k], &t.cryptoObject[k], &t.cryptoMaterial[k]);
          lanes[k] = &t.block[k];
        }
        sampleBlock(xs, ys, n, true, intoPixelStates(lanes));
        for (int i = 0; i < n; ++i) store(t.block[i]);
      }
    }
    return true;
  }

  // Adaptive: every pixel takes a round of minSpp samples; those whose error estimate is
  // still above the target take another, and so on up to spp. After the first round the
  // pixels left are packed 16 to a packet, in block order (still neighbours, mostly), so
  // that packets stay full as pixels drop out.
  AdaptiveScratch& a = *adaptive;
  const size_t area = tile.area();
  a.pixels.resize(area);
  a.passSums.resize(passes ? area * kPasses : 0);
  a.tallies.resize(ranks > 0 ? 2 * area : 0);
  a.live.clear();
  size_t next = 0;
  forEachPixelByBlock([&](int x, int y) {
    PixelState& px = a.pixels[next];
    reset(px, x, y, passes ? &a.passSums[next * kPasses] : nullptr, ranks > 0 ? &a.tallies[2 * next] : nullptr,
          ranks > 0 ? &a.tallies[2 * next + 1] : nullptr);
    px.progressive = ProgressiveSampler(x, y, scene.render.sampleSeed);
    a.live.push_back(uint32_t(next++));
  });
  const int round = scene.render.minSpp;
  for (int first = 0; first < spp && !a.live.empty(); first += round) {
    const int last = std::min(spp, first + round);
    for (size_t c = 0; c < a.live.size(); c += kLanes) {
      if (cancel && cancel->load(std::memory_order_relaxed)) return false;
      PixelState* lanes[kLanes];
      const int nl = int(std::min<size_t>(kLanes, a.live.size() - c));
      for (int k = 0; k < nl; ++k) lanes[k] = &a.pixels[a.live[c + size_t(k)]];
      for (int s = first; s < last; ++s)
        traceIntoStates(lanes, nl, s, [&](int k) { return lanes[k]->progressive.sample(uint32_t(s)); });
    }
    size_t kept = 0;
    for (uint32_t i : a.live)
      if (a.pixels[i].acc.relativeError() > double(scene.render.targetError)) a.live[kept++] = i;
    a.live.resize(kept);
  }
  for (size_t i = 0; i < area; ++i) store(a.pixels[i]);
  return true;
}

// Renders every tile of result.film's window through `accel`, here or as
// options.driver decides.
template <class Accel>
void renderTiles(const Scene& scene, const Accel& accel, const RenderOptions& options, RenderResult& result) {
  const bool avx2 = options.accel.avx2 && cpuHasAvx2();
  const PinholeCamera camera(scene.camera, avx2);
  // Texture footprints for the samples a pixel takes: adaptive pixels take at least minSpp.
  const int spp = options.spp > 0 ? options.spp : scene.render.spp;
  const PixelSteps steps = camera.pixelSteps(scene.render.adaptive() ? scene.render.minSpp : spp);
  std::optional<Emitters> ownEmitters;
  const Emitters* emitters = options.emitters ? options.emitters : &ownEmitters.emplace(scene);
  std::optional<FaceNormals> ownFaces;
  const FaceNormals* faces =
      options.faces ? options.faces : &ownFaces.emplace(scene, result.film.window().area() * size_t(spp));
  const WhittedIntegrator<Accel> integrator(scene, accel, result.features, options.textures, &steps, emitters, faces,
                                            options.accel.avx512 && cpuHasAvx512f(), avx2);
  const bool crypto = result.film.aovs().cryptoRanks > 0;
  const CryptoIds cryptoIds = crypto ? CryptoIds(scene) : CryptoIds();
  tbb::enumerable_thread_specific<AdaptiveScratch> adaptive;
  const TileGrid grid(result.film.window(), tileSizeFor(scene, options, result.film.window()));
  result.tiles = grid.count();
  result.grid = grid;
  result.ledger = std::make_shared<TileLedger>(grid.count());
  // Each tile renders into a film of its own window, one per thread, reused, and is
  // pasted into `film` a line at a time when done: stored straight into the frame's
  // film, four pixels to each of four lines per 4x4 block (and more planes with AOVs),
  // its pixels cost a bare-bunny frame 9% and the POV-Ray frame 5% (side by side).
  tbb::enumerable_thread_specific<Film> tileFilms(
      [&] { return Film(result.film.frameWidth(), result.film.frameHeight(), PixelBounds{}, result.film.aovs()); });
  const TileFunction renderOne = [&](const PixelBounds& tile, Film& film, RayCounts& counts) {
    Film& own = tileFilms.local();
    own.reset(tile);
    if (!renderTile(tile, scene, camera, integrator, own, counts, options.cancel, crypto ? &cryptoIds : nullptr,
                    scene.render.adaptive() ? &adaptive.local() : nullptr, spp))
      return false;
    film.paste(own);
    return true;
  };
  Stopwatch clock;
  const Checkpointer checkpointer(options, result);
  if (options.driver) {
    options.driver(grid, renderOne, result);
  } else {
    ProgressBar progress("render", grid.count(), options.progress);
    std::atomic<size_t> next{0};
    renderTilesHere(grid, renderOne, options, result, next, progress);
    progress.finish();
  }
  result.renderSeconds = clock.seconds();
}

// The whole frame of `scene`, with options.aovs' channels, rendered through `accel` on the
// calling thread's arena: render() without its BVH build and thread setup, for the checks
// and tools that bring an intersector of their own.
template <class Accel>
RenderResult renderFrame(const Scene& scene, const Accel& accel, const RenderOptions& options) {
  RenderResult r{Film(scene.camera.width, scene.camera.height, options.aovs), {}, analyzeFeatures(scene, options.aovs)};
  renderTiles(scene, accel, options, r);
  return r;
}

}  // namespace detail

using detail::renderFrame;
using detail::renderTiles;

}  // namespace lumina
