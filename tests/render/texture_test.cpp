#include "render/texture.h"

#include <gtest/gtest.h>

#include <cmath>

#include "output/png_file.h"
#include "render/renderer.h"
#include "support/run_cli.h"
#include "support/temp_dir.h"
#include "support/test_scenes.h"

namespace lumina {
namespace {

// A w x h image of the given RGBA texels (top row first) as a PNG.
std::string writeTexture(const std::string& path, int w, int h, const std::vector<uint8_t>& rgba) {
  writePng8(path, w, h, 4, rgba);
  return path;
}

// An axis-aligned quad in the plane z, corners (x0, y0)-(x1, y1), uvs the unit square
// (v up), facing +z.
void addQuad(Scene& s, float x0, float y0, float x1, float y1, float z, uint32_t material) {
  Mesh m;
  m.positions = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  m.positions.reserve(5);
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  m.objectId = uint32_t(s.meshes.size() + 1);
  s.meshes.push_back(std::move(m));
}

// Camera at (0, 0, d) looking down -z, framing [-1, 1]^2 of the plane z = 0 exactly.
Scene framedScene(int size) {
  Scene s = test::emptyScene(size, size);
  s.camera.position = {0, 0, 3};
  s.camera.fovDegrees = float(2.0 * std::atan(1.0 / 3.0) * 180.0 / M_PI);
  return s;
}

RenderResult renderWith(const Scene& s, IntersectorKind kind = IntersectorKind::Embree, bool filter = true) {
  Warnings w;
  TextureOptions to;
  to.filter = filter;
  const Textures textures(s, to, w);
  EXPECT_TRUE(w.lines.empty()) << w.lines.front();
  RenderOptions o;
  o.threads = 1;
  o.intersector = kind;
  o.textures = &textures;
  return render(s, o);
}

Material unlitWithMap(const std::string& file) {
  Material m = defaultMaterial();
  m.unlit = true;  // MTL illum 0: the texture's colour as it is
  m.diffuse = Color(1.f);
  m.map(MapSlot::Diffuse).file = file;
  return m;
}

class TextureRender : public test::TempDirTest {};

// OBJ's vt has v up: the image's top row lands at the top of the quad.
TEST_F(TextureRender, QuadrantsLandTheRightWayUp) {
  const std::string tex = writeTexture(file("quadrants.png"), 2, 2,
                                       {255, 0, 0, 255, 0, 255, 0, 255,       // top: red, green
                                        0, 0, 255, 255, 255, 255, 255, 255}); // bottom: blue, white
  Scene s = framedScene(64);
  addQuad(s, -1, -1, 1, 1, 0, test::addMaterial(s, unlitWithMap(tex)));
  const Film& f = renderWith(s).film;
  // Near the quadrant centres: pixel 16's centre is at u = 16.5 / 64, 1/128 past the
  // texel's centre, so bilinear filtering takes 1/64 of the neighbour along each axis
  // (at least (63/64)^2 = 0.969 of the texel), which sRGB decoding turns into at least
  // 0.969^2.4 = 0.927.
  auto expectNear = [&](int x, int y, Color c) {
    const Color p = test::pixel(f, x, y);
    EXPECT_NEAR(p.x, c.x, 0.075f) << x << "," << y;
    EXPECT_NEAR(p.y, c.y, 0.075f) << x << "," << y;
    EXPECT_NEAR(p.z, c.z, 0.075f) << x << "," << y;
  };
  expectNear(16, 16, {1, 0, 0});
  expectNear(48, 16, {0, 1, 0});
  expectNear(16, 48, {0, 0, 1});
  expectNear(48, 48, {1, 1, 1});
}

// An 8-bit colour map holds sRGB: 128 is 0.50196 encoded, 0.21586 linear.
TEST_F(TextureRender, HalfSrgbTexelIsLinear0_2159) {
  std::vector<uint8_t> grey(4 * 4 * 4, 128);
  for (size_t i = 3; i < grey.size(); i += 4) grey[i] = 255;
  const std::string tex = writeTexture(file("grey.png"), 4, 4, grey);
  Scene s = framedScene(8);
  addQuad(s, -1, -1, 1, 1, 0, test::addMaterial(s, unlitWithMap(tex)));
  const Film& f = renderWith(s).film;
  const double expected = std::pow((128.0 / 255.0 + 0.055) / 1.055, 2.4);  // 0.2158605
  // A constant map filters to itself up to the filter weights' rounding (a few ulps).
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_NEAR(test::pixel(f, x, y).y, expected, 1e-5) << x << "," << y;
  EXPECT_NEAR(expected, 0.2159, 5e-5);
}

// A quad whose left half is cut out (alpha 0) renders like the right half alone: for
// camera rays, for the floor's shadow rays and for a mirror's reflection rays.
TEST_F(TextureRender, CutOutQuadRendersLikeTheHalfItLeaves) {
  const std::string alpha = writeTexture(file("half.png"), 2, 1, {255, 255, 255, 0, 255, 255, 255, 255});
  auto scene = [&](bool cut) {
    Scene s = framedScene(64);
    s.camera.position = {0.3f, 1.5f, 4};
    s.camera.lookAt = {0, -0.5f, 0};
    s.camera.fovDegrees = 50;
    s.ambient = Color(0.1f);
    s.lights.push_back(test::pointLight({0.5f, 3, 3}, 6.f));
    Material floor = defaultMaterial();
    floor.reflect = 0.3f;  // reflection rays see the card too
    const uint32_t floorId = test::addMaterial(s, floor);
    Mesh f;
    f.positions = {{-4, -1, -4}, {4, -1, -4}, {4, -1, 4}, {-4, -1, 4}};
    f.positions.reserve(5);
    f.indices = {0, 2, 1, 0, 3, 2};
    f.material = floorId;
    s.meshes.push_back(f);
    Material card = defaultMaterial();
    card.diffuse = Color(0.8f, 0.3f, 0.2f);
    if (cut) {
      card.map(MapSlot::Opacity).file = alpha;
      addQuad(s, -1, -1, 1, 1, 0, test::addMaterial(s, card));
    } else {
      addQuad(s, 0, -1, 1, 1, 0, test::addMaterial(s, card));
    }
    return s;
  };
  for (IntersectorKind kind : {IntersectorKind::Embree, IntersectorKind::Reference}) {
    SCOPED_TRACE(intersectorName(kind));
    const RenderResult cut = renderWith(scene(true), kind);
    const RenderResult half = renderWith(scene(false), kind);
    // The hole's edge (u = 0.5) is the half quad's edge (x = 0): no sample lands within
    // float rounding of it in this view, so every pixel agrees to rounding of the
    // shading (the same plane, intersected as a different triangle).
    int differing = 0;
    float maxDiff = 0.f;
    for (size_t i = 0; i < cut.film.color.size(); ++i) {
      const Color d = vabs(cut.film.color[i] - half.film.color[i]);
      maxDiff = std::max(maxDiff, maxComponent(d));
      differing += maxComponent(d) > 1e-4f;
    }
    EXPECT_EQ(differing, 0) << "max difference " << maxDiff;
    EXPECT_GT(cut.rays[RayKind::Shadow], 0u);
    EXPECT_GT(cut.rays[RayKind::Reflection], 0u);
  }
}

// At 1 spp a finely tiled floor aliases unless lookups are filtered over each camera
// ray's footprint: far away, each pixel covers many checks and should show their mean.
TEST_F(TextureRender, DifferentialsRemoveAliasingOfAFineChecker) {
  const int n = 256;
  std::vector<uint8_t> checker(size_t(n) * n * 4, 255);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) checker[(size_t(y) * n + x) * 4 + c] = (x + y) % 2 ? 255 : 0;
  const std::string tex = writeTexture(file("checker.png"), n, n, checker);
  Scene s = test::emptyScene(48, 48);
  s.camera.position = {0, 0.3f, 2};
  s.camera.lookAt = {0, 0, -10};
  Mesh f;
  f.positions = {{-20, 0, 1}, {20, 0, 1}, {20, 0, -60}, {-20, 0, -60}};
  f.positions.reserve(5);
  f.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  f.indices = {0, 2, 1, 0, 3, 2};
  Material m = unlitWithMap(tex);
  f.material = test::addMaterial(s, m);
  s.meshes.push_back(f);
  auto spread = [&](bool filter) {
    const Film film = renderWith(s, IntersectorKind::Embree, filter).film;
    // The rows just below the horizon: the floor far away.
    double sum = 0, sum2 = 0;
    int count = 0;
    for (int y = 25; y < 30; ++y)
      for (int x = 0; x < 48; ++x) {
        const double v = test::pixel(film, x, y).y;
        sum += v;
        sum2 += v * v;
        ++count;
      }
    const double mean = sum / count;
    return std::sqrt(std::max(0.0, sum2 / count - mean * mean));
  };
  const double filtered = spread(true), point = spread(false);
  // Point lookups interpolate between a black and a white check at wherever they land:
  // raw values spread over [0, 1], about 0.2 once decoded from sRGB (0.20 measured).
  // Filtered, each pixel is close to the mean of many checks (0.03 measured); the bound
  // of a third leaves room for the anisotropy an isotropic MIP lookup does not resolve.
  EXPECT_GT(point, 0.15);
  EXPECT_LT(filtered, point / 3);
}

TEST_F(TextureRender, MissingMapWarnsNamingFileAndMaterialAndRendersThePlainColour) {
  const std::string scene = write("s.json", R"({
    "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "width": 8, "height": 8},
    "materials": {"wood": {"diffuse": [0.5, 0.4, 0.3], "diffuse_map": "no-such.png"}},
    "objects": [{"type": "quad", "vertices": [[-1,-1,0],[1,-1,0],[1,1,0],[-1,1,0]], "material": "wood"}]})");
  const test::CliResult r = test::runLumina("render " + scene + " -q -o " + file("out.exr"));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("no-such.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"wood\""), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(file("out.exr")));
}

}  // namespace
}  // namespace lumina
