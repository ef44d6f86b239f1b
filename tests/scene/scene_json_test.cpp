#include "scene/scene_json.h"

#include <gtest/gtest.h>

#include <set>

#include "support/test_scenes.h"

namespace lumina {
namespace {

const std::string kSphere = R"({"type":"sphere","center":[0,0,0],"radius":1})";

Scene parse(const std::string& text, Warnings* w = nullptr) {
  Warnings local;
  return parseSceneJson(text, test::sourcePath("tests/data/scene.json"), w ? *w : local);
}

// Expects an InputError whose message names `where` and contains `what`.
void expectError(const std::string& text, const std::string& where, const std::string& what) {
  try {
    parse(text);
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(where), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(SceneJson, EveryKeyButObjectsHasADefault) {
  const Scene s = parse(R"({"objects":[)" + kSphere + "]}");
  const Camera defaults;
  // Stored camera-relative: render space's origin is the camera, held in double.
  EXPECT_EQ(s.origin, Vec3d(defaults.position));
  EXPECT_EQ(s.camera.position, Vec3f(0.f));
  EXPECT_EQ(s.camera.lookAt, defaults.lookAt - defaults.position);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_EQ(s.camera.fovDegrees, 45.f);
  EXPECT_EQ(s.render.spp, 1);
  EXPECT_EQ(s.render.maxDepth, 5);
  EXPECT_EQ(s.render.background, Color(0.f));
  EXPECT_EQ(s.ambient, Color(0.05f));
  EXPECT_EQ(s.lights.size(), 2u);  // the key + fill rig when "lights" is absent
  ASSERT_EQ(s.spheres.size(), 1u);
  EXPECT_EQ(s.spheres[0].material, 0u);
  EXPECT_EQ(s.materials[0].name, "default");
}

TEST(SceneJson, ReadsEveryDocumentedKey) {
  const Scene s = parse(R"({
    "camera": {"position":[1,2,3], "look_at":[0,1,0], "up":[0,0,1], "fov":30, "width":64, "height":32},
    "render": {"spp":9, "max_depth":3, "background":[0.1,0.2,0.3], "tile_size":8},
    "ambient": [0.5,0.25,0.125],
    "lights": [{"type":"point", "position":[5,5,5], "color":[1,0.5,0.25], "intensity":2, "falloff":"quadratic"},
               {"type":"directional", "direction":[0,0,-2], "intensity":0.5}],
    "materials": {"m": {"ambient":[0.1,0,0], "diffuse":[0.8,0.1,0.1], "specular":[0.5,0.5,0.5],
                        "shininess":64, "reflect":0.25, "transmit":0.5, "ior":1.33}},
    "objects": [{"type":"sphere", "center":[1,2,3], "radius":0.5, "material":"m"},
                {"type":"triangle", "vertices":[[0,0,0],[1,0,0],[0,1,0]], "normals":[[0,0,1],[0,0,1],[0,0,1]]},
                {"type":"quad", "vertices":[[0,0,0],[1,0,0],[1,1,0],[0,1,0]], "material":"m"},
                {"type":"mesh", "file":"obj-edge-cases/cube.obj", "scale":2, "rotate":[0,1,0,90],
                 "translate":[10,0,0], "material":"m"}]})");
  EXPECT_EQ(s.origin, Vec3d(1, 2, 3));  // the camera, where render space starts
  EXPECT_EQ(s.camera.position, Vec3f(0.f));
  EXPECT_EQ(s.camera.up, Vec3f(0, 0, 1));
  EXPECT_EQ(s.camera.fovDegrees, 30.f);
  EXPECT_EQ(s.camera.width, 64);
  EXPECT_EQ(s.render.spp, 9);
  EXPECT_EQ(s.render.maxDepth, 3);
  EXPECT_EQ(s.render.tileSize, 8);
  EXPECT_EQ(s.render.background, Color(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(s.ambient, Color(0.5f, 0.25f, 0.125f));
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].falloff, Vec3f(0, 0, 1));
  EXPECT_EQ(s.lights[0].radiance(), Color(2, 1, 0.5f));
  EXPECT_EQ(s.lights[1].type, LightType::Directional);
  EXPECT_EQ(s.lights[1].direction, Vec3f(0, 0, -1));
  const Material& m = s.materials[1];
  EXPECT_EQ(m.name, "m");
  EXPECT_EQ(m.shininess, 64.f);
  EXPECT_EQ(m.reflect, 0.25f);
  EXPECT_EQ(m.transmit, 0.5f);
  EXPECT_EQ(m.ior, 1.33f);
  EXPECT_EQ(s.spheres[0].radius, 0.5f);
  EXPECT_EQ(s.spheres[0].material, 1u);
  ASSERT_EQ(s.meshes.size(), 3u);
  EXPECT_EQ(s.meshes[0].normals.size(), 3u);
  EXPECT_EQ(s.meshes[1].triangleCount(), 2u);
  // The cube spans [0,2]^3; scaled by 2 -> [0,4]^3; rotated 90 degrees about y, x' = z
  // and z' = -x -> x in [0,4], z in [-4,0]; translated by 10 in x.
  Bounds3f b;
  for (const Vec3f& p : s.meshes[2].positions) b.extend(Vec3f(Vec3d(p) + s.origin));
  EXPECT_NEAR(b.lo.x, 10, 1e-5);
  EXPECT_NEAR(b.hi.x, 14, 1e-5);
  EXPECT_NEAR(b.lo.z, -4, 1e-5);
  EXPECT_NEAR(b.hi.z, 0, 1e-5);
  EXPECT_EQ(s.meshes[2].material, 1u);
  EXPECT_TRUE(s.meshes[2].triangleMaterials.empty());  // "material" overrides the MTL
  EXPECT_EQ(s.spheres[0].objectId, 1u);
  EXPECT_EQ(s.meshes[2].objectId, 4u);
}

TEST(SceneJson, MeshWithoutMaterialKeepsItsMtl) {
  const Scene s = parse(R"({"objects":[{"type":"mesh","file":"obj-edge-cases/cube.obj"}]})");
  ASSERT_EQ(s.meshes.size(), 1u);
  const Mesh& mesh = s.meshes[0];
  ASSERT_EQ(mesh.triangleMaterials.size(), mesh.triangleCount());
  bool sawRed = false;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) sawRed = sawRed || s.materials[mesh.materialOf(t)].name == "red";
  EXPECT_TRUE(sawRed);
}

// Cryptomatte's object names: "name", or the documented default; an OBJ's o/g parts
// under its object's name (cube.obj's groups are "front cube", "back cube", ...).
TEST(SceneJson, ObjectsAreNamedByNameOrByDefault) {
  const Scene s = parse(R"({"objects":[
    {"type":"sphere","center":[0,0,0],"radius":1,"name":"ball"},
    {"type":"sphere","center":[3,0,0],"radius":1},
    {"type":"mesh","file":"obj-edge-cases/cube.obj","name":"box"},
    {"type":"mesh","file":"obj-edge-cases/cube.obj"}]})");
  auto nameOf = [&](uint32_t id) { return s.objectNames.at(id); };
  EXPECT_EQ(nameOf(s.spheres[0].nameId), "ball");
  EXPECT_EQ(nameOf(s.spheres[1].nameId), "sphere2");
  ASSERT_EQ(s.meshes.size(), 2u);
  std::set<std::string> box, plain;
  for (size_t t = 0; t < s.meshes[0].triangleCount(); ++t) box.insert(nameOf(s.meshes[0].nameOf(t)));
  for (size_t t = 0; t < s.meshes[1].triangleCount(); ++t) plain.insert(nameOf(s.meshes[1].nameOf(t)));
  EXPECT_TRUE(box.count("box/front cube") && box.count("box/back cube")) << *box.begin();
  EXPECT_TRUE(plain.count("cube/top cube")) << *plain.begin();  // the file's stem by default
  expectError(R"({"objects":[{"type":"sphere","name":""}]})", "/objects/0/name", "must not be empty");
}

TEST(SceneJson, UnknownKeysWarnButDoNotFail) {
  Warnings w;
  parse(R"({"objects":[)" + kSphere + R"(], "camera":{"fvo":30}})", &w);
  ASSERT_EQ(w.lines.size(), 1u);
  EXPECT_NE(w.lines[0].find("/camera"), std::string::npos);
  EXPECT_NE(w.lines[0].find("fvo"), std::string::npos);
}

TEST(SceneJson, ZeroAreaTrianglesAreSkippedAndCounted) {
  Warnings w;
  const Scene s = parse(R"({"objects":[)" + kSphere + R"(,
      {"type":"triangle","vertices":[[0,0,0],[1,1,1],[2,2,2]]},
      {"type":"triangle","vertices":[[0,0,0],[0,0,0],[1,0,0]]}]})",
                        &w);
  EXPECT_EQ(s.meshes.size(), 0u);
  EXPECT_EQ(s.stats.skippedDegenerateTriangles, 2u);
  EXPECT_FALSE(w.lines.empty());
}

TEST(SceneJson, MaxDepthBeyondTheCapIsClampedWithAWarning) {
  Warnings w;
  const Scene s = parse(R"({"render":{"max_depth":1000},"objects":[)" + kSphere + "]}", &w);
  EXPECT_EQ(s.render.maxDepth, SceneLimits::kMaxDepth);
  EXPECT_EQ(w.lines.size(), 1u);
}

TEST(SceneJson, ErrorsNameTheLineOrPathAndWhatIsWrong) {
  const std::string objs = R"("objects":[)" + kSphere + "]";
  expectError("{\n\"objects\": [\n}", "scene.json:3", "malformed JSON");
  expectError("[1,2]", "scene.json: /", "expected an object");
  expectError("{}", "scene.json: /", "missing \"objects\"");
  expectError(R"({"objects":[]})", "/objects", "no usable geometry");
  expectError(R"({"objects":[{"type":"cone"}]})", "/objects/0/type", "unknown object type \"cone\"");
  expectError(R"({"objects":[{"type":"sphere","radius":-1}]})", "/objects/0/radius", "radius must be positive");
  expectError(R"({"objects":[{"type":"sphere","radius":"big"}]})", "/objects/0/radius", "expected a number");
  expectError(R"({"objects":[{"type":"sphere","center":[0,0]}]})", "/objects/0/center", "array of 3 numbers");
  expectError(R"({"objects":[{"type":"sphere","material":"gold"}]})", "/objects/0/material", "\"gold\" is not defined");
  expectError(R"({"camera":{"width":0},)" + objs + "}", "/camera/width", "out of range");
  expectError(R"({"camera":{"width":30000,"height":30000},)" + objs + "}", "/camera", "too large");
  expectError(R"({"camera":{"width":64.5},)" + objs + "}", "/camera/width", "expected an integer");
  expectError(R"({"camera":{"position":[1,1,1],"look_at":[1,1,1]},)" + objs + "}", "/camera/look_at",
              "look_at equals position");
  expectError(R"({"camera":{"position":[0,0,5],"up":[0,0,-1]},)" + objs + "}", "/camera/up", "parallel");
  expectError(R"({"lights":[{"type":"spot"}],)" + objs + "}", "/lights/0/type", "unknown light type");
  expectError(R"({"lights":[{"type":"directional","direction":[0,0,0]}],)" + objs + "}", "/lights/0/direction", "zero");
  expectError(R"({"materials":{"m":{"diffuse":[-1,0,0]}},)" + objs + "}", "/materials/m/diffuse", "negative");
  expectError(R"({"materials":{"m":{"reflect":2}},)" + objs + "}", "/materials/m/reflect", "out of range");
  expectError(R"({"objects":[{"type":"mesh","file":"missing.obj"}]})", "missing.obj", "cannot open file");
  expectError(R"({"objects":[{"type":"mesh","file":"obj-edge-cases/test-nan.obj"}]})", "test-nan.obj:12",
              "not a finite number");
  expectError(R"({"objects":[{"type":"mesh","file":"obj-edge-cases/cube.obj","scale":0}]})", "/objects/0/scale",
              "zero");
  expectError(R"({"objects":[{"type":"triangle","vertices":[[0,0,0],[1,0,0]]}]})", "/objects/0/vertices",
              "array of 3 points");
}

TEST(SceneJson, NonFiniteNumbersAreRefused) {
  // JSON has no NaN or Inf literal; 1e999 overflows, which the parser reports.
  expectError(R"({"objects":[{"type":"sphere","center":[1e999,0,0]}]})", "scene.json", "number overflow");
  expectError(R"({"objects":[{"type":"sphere","center":[NaN,0,0]}]})", "scene.json:1", "malformed JSON");
}

TEST(SceneJson, MissingFileAndFolderAreClearErrors) {
  Warnings w;
  EXPECT_THROW(loadSceneJson(test::sourcePath("tests/data/nope.json"), w), InputError);
  try {
    loadSceneJson(test::sourcePath("tests/data"), w);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos);
  }
}

TEST(SceneJson, InstancesPlaceOnePrototypeManyTimes) {
  const Scene s = parse(R"({"objects":[{"type":"instances","file":"obj-edge-cases/cube.obj",
      "transforms":[{"translate":[10,0,0]},{"scale":2,"rotate":[0,1,0,90]}],
      "grid":{"count":[2,3,1],"spacing":[5,5,5]}}]})");
  EXPECT_TRUE(s.meshes.empty());
  ASSERT_EQ(s.prototypes.size(), 1u);
  EXPECT_EQ(s.instances.size(), 2u + 6u);
  EXPECT_EQ(s.triangleCount(), 12u);           // stored once
  EXPECT_EQ(s.instancedTriangleCount(), 96u);  // placed eight times
  // The prototype is stored less its anchor, the file's first vertex (0, 2, 2), and
  // each transform ends in render space: the file's origin lands where it says.
  const Vec3d fileOrigin(0, -2, -2);
  EXPECT_EQ(s.instances[0].toWorld.point(fileOrigin) + s.origin, Vec3d(10, 0, 0));
  EXPECT_EQ(s.instances[7].toWorld.point(fileOrigin) + s.origin, Vec3d(5, 10, 0));  // grid (1, 2, 0)
  expectError(R"({"objects":[{"type":"instances","file":"obj-edge-cases/cube.obj"}]})", "/objects/0",
              "needs \"transforms\" or \"grid\"");
}

}  // namespace
}  // namespace lumina
