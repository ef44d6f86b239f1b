#pragma once
// Plain scene data: what the files say, after validation, with no acceleration types.
#include <cstdint>
#include <string>
#include <vector>

#include "math/transform.h"
#include "math/vec.h"

namespace lumina {

struct Camera {
  Vec3f position{0, 1, 5};
  Vec3f lookAt{0, 0, 0};
  Vec3f up{0, 1, 0};
  float fovDegrees = 45.f;  // vertical
  int width = 640;
  int height = 480;
};

struct RenderSettings {
  int spp = 1;
  int maxDepth = 5;
  Color background{0, 0, 0};
  int tileSize = 0;         // 0: chosen for the frame (autoTileSize, render/renderer.h)
  uint32_t sampleSeed = 0;  // decorrelates sample positions between renders (speed-vs-error)
  // Shadow rays toward emitters (MTL Ke, JSON emission) per shading point, at stratified
  // points spread over the emitters by power (render/emitters.h).
  int emitterSamples = 4;
  // Adaptive sampling (docs/adaptive.md): with targetError > 0, each pixel takes samples in
  // rounds of minSpp until its estimated relative error is at most targetError, or spp
  // (then the cap) are taken. 0: every pixel takes spp.
  float targetError = 0.f;
  int minSpp = 8;
  bool adaptive() const { return targetError > 0.f; }
};

enum class LightType { Point, Directional };

struct Light {
  LightType type = LightType::Point;
  Vec3f position{0, 0, 0};    // point lights
  Vec3f direction{0, -1, 0};  // directional lights: the direction light travels, normalized
  Color color{1, 1, 1};
  float intensity = 1.f;
  // Point lights only: radiance scale 1 / (constant + linear d + quadratic d^2).
  // The default {1,0,0} is no falloff.
  Vec3f falloff{1, 0, 0};

  Color radiance() const { return color * intensity; }
};

// The values shading reads at a point: a material's own, or those its textures give
// there (render/texture.h).
struct ShadingValues {
  Color ambient{0, 0, 0};
  Color diffuse{0.7f, 0.7f, 0.7f};
  Color specular{0, 0, 0};
  float shininess = 32.f;
  float reflect = 0.f;   // kr
  float transmit = 0.f;  // kt
  float ior = 1.f;
  Color filter{1, 1, 1};  // MTL Tf: transmitted light is multiplied by it
  // Schlick's Fresnel (MTL illum 5 and 7): when >= 0, the reflection counts F(cos) and
  // the transmission 1 - F, with this F0 at normal incidence. Negative: constant weights.
  float fresnelF0 = -1.f;
};

// One texture map of a material (an MTL map_* statement or a JSON *_map key).
struct TextureMap {
  std::string file;  // resolved path; empty when the material has no such map
  // MTL -o and -s: the lookup is at uv * scale + offset.
  float offset[2] = {0.f, 0.f};
  float scale[2] = {1.f, 1.f};
  bool clamp = false;          // -clamp on: no wrapping outside [0, 1]
  int channel = -1;            // -imfchan r, g, b, m (matte/alpha) or l/z (luminance): -1 = all/luminance
  float bumpMultiplier = 1.f;  // -bm (bump maps)
  bool empty() const { return file.empty(); }
};

// The maps a material can carry. Colour maps multiply their colour; map_Ns replaces the
// exponent by its value times Ns; map_d multiplies the opacity (d), which makes a cut-out;
// bump (a height map) and norm (a tangent-space normal map) bend the shading normal.
enum class MapSlot : uint8_t { Ambient, Diffuse, Specular, Shininess, Opacity, Bump, Normal, Count };
constexpr size_t kMapSlots = size_t(MapSlot::Count);
const char* mapSlotName(MapSlot slot);  // "map_Kd", ...

// Blinn-Phong plus the Whitted recursion weights, and the maps that vary them.
struct Material : ShadingValues {
  std::string name;
  float opacity = 1.f;      // MTL d; with map_d it scales the map (a cut-out)
  bool unlit = false;       // MTL illum 0: the diffuse colour as it is, no lights
  Color emission{0, 0, 0};  // MTL Ke: radiance leaving both sides of the surface
  bool emits() const { return emission.x > 0.f || emission.y > 0.f || emission.z > 0.f; }
  TextureMap maps[kMapSlots];

  const TextureMap& map(MapSlot s) const { return maps[size_t(s)]; }
  TextureMap& map(MapSlot s) { return maps[size_t(s)]; }
  // Any map that changes the shading values or normal (not the opacity).
  bool textured() const {
    for (size_t i = 0; i < kMapSlots; ++i)
      if (MapSlot(i) != MapSlot::Opacity && !maps[i].empty()) return true;
    return false;
  }
  // Parts of the surface are holes: every ray passes them as if nothing were there.
  bool cutout() const { return !map(MapSlot::Opacity).empty(); }
};

struct Sphere {
  Vec3f center;
  float radius = 1.f;
  uint32_t material = 0;
  uint32_t objectId = 0;  // 1-based position in the scene's objects; 0 is the background
  uint32_t nameId = 0;    // Scene::objectNames
};

struct Vec2f {
  float u = 0.f, v = 0.f;
};

// One id per triangle, stored as runs: triangles [first[k], first[k + 1]) take ids[k].
// OBJ parts come in long runs (an `o` line before thousands of triangles): a 10M-triangle
// file of 391 parts holds 391 entries instead of 40 MB.
struct TriangleRuns {
  std::vector<uint32_t> first;  // ascending, first[0] == 0; no run is empty
  std::vector<uint32_t> ids;

  bool empty() const { return first.empty(); }
  // Appends a run starting at triangle `start` (the previous run ends there); a run of
  // the same id as the last one extends it, and an empty last run is replaced.
  void append(uint32_t start, uint32_t id);
  // Ends the runs at triangle `count`: a last run starting there (empty) is dropped.
  void close(uint32_t count);
  uint32_t at(size_t tri) const;  // tri must lie below the last run's end
  // Applies f to every run's id, in place.
  template <class F>
  void mapIds(F&& f) {
    for (uint32_t& id : ids) id = f(id);
  }
};

// Triangles sharing one vertex buffer. normals and uvs are each empty or parallel to
// positions.
// materials is empty (every triangle uses `material`) or one index per triangle.
struct Mesh {
  std::string name;
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
  std::vector<Vec2f> uvs;         // OBJ vt: v up
  std::vector<uint32_t> indices;  // 3 per triangle
  std::vector<uint32_t> triangleMaterials;
  // Scene::objectNames of each triangle (OBJ o/g parts), or empty: all are nameId.
  TriangleRuns triangleNames;
  uint32_t material = 0;
  uint32_t objectId = 0;
  uint32_t nameId = 0;

  size_t triangleCount() const { return indices.size() / 3; }
  uint32_t materialOf(size_t tri) const { return triangleMaterials.empty() ? material : triangleMaterials[tri]; }
  uint32_t nameOf(size_t tri) const { return triangleNames.empty() ? nameId : triangleNames.at(tri); }
};

// One placement of a prototype mesh (kept once, in object space) by a transform.
struct Instance {
  uint32_t prototype = 0;
  Transform toWorld;
  uint32_t objectId = 0;
};

struct SceneStats {
  size_t skippedDegenerateTriangles = 0;
};

struct Scene {
  Camera camera;
  RenderSettings render;
  Color ambient{0.05f, 0.05f, 0.05f};
  std::vector<Light> lights;
  std::vector<Material> materials;  // index 0 is always the default grey
  std::vector<Mesh> meshes;
  std::vector<Sphere> spheres;
  std::vector<Mesh> prototypes;  // meshes placed by instances, in object space
  std::vector<Instance> instances;
  SceneStats stats;
  // The objects' names, for Cryptomatte (docs/scene-format.md): a JSON object's "name"
  // (or its default), an OBJ part's "object/part". Meshes and spheres hold indices.
  std::vector<std::string> objectNames;
  // World position of the coordinates' origin: non-zero after rebaseNearCamera().
  Vec3d origin{0, 0, 0};
  bool autoFramed = false;  // camera and lights were derived from the bounds (bare OBJ)

  size_t triangleCount() const;           // stored triangles (prototypes once)
  size_t instancedTriangleCount() const;  // triangles the instances place
  Bounds3f bounds() const;

  // Hit naming (accel/intersector.h): meshes are geomIds [0, M), the spheres M, and
  // instance i is M + 1 + i (primId: its prototype's triangle).
  uint32_t sphereGeom() const { return uint32_t(meshes.size()); }
  uint32_t instanceGeom(size_t i) const { return uint32_t(meshes.size() + 1 + i); }
  bool isInstance(uint32_t geomId) const { return geomId > meshes.size() && geomId != UINT32_MAX; }
  const Instance& instanceOf(uint32_t geomId) const { return instances[geomId - meshes.size() - 1]; }
  // The mesh holding a triangle hit (a prototype for instances), and the triangle's
  // corners in render space.
  const Mesh& meshOf(uint32_t geomId) const {
    return isInstance(geomId) ? prototypes[instanceOf(geomId).prototype] : meshes[geomId];
  }
  void triangle(uint32_t geomId, uint32_t primId, Vec3f out[3]) const;
  // The objectNames index of a hit.
  uint32_t nameOf(uint32_t geomId, uint32_t primId) const {
    return geomId == sphereGeom() ? spheres[primId].nameId : meshOf(geomId).nameOf(primId);
  }
  // Adds names to objectNames (each once) and returns their indices, in one pass over the
  // list however many there are (an OBJ can have tens of thousands of parts).
  std::vector<uint32_t> addObjectNames(const std::vector<std::string>& names);
  uint32_t addObjectName(const std::string& name) { return addObjectNames({name}).front(); }
  // Some material names a texture map.
  bool hasMaps() const;
  // Some triangle's material emits (spheres do not light the scene, see docs).
  bool hasEmitters() const;
  // Some triangle of the mesh has a cut-out material (see accel/intersector.h).
  bool meshCuts(const Mesh& mesh) const;
};

// The neutral grey Blinn-Phong material used when nothing else is given.
Material defaultMaterial();

}  // namespace lumina

namespace lumina {
// Removes zero-area triangles (exactly zero cross product in double precision, which
// covers collinear and duplicate-vertex triangles); returns how many were removed.
size_t removeDegenerateTriangles(Mesh& mesh);
// Whether every point is finite (checked in parallel: meshes hold millions).
bool allFinite(const std::vector<Vec3f>& points);
// Camera-relative coordinates (pbrt-v4's "camera-world" rendering space). Float
// coordinates near 1e6 are 1/16 apart, so hit points, normals and ray offsets computed
// there lose what a small scene needs; shifting everything by the camera position
// (subtracted in double) puts the finest precision where the camera looks, whatever
// the scene's distance from the world origin. Loaders apply it to every scene.
void rebaseNearCamera(Scene& scene);

// Applies an affine transform to positions and normals, keeping winding consistent.
void applyTransform(Mesh& mesh, const Transform& xf);

// Limits checked before anything is allocated for the image.
struct SceneLimits {
  static constexpr int kMaxDimension = 32768;
  static constexpr long long kMaxPixels = 1LL << 28;  // 268M pixels
  static constexpr int kMaxSpp = 1 << 16;
  static constexpr int kMaxDepth = 64;  // deeper requests are clamped, with a warning
};

// Checks a camera's width and height against SceneLimits, for every scene source and
// every override of them; `where` prefixes the message.
void validateResolution(long long width, long long height, const std::string& where);

}  // namespace lumina
