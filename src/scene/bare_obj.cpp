#include "scene/bare_obj.h"

#include <cmath>

#include "scene/obj_mesh.h"

namespace lumina {

namespace {
struct CameraBasis {
  Vec3f forward, right, up;
};
CameraBasis basisOf(const Camera& c) {
  CameraBasis b;
  b.forward = normalize(c.lookAt - c.position);
  b.right = normalize(cross(b.forward, c.up));
  b.up = cross(b.right, b.forward);
  return b;
}
}  // namespace

void frameBounds(const Bounds3f& bounds, Camera& camera) {
  // Three-quarter view from the front (+Z), slightly right and above, as model viewers
  // open an OBJ; the bounding sphere fits the narrower of the two fields of view.
  const Vec3f center = bounds.center();
  const float radius = std::max(0.5f * length(bounds.diagonal()), 1e-30f);
  const float vfov = camera.fovDegrees * float(M_PI) / 180.f;
  const float aspect = float(camera.width) / float(camera.height);
  const float hfov = 2.f * std::atan(std::tan(0.5f * vfov) * aspect);
  const float halfAngle = 0.5f * std::min(vfov, hfov);
  const float distance = 1.1f * radius / std::sin(halfAngle);
  const Vec3f viewDir = normalize(Vec3f(0.35f, 0.3f, 1.f));
  camera.position = center + viewDir * distance;
  camera.lookAt = center;
  camera.up = {0, 1, 0};
}

std::vector<Light> defaultLightRig(const Camera& camera) {
  // Directional lights keep the rig independent of the scene's scale. The key comes
  // from above-left of the viewer, the fill (a quarter as bright) from lower right.
  const CameraBasis b = basisOf(camera);
  Light key;
  key.type = LightType::Directional;
  key.direction = -normalize(b.up * 1.0f - b.right * 0.6f - b.forward * 0.8f);
  key.intensity = 0.9f;
  Light fill;
  fill.type = LightType::Directional;
  fill.direction = -normalize(b.right * 0.8f - b.up * 0.2f - b.forward * 0.6f);
  fill.intensity = 0.25f;
  return {key, fill};
}

Scene loadBareObj(const std::string& path, Warnings& warnings, const LoadOptions& options) {
  Scene scene;
  scene.materials.push_back(defaultMaterial());
  ObjData data = readObj(path, warnings, options);
  scene.origin = data.anchor;  // render space starts at the model; the camera shift follows
  // A bare OBJ's parts are named by their o/g lines alone (no object above them).
  addObjToScene(std::move(data), path, "", std::nullopt, Transform(), 1, scene, warnings);
  frameBounds(scene.bounds(), scene.camera);
  scene.autoFramed = true;
  // The key-and-fill rig only for a model that does not light itself (MTL Ke).
  if (!scene.hasEmitters()) scene.lights = defaultLightRig(scene.camera);
  return scene;
}

void resizeFrame(Scene& scene, int width, int height, const std::string& where) {
  validateResolution(width, height, where);
  scene.camera.width = width;
  scene.camera.height = height;
  if (scene.autoFramed) {
    frameBounds(scene.bounds(), scene.camera);
    scene.lights = defaultLightRig(scene.camera);
  }
}

}  // namespace lumina
