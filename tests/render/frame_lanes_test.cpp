// resolveFrameLanes must resolve every hit it takes exactly as WhittedIntegrator::frame
// does, bit for bit in every field the shadow tests and shading read, in its AVX-512 and
// AVX2 forms and lane by lane; it must leave exactly the instance hits to the caller,
// clear every other lane, and its lanes (LaneHit) must branch as the scalar frames do,
// with the directions branchDirections works out ahead as well as without; and the local
// terms worked out in lanes (surfaceLightLanes16) must be localOf's, and the children
// worked out and appended in lanes (branchChildren16, appendChildren16) branches()', and
// the lanes chosen to branch in lanes (branchLanes16) prepareBranches' lane-by-lane ones.
#include "render/frame_lanes.h"

#include <gtest/gtest.h>

#include <cstring>

#include "accel/embree_accel.h"
#include "render/features.h"
#include "render/light_lanes.h"
#include "render/optics.h"
#include "render/sampler.h"
#include "render/wave_lanes.h"
#include "scene/scene_json.h"
#include "support/test_scenes.h"
#include "util/cpu.h"

namespace lumina {
namespace {

using namespace test;

// Smooth (suzanne's vertex normals), flat and per-triangle materials (the Cornell box's
// MTL), an unlit quad (MTL illum 0), a mirror and a Fresnel glass sphere (illum 7), and
// instances: every kind of hit.
Scene mixedScene() {
  Warnings w;
  const std::string json = R"({"camera":{"position":[0,1,7],"width":16,"height":16},
      "render":{"background":[0.2,0.3,0.4]},
      "materials":{"mirror":{"reflect":0.9,"shininess":300},
                   "glass":{"transmit":0.9,"reflect":0.1,"ior":1.5},
                   "ground":{"diffuse":[0.5,0.5,0.5]}},
      "objects":[{"type":"mesh","file":"models/suzanne.obj","translate":[0,0.5,0]},
        {"type":"mesh","file":"cornell/CornellBox-Original.obj","scale":1.5,"translate":[-3,-1,-3]},
        {"type":"quad","vertices":[[-8,-1,-8],[-8,-1,8],[8,-1,8],[8,-1,-8]],"material":"ground"},
        {"type":"sphere","center":[1.8,0,1],"radius":0.7,"material":"mirror"},
        {"type":"sphere","center":[-1.6,0.2,1.5],"radius":0.6,"material":"glass"},
        {"type":"instances","file":"models/suzanne.obj","transforms":[
          {"translate":[2.5,0.5,-2]},{"rotate":[0,1,0,40],"translate":[-2.5,1.5,-1]}]}]})";
  Scene s = parseSceneJson(json, sourcePath("scenes/x.json"), w);
  for (Material& m : s.materials) {
    if (m.name == "ground") m.unlit = true;
    if (m.name == "glass") m.fresnelF0 = 0.04f;
    if (m.name == "ground" || m.name == "mirror") m.emission = Color(0.25f, 0.5f, 0.75f);  // unlit and lit emitters
    if (m.name == "mirror") m.transmit = 0.5f;  // reflect + transmit over 1: branches() shares the weights out
  }
  return s;
}

// Lane k of every array of `a` and lane j of `b`, bit for bit.
bool sameLane(const FrameLanes& a, int k, const FrameLanes& b, int j) {
  constexpr size_t kArrays = sizeof(FrameLanes) / sizeof(FrameLanes::px);
  static_assert(kArrays * sizeof(FrameLanes::px) == sizeof(FrameLanes));  // nothing but 16-lane arrays
  const auto* pa = reinterpret_cast<const unsigned char*>(&a);
  const auto* pb = reinterpret_cast<const unsigned char*>(&b);
  for (size_t q = 0; q < kArrays; ++q)
    if (std::memcmp(pa + q * sizeof(a.px) + 4 * size_t(k), pb + q * sizeof(b.px) + 4 * size_t(j), 4) != 0) return false;
  return true;
}

bool sameBranches(const Branch (&a)[2], const Branch (&b)[2], int n) {
  for (int i = 0; i < n; ++i) {
    const Ray &x = a[i].ray, &y = b[i].ray;
    if (std::memcmp(&x.org, &y.org, sizeof x.org) || std::memcmp(&x.dir, &y.dir, sizeof x.dir) || x.kind != y.kind ||
        std::memcmp(&a[i].coefficient, &b[i].coefficient, sizeof(Color)) || a[i].weight != b[i].weight)
      return false;
  }
  return true;
}

void expectScalarFrames(bool avx2, bool avx512, bool cachedNormals) {
  const Scene s = mixedScene();
  const EmbreeAccel accel(s);
  const Features features = analyzeFeatures(s, {});
  const FaceNormals faces(s, size_t(1) << 30);
  const FaceNormals* cache = cachedNormals ? &faces : nullptr;
  const WhittedIntegrator<EmbreeAccel> integrator(s, accel, features, nullptr, nullptr, nullptr, cache);
  const Bounds3f box = s.bounds();
  Pcg32 rng(3, 5);
  const auto inBox = [&](float grow) {
    const Vec3f e = box.hi - box.lo;
    return box.lo - e * grow +
           Vec3f(rng.uniform() * e.x, rng.uniform() * e.y, rng.uniform() * e.z) * (1.f + 2.f * grow);
  };
  long hits = 0, spheres = 0, smooth = 0, instances = 0, unlit = 0, branching = 0, totals = 0, differ = 0;
  long emitting = 0;  // AVX-512 only: front-side hits on emitters among the local terms compared
  long children = 0, cut = 0;  // AVX-512 only: the children compared, and those of them near the cutoff
  long chosenLanes = 0, notChosen = 0;  // AVX-512 only: hits branchLanes16 must and must not pick
  RayPacket rays;     // one for all packets: lanes past n keep the last packet's hits
  LaneGather gather;  // one for all packets too, as a tile's: its lanes keep earlier packets' values
  for (int packet = 0; packet < 4000; ++packet) {
    const int n = packet % 5 == 0 ? 1 + int(rng.next() % 16) : 16;
    for (int k = 0; k < 16; ++k) {
      const Vec3f o = inBox(0.3f), target = inBox(0.f);
      // Unnormalized directions, as reflection rays' may be within rounding.
      rays.setRay(k, ray(o, (target - o) * (0.5f + rng.uniform())));
      if (k % 4 == 0 && packet % 2 == 0) {  // inside the glass near its surface: grazing exits, TIR
        const Vec3f u = normalize(inBox(0.f) - box.lo), glass = s.spheres[1].center;
        rays.setRay(k, ray(glass + u * (0.9f * s.spheres[1].radius), normalize(inBox(0.f) - inBox(0.f))));
      }
    }
    LaneMask valid;
    for (int k = 0; k < 16; ++k) valid[k] = k < n ? -1 : 0;
    intersectPacket(accel, rays, valid);
    FrameLanes lanes;
    for (int k = 0; k < 16; ++k) lanes.lit[k] = -1;  // stale values the call must clear
    const ResolvedLanes r = resolveFrameLanes(s, cache, rays, n, lanes, gather, avx2, avx512);
    float ior[16];
    for (int k = 0; k < 16; ++k) ior[k] = s.materials[lanes.material[k]].ior;
    BranchLanes dirs;
    branchDirections(lanes, ior, dirs, avx2, avx512);
    if (avx512) {  // the local terms in lanes: each resolved hit's localOf, the background elsewhere
      ColorLanes direct, local;
      for (int k = 0; k < 16; ++k) direct.set(k, Color(rng.uniform(), rng.uniform(), rng.uniform()));
      const uint32_t resolved = r.hit & ~r.left;
      surfaceLightLanes16(s, lanes, resolved, direct, local);
      for (int k = 0; k < 16; ++k) {
        const bool on = (resolved >> k) & 1;
        const Color want =
            on ? integrator.localOf(lanes.material[k], lanes.entering[k] != 0, direct.at(k)) : s.render.background;
        const Color got = local.at(k);
        differ += std::memcmp(&want, &got, sizeof want) != 0;
        emitting += on && lanes.entering[k] != 0 && s.materials[lanes.material[k]].emits();
      }
      // The children in lanes: each resolved hit's branches() from its lane, at the
      // lane's weight, times its scale, appended in lane order after places already
      // taken, the reflections apart from the refractions.
      alignas(64) float weight[16], sR[16], sG[16], sB[16];
      for (int k = 0; k < 16; ++k) {
        weight[k] = rng.uniform() < 0.2f ? 2e-4f * (0.5f + rng.uniform()) : rng.uniform();  // some near the cutoff
        sR[k] = rng.uniform(), sG[k] = rng.uniform(), sB[k] = rng.uniform();
      }
      ChildLanes c;
      branchChildren16(s, lanes, resolved, features.reflection, features.refraction, weight, sR, sG, sB, c);
      WaveList lists[2];
      int ends[2] = {3, 5};
      appendChildren16(dirs, c, c.reflect, c.refract, kLaneOrder, lists[0], ends[0], lists[1], ends[1]);
      int at[2] = {3, 5};
      for (int k = 0; k < 16; ++k) {
        Branch want[2];
        const BranchDirections d{dirs, k};
        const int nb =
            (resolved >> k) & 1 ? integrator.branches(LaneHit{lanes, s, k}, 0, weight[k], want, nullptr, &d) : 0;
        differ += int((c.reflect >> k) & 1) + int((c.refract >> k) & 1) != nb;
        for (int i = 0; i < nb; ++i) {
          const int l = want[i].ray.kind == RayKind::Reflection ? 0 : 1, j = at[l]++;
          const WaveList& got = lists[l];
          const Color worth = Color(sR[k], sG[k], sB[k]) * want[i].coefficient;
          const Vec3f org(got.orgX[j], got.orgY[j], got.orgZ[j]), dir(got.dirX[j], got.dirY[j], got.dirZ[j]);
          const Color scale = got.scale(j);
          differ += std::memcmp(&org, &want[i].ray.org, sizeof org) ||
                    std::memcmp(&dir, &want[i].ray.dir, sizeof dir) || got.tnear[j] != want[i].ray.tnear ||
                    got.tfar[j] != want[i].ray.tfar || std::memcmp(&scale, &worth, sizeof worth) ||
                    got.weight[j] != want[i].weight || got.lane[j] != k;
          children += 1;
          cut += want[i].weight < 1e-3f;
        }
      }
      differ += at[0] != ends[0] || at[1] != ends[1];
      // prepareBranches' choice in lanes (branchLanes16): the first n lanes' hits whose
      // material may branch, as the lane-by-lane loop picks them, and their directions
      // with their own index of refraction (1 elsewhere).
      const BranchMaterial* materials = integrator.branchMaterials();
      uint32_t mayBranch = 0;
      alignas(64) float branchIor[16];
      for (int k = 0; k < 16; ++k) {
        branchIor[k] = 1.f;
        if (k >= n || !rays.hit(k) || !materials[lanes.material[k]].mayBranch) continue;
        mayBranch |= 1u << k;
        branchIor[k] = materials[lanes.material[k]].ior;
      }
      BranchLanes wantDirs, gotDirs;
      branchDirections16(lanes, branchIor, wantDirs);
      const uint32_t chosen = branchLanes16(materials, rays, n, lanes, gotDirs);
      differ += chosen != mayBranch || (mayBranch && std::memcmp(&wantDirs, &gotDirs, sizeof wantDirs) != 0);
      chosenLanes += __builtin_popcount(mayBranch);
      notChosen += __builtin_popcount(r.hit & ~mayBranch);
    }
    for (int k = 0; k < 16; ++k) {
      const bool hit = k < n && rays.hit(k);
      EXPECT_EQ(((r.hit >> k) & 1) != 0, hit) << "lane " << k;
      if (!hit) {
        differ += lanes.lit[k] != 0;
        continue;
      }
      ++hits;
      const Hit h = rays.hitOf(k);
      const bool instance = s.isInstance(h.geomId);
      instances += instance;
      EXPECT_EQ(((r.left >> k) & 1) != 0, instance) << "lane " << k;
      if (instance) {
        differ += lanes.lit[k] != 0;
        continue;
      }
      LocalFrame f;
      integrator.frame(rays.ray(k), h, f);
      FrameLanes expected;
      expected.set(0, f);
      if (!sameLane(lanes, k, expected, 0)) {
        ++differ;
        continue;
      }
      spheres += h.geomId == s.sphereGeom();
      unlit += s.materials[f.sp.materialIndex].unlit;
      smooth += h.geomId != s.sphereGeom() && !s.meshes[h.geomId].normals.empty();
      // The same branches from the lane where it lies (LaneHit), with the directions
      // worked out ahead and without.
      Branch fromScalar[2], fromLanes[2], fromDirections[2];
      const int depth = int(rng.next() % 3);
      const float weight = rng.uniform() < 0.1f ? 2e-4f : 1.f;  // near the cutoff, with Fresnel's weights
      const int nb = integrator.branches(f, depth, weight, fromScalar);
      const LaneHit lane{lanes, s, int(k)};
      differ += integrator.branches(lane, depth, weight, fromLanes) != nb || !sameBranches(fromScalar, fromLanes, nb);
      const BranchDirections d{dirs, int(k)};
      differ += integrator.branches(lane, depth, weight, fromDirections, nullptr, &d) != nb ||
                !sameBranches(fromScalar, fromDirections, nb);
      branching += nb > 0;
      if (s.materials[lanes.material[k]].transmit > 0.f) {
        const bool total = refract(f.d, f.nFacing, f.entering ? 1.f : ior[k], f.entering ? ior[k] : 1.f).total;
        differ += total != d.total();
        totals += total;
      }
    }
  }
  EXPECT_EQ(differ, 0) << "of " << hits << " hits";
  // Every kind of hit was compared, in numbers.
  EXPECT_GT(spheres, 1000);
  EXPECT_GT(smooth, 1000);
  EXPECT_GT(instances, 500);
  EXPECT_GT(unlit, 1000);
  EXPECT_GT(hits - spheres - smooth - instances, 5000);  // flat triangles
  EXPECT_GT(branching, 1000);
  EXPECT_GT(totals, 20);  // total internal reflection inside the glass, both ways compared
  if (avx512) {
    EXPECT_GT(emitting, 1000);
    EXPECT_GT(children, 5000);
    EXPECT_GT(cut, 100);
    EXPECT_GT(chosenLanes, 5000);
    EXPECT_GT(notChosen, 5000);
  }
}

TEST(FrameLanes, ResolveHitsAsTheScalarFrameBitForBit) {
  expectScalarFrames(false, false, true);
}

TEST(FrameLanes, AndWithoutCachedNormals) {
  expectScalarFrames(false, false, false);
}

TEST(FrameLanes, AndSoDoesTheAvx2Form) {
  if (!cpuHasAvx2()) GTEST_SKIP() << "this CPU has no AVX2";
  expectScalarFrames(true, false, true);
  expectScalarFrames(true, false, false);
}

TEST(FrameLanes, AndSoDoesTheAvx512Form) {
  if (!cpuHasAvx512f()) GTEST_SKIP() << "this CPU has no AVX-512";
  expectScalarFrames(false, true, true);
  expectScalarFrames(false, true, false);
}

}  // namespace
}  // namespace lumina
