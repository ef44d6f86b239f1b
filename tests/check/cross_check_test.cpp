#include "check/cross_check.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "accel/embree_accel.h"
#include "accel/reference_accel.h"
#include "check/compare_rays.h"
#include "render/sampler.h"
#include "scene/load_scene.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

using namespace test;

// The bounds the issue holds on every shipped scene: Embree against the double reference.
TEST(CrossCheck, EveryShippedSceneAgreesWithinTheBounds) {
  for (const auto& e : std::filesystem::recursive_directory_iterator(sourcePath("scenes"))) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    Warnings w;
    Scene s = loadScene(e.path().string(), w);
    s.camera.width = std::min(s.camera.width, 320);
    s.camera.height = std::min(s.camera.height, 240);
    CheckOptions o;
    o.randomRays = 100000;
    const CrossCheckReport r = crossCheck(s, o);
    EXPECT_EQ(r.unexplained(), 0u) << formatReportTable(r);
    EXPECT_GE(r.hitAgreement(), 0.9999);
    if (s.instances.empty()) {
      EXPECT_GE(r.primAgreement(), 0.9999);
      EXPECT_LT(r.distanceRel.p999, 1e-5);
    } else {
      // Embree carries rays into an instance's object space in float, which puts an
      // absolute error of a few 1e-7 of the placement's magnitude on every instanced hit
      // (relative error is unbounded for the short shadow rays between close copies)
      // and moves a few more hits across edges.
      EXPECT_GE(r.primAgreement(), 0.999);
      EXPECT_LT(r.distanceAbs.p999, 1e-5 * double(length(s.bounds().diagonal())));
    }
    EXPECT_EQ(r.occlusionAgree, r.occlusionRays);
    ASSERT_TRUE(r.hasImages);
    EXPECT_GE(r.image.psnr, 50.0);
    EXPECT_FALSE(r.image.nonFinite);
  }
}

// An intersector that is wrong in a way no rounding explains: it reports t 0.1% long
// on one triangle in ten, and misses another one in ten.
class SkewedAccel {
 public:
  explicit SkewedAccel(const Scene& s) : inner_(s) {}
  bool intersect(const Ray& r, Hit& h) const {
    if (!inner_.intersect(r, h)) return false;
    if (h.primId % 10 == 3) return false;
    if (h.primId % 10 == 7) h.t *= 1.001f;
    return true;
  }
  bool occluded(const Ray& r) const { return inner_.occluded(r); }

 private:
  EmbreeAccel inner_;
};

Scene bunny() {
  Warnings w;
  return loadScene(sourcePath("scenes/models/bunny.obj"), w);
}

std::vector<Ray> raysToward(const Scene& s, size_t n) {
  std::vector<Ray> rays;
  Pcg32 rng(3, 5);
  const Bounds3f b = s.bounds();
  for (size_t i = 0; i < n; ++i) {
    Ray r;
    r.org = s.camera.position;
    const Vec3f target(b.lo.x + rng.uniform() * (b.hi.x - b.lo.x), b.lo.y + rng.uniform() * (b.hi.y - b.lo.y),
                       b.lo.z + rng.uniform() * (b.hi.z - b.lo.z));
    r.dir = normalize(target - r.org);
    rays.push_back(r);
  }
  return rays;
}

TEST(CrossCheck, AWrongIntersectorIsCaught) {
  const Scene s = bunny();
  const SkewedAccel wrong(s);
  const ReferenceAccel<double> ref(s);
  const CrossCheckReport r = compareRays(s, wrong, ref, raysToward(s, 20000), CheckTolerances{});
  EXPECT_GT(r.unexplained(), 100u);
  EXPECT_LT(r.hitAgreement(), 0.99);
  EXPECT_GT(r.distanceRel.max, 5e-4);  // the 0.1% error shows in the distance figures
}

TEST(CrossCheck, RaysThroughSharedEdgesDisagreeOnlyForExplainedReasons) {
  // Rays aimed exactly at the midpoints of the bunny's edges: float and double Cramer
  // disagree on which side some fall, and every such case must be called an edge case.
  const Scene s = bunny();
  const Mesh& m = s.meshes[0];
  std::vector<Ray> rays;
  for (size_t t = 0; t < m.triangleCount(); t += 7) {
    const Vec3f a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]];
    Ray r;
    r.org = s.camera.position;
    r.dir = normalize((a + b) * 0.5f - r.org);
    rays.push_back(r);
  }
  const ReferenceAccel<float> f(s);
  const ReferenceAccel<double> d(s);
  const CrossCheckReport r = compareRays(s, f, d, rays, CheckTolerances{});
  EXPECT_EQ(r.unexplained(), 0u) << formatReportTable(r);
  EXPECT_GT(r.causes[size_t(Cause::Edge)], 0u);  // the case really arises
}

TEST(CrossCheck, ReportJsonHasTheDocumentedKeys) {
  Scene s = emptyScene(8, 8);
  addSphere(s, {0, 0, 0}, 1.f);
  CheckOptions o;
  o.randomRays = 100;
  const std::string json = reportJson(crossCheck(s, o));
  for (const char* key : {"\"rays\"", "\"hit_agreement\"", "\"prim_agreement\"", "\"unexplained\"", "\"distance_rel\"",
                          "\"distance_abs\"", "\"normal_angle_rad\"", "\"causes\"", "\"psnr\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace lumina
