#pragma once
// A bare .obj rendered without a scene file: a camera framing its bounding box, a key
// light and a dim fill light, and its MTL materials (or the default grey).
#include <string>

#include "scene/obj_mesh.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

Scene loadBareObj(const std::string& path, Warnings& warnings, const LoadOptions& options = {});

// Places the camera to frame `bounds` (already in camera.width/height aspect) and
// returns a key + fill light rig for it. Used for bare OBJs and JSON scenes without lights.
void frameBounds(const Bounds3f& bounds, Camera& camera);
std::vector<Light> defaultLightRig(const Camera& camera);

// Sets the image size (checked by validateResolution, `where` naming the option); an
// auto-framed camera and its light rig are framed again for the new aspect ratio.
void resizeFrame(Scene& scene, int width, int height, const std::string& where);

}  // namespace lumina
