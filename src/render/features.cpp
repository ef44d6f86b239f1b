#include "render/features.h"

#include "render/emitters.h"

namespace lumina {

namespace {
bool isBlack(const Color& c) {
  return c.x <= 0.f && c.y <= 0.f && c.z <= 0.f;
}
}  // namespace

Features analyzeFeatures(const Scene& scene, const AovSet& aovs, const Emitters* emitters) {
  Features f;
  f.aovs = aovs;
  // Only materials some primitive uses count; an unused glass material costs nothing.
  std::vector<uint8_t> used(scene.materials.size(), 0);
  for (const Mesh& m : scene.meshes) {
    if (m.triangleMaterials.empty()) used[m.material] = 1;
    for (uint32_t id : m.triangleMaterials) used[id] = 1;
  }
  for (const Sphere& s : scene.spheres) used[s.material] = 1;
  for (const Mesh& m : scene.prototypes) {
    if (m.triangleMaterials.empty()) used[m.material] = 1;
    for (uint32_t id : m.triangleMaterials) used[id] = 1;
  }

  bool anyLit = false;  // a light can only contribute to diffuse or specular surfaces
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    if (!used[i]) continue;
    const Material& m = scene.materials[i];
    const bool recurse = scene.render.maxDepth > 0;
    f.reflection = f.reflection || (recurse && m.reflect > 0.f);
    f.refraction = f.refraction || (recurse && m.transmit > 0.f);
    anyLit = anyLit || !isBlack(m.diffuse) || !isBlack(m.specular);
    f.cutouts = f.cutouts || m.cutout();
    f.textures = f.textures || m.textured() || m.cutout();
  }
  if (anyLit) f.emitterTriangles = emitters ? emitters->triangles() : Emitters(scene).triangles();
  for (const Light& l : scene.lights) {
    const bool active = anyLit && l.intensity > 0.f && !isBlack(l.color);
    f.lightActive.push_back(active);
    f.activeLights += active;
  }
  return f;
}

std::vector<std::string> Features::describe(const Scene& scene) const {
  auto onOff = [](bool b) { return b ? "on " : "off"; };
  std::vector<std::string> lines;
  lines.push_back(std::string("primary rays        on "));
  lines.push_back(std::string("shadow rays         ") + onOff(shadows()) + "  (" + std::to_string(activeLights) +
                  " of " + std::to_string(scene.lights.size()) + " lights can contribute)");
  lines.push_back(std::string("emitter rays        ") + onOff(emitterTriangles > 0) + "  (" +
                  std::to_string(emitterTriangles) + " emitting triangles, " +
                  std::to_string(scene.render.emitterSamples) + " samples per shading point)");
  lines.push_back(std::string("texture lookups     ") + onOff(textures) +
                  (cutouts ? "  (with cut-outs: Embree filter functions on their meshes)" : ""));
  lines.push_back(std::string("reflection rays     ") + onOff(reflection) +
                  (reflection ? "" : "  (no material reflects, or max_depth is 0)"));
  lines.push_back(std::string("refraction rays     ") + onOff(refraction) +
                  (refraction ? "" : "  (no material transmits, or max_depth is 0)"));
  std::string aovList;
  if (aovs.depth) aovList += " depth";
  if (aovs.normal) aovList += " normal";
  if (aovs.albedo) aovList += " albedo";
  if (aovs.object) aovList += " object";
  lines.push_back(std::string("AOV buffers         ") + onOff(aovs.any()) + (aovs.any() ? " " + aovList : ""));
  return lines;
}

}  // namespace lumina
