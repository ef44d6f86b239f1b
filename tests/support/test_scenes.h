#pragma once
// Small scenes built in code for tests, and helpers to render them and read pixels.
#include <string>

#include "output/film.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace lumina::test {

// A scene with only the default material, no lights, zero ambient, black background.
inline Scene emptyScene(int width = 1, int height = 1) {
  Scene s;
  s.materials.push_back(defaultMaterial());
  s.camera.position = {0, 0, 5};
  s.camera.lookAt = {0, 0, 0};
  s.camera.width = width;
  s.camera.height = height;
  s.ambient = Color(0.f);
  return s;
}

inline uint32_t addMaterial(Scene& s, const Material& m) {
  s.materials.push_back(m);
  return uint32_t(s.materials.size() - 1);
}

inline void addSphere(Scene& s, Vec3f c, float r, uint32_t material = 0) {
  Sphere sp;
  sp.center = c;
  sp.radius = r;
  sp.material = material;
  sp.objectId = uint32_t(s.meshes.size() + s.spheres.size() + 1);
  s.spheres.push_back(sp);
}

inline void addTriangle(Scene& s, Vec3f a, Vec3f b, Vec3f c, uint32_t material = 0) {
  Mesh m;
  m.positions = {a, b, c};
  m.indices = {0, 1, 2};
  m.material = material;
  m.objectId = uint32_t(s.meshes.size() + s.spheres.size() + 1);
  s.meshes.push_back(m);
}

inline Light directionalLight(Vec3f direction, float intensity = 1.f) {
  Light l;
  l.type = LightType::Directional;
  l.direction = normalize(direction);
  l.intensity = intensity;
  return l;
}

inline Light pointLight(Vec3f position, float intensity = 1.f) {
  Light l;
  l.type = LightType::Point;
  l.position = position;
  l.intensity = intensity;
  return l;
}

inline Ray ray(Vec3f o, Vec3f d, float tnear = 0.f, float tfar = INFINITY) {
  Ray r;
  r.org = o;
  r.dir = d;
  r.tnear = tnear;
  r.tfar = tfar;
  return r;
}

inline RenderResult renderScene(const Scene& s, int threads = 1, AovSet aovs = {}) {
  RenderOptions o;
  o.threads = threads;
  o.aovs = aovs;
  return render(s, o);
}

inline Color pixel(const Film& f, int x, int y) {
  return f.color[f.index(x, y)];
}

inline float luminance(const Color& c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

inline std::string sourcePath(const std::string& rel) {
  return std::string(LUMINA_SOURCE_DIR) + "/" + rel;
}

}  // namespace lumina::test
