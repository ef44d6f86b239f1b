// A film reused tile after tile (Film::reset) must hold exactly what a new film of the
// window holds: pixels a render leaves unwritten (no hit: depth, normal, P) keep those
// values, so a stale value from the tile before would reach the image.
#include "output/film.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace lumina {
namespace {

AovSet everyPlane() {
  AovSet a;
  a.depth = a.normal = a.albedo = a.object = a.position = a.passes = a.samples = true;
  a.cryptoRanks = 2;
  return a;
}

std::vector<std::pair<const float*, size_t>> planes(const Film& f) {
  std::vector<std::pair<const float*, size_t>> out;
  f.forEachPlane([&](const float* p, size_t k) { out.emplace_back(p, k * f.window().area()); });
  return out;
}

TEST(Film, ResetGivesEveryPlaneOfTheNewWindowANewFilmsValues) {
  const AovSet aovs = everyPlane();
  Film reused(100, 80, PixelBounds{10, 42, 5, 25}, aovs);  // 32x20, larger than the next window
  reused.forEachPlane([&](float* p, size_t k) {
    for (size_t i = 0; i < k * reused.window().area(); ++i) p[i] = 7.f;  // a tile's pixels
  });
  const PixelBounds next{50, 83, 40, 57};  // 33x17: another shape, fewer pixels
  reused.reset(next);
  const Film fresh(100, 80, next, aovs);
  EXPECT_EQ(reused.window().x0, 50);
  EXPECT_EQ(reused.window().y1, 57);
  EXPECT_EQ(reused.index(50, 41), size_t(33));
  const auto a = planes(reused), b = planes(fresh);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), Film::kMaxPlanes);  // every plane there is, so kMaxPlanes is the bound
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].second, b[i].second) << "plane " << i;
    EXPECT_EQ(std::memcmp(a[i].first, b[i].first, a[i].second * sizeof(float)), 0) << "plane " << i;
  }
  // The values themselves, not only agreement: Z is the background depth, the rest zero.
  EXPECT_EQ(reused.depth.size(), next.area());
  for (float z : reused.depth) ASSERT_EQ(z, kBackgroundDepth);
  for (const Vec3f& n : reused.normal) ASSERT_TRUE(n.x == 0.f && n.y == 0.f && n.z == 0.f);
  for (float c : reused.cryptoObject) ASSERT_EQ(c, 0.f);
}

TEST(Film, PasteOfAResetFilmPutsItsPixelsInPlace) {
  const AovSet aovs = everyPlane();
  Film frame(64, 48, aovs);
  Film tile(64, 48, PixelBounds{0, 16, 0, 16}, aovs);
  tile.reset(PixelBounds{16, 32, 32, 48});
  tile.color[tile.index(20, 40)] = Color(1.f, 2.f, 3.f);
  tile.passes[4][tile.index(31, 47)] = Color(5.f);
  frame.paste(tile);
  EXPECT_EQ(frame.color[frame.index(20, 40)].y, 2.f);
  EXPECT_EQ(frame.passes[4][frame.index(31, 47)].z, 5.f);
  EXPECT_EQ(frame.color[frame.index(19, 40)].y, 0.f);
  EXPECT_EQ(frame.depth[frame.index(16, 32)], kBackgroundDepth);
}

}  // namespace
}  // namespace lumina
