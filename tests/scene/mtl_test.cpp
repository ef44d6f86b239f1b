#include "scene/mtl.h"

#include <gtest/gtest.h>

#include <sstream>

#include "scene/obj_mesh.h"
#include "support/temp_dir.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;

MtlLibrary parse(const std::string& text, Warnings& w, const fs::path& dir = "/models") {
  std::istringstream in(text);
  MtlLibrary lib;
  parseMtl(in, "lib.mtl", dir, {}, lib, w);
  return lib;
}

const Material& only(const MtlLibrary& lib) {
  EXPECT_EQ(lib.materials.size(), 1u);
  return lib.materials.at(0);
}

TEST(Mtl, TextureOptionsMayComeBeforeOrAfterTheName) {
  Warnings w;
  const MtlLibrary lib = parse("newmtl m\n"
                               "map_Kd -s 2 3 -o 0.25 0.5 -clamp on wood.png\n"
                               "map_Ks specular.png -clamp off -imfchan r\n"
                               "map_d -imfchan m leaf.png -blendu off\n",
                               w);
  const Material& m = only(lib);
  const TextureMap& kd = m.map(MapSlot::Diffuse);
  EXPECT_EQ(kd.file, "/models/wood.png");
  EXPECT_EQ(kd.scale[0], 2.f);
  EXPECT_EQ(kd.scale[1], 3.f);
  EXPECT_EQ(kd.offset[0], 0.25f);
  EXPECT_EQ(kd.offset[1], 0.5f);
  EXPECT_TRUE(kd.clamp);
  const TextureMap& ks = m.map(MapSlot::Specular);
  EXPECT_EQ(ks.file, "/models/specular.png");  // the options after it are not part of the name
  EXPECT_FALSE(ks.clamp);
  EXPECT_EQ(ks.channel, 0);
  EXPECT_EQ(m.map(MapSlot::Opacity).channel, 3);
  EXPECT_TRUE(m.cutout());
  EXPECT_TRUE(w.lines.empty());
}

TEST(Mtl, NamesKeepTheirSpacesAndBackslashesAreFolderSeparators) {
  Warnings w;
  const MtlLibrary lib = parse("newmtl a\nmap_Kd texture 01.png\n"
                               "newmtl b\nmap_Kd -bm 2 textures\\\\bark\\\\bark  02.jpg\n",
                               w);
  ASSERT_EQ(lib.materials.size(), 2u);
  EXPECT_EQ(lib.materials[0].map(MapSlot::Diffuse).file, "/models/texture 01.png");
  EXPECT_EQ(lib.materials[1].map(MapSlot::Diffuse).file, "/models/textures/bark/bark  02.jpg");
}

TEST(Mtl, MalformedOptionsNameFileAndLine) {
  auto fails = [](const std::string& text, const std::string& what) {
    Warnings w;
    try {
      parse(text, w);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("lib.mtl:2"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  fails("newmtl m\nmap_Kd -clamp maybe a.png\n", "-clamp takes on or off");
  fails("newmtl m\nmap_Kd -s x a.png\n", "-s needs a number");
  fails("newmtl m\nmap_Kd -imfchan q a.png\n", "-imfchan");
  fails("newmtl m\nmap_Kd -clamp on\n", "names no file");
  fails("newmtl m\nKd 0.5 nan 0.5\n", "not a finite number");
  fails("newmtl m\nKd 0.5 0.25\n", "takes 1 or 3 numbers, not 2");  // read past its end (fuzz_mtl)
  fails("newmtl m\nNs\n", "takes 1 numbers");
  fails("newmtl m\nillum 2.5\n", "whole number");
}

TEST(Mtl, DWinsOverTrWithOneWarning) {
  for (const char* text : {"newmtl m\nd 0.75\nTr 0.5\n", "newmtl m\nTr 0.5\nd 0.75\n"}) {
    Warnings w;
    const MtlLibrary lib = parse(text, w);
    const Material& m = only(lib);
    EXPECT_EQ(m.opacity, 0.75f) << text;
    EXPECT_FLOAT_EQ(m.transmit, 0.25f) << text;
    ASSERT_EQ(w.lines.size(), 1u) << text;
    EXPECT_NE(w.lines[0].find("both d and Tr"), std::string::npos);
  }
  Warnings w;
  const MtlLibrary tr = parse("newmtl m\nTr 0.2\n", w);
  EXPECT_FLOAT_EQ(only(tr).opacity, 0.8f);  // Tr alone is 1 - d
}

// The table of docs/scene-format.md, value by value.
TEST(Mtl, IllumModelsMapOntoTheWhittedModel) {
  auto material = [](int illum) {
    Warnings w;
    std::istringstream in("newmtl m\nKd 0.5 0.5 0.5\nKs 0.25 0.5 0.125\nNi 1.5\nTf 0.5 0.25 1\nillum " +
                          std::to_string(illum) + "\n");
    MtlLibrary lib;
    parseMtl(in, "lib.mtl", "/", {}, lib, w);
    return lib.materials.at(0);
  };
  const float f0 = (0.5f / 2.5f) * (0.5f / 2.5f);
  EXPECT_TRUE(material(0).unlit);
  EXPECT_EQ(material(1).specular, Color(0.f));
  EXPECT_EQ(material(2).specular, Color(0.25f, 0.5f, 0.125f));
  EXPECT_EQ(material(2).reflect, 0.f);
  EXPECT_EQ(material(3).reflect, 0.5f);  // max of Ks
  for (int glass : {4, 6}) {
    const Material m = material(glass);
    EXPECT_EQ(m.reflect, 0.5f) << glass;
    EXPECT_EQ(m.transmit, 1.f) << glass;
    EXPECT_EQ(m.ior, 1.5f) << glass;
    EXPECT_EQ(m.filter, Color(0.5f, 0.25f, 1.f)) << glass;
    EXPECT_LT(m.fresnelF0, 0.f) << glass;
  }
  EXPECT_EQ(material(5).reflect, 1.f);
  EXPECT_EQ(material(5).fresnelF0, 0.5f);  // Ks at normal incidence
  EXPECT_EQ(material(5).transmit, 0.f);
  EXPECT_FLOAT_EQ(material(7).fresnelF0, f0);
  EXPECT_EQ(material(7).transmit, 1.f);
  EXPECT_EQ(material(8).reflect, 0.5f);
  EXPECT_EQ(material(9).reflect, 0.f);
  EXPECT_EQ(material(9).transmit, 1.f);
  EXPECT_EQ(material(10).reflect, 0.f);  // documented as illum 2
  EXPECT_FALSE(material(2).unlit);
}

TEST(Mtl, AMaterialDefinedTwiceKeepsItsFirstDefinition) {
  Warnings w;
  const MtlLibrary lib = parse("newmtl m\nKd 1 0 0\nnewmtl m\nKd 0 1 0\n", w);
  EXPECT_EQ(only(lib).diffuse, Color(1, 0, 0));
  ASSERT_EQ(w.lines.size(), 1u);
  EXPECT_NE(w.lines[0].find("lib.mtl:3"), std::string::npos);
}

class MtlFiles : public test::TempDirTest {};

// tinyobjloader's texture cases from its bug reports, shipped in tests/data.
TEST_F(MtlFiles, TinyobjloaderTextureCasesLoadAsTheirAuthorsMeant) {
  const std::string dir = test::sourcePath("tests/data/obj-edge-cases/");
  Warnings w;
  MtlLibrary lib;
  readMtlFile(dir + "texture-options-issue-85.mtl", "x.obj", {}, lib, w);
  ASSERT_EQ(lib.materials.size(), 3u);
  EXPECT_EQ(lib.materials[0].map(MapSlot::Ambient).file, dir + "ambient.jpg");
  EXPECT_TRUE(lib.materials[0].map(MapSlot::Ambient).clamp);
  EXPECT_EQ(lib.materials[0].map(MapSlot::Diffuse).offset[0], 0.1f);
  EXPECT_EQ(lib.materials[0].map(MapSlot::Specular).scale[1], 0.2f);
  EXPECT_EQ(lib.materials[0].map(MapSlot::Shininess).file, dir + "specular_highlight.jpg");
  EXPECT_EQ(lib.materials[1].map(MapSlot::Diffuse).file, dir + "diffuse.jpg");  // -blendu on
  EXPECT_EQ(lib.materials[2].map(MapSlot::Opacity).file, dir + "alpha.jpg");    // -type cube_right
  MtlLibrary spaces;
  readMtlFile(dir + "texture-filename-with-whitespace.mtl", "x.obj", {}, spaces, w);
  EXPECT_EQ(spaces.materials.at(0).map(MapSlot::Diffuse).file, dir + "texture 01.png");
  MtlLibrary trd;
  readMtlFile(dir + "tr-and-d-issue-43.mtl", "x.obj", {}, trd, w);
  EXPECT_EQ(trd.materials.at(0).opacity, 0.75f);
  EXPECT_EQ(trd.materials.at(1).opacity, 0.75f);
}

TEST_F(MtlFiles, SandboxRefusesTexturesOutsideIt) {
  Warnings w;
  std::istringstream in("newmtl m\nmap_Kd ../../secret.png\n");
  MtlLibrary lib;
  try {
    parseMtl(in, "lib.mtl", dir, MtlOptions{fs::canonical(dir)}, lib, w);
    ADD_FAILURE() << "a texture outside the sandbox was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lib.mtl:2"), std::string::npos) << e.what();
  }
}

// Both OBJ parsers read vt and share vertices by (position, uv).
TEST_F(MtlFiles, BothParsersReadTextureCoordinates) {
  const std::string obj = write("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                                            "f 1/1 2/2 3/3 4/4\nf 1/5 3/3 4/4\n");
  for (auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    Warnings w;
    LoadOptions lo;
    lo.objParser = parser;
    const ObjData d = readObj(obj, w, lo);
    ASSERT_EQ(d.mesh.uvs.size(), d.mesh.positions.size());
    EXPECT_EQ(d.mesh.positions.size(), 5u);  // vertex 1 appears with two uvs
    EXPECT_EQ(d.mesh.uvs[2].u, 1.f);
    EXPECT_EQ(d.mesh.uvs[2].v, 1.f);
    EXPECT_EQ(d.mesh.uvs[4].u, 0.5f);
  }
  const std::string bad = write("bad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
  for (auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    Warnings w;
    LoadOptions lo;
    lo.objParser = parser;
    try {
      readObj(bad, w, lo);
      ADD_FAILURE() << "a vt index out of range was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.obj:5"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("texture coordinate out of range"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace lumina
