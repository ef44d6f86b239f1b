// What a compositor reads: `lumina render --aov all` read back by OpenImageIO and by
// OpenEXR's own exrheader (Debian's openexr package, where installed), channel by channel.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <map>

#include "support/run_cli.h"
#include "support/temp_dir.h"

namespace lumina {
namespace {

using namespace test;

// Two quads filling a 16 x 16 frame, meeting at a vertical edge 0.3 of the way across
// pixel column 8, and a glass sphere in front of the left one; the camera is far from the
// world origin.
std::string sceneJson() {
  const double halfWidth = 5.0 * std::tan(0.5 * 45.0 * M_PI / 180.0);
  const double edge = -halfWidth + 2.0 * halfWidth * 8.3 / 16.0;
  const double ox = 5000.5, oy = -30.25, oz = 70.125;  // world offset of everything
  auto pt = [&](double x, double y, double z) {
    return "[" + std::to_string(x + ox) + ", " + std::to_string(y + oy) + ", " + std::to_string(z + oz) + "]";
  };
  auto quad = [&](double x0, double x1, const char* name, const char* material) {
    return std::string(R"({"type": "quad", "name": ")") + name + R"(", "material": ")" + material +
           R"(", "vertices": [)" + pt(x0, -10, 0) + ", " + pt(x1, -10, 0) + ", " + pt(x1, 10, 0) + ", " +
           pt(x0, 10, 0) + "]}";
  };
  return R"({"camera": {"position": )" + pt(0, 0, 5) + R"(, "look_at": )" + pt(0, 0, 0) +
         R"(, "fov": 45, "width": 16, "height": 16},
  "render": {"spp": 256, "max_depth": 4},
  "lights": [{"type": "point", "position": )" +
         pt(1, 2, 4) + R"(, "intensity": 1.0}],
  "materials": {"red": {"diffuse": [0.8, 0.1, 0.1], "specular": [0.3, 0.3, 0.3], "shininess": 20},
                "blue": {"diffuse": [0.1, 0.1, 0.8], "reflect": 0.3},
                "glass": {"diffuse": [0, 0, 0], "transmit": 0.9, "reflect": 0.1, "ior": 1.5}},
  "objects": [)" +
         quad(-10, edge, "left", "red") + ", " + quad(edge, 10, "right", "blue") +
         R"(, {"type": "sphere", "name": "ball", "center": )" + pt(-1.2, 0.8, 1) +
         R"(, "radius": 0.5, "material": "glass"}]})";
}

class CompositingExr : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const std::string scene = write("two.json", sceneJson());
    exr = file("all.exr");
    const CliResult r = runLumina("render '" + scene + "' --aov all -q -o '" + exr + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    in = OIIO::ImageInput::open(exr);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    pixels.resize(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    for (int c = 0; c < spec.nchannels; ++c) channel[spec.channelnames[size_t(c)]] = c;
  }
  float at(int x, int y, const std::string& name) const {
    const OIIO::ImageSpec& spec = in->spec();
    return pixels[(size_t(y) * size_t(spec.width) + size_t(x)) * size_t(spec.nchannels) + size_t(channel.at(name))];
  }
  // The metadata key of a Cryptomatte layer, found by its name as decoders find it.
  std::string cryptoPrefix(const std::string& layer) const {
    for (const OIIO::ParamValue& p : in->spec().extra_attribs) {
      const std::string name = p.name().string();
      if (name.rfind("cryptomatte/", 0) == 0 && name.size() > 5 && name.substr(name.size() - 5) == "/name" &&
          p.get_string() == layer)
        return name.substr(0, name.size() - 4);
    }
    return "";
  }
  std::string exr;
  std::unique_ptr<OIIO::ImageInput> in;
  std::vector<float> pixels;
  std::map<std::string, int> channel;
};

TEST_F(CompositingExr, ChannelsHaveTheNamesAndTypesCompositorsExpect) {
  const OIIO::ImageSpec& spec = in->spec();
  auto typeOf = [&](const std::string& name) { return spec.channelformat(channel.at(name)); };
  for (const char* half : {"R", "G", "B", "A", "albedo.R"}) EXPECT_EQ(typeOf(half), OIIO::TypeDesc::HALF) << half;
  for (const char* pass : {"ambient", "diffuse", "specular", "emission", "reflection", "refraction", "background"})
    for (const char* c : {".R", ".G", ".B"})
      EXPECT_EQ(typeOf(std::string(pass) + c), OIIO::TypeDesc::HALF) << pass << c;
  for (const char* f : {"Z", "P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "object"})
    EXPECT_EQ(typeOf(f), OIIO::TypeDesc::FLOAT) << f;
  for (const char* layer : {"CryptoObject", "CryptoMaterial"})
    for (int k = 0; k < 3; ++k)
      for (const char* c : {".R", ".G", ".B", ".A"}) {
        char name[64];
        std::snprintf(name, sizeof name, "%s%02d%s", layer, k, c);
        EXPECT_EQ(typeOf(name), OIIO::TypeDesc::FLOAT) << name;
      }
  EXPECT_EQ(spec.nchannels, 4 + 1 + 3 + 3 + 1 + 3 + 21 + 2 * 12);
}

TEST_F(CompositingExr, HeaderCarriesCameraRendererAndCryptomatteMetadata) {
  const OIIO::ImageSpec& spec = in->spec();
  for (const char* m : {"worldToCamera", "worldToNDC"}) {
    const OIIO::ParamValue* p = spec.find_attribute(m);
    ASSERT_NE(p, nullptr) << m;
    EXPECT_EQ(p->type(), OIIO::TypeMatrix44) << m;
  }
  // worldToCamera takes the camera's world position (5000.5, -30.25, 75.125) to the origin.
  const float* w2c = static_cast<const float*>(spec.find_attribute("worldToCamera")->data());
  const double eye[3] = {5000.5, -30.25, 75.125};
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(eye[0] * w2c[0 * 4 + k] + eye[1] * w2c[1 * 4 + k] + eye[2] * w2c[2 * 4 + k] + w2c[3 * 4 + k], 0.0,
                2e-3);
  const OIIO::ParamValue* software = spec.find_attribute("Software");
  ASSERT_NE(software, nullptr);
  EXPECT_EQ(software->get_string().rfind("Lumina ", 0), 0u) << software->get_string();
  EXPECT_EQ(spec.get_int_attribute("lumina:spp"), 256);
  EXPECT_GT(spec.get_float_attribute("lumina:renderSeconds"), 0.f);
  EXPECT_NE(spec.get_string_attribute("lumina:scene").find("two.json"), std::string::npos);
  for (const char* layer : {"CryptoObject", "CryptoMaterial"}) {
    const std::string prefix = cryptoPrefix(layer);
    ASSERT_FALSE(prefix.empty()) << layer;
    EXPECT_EQ(prefix.size(), std::string("cryptomatte/0123456/").size());
    EXPECT_EQ(spec.get_string_attribute(prefix + "hash"), "MurmurHash3_32");
    EXPECT_EQ(spec.get_string_attribute(prefix + "conversion"), "uint32_to_float32");
  }
  const auto objects = nlohmann::json::parse(spec.get_string_attribute(cryptoPrefix("CryptoObject") + "manifest"));
  for (const char* name : {"left", "right", "ball"}) EXPECT_TRUE(objects.contains(name)) << name;
  const auto materials = nlohmann::json::parse(spec.get_string_attribute(cryptoPrefix("CryptoMaterial") + "manifest"));
  for (const char* name : {"red", "blue", "glass"}) EXPECT_TRUE(materials.contains(name)) << name;
}

// The matte of "left" keyed from the manifest, decoded as the Nuke and Fusion decoders do
// (the sum of the coverages of every rank holding the id), against the geometry.
TEST_F(CompositingExr, MatteKeyedFromTheManifestFollowsTheGeometry) {
  const auto manifest =
      nlohmann::json::parse(in->spec().get_string_attribute(cryptoPrefix("CryptoObject") + "manifest"));
  auto idOf = [&](const std::string& name) {
    const uint32_t bits = uint32_t(std::stoul(manifest.at(name).get<std::string>(), nullptr, 16));
    float id;
    std::memcpy(&id, &bits, sizeof id);
    return id;
  };
  auto matte = [&](int x, int y, float id) {
    float m = 0;
    for (int k = 0; k < 3; ++k) {
      char layer[32];
      std::snprintf(layer, sizeof layer, "CryptoObject%02d", k);
      const std::string l(layer);
      if (at(x, y, l + ".R") == id) m += at(x, y, l + ".G");
      if (at(x, y, l + ".B") == id) m += at(x, y, l + ".A");
    }
    return m;
  };
  const float left = idOf("left"), right = idOf("right"), ball = idOf("ball");
  int ballPixels = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      SCOPED_TRACE(std::to_string(x) + "," + std::to_string(y));
      const float l = matte(x, y, left), r = matte(x, y, right), b = matte(x, y, ball);
      EXPECT_EQ(l + r + b, 1.f);  // every pixel covered; counts over 256 are exact
      ballPixels += b > 0.f;
      if (x > 8) {
        EXPECT_EQ(l, 0.f);
      }
      if (x < 8) {
        EXPECT_EQ(r, 0.f);
      }
      if (x == 8 && b == 0.f) {
        EXPECT_NEAR(l, 0.3f, 1.f / 16.f);  // one column of 16 strata straddles the edge
      }
    }
  EXPECT_GT(ballPixels, 4);
}

// Summed, the passes as stored (half) rebuild the stored beauty within half's rounding.
TEST_F(CompositingExr, PassesReadBackRebuildTheBeauty) {
  const char* passes[] = {"ambient", "diffuse", "specular", "emission", "reflection", "refraction", "background"};
  double refraction = 0, reflection = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (const char* c : {"R", "G", "B"}) {
        double sum = 0, magnitude = 0;
        for (const char* p : passes) {
          const float v = at(x, y, std::string(p) + "." + c);
          sum += v;
          magnitude += std::fabs(v);
        }
        reflection += at(x, y, std::string("reflection.") + c);
        refraction += at(x, y, std::string("refraction.") + c);
        // Each of the 8 half values is within 2^-11 of what was rendered.
        EXPECT_NEAR(sum, at(x, y, c), 8 * std::ldexp(1.0, -11) * (magnitude + std::fabs(at(x, y, c))));
      }
  EXPECT_GT(reflection, 0.0);
  EXPECT_GT(refraction, 0.0);
}

TEST_F(CompositingExr, ExrheaderReadsTheSameChannelsAndAttributes) {
  if (runCommand("command -v exrheader").exitCode != 0)
    GTEST_SKIP() << "exrheader not installed (apt-get install openexr)";
  const CliResult r = runCommand("exrheader '" + exr + "'");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* line :
       {"worldToCamera (type m44f)", "worldToNDC (type m44f)", "CryptoObject00.R, 32-bit floating-point",
        "CryptoMaterial02.A, 32-bit floating-point", "diffuse.R, 16-bit floating-point", "P.X, 32-bit floating-point",
        "lumina:spp (type int): 256", "(type string): \"CryptoObject\""})
    EXPECT_NE(r.out.find(line), std::string::npos) << line;
}

}  // namespace
}  // namespace lumina
