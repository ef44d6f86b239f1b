// tools/make-large-scene: many transformed copies of the real meshes in scenes/models,
// flattened into one OBJ (about 10 million triangles, a few hundred MB by default).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "math/transform.h"
#include "scene/obj_mesh.h"
#include "scene/obj_tinyobj.h"

using namespace lumina;

int main(int argc, char** argv) {
  std::string out = "out/large.obj", models = "scenes/models";
  size_t target = 10000000;
  CLI::App app{"Writes a large OBJ of the real meshes, tiled, for the large-scene benchmark"};
  app.add_option("--triangles", target, "About how many triangles")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--out", out, "OBJ file to write")->capture_default_str();
  app.add_option("--models", models, "Folder of the meshes to tile")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::vector<Mesh> meshes;
  for (const char* name : {"bunny.obj", "teapot.obj", "suzanne.obj"}) {
    Warnings w;
    ObjData d = parseObjTinyobj(models + "/" + name, w);
    // Normalize each model to a unit-sized box at the origin.
    Bounds3f b;
    for (const Vec3f& p : d.mesh.positions) b.extend(p);
    const float s = 1.f / maxComponent(b.diagonal());
    for (Vec3f& p : d.mesh.positions) p = (p - b.center()) * s;
    d.mesh.normals.clear();
    meshes.push_back(std::move(d.mesh));
  }
  FILE* f = std::fopen(out.c_str(), "wb");
  if (!f) {
    std::perror(out.c_str());
    return 1;
  }
  std::vector<char> buf(1 << 22);
  std::setvbuf(f, buf.data(), _IOFBF, buf.size());
  std::fprintf(f, "# %s: copies of scenes/models meshes, written by tools/make-large-scene\n", out.c_str());
  size_t triangles = 0, vertexBase = 1, copy = 0;
  const int side = int(std::ceil(std::cbrt(double(target) / 40000.0)));
  while (triangles < target) {
    const Mesh& m = meshes[copy % meshes.size()];
    const int gx = int(copy % size_t(side)), gy = int((copy / size_t(side)) % size_t(side)),
              gz = int(copy / size_t(side * side));
    const Transform xf = Transform::translate({1.5 * gx, 1.5 * gy, 1.5 * gz}) *
                         Transform::rotate({0.2, 1, 0.1}, double(copy * 37 % 360)) *
                         Transform::scale(Vec3d(0.8 + 0.4 * double(copy % 5) / 4.0));
    std::fprintf(f, "o copy%zu\n", copy);
    for (const Vec3f& p : m.positions) {
      const Vec3d q = xf.point(Vec3d(p));
      std::fprintf(f, "v %.6f %.6f %.6f\n", q.x, q.y, q.z);
    }
    for (size_t t = 0; t < m.triangleCount(); ++t)
      std::fprintf(f, "f %zu %zu %zu\n", vertexBase + m.indices[3 * t], vertexBase + m.indices[3 * t + 1],
                   vertexBase + m.indices[3 * t + 2]);
    vertexBase += m.positions.size();
    triangles += m.triangleCount();
    ++copy;
  }
  std::fclose(f);
  std::printf("%s: %zu triangles, %zu vertices, %zu copies\n", out.c_str(), triangles, vertexBase - 1, copy);
  return 0;
}
