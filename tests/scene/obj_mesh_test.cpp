#include "scene/obj_mesh.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "scene/load_scene.h"
#include "scene/obj_tinyobj.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

std::string data(const std::string& f) {
  return test::sourcePath("tests/data/" + f);
}

TEST(ObjMesh, LoadsNormalsAndSplitsVerticesWithDifferentNormals) {
  Warnings w;
  const ObjData d = parseObjTinyobj(data("obj/smooth_quad.obj"), w);
  EXPECT_EQ(d.mesh.triangleCount(), 3u);  // a quad fanned into 2, plus 1
  // 4 (v, vn) pairs for the quad and 3 more for the second normal: vertices 1, 3, 4.
  EXPECT_EQ(d.mesh.positions.size(), 7u);
  ASSERT_EQ(d.mesh.normals.size(), d.mesh.positions.size());
  EXPECT_EQ(d.mesh.normals[0], Vec3f(0, 0, 1));
  EXPECT_EQ(d.mesh.normals[4], Vec3f(0, 0.6f, 0.8f));
  EXPECT_TRUE(w.lines.empty());
}

TEST(ObjMesh, MapsMtlOntoTheMaterialModel) {
  Warnings w;
  const ObjData d = parseObjTinyobj(data("obj/smooth_quad.obj"), w);
  ASSERT_EQ(d.materials.size(), 1u);
  const Material& m = d.materials[0];
  EXPECT_EQ(m.name, "shiny");
  EXPECT_EQ(m.ambient, Color(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(m.diffuse, Color(0.4f, 0.5f, 0.6f));
  EXPECT_EQ(m.specular, Color(0.7f, 0.8f, 0.9f));
  EXPECT_EQ(m.shininess, 77.f);
  EXPECT_EQ(m.ior, 1.45f);
  EXPECT_EQ(m.transmit, 0.75f);  // glass (illum 7) that is not wholly opaque: 1 - d
  // illum 7: reflection and refraction weighted by Schlick's Fresnel, F0 from Ni.
  EXPECT_EQ(m.reflect, 1.f);
  EXPECT_FLOAT_EQ(m.fresnelF0, (0.45f / 2.45f) * (0.45f / 2.45f));
  EXPECT_EQ(m.filter, Color(1.f));  // no Tf: nothing filtered
  ASSERT_EQ(d.mesh.triangleMaterials.size(), 3u);
  EXPECT_EQ(d.mesh.triangleMaterials[0], 0u);
}

TEST(ObjMesh, TriangulatesPolygonsAndResolvesNegativeIndices) {
  Warnings w;
  const ObjData d = parseObjTinyobj(data("obj/hexagon.obj"), w);
  EXPECT_EQ(d.mesh.triangleCount(), 4u + 1u);
  EXPECT_TRUE(d.mesh.normals.empty());  // no vn: geometric normals
}

void expectLoadError(const std::string& file, const std::string& where, const std::string& what) {
  Warnings w;
  try {
    Scene s = loadScene(data(file), w);
    ADD_FAILURE() << file << " loaded with " << s.triangleCount() << " triangles";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

TEST(ObjMesh, BadFilesFailWithFileLineAndReason) {
  expectLoadError("obj/out_of_range.obj", "out_of_range.obj:5", "vertex out of range");
  expectLoadError("obj/normal_out_of_range.obj", "normal_out_of_range.obj:5", "normal out of range");
  expectLoadError("obj/empty.obj", "empty.obj", "no usable geometry");
  expectLoadError("obj/binary.obj", "binary.obj", "binary");
  expectLoadError("obj/does-not-exist.obj", "does-not-exist.obj", "cannot open");
}

// Real odd and malformed files from tinyobjloader's bug reports: each loads or fails
// with one clear line; none may crash.
TEST(ObjMesh, EdgeCaseCorpus) {
  struct Case {
    const char* file;
    size_t triangles;   // expected when it loads
    const char* error;  // expected message fragment when it must fail
  };
  const Case cases[] = {
      {"cornell_box.obj", 36, nullptr},
      {"cube.obj", 12, nullptr},
      {"refl.obj", 12, nullptr},
      {"no_material.obj", 36, nullptr},
      {"missing_material_file.obj", 36, nullptr},
      {"issue-161-inconsistent-f.obj", 12, nullptr},
      {"invalid-face-definition.obj", 0, "no usable geometry"},
      {"invalid-relative-vertex-index.obj", 0, ":1: face refers to vertex out of range"},
      {"issue-140-zero-face-idx.obj", 0, ":16: face index 0 is not allowed"},
      {"test-nan.obj", 0, ":12: 'v' coordinate \"nan\" is not a finite number"},
      // The MTL texture cases: their maps are missing, so they warn and load.
      {"texture-options-issue-85.obj", 1, nullptr},
      {"texture-filename-with-whitespace.obj", 12, nullptr},
      {"tr-and-d-issue-43.obj", 400, nullptr},
      {"norm-texopt.obj", 1, nullptr},
      {"map-bump.obj", 400, nullptr},
      {"pbr-mat-ext.obj", 2, nullptr},
      {"issue-246-usemtl-whitespace.obj", 1, nullptr},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string file = "obj-edge-cases/" + std::string(c.file);
    if (c.error) {
      expectLoadError(file, c.file, c.error);
    } else {
      Warnings w;
      const Scene s = loadScene(data(file), w);
      EXPECT_EQ(s.triangleCount(), c.triangles);
    }
  }
  // Every file in the corpus is covered above.
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(data("obj-edge-cases")))
    files += e.path().extension() == ".obj";
  EXPECT_EQ(files, std::size(cases));
}

TEST(ObjMesh, MissingMaterialsWarnOncePerName) {
  Warnings w;
  loadScene(data("obj-edge-cases/missing_material_file.obj"), w);
  size_t white = 0;
  for (const std::string& l : w.lines) white += l.find("'white'") != std::string::npos;
  EXPECT_EQ(white, 1u);
}

TEST(BareObj, FramesTheModelAndLightsIt) {
  Warnings w;
  const Scene s = loadScene(data("obj-edge-cases/cube.obj"), w);
  EXPECT_TRUE(s.autoFramed);
  EXPECT_EQ(s.lights.size(), 2u);
  EXPECT_GT(s.lights[0].intensity, s.lights[1].intensity);  // key brighter than fill
  // The box centre, in world coordinates (the loader made the scene camera-relative).
  EXPECT_EQ(Vec3d(s.camera.lookAt) + s.origin, Vec3d(1, 1, 1));
  EXPECT_EQ(s.camera.position, Vec3f(0, 0, 0));
  // The camera sits outside the bounding sphere (radius sqrt3 around the centre).
  EXPECT_GT(length(s.camera.position - s.camera.lookAt), std::sqrt(3.f));
  // Every corner of the box projects inside the image.
  const Vec3f fwd = normalize(s.camera.lookAt - s.camera.position);
  const float halfV = std::tan(0.5f * s.camera.fovDegrees * float(M_PI) / 180.f);
  const Vec3f right = normalize(cross(fwd, s.camera.up)), up = cross(right, fwd);
  for (int i = 0; i < 8; ++i) {
    const Vec3f corner = Vec3f(Vec3d(float(i & 1) * 2, float((i >> 1) & 1) * 2, float((i >> 2) & 1) * 2) - s.origin);
    const Vec3f d = corner - s.camera.position;
    const float z = dot(d, fwd);
    EXPECT_LT(std::abs(dot(d, up) / z), halfV);
    EXPECT_LT(std::abs(dot(d, right) / z), halfV * 640.f / 480.f);
  }
}

}  // namespace
}  // namespace lumina
