#pragma once
// The scenes of the stability cases (check/stability.h), also written to scenes/stability/
// and used by tests: exact generated meshes, and the small Whitted scene the scale and
// translation cases move.
#include <string>

#include "math/vec.h"
#include "scene/scene.h"

namespace lumina {

Mesh icosphere(int subdivisions, float radius, bool smoothNormals);
Mesh cube(float halfSize);
// A small test scene (ground, two spheres, a triangle, two lights) scaled by `scale`
// and moved by `offset`, camera and lights with it.
Scene scaleTestScene(double scale, const Vec3d& offset, int width, int height);
// The same scene as JSON text, every coordinate written in full double precision, for the
// cases that go through the scene loader (offsets float cannot hold).
std::string scaleTestSceneJson(double scale, const Vec3d& offset, int width, int height);

}  // namespace lumina
