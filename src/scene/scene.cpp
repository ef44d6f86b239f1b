#include "scene/scene.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <unordered_map>
#include <utility>

#include "math/transform.h"
#include "util/error.h"

namespace lumina {

Material defaultMaterial() {
  Material m;
  m.name = "default";
  m.ambient = {0.7f, 0.7f, 0.7f};
  m.diffuse = {0.7f, 0.7f, 0.7f};
  m.specular = {0.2f, 0.2f, 0.2f};
  m.shininess = 32.f;
  return m;
}

bool Scene::hasMaps() const {
  for (const Material& m : materials)
    for (const TextureMap& map : m.maps)
      if (!map.empty()) return true;
  return false;
}

bool Scene::hasEmitters() const {
  std::vector<uint8_t> emits(materials.size());
  bool any = false;
  for (size_t i = 0; i < materials.size(); ++i) any = any || (emits[i] = materials[i].emits());
  if (!any) return false;
  for (const Mesh& m : meshes) {
    if (m.triangleMaterials.empty() ? emits[m.material] : false) return true;
    for (uint32_t t : m.triangleMaterials)
      if (emits[t]) return true;
  }
  return false;
}

bool Scene::meshCuts(const Mesh& mesh) const {
  if (mesh.triangleMaterials.empty()) return materials[mesh.material].cutout();
  std::vector<uint8_t> seen(materials.size(), 0);
  for (uint32_t m : mesh.triangleMaterials) {
    if (seen[m]) continue;
    seen[m] = 1;
    if (materials[m].cutout()) return true;
  }
  return false;
}

size_t Scene::triangleCount() const {
  size_t n = 0;
  for (const Mesh& m : meshes) n += m.triangleCount();
  for (const Mesh& m : prototypes) n += m.triangleCount();
  return n;
}

size_t Scene::instancedTriangleCount() const {
  size_t n = 0;
  for (const Instance& i : instances) n += prototypes[i.prototype].triangleCount();
  return n;
}

void Scene::triangle(uint32_t geomId, uint32_t primId, Vec3f out[3]) const {
  const Mesh& m = meshOf(geomId);
  const uint32_t* idx = &m.indices[3 * size_t(primId)];
  for (int k = 0; k < 3; ++k) out[k] = m.positions[idx[k]];
  if (isInstance(geomId)) {
    const Transform& xf = instanceOf(geomId).toWorld;
    for (int k = 0; k < 3; ++k) out[k] = Vec3f(xf.point(Vec3d(out[k])));
  }
}

namespace {

// Meshes of millions of vertices are walked a block per task: on one thread such a pass
// was tens of milliseconds of the load (and a bare OBJ's framing walks them twice).
constexpr size_t kVertexBlock = 1 << 16;

Bounds3f boundsOf(const std::vector<Vec3f>& points) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), kVertexBlock), Bounds3f{},
      [&](const tbb::blocked_range<size_t>& r, Bounds3f b) {
        for (size_t i = r.begin(); i != r.end(); ++i) b.extend(points[i]);
        return b;
      },
      [](Bounds3f a, const Bounds3f& b) {
        a.extend(b);
        return a;
      });
}

}  // namespace

Bounds3f Scene::bounds() const {
  Bounds3f b;
  for (const Mesh& m : meshes) b.extend(boundsOf(m.positions));
  for (const Sphere& s : spheres) {
    b.extend(s.center - Vec3f(s.radius));
    b.extend(s.center + Vec3f(s.radius));
  }
  for (const Instance& inst : instances) {
    const Bounds3f p = boundsOf(prototypes[inst.prototype].positions);
    for (int c = 0; c < 8; ++c)  // the prototype box's corners, placed
      b.extend(
          Vec3f(inst.toWorld.point(Vec3d(c & 1 ? p.hi.x : p.lo.x, c & 2 ? p.hi.y : p.lo.y, c & 4 ? p.hi.z : p.lo.z))));
  }
  return b;
}

}  // namespace lumina

namespace lumina {

std::vector<uint32_t> Scene::addObjectNames(const std::vector<std::string>& names) {
  std::unordered_map<std::string, uint32_t> index;
  for (uint32_t i = 0; i < objectNames.size(); ++i) index.emplace(objectNames[i], i);
  std::vector<uint32_t> out;
  out.reserve(names.size());
  for (const std::string& n : names) {
    const auto [it, added] = index.emplace(n, uint32_t(objectNames.size()));
    if (added) objectNames.push_back(n);
    out.push_back(it->second);
  }
  return out;
}

void TriangleRuns::append(uint32_t start, uint32_t id) {
  close(start);  // an empty last run: this one replaces it
  if (!ids.empty() && ids.back() == id) return;
  first.push_back(start);
  ids.push_back(id);
}

void TriangleRuns::close(uint32_t count) {
  if (!first.empty() && first.back() == count) {
    first.pop_back();
    ids.pop_back();
  }
}

uint32_t TriangleRuns::at(size_t tri) const {
  const auto after = std::upper_bound(first.begin(), first.end(), tri);
  return ids[size_t(after - first.begin()) - 1];
}

namespace {

bool degenerate(const Mesh& mesh, size_t t) {
  const Vec3d a(mesh.positions[mesh.indices[3 * t]]);
  const Vec3d b(mesh.positions[mesh.indices[3 * t + 1]]);
  const Vec3d c(mesh.positions[mesh.indices[3 * t + 2]]);
  const Vec3d n = cross(b - a, c - a);
  return n.x == 0 && n.y == 0 && n.z == 0;
}

}  // namespace

bool allFinite(const std::vector<Vec3f>& points) {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, points.size(), kVertexBlock), true,
      [&](const tbb::blocked_range<size_t>& r, bool ok) {
        for (size_t i = r.begin(); ok && i != r.end(); ++i) ok = isFinite(points[i]);
        return ok;
      },
      [](bool a, bool b) { return a && b; });
}

size_t removeDegenerateTriangles(Mesh& mesh) {
  // Most meshes have none: found in parallel, the serial compaction starts at the first.
  const size_t first = tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, mesh.triangleCount(), kVertexBlock), mesh.triangleCount(),
      [&](const tbb::blocked_range<size_t>& r, size_t found) {
        for (size_t t = r.begin(); t != r.end() && t < found; ++t)
          if (degenerate(mesh, t)) return t;
        return found;
      },
      [](size_t a, size_t b) { return std::min(a, b); });
  if (first == mesh.triangleCount()) return 0;
  size_t kept = 0, removed = 0;
  const bool perTriangle = !mesh.triangleMaterials.empty(), named = !mesh.triangleNames.empty();
  // The name runs start where as many triangles were kept as before their old start.
  TriangleRuns names;
  size_t run = 0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (; named && run < mesh.triangleNames.first.size() && mesh.triangleNames.first[run] == t; ++run)
      names.append(uint32_t(kept), mesh.triangleNames.ids[run]);
    if (t >= first && degenerate(mesh, t)) {
      ++removed;
      continue;
    }
    for (int k = 0; k < 3; ++k) mesh.indices[3 * kept + k] = mesh.indices[3 * t + k];
    if (perTriangle) mesh.triangleMaterials[kept] = mesh.triangleMaterials[t];
    ++kept;
  }
  mesh.indices.resize(3 * kept);
  if (perTriangle) mesh.triangleMaterials.resize(kept);
  if (named) {
    names.close(uint32_t(kept));  // a last run whose triangles all went
    mesh.triangleNames = std::move(names);
  }
  return removed;
}

void applyTransform(Mesh& mesh, const Transform& xf) {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, mesh.positions.size(), kVertexBlock),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i)
                        mesh.positions[i] = Vec3f(xf.point(Vec3d(mesh.positions[i])));
                    });
  for (Vec3f& nrm : mesh.normals) {
    const Vec3d v(nrm);
    if (dot(v, v) > 0) nrm = Vec3f(xf.normal(v));
  }
  // A mirroring transform flips the winding; swap two corners so the geometric normal
  // keeps facing the same side as before (and as the shading normals).
  if (xf.determinant() < 0)
    for (size_t t = 0; t < mesh.triangleCount(); ++t) std::swap(mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]);
}

void rebaseNearCamera(Scene& scene) {
  const Vec3d shift(scene.camera.position);
  auto move = [&](Vec3f& p) { p = Vec3f(Vec3d(p) - shift); };
  for (Mesh& m : scene.meshes)
    for (Vec3f& p : m.positions) move(p);
  for (Sphere& s : scene.spheres) move(s.center);
  for (Instance& i : scene.instances)
    for (int r = 0; r < 3; ++r) i.toWorld.m[r][3] -= shift[r];
  for (Light& l : scene.lights)
    if (l.type == LightType::Point) move(l.position);
  move(scene.camera.position);
  move(scene.camera.lookAt);
  scene.origin = scene.origin + shift;
}

void validateResolution(long long width, long long height, const std::string& where) {
  if (width < 1 || height < 1) throw InputError(where, "resolution must be at least 1x1");
  if (width > SceneLimits::kMaxDimension || height > SceneLimits::kMaxDimension ||
      width * height > SceneLimits::kMaxPixels)
    throw InputError(where, "resolution " + std::to_string(width) + "x" + std::to_string(height) +
                                " is too large (at most " + std::to_string(SceneLimits::kMaxDimension) +
                                " per side and " + std::to_string(SceneLimits::kMaxPixels) + " pixels)");
}

}  // namespace lumina
