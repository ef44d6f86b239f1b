// --sandbox: a scene may read only files in its own folder, however the names are spelt.
#include "scene/sandbox.h"

#include <gtest/gtest.h>

#include <fstream>

#include "scene/load_scene.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

class Sandbox : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(dir / "scene" / "models");
    fs::create_directories(dir / "scene-evil");
    write("outside.obj", kTriangle);
    write("scene-evil/x.obj", kTriangle);
    write("scene/models/ok.obj", std::string("mtllib ok.mtl\n") + kTriangle);
    write("scene/models/ok.mtl", "newmtl m\nKd 1 0 0\n");
    write("outside.mtl", "newmtl m\nKd 1 0 0\n");
    fs::create_symlink(dir / "outside.obj", dir / "scene" / "link.obj");
  }
  // A scene in dir/scene naming `file` as a mesh.
  std::string sceneNaming(const std::string& file) {
    return write("scene/s.json", R"({"objects":[{"type":"mesh","file":")" + file + R"("}]})");
  }
  // The error loading `scene` gives, or "" if it loads.
  std::string loadError(const std::string& scene, bool sandbox, LoadOptions::ObjParser parser) {
    LoadOptions o;
    o.sandbox = sandbox;
    o.objParser = parser;
    Warnings w;
    try {
      loadScene(scene, w, o);
      return "";
    } catch (const InputError& e) {
      return e.what();
    }
  }
};

TEST_F(Sandbox, NamesLeavingTheSceneFolderAreRefused) {
  const std::string outside = (dir / "outside.obj").string();
  for (const auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    for (const std::string& name : {std::string("../outside.obj"), outside, std::string("link.obj"),
                                    std::string("models/../../outside.obj"), std::string("../scene-evil/x.obj")}) {
      const std::string s = sceneNaming(name);
      EXPECT_EQ(loadError(s, false, parser), "") << name << " must load without --sandbox";
      const std::string err = loadError(s, true, parser);
      EXPECT_NE(err.find("/objects/0/file"), std::string::npos) << name << ": " << err;
      EXPECT_NE(err.find("--sandbox"), std::string::npos) << name << ": " << err;
    }
  }
}

TEST_F(Sandbox, NamesInsideTheFolderStillLoad) {
  for (const auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    EXPECT_EQ(loadError(sceneNaming("models/ok.obj"), true, parser), "");
    EXPECT_EQ(loadError(sceneNaming("./models/../models/ok.obj"), true, parser), "");
  }
}

TEST_F(Sandbox, AnMtllibLeavingTheFolderIsRefusedInBothParsers) {
  write("scene/models/evil.obj", std::string("# materials from elsewhere\nmtllib ../../outside.mtl\n") + kTriangle);
  for (const auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    const std::string s = sceneNaming("models/evil.obj");
    EXPECT_EQ(loadError(s, false, parser), "");
    const std::string err = loadError(s, true, parser);
    EXPECT_NE(err.find("evil.obj"), std::string::npos) << err;
    EXPECT_NE(err.find("mtllib"), std::string::npos) << err;
    // A bare OBJ is its own sandbox root.
    EXPECT_NE(loadError(file("scene/models/evil.obj"), true, parser).find("--sandbox"), std::string::npos);
  }
}

TEST_F(Sandbox, ViolationsAreJudgedComponentByComponent) {
  const fs::path root = sandboxRootFor(file("scene/s.json"));
  EXPECT_EQ(sandboxViolation("models/ok.obj", root, root), "");
  EXPECT_NE(sandboxViolation("../scene-evil/x.obj", root, root), "");  // shares the prefix "scene"
  EXPECT_NE(sandboxViolation("/etc/passwd", root, root), "");
  EXPECT_EQ(sandboxViolation("/etc/passwd", root, fs::path()), "");  // no sandbox
}

TEST_F(Sandbox, FormatDirectivesInNamesAreJustText) {
  // Names reach error messages; they must never be used as a format string.
  const std::string s = sceneNaming("%s%n%x%n.obj");
  const std::string err = loadError(s, false, LoadOptions::ObjParser::Fast);
  EXPECT_NE(err.find("%s%n%x%n.obj"), std::string::npos) << err;
}

}  // namespace
}  // namespace lumina
