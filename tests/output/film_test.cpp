// A film reused tile after tile (Film::reset) must hold exactly what a new film of the
// window holds: pixels a render leaves unwritten (no hit: depth, normal, P) keep those
// values, so a stale value from the tile before would reach the image.
#include "output/film.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// Each plane's data and floats per pixel, in forEachPlane's order.
std::vector<std::pair<const float*, size_t>> planes(const Film& f) {
  std::vector<std::pair<const float*, size_t>> out;
  f.forEachPlane([&](const float* p, size_t k) { out.emplace_back(p, k); });
  return out;
}

// Every plane of `a` holds the bits of `b`'s, over the same window.
void expectSamePlanes(const Film& a, const Film& b) {
  const auto pa = planes(a), pb = planes(b);
  ASSERT_EQ(pa.size(), pb.size());
  ASSERT_EQ(a.window().area(), b.window().area());
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].second, pb[i].second) << "plane " << i;
    EXPECT_EQ(std::memcmp(pa[i].first, pb[i].first, pa[i].second * a.window().area() * sizeof(float)), 0)
        << "plane " << i;
  }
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
  ASSERT_EQ(planes(reused).size(), Film::kMaxPlanes);  // every plane there is, so kMaxPlanes is the bound
  expectSamePlanes(reused, fresh);
  // The values themselves, not only agreement: Z is the background depth, the rest zero.
  EXPECT_EQ(reused.depth.size(), next.area());
  for (float z : reused.depth) ASSERT_EQ(z, kBackgroundDepth);
  for (const Vec3f& n : reused.normal) ASSERT_TRUE(n.x == 0.f && n.y == 0.f && n.z == 0.f);
  for (float c : reused.cryptoObject) ASSERT_EQ(c, 0.f);
}

TEST(Film, ResetToALargerWindowAlsoGivesANewFilmsValues) {
  const AovSet aovs = everyPlane();
  Film reused(100, 80, PixelBounds{0, 4, 0, 4}, aovs);  // an edge tile first: 16 pixels
  reused.forEachPlane([&](float* p, size_t k) { std::fill_n(p, k * reused.window().area(), 7.f); });
  const PixelBounds next{32, 64, 32, 64};
  reused.reset(next);
  const Film fresh(100, 80, next, aovs);
  expectSamePlanes(reused, fresh);
}

// Every plane of a reset tile film, each float distinct, lands in its place in the frame's
// film, and nothing outside the tile changes.
TEST(Film, PasteOfAResetFilmPutsEveryPlaneInPlace) {
  const AovSet aovs = everyPlane();
  Film frame(64, 48, aovs);
  const Film untouched(64, 48, aovs);
  Film tile(64, 48, PixelBounds{0, 16, 0, 16}, aovs);
  const PixelBounds at{16, 35, 30, 48};  // 19x18, not where the tile film started
  tile.reset(at);
  size_t plane = 0;
  tile.forEachPlane([&](float* p, size_t k) {
    for (size_t i = 0; i < k * at.area(); ++i) p[i] = float(1000 * (plane + 1) + i);
    ++plane;
  });
  frame.paste(tile);
  const auto framePlanes = planes(frame), oldPlanes = planes(untouched);
  ASSERT_EQ(framePlanes.size(), Film::kMaxPlanes);
  for (size_t q = 0; q < framePlanes.size(); ++q) {
    const auto [p, k] = framePlanes[q];
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x)
        for (size_t c = 0; c < k; ++c) {
          const float got = p[frame.index(x, y) * k + c];
          const bool inside = x >= at.x0 && x < at.x1 && y >= at.y0 && y < at.y1;
          const float want =
              inside ? float(1000 * (q + 1) + tile.index(x, y) * k + c) : oldPlanes[q].first[frame.index(x, y) * k + c];
          ASSERT_EQ(got, want) << "plane " << q << " pixel " << x << "," << y;
        }
  }
}

// paste writes the frame's lines with 16-byte streaming stores between unaligned ends:
// windows starting at every column modulo 4 and of every width up to 9 (head only, tail
// only, both, neither, a line shorter than one store) must land exactly, plane by plane.
TEST(Film, PasteAtEveryAlignmentPutsEachFloatInPlace) {
  const AovSet aovs = everyPlane();
  for (int x0 = 0; x0 < 5; ++x0)
    for (int width = 1; width <= 9; ++width) {
      Film frame(23, 7, aovs);
      const PixelBounds at{x0, x0 + width, 2, 5};
      Film tile(23, 7, at, aovs);
      size_t plane = 0;
      tile.forEachPlane([&](float* p, size_t k) {
        for (size_t i = 0; i < k * at.area(); ++i) p[i] = float(100000 * (plane + 1) + i + 1);
        ++plane;
      });
      frame.paste(tile);
      const Film fresh(23, 7, aovs);
      const auto got = planes(frame), old = planes(fresh);
      for (size_t q = 0; q < got.size(); ++q) {
        const auto [p, k] = got[q];
        for (int y = 0; y < 7; ++y)
          for (int x = 0; x < 23; ++x)
            for (size_t c = 0; c < k; ++c) {
              const bool inside = x >= at.x0 && x < at.x1 && y >= at.y0 && y < at.y1;
              const float want = inside ? float(100000 * (q + 1) + tile.index(x, y) * k + c + 1)
                                        : old[q].first[frame.index(x, y) * k + c];
              ASSERT_EQ(p[frame.index(x, y) * k + c], want)
                  << "x0 " << x0 << " width " << width << " plane " << q << " pixel " << x << "," << y;
            }
      }
    }
}

}  // namespace
}  // namespace lumina
