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

// The spread (standard deviation) of the rows just below the horizon of a 48 x 48 render:
// the floor far away, where each pixel covers many checks.
double farRowSpread(const Scene& s, bool filter) {
  const Film film = renderWith(s, IntersectorKind::Embree, filter).film;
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
}

Material unlitWithMap(const std::string& file) {
  Material m = defaultMaterial();
  m.unlit = true;  // MTL illum 0: the texture's colour as it is
  m.diffuse = Color(1.f);
  m.map(MapSlot::Diffuse).file = file;
  return m;
}

// A 256 x 256 checker of one-texel black and white squares.
std::string writeFineChecker(const std::string& path) {
  const int n = 256;
  std::vector<uint8_t> checker(size_t(n) * n * 4, 255);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      for (int c = 0; c < 3; ++c) checker[(size_t(y) * n + x) * 4 + c] = (x + y) % 2 ? 255 : 0;
  return writeTexture(path, n, n, checker);
}

class TextureRender : public test::TempDirTest {};

// OBJ's vt has v up: the image's top row lands at the top of the quad.
TEST_F(TextureRender, QuadrantsLandTheRightWayUp) {
  const std::string tex = writeTexture(file("quadrants.png"), 2, 2,
                                       {255, 0, 0, 255, 0, 255, 0, 255,        // top: red, green
                                        0, 0, 255, 255, 255, 255, 255, 255});  // bottom: blue, white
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
  const std::string tex = writeFineChecker(file("checker.png"));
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
  const double filtered = farRowSpread(s, true), point = farRowSpread(s, false);
  // Point lookups interpolate between a black and a white check at wherever they land:
  // raw values spread over [0, 1], about 0.2 once decoded from sRGB (0.20 measured).
  // Filtered, each pixel is close to the mean of many checks (0.03 measured); the bound
  // of a third leaves room for the anisotropy an isotropic MIP lookup does not resolve.
  EXPECT_GT(point, 0.15);
  EXPECT_LT(filtered, point / 3);
}

// A uniform map of one colour (8-bit), w x h.
std::string writeUniform(const std::string& path, int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  std::vector<uint8_t> px;
  for (int i = 0; i < w * h; ++i) px.insert(px.end(), {r, g, b, 255});
  return writeTexture(path, w, h, px);
}

// The diffuse light at the centre of a quad facing +z under one directional light that
// travels along `travel`, with the material's normal or bump map.
float litCentre(const std::string& map, MapSlot slot, Vec3f travel, float strength = 1.f) {
  Scene s = framedScene(9);
  s.lights.push_back(test::directionalLight(normalize(travel)));
  Material m = defaultMaterial();
  m.ambient = m.specular = Color(0.f);
  m.diffuse = Color(1.f);
  if (!map.empty()) {
    m.map(slot).file = map;
    m.map(slot).bumpMultiplier = strength;
  }
  addQuad(s, -1, -1, 1, 1, 0, test::addMaterial(s, m));
  return test::pixel(renderWith(s).film, 4, 4).y;
}

// Tangent-space normals (OpenGL convention): red tilts toward +u (here +x), green toward
// +v (+y). A light from +x brightens a normal tilted toward +x and darkens one tilted
// away; a flat map (128, 128, 255) leaves the surface as it was.
TEST_F(TextureRender, NormalMapsTiltTheShadingNormalTheRightWay) {
  const Vec3f fromPlusX(-1, 0, -1);  // travels toward -x: light from +x
  const float flat = litCentre("", MapSlot::Normal, fromPlusX);
  EXPECT_NEAR(flat, std::sqrt(0.5f), 1e-5f);
  // (0.6, 0, 0.8) in tangent space: 8-bit (204, 128, 230) decodes to (0.6, 0.004, 0.8).
  const float towardLight = litCentre(writeUniform(file("plus.png"), 4, 4, 204, 128, 230), MapSlot::Normal, fromPlusX);
  const float away = litCentre(writeUniform(file("minus.png"), 4, 4, 51, 128, 230), MapSlot::Normal, fromPlusX);
  // n.l = (0.6 + 0.8) / sqrt(2) and (-0.6 + 0.8) / sqrt(2), to the 8-bit steps (1/255).
  EXPECT_NEAR(towardLight, 1.4f / std::sqrt(2.f), 0.01f);
  EXPECT_NEAR(away, 0.2f / std::sqrt(2.f), 0.01f);
  const float up = litCentre(writeUniform(file("up.png"), 4, 4, 128, 204, 230), MapSlot::Normal, {0, -1, -1});
  EXPECT_NEAR(up, 1.4f / std::sqrt(2.f), 0.01f);  // green is +v, the image's up
  EXPECT_NEAR(litCentre(writeUniform(file("flat.png"), 4, 4, 128, 128, 255), MapSlot::Normal, fromPlusX), flat, 0.01f);
}

// A height map (bump) bends the normal by its slope; a "bump" file that holds normals
// (bluish, R and G near 0.5) is used as a normal map.
TEST_F(TextureRender, BumpMapsBendByTheirSlopeAndNormalMapsNamedBumpAreRecognised) {
  const int n = 256;
  std::vector<uint8_t> ramp;  // height rising with u: 0 at the left, 1 at the right
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) ramp.insert(ramp.end(), {uint8_t(x), uint8_t(x), uint8_t(x), 255});
  const std::string rampFile = writeTexture(file("ramp.png"), n, n, ramp);
  // Height h = u (x / 255 per texel x / 256 of u: slope 256/255), displacing along n in
  // scene units: dp/du = (2, 0, 0) + n dh/du, so the normal is (-2 s, 0, 4) normalized,
  // s = 256/255: tilted toward -x, where the light comes from.
  const Vec3f fromMinusX(1, 0, -1);
  const float s = 256.f / 255.f;
  const Vec3f bent = normalize(Vec3f(-2.f * s, 0, 4));
  EXPECT_NEAR(litCentre(rampFile, MapSlot::Bump, fromMinusX), dot(bent, normalize(Vec3f(-1, 0, 1))), 0.01f);
  EXPECT_NEAR(litCentre(rampFile, MapSlot::Bump, fromMinusX, 0.f), std::sqrt(0.5f), 1e-4f);  // -bm 0: flat

  // A _ddn map: normals tilted left and right in a checker, averaging (0.5, 0.5, 0.9).
  std::vector<uint8_t> tilts;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) tilts.insert(tilts.end(), {uint8_t((x + y) % 2 ? 204 : 51), 128, 230, 255});
  const std::string ddn = writeTexture(file("wall_ddn.png"), 8, 8, tilts);
  Scene scene = framedScene(4);
  Material m = defaultMaterial();
  m.map(MapSlot::Bump).file = ddn;
  const uint32_t asNormals = test::addMaterial(scene, m);
  m.map(MapSlot::Bump).file = rampFile;
  const uint32_t asHeights = test::addMaterial(scene, m);
  Warnings w;
  const Textures t(scene, TextureOptions{}, w);
  EXPECT_TRUE(t.bumpIsNormalMap(asNormals));
  EXPECT_FALSE(t.bumpIsNormalMap(asHeights));
  // Named bump, shaded exactly as the same file named norm.
  EXPECT_EQ(litCentre(ddn, MapSlot::Bump, {-1, 0, -1}), litCentre(ddn, MapSlot::Normal, {-1, 0, -1}));
}

// The same through a mirror and through a glass slab: reflection and refraction rays carry
// their differentials (pbrt-v3), so the far floor seen in them is filtered too.
TEST_F(TextureRender, DifferentialsCarryThroughMirrorsAndGlass) {
  const std::string tex = writeFineChecker(file("checker.png"));
  for (const bool mirror : {true, false}) {
    SCOPED_TRACE(mirror ? "mirror" : "glass slab");
    Scene s = test::emptyScene(48, 48);
    s.camera.position = {0, 0.3f, 0};
    s.camera.lookAt = mirror ? Vec3f(0, 0, -10) : Vec3f(0, 0, 10);
    Mesh f;  // the floor, behind the camera as seen in the mirror, in front through the slab
    f.positions = {{-20, 0, -2}, {20, 0, -2}, {20, 0, 60}, {-20, 0, 60}};
    f.positions.reserve(5);
    f.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    f.indices = {0, 2, 1, 0, 3, 2};
    f.material = test::addMaterial(s, unlitWithMap(tex));
    s.meshes.push_back(f);
    Material m = defaultMaterial();
    m.ambient = m.diffuse = m.specular = Color(0.f);
    if (mirror) {
      m.reflect = 1.f;
      addQuad(s, -30, -0.01f, 30, 30, -1, test::addMaterial(s, m));
    } else {
      m.transmit = 1.f;
      m.ior = 1.5f;
      const uint32_t glass = test::addMaterial(s, m);
      // A slab between z = 1 and z = 1.2, its faces facing out of it.
      Mesh front, back;
      front.positions = {{-30, -0.01f, 1}, {-30, 30, 1}, {30, 30, 1}, {30, -0.01f, 1}};
      back.positions = {{-30, -0.01f, 1.2f}, {30, -0.01f, 1.2f}, {30, 30, 1.2f}, {-30, 30, 1.2f}};
      for (Mesh* q : {&front, &back}) {
        q->positions.reserve(5);
        q->indices = {0, 1, 2, 0, 2, 3};
        q->material = glass;
        s.meshes.push_back(*q);
      }
    }
    const double filtered = farRowSpread(s, true), point = farRowSpread(s, false);
    EXPECT_GT(point, 0.15);  // as for camera rays: the far checks alias unfiltered
    EXPECT_LT(filtered, point / 3);
  }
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
