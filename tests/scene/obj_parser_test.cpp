// Lumina's parallel OBJ parser against tinyobjloader on every OBJ in the repository:
// the same triangles (corner positions and normals, in order), the same materials, and
// the same errors (message and line).
#include "scene/obj_parser.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/obj_tinyobj.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

std::vector<std::string> repositoryObjs() {
  std::vector<std::string> files;
  for (const char* dir : {"scenes", "tests/data"})
    for (const auto& e : std::filesystem::recursive_directory_iterator(test::sourcePath(dir)))
      if (e.path().extension() == ".obj") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

// The o/g name a triangle belongs to ("" before any).
std::string partName(const ObjData& d, size_t t) {
  if (d.mesh.triangleNames.empty() || d.mesh.triangleNames.at(t) == UINT32_MAX) return "";
  return d.partNames.at(d.mesh.triangleNames.at(t));
}

void expectSameMesh(const ObjData& a, const ObjData& b) {
  ASSERT_EQ(a.mesh.triangleCount(), b.mesh.triangleCount());
  ASSERT_EQ(a.mesh.normals.empty(), b.mesh.normals.empty());
  ASSERT_EQ(a.mesh.uvs.empty(), b.mesh.uvs.empty());
  ASSERT_EQ(a.mesh.triangleMaterials.size(), b.mesh.triangleMaterials.size());
  for (size_t t = 0; t < a.mesh.triangleCount(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t ia = a.mesh.indices[3 * t + k], ib = b.mesh.indices[3 * t + k];
      ASSERT_EQ(a.mesh.positions[ia], b.mesh.positions[ib]) << "triangle " << t;
      if (!a.mesh.normals.empty()) {
        ASSERT_EQ(a.mesh.normals[ia], b.mesh.normals[ib]) << "triangle " << t;
      }
      if (!a.mesh.uvs.empty()) {
        ASSERT_EQ(a.mesh.uvs[ia].u, b.mesh.uvs[ib].u) << "triangle " << t;
        ASSERT_EQ(a.mesh.uvs[ia].v, b.mesh.uvs[ib].v) << "triangle " << t;
      }
    }
    if (!a.mesh.triangleMaterials.empty()) {
      ASSERT_EQ(a.mesh.triangleMaterials[t], b.mesh.triangleMaterials[t]);
    }
    ASSERT_EQ(partName(a, t), partName(b, t)) << "triangle " << t;
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t m = 0; m < a.materials.size(); ++m) {
    EXPECT_EQ(a.materials[m].name, b.materials[m].name);
    EXPECT_EQ(a.materials[m].diffuse, b.materials[m].diffuse);
    EXPECT_EQ(a.materials[m].reflect, b.materials[m].reflect);
    EXPECT_EQ(a.materials[m].transmit, b.materials[m].transmit);
  }
}

TEST(ObjParser, MatchesTinyobjloaderOnEveryObjInTheRepository) {
  size_t loaded = 0, refused = 0;
  for (const std::string& file : repositoryObjs()) {
    SCOPED_TRACE(file);
    Warnings wa, wb;
    std::string errA, errB;
    ObjData a, b;
    try {
      a = parseObjTinyobj(file, wa);
    } catch (const InputError& e) {
      errA = e.what();
    }
    // Tiny chunks, so that every file is split across many and the joins are exercised.
    ObjParserOptions tiny;
    tiny.chunkBytes = 97;
    try {
      b = parseObjParallel(file, wb, tiny);
    } catch (const InputError& e) {
      errB = e.what();
    }
    if (!errA.empty() || !errB.empty()) {
      // The same file and line; the wording of messages from tinyobjloader may differ.
      EXPECT_FALSE(errA.empty()) << "only the fast parser refused: " << errB;
      EXPECT_FALSE(errB.empty()) << "only tinyobjloader refused: " << errA;
      EXPECT_EQ(errA.substr(0, errA.find(": ")), errB.substr(0, errB.find(": ")));
      ++refused;
      continue;
    }
    expectSameMesh(a, b);
    ++loaded;
  }
  EXPECT_GE(loaded, 10u);
  EXPECT_GE(refused, 3u);
}

// o and g name the parts that follow them (Cryptomatte's object names), whole lines with
// their spaces; both parsers agree, across chunk joins.
TEST(ObjParser, PartNamesFollowOAndGLines) {
  const std::string path = (std::filesystem::temp_directory_path() / "lumina-parts.obj").string();
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                         "f 1 2 3\n"
                         "o Body Part\nf 2 4 3\nf 1 2 4\n"
                         "g wheel\nf 1 3 4\n"
                         "o Body Part\nf 1 4 2\n";
  Warnings w;
  ObjParserOptions tiny;
  tiny.chunkBytes = 16;
  const ObjData fast = parseObjParallel(path, w, tiny), reference = parseObjTinyobj(path, w);
  std::filesystem::remove(path);
  for (const ObjData* d : {&fast, &reference}) {
    ASSERT_EQ(d->mesh.triangleCount(), 5u);
    const std::string expected[5] = {"", "Body Part", "Body Part", "wheel", "Body Part"};
    for (size_t t = 0; t < 5; ++t) EXPECT_EQ(partName(*d, t), expected[t]) << t;
    EXPECT_EQ(d->partNames.size(), 2u);  // each name once
  }
}

TEST(ObjParser, ChunkSizeDoesNotChangeTheResult) {
  const std::string file = test::sourcePath("scenes/models/bunny.obj");
  Warnings w;
  ObjParserOptions big, small;
  small.chunkBytes = 4096;
  const ObjData a = parseObjParallel(file, w, big), b = parseObjParallel(file, w, small);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.positions.size(), b.mesh.positions.size());
  EXPECT_EQ(a.mesh.triangleCount(), 69451u);
}

TEST(ObjParser, NegativeIndicesReachAcrossChunks) {
  const std::string path = (std::filesystem::temp_directory_path() / "lumina-relative.obj").string();
  {
    std::ofstream out(path);
    for (int i = 0; i < 50; ++i) out << "v " << i << " 0 0\nv " << i << " 1 0\nv " << i << " 0 1\nf -3 -2 -1\n";
  }
  Warnings w;
  ObjParserOptions tiny;
  tiny.chunkBytes = 13;
  const ObjData fast = parseObjParallel(path, w, tiny), ref = parseObjTinyobj(path, w);
  expectSameMesh(fast, ref);
  EXPECT_EQ(fast.mesh.triangleCount(), 50u);
  std::filesystem::remove(path);
}

// Normals and texture coordinates named relative to the face, each in a chunk of its own
// line: "-1" from a chunk that holds no normal yet reaches back into the one before.
TEST(ObjParser, RelativeNormalAndUvIndicesReachAcrossChunks) {
  const std::string path = (std::filesystem::temp_directory_path() / "lumina-relative-vn.obj").string();
  {
    std::ofstream out(path);
    for (int i = 0; i < 20; ++i)
      out << "v " << i << " 0 0\nv " << i << " 1 0\nv " << i << " 0 1\nvt 0." << i << " 0.5\nvn 0 0." << i
          << " 1\nf -3/-1/-1 -2/-1/-1 -1/-1/-1\n";
  }
  Warnings w;
  ObjParserOptions tiny;
  tiny.chunkBytes = 13;
  const ObjData fast = parseObjParallel(path, w, tiny), ref = parseObjTinyobj(path, w);
  expectSameMesh(fast, ref);
  ASSERT_EQ(fast.mesh.triangleCount(), 20u);
  ASSERT_FALSE(fast.mesh.normals.empty());
  EXPECT_EQ(fast.mesh.normals[fast.mesh.indices[3 * 7]], Vec3f(0, 0.7f, 1));
  EXPECT_EQ(fast.mesh.uvs[fast.mesh.indices[3 * 7]].u, 0.7f);
  std::filesystem::remove(path);
}

// Both parsers end in one core (obj_builder.h): a normal index out of range is refused at
// its line by both, even in a file where other corners name no normal (and the mesh would
// be shaded flat).
TEST(ObjParser, BothParsersRefuseAnOutOfRangeIndexAtItsLine) {
  const std::string path = (std::filesystem::temp_directory_path() / "lumina-mixed-vn.obj").string();
  {
    std::ofstream out(path);
    out << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1 2 3\n# a comment\nf 1//1 2//1 3//2\n";
  }
  for (int parser = 0; parser < 2; ++parser) {
    Warnings w;
    try {
      parser ? parseObjTinyobj(path, w) : parseObjParallel(path, w);
      ADD_FAILURE() << "parser " << parser << " accepted normal 2 of 1";
    } catch (const InputError& e) {
      EXPECT_NE(
          std::string(e.what()).find("lumina-mixed-vn.obj:7: face refers to normal out of range (file has 1 normals)"),
          std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lumina
