#include "scene/scene.h"

#include <gtest/gtest.h>

#include <vector>

namespace lumina {
namespace {

// The ids a run list gives triangles [0, n), one by one.
std::vector<uint32_t> idsOf(const TriangleRuns& runs, size_t n) {
  std::vector<uint32_t> out;
  for (size_t t = 0; t < n; ++t) out.push_back(runs.at(t));
  return out;
}

TEST(TriangleRuns, GiveEachTriangleItsRunsId) {
  TriangleRuns r;
  r.append(0, 7);
  r.append(3, 7);  // the same id: extends the run
  r.append(5, 2);
  r.append(6, 9);
  r.append(6, 4);  // replaces the empty run of 9
  r.append(8, 2);
  EXPECT_EQ(r.first, (std::vector<uint32_t>{0, 5, 6, 8}));
  EXPECT_EQ(idsOf(r, 10), (std::vector<uint32_t>{7, 7, 7, 7, 7, 2, 4, 4, 2, 2}));
  r.append(10, 9);
  r.append(10, 2);  // replaces the empty run of 9, and so extends the run of 2 before it
  EXPECT_EQ(r.first, (std::vector<uint32_t>{0, 5, 6, 8}));
  r.mapIds([](uint32_t id) { return id + 100; });
  EXPECT_EQ(idsOf(r, 11), (std::vector<uint32_t>{107, 107, 107, 107, 107, 102, 104, 104, 102, 102, 102}));
}

// Triangle t of the mesh is degenerate where `flat` says so (its three corners on a line).
Mesh meshOf(const std::vector<bool>& flat) {
  Mesh m;
  for (size_t t = 0; t < flat.size(); ++t) {
    const float x = float(t);
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.push_back({x, 0.f, 0.f});
    m.positions.push_back({x + 1.f, 0.f, 0.f});
    m.positions.push_back(flat[t] ? Vec3f(x + 2.f, 0.f, 0.f) : Vec3f(x, 1.f, 0.f));
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
  }
  return m;
}

TEST(RemoveDegenerateTriangles, KeepsEachKeptTrianglesName) {
  // Parts 1 (triangles 0-2), 2 (3-5, all degenerate), 3 (6-8), 1 again (9-10), 4 (11, degenerate).
  const std::vector<bool> flat = {false, true, false, true, true, true, false, false, true, false, false, true};
  const std::vector<uint32_t> names = {1, 1, 1, 2, 2, 2, 3, 3, 3, 1, 1, 4};
  Mesh m = meshOf(flat);
  for (uint32_t start : {0u, 3u, 6u, 9u, 11u}) m.triangleNames.append(start, names[start]);
  std::vector<uint32_t> expected;
  for (size_t t = 0; t < flat.size(); ++t)
    if (!flat[t]) expected.push_back(names[t]);
  EXPECT_EQ(removeDegenerateTriangles(m), 6u);
  ASSERT_EQ(m.triangleCount(), expected.size());
  std::vector<uint32_t> got;
  for (size_t t = 0; t < m.triangleCount(); ++t) got.push_back(m.nameOf(t));
  EXPECT_EQ(got, expected);
  // Part 2 lost every triangle and part 4 too: no run is left empty, and 3's run ends at 1's.
  EXPECT_EQ(m.triangleNames.first, (std::vector<uint32_t>{0, 2, 4}));
}

TEST(RemoveDegenerateTriangles, FindsThemInEveryBlockOfALargeMesh) {
  // Blocks of 65,536 triangles are searched in parallel: zero-area ones in the second and
  // fourth block, none in the first, a name run ending between them.
  std::vector<bool> flat(200001, false);
  flat[70000] = flat[131073] = flat[200000] = true;
  Mesh m = meshOf(flat);
  m.triangleNames.append(0, 1);
  m.triangleNames.append(100000, 2);
  EXPECT_EQ(removeDegenerateTriangles(m), 3u);
  ASSERT_EQ(m.triangleCount(), 199998u);
  EXPECT_EQ(m.triangleNames.first, (std::vector<uint32_t>{0, 99999}));
  EXPECT_EQ(m.indices[3 * 70000], 3u * 70001u);  // triangle 70001 moved down one place
  EXPECT_EQ(m.indices[3 * 131072], 3u * 131074u);
}

TEST(RemoveDegenerateTriangles, OfEveryTriangleLeavesNoNames) {
  Mesh m = meshOf({true, true});
  m.triangleNames.append(0, 5);
  EXPECT_EQ(removeDegenerateTriangles(m), 2u);
  EXPECT_TRUE(m.triangleNames.empty());
  EXPECT_EQ(m.nameOf(0), m.nameId);
}

}  // namespace
}  // namespace lumina
