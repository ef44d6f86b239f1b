// The 8-bit preview's exposure and view transforms (OpenColorIO's built-ins and a config
// given by the user), read back by OpenImageIO against the linear EXR of the same render.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "output/image_writer.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lumina {
namespace {

using namespace test;

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> px;
  float at(int i, int c) const { return px[size_t(i) * size_t(channels) + size_t(c)]; }
};

Image read(const std::string& path, OIIO::TypeDesc type) {
  Image img;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  img.px.resize(size_t(img.width) * size_t(img.height) * size_t(img.channels));
  std::vector<uint8_t> bytes(img.px.size());
  if (type == OIIO::TypeDesc::UINT8) {
    in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::UINT8, bytes.data());
    for (size_t i = 0; i < bytes.size(); ++i) img.px[i] = bytes[i];  // the 8-bit codes
  } else {
    in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.px.data());
  }
  return img;
}

bool haveOcio() {
  return std::filesystem::exists(std::string(LUMINA_SOURCE_DIR) + "/build/lumina-ocio.so") ||
         std::filesystem::exists(std::filesystem::path(LUMINA_BINARY).parent_path() / "lumina-ocio.so");
}

// Two emitters, radiance 0.5 and 6, beside a lit grey quad: values under and over 1.
constexpr const char* kBright = R"({
  "camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 45, "width": 48, "height": 32},
  "lights": [{"type": "point", "position": [0, 2, 5], "intensity": 1.0}],
  "materials": {"dim": {"diffuse": [0, 0, 0], "ambient": [0, 0, 0], "emission": [0.5, 0.5, 0.5]},
                "bright": {"diffuse": [0, 0, 0], "ambient": [0, 0, 0], "emission": [6, 6, 6]}},
  "objects": [
    {"type": "quad", "material": "dim", "vertices": [[-2, -1, 0], [-0.1, -1, 0], [-0.1, 1, 0], [-2, 1, 0]]},
    {"type": "quad", "material": "bright", "vertices": [[0.1, -1, 0], [2, -1, 0], [2, 1, 0], [0.1, 1, 0]]}]})";

class Preview : public TempDirTest {
 protected:
  // Renders the bright scene to a float EXR and a preview with `args`.
  void renderBoth(const std::string& args, const std::string& env = "") {
    const std::string scene = write("bright.json", kBright);
    const CliResult r = runCommand(env + " '" + std::string(LUMINA_BINARY) + "' render '" + scene +
                                   "' -q --float -o '" + file("a.exr") + "' --preview '" + file("a.png") + "' " + args);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    exr = read(file("a.exr"), OIIO::TypeDesc::FLOAT);
    png = read(file("a.png"), OIIO::TypeDesc::UINT8);
    ASSERT_EQ(png.width, exr.width);
  }
  Image exr, png;
};

TEST_F(Preview, ExposureScalesTheLinearValuesBeforeTheEncoding) {
  renderBoth("--exposure -1.5");
  const Srgb8Encoder encode;
  const float scale = std::exp2(-1.5f);
  for (int i = 0; i < exr.width * exr.height; ++i)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(png.at(i, c), float(encode(exr.at(i, c) * scale))) << i;
}

TEST_F(Preview, FilmicKeepsDetailOverOneThatClipLoses) {
  if (!haveOcio()) GTEST_SKIP() << "built without OpenColorIO";
  renderBoth("--view filmic");
  const Srgb8Encoder encode;
  float dim = -1, bright = -1;
  for (int i = 0; i < exr.width * exr.height; ++i) {
    if (exr.at(i, 0) == 6.f) bright = png.at(i, 0);
    if (exr.at(i, 0) == 0.5f) dim = png.at(i, 0);
  }
  ASSERT_GE(dim, 0.f);
  ASSERT_GE(bright, 0.f);
  EXPECT_EQ(encode(6.f), 255);  // what clip shows
  EXPECT_LT(bright, 255.f);     // filmic rolls the highlight off instead
  EXPECT_GT(bright, dim + 40);  // and keeps it well above the dim emitter
}

TEST_F(Preview, StandardViewIsTheSrgbEncodingThroughOpenColorIO) {
  if (!haveOcio()) GTEST_SKIP() << "built without OpenColorIO";
  renderBoth("--view standard");
  const Srgb8Encoder encode;
  // OpenColorIO's sRGB curve in float against Lumina's: at most one code apart.
  for (int i = 0; i < exr.width * exr.height; ++i)
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(png.at(i, c), float(encode(exr.at(i, c))), 1.f) << i;
}

// A config of the user's own: its only view halves the values and encodes nothing, so
// the preview must be exactly round(255 * min(1, v / 2)); the same through $OCIO.
constexpr const char* kHalvingConfig = R"(ocio_profile_version: 2
roles:
  default: linear
  scene_linear: linear
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  test:
    - !<View> {name: half, colorspace: halved}
active_displays: [test]
active_views: [half]
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: halved
    from_scene_reference: !<MatrixTransform> {matrix: [0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1]}
)";

TEST_F(Preview, AUsersConfigGivesItsDefaultViewByOptionOrByEnvironment) {
  if (!haveOcio()) GTEST_SKIP() << "built without OpenColorIO";
  const std::string config = write("half.ocio", kHalvingConfig);
  for (const bool byEnv : {false, true}) {
    SCOPED_TRACE(byEnv ? "$OCIO" : "--ocio-config");
    if (byEnv)
      renderBoth("", "OCIO='" + config + "'");
    else
      renderBoth("--ocio-config '" + config + "'");
    for (int i = 0; i < exr.width * exr.height; ++i)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(png.at(i, c), std::lround(255.f * std::min(1.f, 0.5f * exr.at(i, c)))) << i;
  }
}

// The config is read once, when the view is checked before the render: a preview written
// with the checked view applies it even after the file is gone, and one without it
// reads the file again (and fails here).
TEST_F(Preview, AConfigIsReadOnceWhenTheViewIsChecked) {
  if (!haveOcio()) GTEST_SKIP() << "built without OpenColorIO";
  const std::string config = write("half.ocio", kHalvingConfig);
  WriteOptions wo;
  wo.preview.config = config;
  wo.preview.view.clear();  // the config's default view
  wo.preview.resolved = checkPreview(wo.preview, "--view").resolved;
  ASSERT_TRUE(wo.preview.resolved);
  std::filesystem::remove(config);
  Film film(2, 1, {});
  film.color[0] = Color(1.f, 1.f, 1.f);
  film.color[1] = Color(4.f, 0.5f, 0.f);
  writeImage(film, file("p.png"), wo);
  const Image png = read(file("p.png"), OIIO::TypeDesc::UINT8);
  ASSERT_EQ(png.width, 2);
  const float expected[2][3] = {{128, 128, 128}, {255, 64, 0}};  // round(255 min(1, v / 2))
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(png.at(i, c), expected[i][c]) << i << " " << c;
  wo.preview.resolved = nullptr;
  EXPECT_THROW(writeImage(film, file("q.png"), wo), InputError);
}

TEST_F(Preview, BadViewsAreOneLineBeforeRenderingAndWriteNothing) {
  if (!haveOcio()) GTEST_SKIP() << "built without OpenColorIO";
  const std::string scene = write("bright.json", kBright);
  const std::string config = write("half.ocio", kHalvingConfig);
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {{"--view sepia", "unknown built-in view \"sepia\""},
                        {"--ocio-config '" + file("missing.ocio") + "'", "missing.ocio"},
                        {"--ocio-config '" + config + "' --view nope", "has no view \"nope\""},
                        {"--ocio-config '" + config + "' --display tv", "no display \"tv\""},
                        {"--exposure nan", "exposure"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliResult r = runLumina("render '" + scene + "' -q -o '" + file("x.png") + "' " + c.args);
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(file("x.png")));
  }
}

}  // namespace
}  // namespace lumina
