// Scenes far from the origin (survey coordinates: 1e5 to 4e6, offsets float cannot hold)
// render like the same scenes at the origin: every loader reads coordinates in double and
// subtracts the camera (or, for an OBJ, its first vertex) before storing float.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "check/image_compare.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "support/temp_dir.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

const Vec3d kFar(500000.123, 4000000.1, -123456.789);

class FarCoordinates : public test::TempDirTest {};

// A copy of an OBJ with every vertex moved by `offset`, written with 10 decimals.
std::string movedObj(const std::string& from, const std::string& to, const Vec3d& offset) {
  std::ifstream in(from);
  std::ofstream out(to);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      double x, y, z;
      if (std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) == 3) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "v %.10f %.10f %.10f", x + offset.x, y + offset.y, z + offset.z);
        line = buf;
      }
    }
    out << line << "\n";
  }
  return to;
}

Film renderSmall(Scene s) {
  s.camera.width = 96;
  s.camera.height = 72;
  if (s.autoFramed) {
    frameBounds(s.bounds(), s.camera);
    s.lights = defaultLightRig(s.camera);
    rebaseNearCamera(s);
  }
  return test::renderScene(s, 2).film;
}

TEST_F(FarCoordinates, ABareObjAtSurveyCoordinatesRendersLikeTheOriginal) {
  const std::string original = test::sourcePath("scenes/models/suzanne.obj");
  const std::string far = movedObj(original, file("far.obj"), kFar);
  for (auto parser : {LoadOptions::ObjParser::Fast, LoadOptions::ObjParser::Tinyobj}) {
    SCOPED_TRACE(parser == LoadOptions::ObjParser::Fast ? "fast" : "tinyobj");
    LoadOptions lo;
    lo.objParser = parser;
    Warnings w;
    const Scene a = loadScene(original, w, lo), b = loadScene(far, w, lo);
    // It frames the same: the bounds, in world space, are the original's moved.
    const Bounds3f ba = a.bounds(), bb = b.bounds();
    EXPECT_NEAR(double(bb.lo.x) + b.origin.x - kFar.x, double(ba.lo.x) + a.origin.x, 1e-4);
    EXPECT_NEAR(double(bb.hi.y) + b.origin.y - kFar.y, double(ba.hi.y) + a.origin.y, 1e-4);
    const ImageDifference d = compareFilms(renderSmall(a), renderSmall(b));
    // 10 decimals and a double subtraction leave each coordinate within 1e-9 of the
    // original's; float then rounds both the same way but for the odd ulp.
    EXPECT_GE(d.psnr, 60.0);
  }
}

TEST_F(FarCoordinates, TheShowcaseMovedByInexactOffsetsRendersLikeTheOriginal) {
  std::ifstream in(test::sourcePath("scenes/showcase.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  auto move = [](nlohmann::json& p) {
    for (int i = 0; i < 3; ++i) p[i] = p[i].get<double>() + kFar[i];
  };
  move(j["camera"]["position"]);
  move(j["camera"]["look_at"]);
  for (auto& l : j["lights"]) move(l["position"]);
  for (auto& o : j["objects"]) {
    if (o.contains("vertices"))
      for (auto& v : o["vertices"]) move(v);
    if (o.contains("center")) move(o["center"]);
    if (o.contains("translate")) move(o["translate"]);
    if (o.contains("file")) o["file"] = test::sourcePath("scenes/" + o["file"].get<std::string>());
  }
  {
    std::ofstream out(file("far.json"));
    out << std::setprecision(17) << j.dump();
  }
  Warnings w;
  const Scene a = loadScene(test::sourcePath("scenes/showcase.json"), w);
  const Scene b = loadScene(file("far.json"), w);
  EXPECT_NEAR(b.origin.y, 1.7 + kFar.y, 1e-6);
  const ImageDifference d = compareFilms(renderSmall(a), renderSmall(b));
  // The bound is 40 dB; read in float first, a 1e5 move gave 36.8 dB. In double
  // the relative coordinates agree with the original's to about 1e-9, far under float's
  // own rounding of them.
  EXPECT_GE(d.psnr, 60.0);
}

}  // namespace
}  // namespace lumina
