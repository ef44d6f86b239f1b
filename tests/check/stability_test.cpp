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

bool startsWith(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

template <class Fn>
void forRows(Fn&& fn) {
  for (const StabilityCase& c : suite())
    for (const StabilityRow& r : c.rows) {
      SCOPED_TRACE(r.caseName + " / " + r.intersector);
      fn(r);
    }
}

TEST(Stability, EveryCaseRanOnAllFourIntersectors) {
  size_t watertight = 0;
  for (const StabilityCase& c : suite()) watertight += startsWith(c.name, "watertight");
  EXPECT_EQ(watertight, 5u);  // icosphere, cube and the three real meshes in scenes/models
  for (const char* name : {"reference-float", "reference", "embree", "embree-robust"}) {
    size_t rows = 0;
    forRows([&](const StabilityRow& r) { rows += r.intersector == name; });
    EXPECT_GT(rows, 20u) << name;
  }
}

TEST(Stability, NoNanOrInfAnywhere) {
  forRows([](const StabilityRow& r) { EXPECT_EQ(r.nanHits, 0u); });
}

TEST(Stability, LuminasDefaultModeNeverLeaksThroughSharedEdges) {
  // Lumina renders with Embree's robust mode: on the icosphere, the cube and the three
  // real meshes, not one ray aimed at a shared edge or vertex gets through.
  forRows([](const StabilityRow& r) {
    if (r.intersector != "embree-robust" || !startsWith(r.caseName, "watertight")) return;
    EXPECT_GT(r.rays, 50u);
    EXPECT_EQ(r.leaks, 0u);
  });
}

TEST(Stability, TheCheckSeesTheLeaksOfTheNonWatertightModes) {
  // The same rays do leak through float Cramer and Embree's default mode: the count
  // above is zero because robust mode is watertight, not because the test cannot see.
  size_t leaks = 0;
  forRows([&](const StabilityRow& r) {
    if (startsWith(r.caseName, "watertight: icosphere") && (r.intersector == "embree" || r.intersector == "reference-float"))
      leaks += r.leaks;
  });
  EXPECT_GT(leaks, 10u);
}

TEST(Stability, NoSelfIntersectionAtAnyScale) {
  size_t rows = 0;
  forRows([&](const StabilityRow& r) {
    if (!startsWith(r.caseName, "acne:")) return;
    ++rows;
    EXPECT_GT(r.rays, 1000u);
    EXPECT_EQ(r.acne, 0u);
  });
  EXPECT_EQ(rows, 12u * 4u);
}

TEST(Stability, CameraRelativeImagesMatchTheUntransformedOne) {
  // Scaled copies differ only by float rounding (over 100 dB); moved copies are exactly
  // the same scene in camera-relative space, so their images are identical.
  forRows([](const StabilityRow& r) {
    if (!startsWith(r.caseName, "image:") || r.caseName.find("camera-relative") == std::string::npos) return;
    EXPECT_GE(r.psnr, 100.0);
    if (r.caseName.find("moved") != std::string::npos) {
      EXPECT_GE(r.psnr, 200.0);
    }
  });
}

// Offsets float cannot hold (123456.789, 4e6 + 0.1), read from JSON: the loader subtracts
// the camera in double, so every intersector renders them as the original to within
// 40 dB (the bound; read in float first, a 1e5 move gave 36.8 dB).
TEST(Stability, InexactFarOffsetsLoadedFromJsonRenderLikeTheOriginal) {
  size_t rows = 0;
  forRows([&](const StabilityRow& r) {
    if (!startsWith(r.caseName, "image:") || r.caseName.find("loaded from JSON") == std::string::npos) return;
    if (r.caseName.find("read in float first") != std::string::npos) {
      // The comparison rows. At 4e6 float's spacing is 0.25 and the scene is lost; at
      // 123456.789 the spacing (1/128) divides the scene's 1/16 grid, so this scene
      // happens to survive (a scene off the grid would not, as the showcase did not).
      if (r.caseName.find("4e6") != std::string::npos) {
        EXPECT_LT(r.psnr, 40.0) << r.intersector;
      }
      return;
    }
    ++rows;
    EXPECT_GE(r.psnr, 40.0) << r.caseName << " " << r.intersector;
    EXPECT_EQ(r.nanHits, 0u);
  });
  EXPECT_EQ(rows, 2u * 4u);  // two offsets, four intersectors (Embree robust and not, both references)
}

TEST(Stability, DegenerateTrianglesAreNeverHitAndSliversAlwaysAre) {
  forRows([](const StabilityRow& r) {
    if (r.caseName == "degenerate: zero-area") {
      EXPECT_EQ(r.hits, 0u);
    }
    if (startsWith(r.caseName, "degenerate: slivers") && r.intersector != "reference-float") {
      EXPECT_EQ(r.leaks, 0u);
      EXPECT_LT(r.distanceRel.p999, 1e-5);
    }
  });
}

TEST(Stability, RaysStartingInsideASphereFindItsFarSide) {
  forRows([](const StabilityRow& r) {
    if (r.caseName != "refraction: rays starting inside a sphere") return;
    EXPECT_EQ(r.leaks, 0u);
    // float Cramer's sphere is float; the others solve in double (a few ulps of float t).
    EXPECT_LT(r.distanceRel.p999, r.intersector == "reference-float" ? 1e-4 : 1e-6);
  });
}

TEST(Stability, CriticalAngleSplitsCleanlyIntoTransmittedAndReflected) {
  forRows([](const StabilityRow& r) {
    if (r.caseName != "refraction: critical angle") return;
    EXPECT_EQ(r.rays, 1001u);
    EXPECT_GT(r.hits, 400u);  // about half the angles are below critical
    EXPECT_LT(r.hits, 600u);
  });
}

TEST(Stability, EmbreeAgainstTheDoubleReferenceHasNoUnexplainedDisagreement) {
  for (const StabilityCase& c : suite()) {
    if (!c.hasCrossCheck) continue;
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.crossCheck.unexplained(), 0u);
    if (startsWith(c.name, "watertight") || c.name == "grazing") continue;
    // Rays aimed exactly at edges have no single right primitive, and grazing rays no
    // accurate float distance (its error grows as 1/sin of the angle); everywhere else:
    EXPECT_GE(c.crossCheck.primAgreement(), 0.9999);
    EXPECT_LT(c.crossCheck.distanceRel.p999, 1e-5);
  }
}

}  // namespace
}  // namespace lumina
