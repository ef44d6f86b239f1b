// The hard-case suite with the bounds the project holds on every run (the same cases,
// at a third of the report's ray counts, as docs/stability.md).
#include "check/stability.h"

#include <gtest/gtest.h>

#include "support/test_scenes.h"

namespace lumina {
namespace {

const std::vector<StabilityCase>& suite() {
  static const std::vector<StabilityCase> cases = [] {
    StabilityOptions o;
    o.modelsDir = test::sourcePath("scenes/models");
    o.effort = 0.3;
    return runStabilitySuite(o);
  }();
  return cases;
}

using I = StabilityIntersector;
using P = StabilityProbe;

// Calls fn on every row of probe `probe` and returns how many there were, so that each
// test can also say how many rows it held its bound on (a test that matches no row fails).
template <class Fn>
size_t forRows(StabilityProbe probe, Fn&& fn) {
  size_t n = 0;
  for (const StabilityCase& c : suite())
    for (const StabilityRow& r : c.rows) {
      if (r.probe != probe) continue;
      SCOPED_TRACE(r.caseName + " / " + intersectorName(r.intersector));
      ++n;
      fn(r);
    }
  return n;
}

// The four intersectors, each once per row group.
constexpr size_t kIntersectors = 4;

TEST(Stability, EveryCaseRanOnAllFourIntersectors) {
  size_t watertight = 0;
  for (const StabilityCase& c : suite()) watertight += c.kind == StabilityCaseKind::Watertight;
  EXPECT_EQ(watertight, 5u);  // icosphere, cube and the three real meshes in scenes/models
  for (I name : {I::ReferenceFloat, I::Reference, I::Embree, I::EmbreeRobust}) {
    size_t rows = 0;
    for (const StabilityCase& c : suite())
      for (const StabilityRow& r : c.rows) rows += r.intersector == name;
    EXPECT_GT(rows, 20u) << intersectorName(name);
  }
}

TEST(Stability, NoNanOrInfAnywhere) {
  size_t rows = 0;
  for (const StabilityCase& c : suite())
    for (const StabilityRow& r : c.rows) {
      SCOPED_TRACE(r.caseName);
      EXPECT_EQ(r.nanHits, 0u);
      ++rows;
    }
  EXPECT_GT(rows, 100u);
}

TEST(Stability, LuminasDefaultModeNeverLeaksThroughSharedEdges) {
  // Lumina renders with Embree's robust mode: on the icosphere, the cube and the three
  // real meshes, not one ray aimed at a shared edge or vertex gets through.
  size_t rows = 0;
  forRows(P::Watertight, [&](const StabilityRow& r) {
    if (r.intersector != I::EmbreeRobust) return;
    ++rows;
    EXPECT_GT(r.rays, 50u);
    EXPECT_EQ(r.leaks, 0u);
  });
  EXPECT_EQ(rows, 5u);
}

TEST(Stability, TheCheckSeesTheLeaksOfTheNonWatertightModes) {
  // The same rays do leak through float Cramer and Embree's default mode: the count
  // above is zero because robust mode is watertight, not because the test cannot see.
  // The icosphere is the suite's first watertight case.
  const StabilityCase& icosphere = suite().front();
  ASSERT_EQ(icosphere.kind, StabilityCaseKind::Watertight);
  size_t leaks = 0, rows = 0;
  for (const StabilityRow& r : icosphere.rows)
    if (r.intersector == I::Embree || r.intersector == I::ReferenceFloat) {
      leaks += r.leaks;
      ++rows;
    }
  EXPECT_EQ(rows, 2u);
  EXPECT_GT(leaks, 10u);
}

TEST(Stability, NoSelfIntersectionAtAnyScale) {
  const size_t rows = forRows(P::Acne, [&](const StabilityRow& r) {
    EXPECT_GT(r.rays, 1000u);
    EXPECT_EQ(r.acne, 0u);
  });
  EXPECT_EQ(rows, 12u * kIntersectors);  // 6 placements, raw and camera-relative
}

TEST(Stability, CameraRelativeImagesMatchTheUntransformedOne) {
  // Scaled copies differ only by float rounding (over 100 dB); moved copies are exactly
  // the same scene in camera-relative space, so their images are identical.
  size_t rows = 0, moved = 0;
  forRows(P::Image, [&](const StabilityRow& r) {
    if (r.placement != StabilityPlacement::CameraRelative) return;
    ++rows;
    EXPECT_GE(r.psnr, 100.0);
    if (r.offset > 0) {
      ++moved;
      EXPECT_GE(r.psnr, 200.0);
    }
  });
  EXPECT_EQ(rows, 6u * kIntersectors);
  EXPECT_EQ(moved, 3u * kIntersectors);
}

// Offsets float cannot hold (123456.789, 4e6 + 0.1), read from JSON: the loader subtracts
// the camera in double, so every intersector renders them as the original to within
// 40 dB (the bound; read in float first, a 1e5 move gave 36.8 dB).
TEST(Stability, InexactFarOffsetsLoadedFromJsonRenderLikeTheOriginal) {
  size_t rows = 0, lost = 0;
  forRows(P::Image, [&](const StabilityRow& r) {
    if (r.placement == StabilityPlacement::FloatFirst) {
      // The comparison rows. At 4e6 float's spacing is 0.25 and the scene is lost; at
      // 123456.789 the spacing (1/128) divides the scene's 1/16 grid, so this scene
      // happens to survive (a scene off the grid would not, as the showcase did not).
      if (r.offset > 1e6) {
        ++lost;
        EXPECT_LT(r.psnr, 40.0);
      }
      return;
    }
    if (r.placement != StabilityPlacement::LoadedFromJson) return;
    ++rows;
    EXPECT_GE(r.psnr, 40.0);
    EXPECT_EQ(r.nanHits, 0u);
  });
  EXPECT_EQ(rows, 2u * kIntersectors);  // two offsets, four intersectors (Embree robust and not, both references)
  EXPECT_EQ(lost, kIntersectors);
}

TEST(Stability, DegenerateTrianglesAreNeverHitAndSliversAlwaysAre) {
  EXPECT_EQ(forRows(P::ZeroArea, [](const StabilityRow& r) { EXPECT_EQ(r.hits, 0u); }), kIntersectors);
  size_t slivers = 0;
  forRows(P::Slivers, [&](const StabilityRow& r) {
    if (r.intersector == I::ReferenceFloat) return;
    ++slivers;
    EXPECT_EQ(r.leaks, 0u);
    EXPECT_LT(r.distanceRel.p999, 1e-5);
  });
  EXPECT_EQ(slivers, kIntersectors - 1);
}

TEST(Stability, RaysStartingInsideASphereFindItsFarSide) {
  const size_t rows = forRows(P::InsideSphere, [](const StabilityRow& r) {
    EXPECT_EQ(r.leaks, 0u);
    // float Cramer's sphere is float; the others solve in double (a few ulps of float t).
    EXPECT_LT(r.distanceRel.p999, r.intersector == I::ReferenceFloat ? 1e-4 : 1e-6);
  });
  EXPECT_EQ(rows, kIntersectors);
}

TEST(Stability, CriticalAngleSplitsCleanlyIntoTransmittedAndReflected) {
  const size_t rows = forRows(P::CriticalAngle, [](const StabilityRow& r) {
    EXPECT_EQ(r.rays, 1001u);
    EXPECT_GT(r.hits, 400u);  // about half the angles are below critical
    EXPECT_LT(r.hits, 600u);
  });
  EXPECT_EQ(rows, 1u);
}

TEST(Stability, EmbreeAgainstTheDoubleReferenceHasNoUnexplainedDisagreement) {
  size_t checked = 0;
  for (const StabilityCase& c : suite()) {
    if (!c.hasCrossCheck) continue;
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.crossCheck.unexplained(), 0u);
    if (c.kind == StabilityCaseKind::Watertight || c.kind == StabilityCaseKind::Grazing) continue;
    ++checked;
    // Rays aimed exactly at edges have no single right primitive, and grazing rays no
    // accurate float distance (its error grows as 1/sin of the angle); everywhere else:
    EXPECT_GE(c.crossCheck.primAgreement(), 0.9999);
    EXPECT_LT(c.crossCheck.distanceRel.p999, 1e-5);
  }
  EXPECT_EQ(checked, 2u);  // degenerate and refraction
}

}  // namespace
}  // namespace lumina
