#include "check/stability_scenes.h"

#include <cmath>
#include <map>
#include <sstream>

namespace lumina {

Mesh icosphere(int subdivisions, float radius, bool smoothNormals) {
  const float t = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Vec3f> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<uint32_t> f = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                             4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                             6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (Vec3f& p : v) p = normalize(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalize((v[a] + v[b]) * 0.5f));
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<uint32_t> next;
    for (size_t i = 0; i < f.size(); i += 3) {
      const uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f.swap(next);
  }
  Mesh m;
  m.name = "icosphere";
  for (const Vec3f& p : v) m.positions.push_back(p * radius);
  if (smoothNormals) m.normals = v;
  m.indices = f;
  return m;
}

Mesh cube(float h) {
  Mesh m;
  m.name = "cube";
  m.positions = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h}, {-h, -h, h}, {h, -h, h}, {h, h, h}, {-h, h, h}};
  m.indices = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
               3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
  return m;
}

Scene scaleTestScene(double scale, const Vec3d& offset, int width, int height) {
  // Every coordinate is a multiple of 1/16, so the moved copies are exactly representable
  // in float up to 2^20: any difference in their images comes from the renderer.
  auto place = [&](Vec3d p) { return Vec3f(p * scale + offset); };
  Scene s;
  s.materials.push_back(defaultMaterial());
  Material mirror;
  mirror.diffuse = Color(0.05f);
  mirror.specular = Color(0.5f);
  mirror.shininess = 200;
  mirror.reflect = 0.7f;
  s.materials.push_back(mirror);
  Material glass;
  glass.diffuse = Color(0.f);
  glass.specular = Color(0.3f);
  glass.shininess = 200;
  glass.transmit = 0.9f;
  glass.ior = 1.5f;
  s.materials.push_back(glass);
  Mesh ground;
  ground.positions = {place({-4, 0, -4}),    place({-4, 0, 4}),    place({4, 0, 4}),     place({4, 0, -4}),
                      place({-0.5, 0, 1.5}), place({0.5, 0, 1.5}), place({0, 1.25, 1.5})};
  ground.indices = {0, 1, 2, 0, 2, 3, 4, 5, 6};
  ground.objectId = 1;
  ground.positions.reserve(ground.positions.size() + 1);
  s.meshes.push_back(ground);
  Sphere a, b;
  a.center = place({-1, 1, 0});
  a.radius = float(scale);
  a.material = 1;
  a.objectId = 2;
  b.center = place({1.25, 0.625, 0.3125});
  b.radius = float(0.625 * scale);
  b.material = 2;
  b.objectId = 3;
  s.spheres = {a, b};
  Light l1, l2;
  l1.position = place({3, 5, 4});
  l1.intensity = 0.8f;
  l2.position = place({-4, 3, 3});
  l2.intensity = 0.4f;
  s.lights = {l1, l2};
  s.ambient = Color(0.1f);
  s.camera.position = place({0, 1.75, 6});
  s.camera.lookAt = place({0, 0.6875, 0});
  s.camera.width = width;
  s.camera.height = height;
  s.render.maxDepth = 5;
  return s;
}

std::string scaleTestSceneJson(double scale, const Vec3d& offset, int width, int height) {
  std::ostringstream j;
  j.precision(17);
  auto at = [&](Vec3d p) {
    const Vec3d q = p * scale + offset;
    std::ostringstream v;
    v.precision(17);
    v << "[" << q.x << "," << q.y << "," << q.z << "]";
    return v.str();
  };
  j << "{\"camera\":{\"position\":" << at({0, 1.75, 6}) << ",\"look_at\":" << at({0, 0.6875, 0})
    << ",\"width\":" << width << ",\"height\":" << height << "},"
    << "\"render\":{\"max_depth\":5},\"ambient\":[0.1,0.1,0.1],"
    << "\"lights\":[{\"position\":" << at({3, 5, 4}) << ",\"intensity\":0.8},{\"position\":" << at({-4, 3, 3})
    << ",\"intensity\":0.4}],"
    << "\"materials\":{\"mirror\":{\"ambient\":[0,0,0],\"diffuse\":[0.05,0.05,0.05],\"specular\":[0.5,0.5,0.5],"
    << "\"shininess\":200,\"reflect\":0.7},\"glass\":{\"ambient\":[0,0,0],\"diffuse\":[0,0,0],"
    << "\"specular\":[0.3,0.3,0.3],\"shininess\":200,\"transmit\":0.9,\"ior\":1.5}},"
    << "\"objects\":[{\"type\":\"quad\",\"vertices\":[" << at({-4, 0, -4}) << "," << at({-4, 0, 4}) << ","
    << at({4, 0, 4}) << "," << at({4, 0, -4}) << "]},"
    << "{\"type\":\"triangle\",\"vertices\":[" << at({-0.5, 0, 1.5}) << "," << at({0.5, 0, 1.5}) << ","
    << at({0, 1.25, 1.5}) << "]},"
    << "{\"type\":\"sphere\",\"center\":" << at({-1, 1, 0}) << ",\"radius\":" << scale << ",\"material\":\"mirror\"},"
    << "{\"type\":\"sphere\",\"center\":" << at({1.25, 0.625, 0.3125}) << ",\"radius\":" << 0.625 * scale
    << ",\"material\":\"glass\"}]}";
  return j.str();
}

}  // namespace lumina
