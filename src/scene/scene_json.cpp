#include "scene/scene_json.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "math/transform.h"
#include "scene/bare_obj.h"
#include "scene/obj_mesh.h"
#include "scene/sandbox.h"

namespace lumina {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A string from the scene as it goes into a message: control characters escaped, so that
// every error and warning stays one line.
std::string printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else if ((unsigned char)c < 0x20 || c == 0x7f) {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[(unsigned char)c >> 4];
      out += hex[c & 15];
    } else {
      out += c;
    }
  }
  return out;
}

// A JSON value plus its JSON-pointer path, so every message can say exactly where.
class Node {
 public:
  Node(const json& value, std::string pointer, const std::string& file, Warnings& warnings)
      : value_(value), pointer_(std::move(pointer)), file_(file), warnings_(warnings) {}

  std::string where() const { return file_ + ": " + (pointer_.empty() ? "/" : pointer_); }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(where(), message); }

  const json& value() const { return value_; }
  bool has(const char* key) const { return value_.contains(key); }
  Node operator[](const char* key) const { return child(value_.at(key), pointer_ + "/" + key); }
  // A member whose key comes from the file (a material name): looked up as it is (it may
  // hold a NUL), named printably in the path.
  Node member(const std::string& key) const { return child(value_.at(key), pointer_ + "/" + printable(key)); }
  Node operator[](size_t i) const { return child(value_.at(i), pointer_ + "/" + std::to_string(i)); }

  void expectObject() const {
    if (!value_.is_object()) fail("expected an object, got " + typeName());
  }
  void expectArray() const {
    if (!value_.is_array()) fail("expected an array, got " + typeName());
  }
  // Warns once per key not in `known`: a typo must not silently change a render.
  void warnUnknownKeys(std::initializer_list<const char*> known) const {
    for (auto it = value_.begin(); it != value_.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) warnings_.add(where(), "unknown key \"" + printable(it.key()) + "\" ignored");
    }
  }

  double number() const {
    if (!value_.is_number()) fail("expected a number, got " + typeName());
    const double v = value_.get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double number(double lo, double hi) const {
    const double v = number();
    if (v < lo || v > hi) {
      std::ostringstream s;
      s << "value " << v << " out of range [" << lo << ", " << hi << "]";
      fail(s.str());
    }
    return v;
  }
  // A number kept as a float: beyond float's range it would become infinite.
  float single() const {
    const double v = number();
    if (std::fabs(v) > double(std::numeric_limits<float>::max())) {
      std::ostringstream s;
      s << "value " << v << " is out of single-precision range (magnitude at most 3.4e38)";
      fail(s.str());
    }
    return float(v);
  }
  long long integer(long long lo, long long hi) const {
    if (!value_.is_number_integer()) fail("expected an integer, got " + typeName());
    // Integers over 2^63 - 1 arrive unsigned; read as long long they would wrap negative.
    const bool huge = value_.is_number_unsigned() && value_.get<unsigned long long>() > (unsigned long long)hi;
    const long long v = huge ? hi : value_.get<long long>();
    if (huge || v < lo || v > hi)
      fail("value " + (huge ? std::to_string(value_.get<unsigned long long>()) : std::to_string(v)) +
           " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  std::string string() const {
    if (!value_.is_string()) fail("expected a string, got " + typeName());
    return value_.get<std::string>();
  }
  // A point, kept in double until the scene's origin is subtracted (see SceneParser).
  Vec3d vec3d() const {
    if (!value_.is_array() || value_.size() != 3) fail("expected an array of 3 numbers");
    return Vec3d((*this)[size_t(0)].number(), (*this)[1].number(), (*this)[2].number());
  }
  Vec3f vec3() const {
    if (!value_.is_array() || value_.size() != 3) fail("expected an array of 3 numbers");
    return Vec3f((*this)[size_t(0)].single(), (*this)[1].single(), (*this)[2].single());
  }
  Color color() const {
    const Vec3f c = vec3();
    if (c.x < 0 || c.y < 0 || c.z < 0) fail("colour components must not be negative");
    return c;
  }
  size_t size() const { return value_.size(); }

 private:
  Node child(const json& v, std::string p) const { return Node(v, std::move(p), file_, warnings_); }
  std::string typeName() const { return value_.type_name(); }

  const json& value_;
  std::string pointer_;
  const std::string& file_;
  Warnings& warnings_;
};

template <typename Fn>
void ifHas(const Node& n, const char* key, Fn&& fn) {
  if (n.has(key)) fn(n[key]);
}

// The camera, and in `origin` its position in double: the scene's render-space origin.
// Everything is stored relative to it (camera-relative rendering, see rebaseNearCamera),
// subtracted in double before anything is rounded to float.
void parseCamera(const Node& n, Camera& cam, Vec3d& origin) {
  n.expectObject();
  n.warnUnknownKeys({"position", "look_at", "up", "fov", "width", "height"});
  Vec3d position(cam.position), lookAt(cam.lookAt);
  ifHas(n, "position", [&](const Node& v) { position = v.vec3d(); });
  ifHas(n, "look_at", [&](const Node& v) { lookAt = v.vec3d(); });
  origin = position;
  cam.position = Vec3f(0.f);
  cam.lookAt = Vec3f(lookAt - position);
  ifHas(n, "up", [&](const Node& v) { cam.up = v.vec3(); });
  ifHas(n, "fov", [&](const Node& v) { cam.fovDegrees = float(v.number(1e-3, 179.0)); });
  ifHas(n, "width", [&](const Node& v) { cam.width = int(v.integer(1, SceneLimits::kMaxDimension)); });
  ifHas(n, "height", [&](const Node& v) { cam.height = int(v.integer(1, SceneLimits::kMaxDimension)); });
  const Vec3f view = cam.lookAt - cam.position;
  if (dot(view, view) == 0.f) (n.has("look_at") ? n["look_at"] : n).fail("look_at equals position");
  if (dot(cam.up, cam.up) == 0.f) n["up"].fail("up vector is zero");
  if (length(cross(normalize(view), normalize(cam.up))) < 1e-6f)
    (n.has("up") ? n["up"] : n).fail("up is parallel to the viewing direction");
}

void parseRender(const Node& n, RenderSettings& r, Warnings& warnings) {
  n.expectObject();
  n.warnUnknownKeys({"spp", "max_depth", "background", "tile_size", "emitter_samples", "target_error", "min_spp"});
  ifHas(n, "emitter_samples", [&](const Node& v) { r.emitterSamples = int(v.integer(1, 4096)); });
  ifHas(n, "spp", [&](const Node& v) { r.spp = int(v.integer(1, SceneLimits::kMaxSpp)); });
  ifHas(n, "target_error", [&](const Node& v) {
    r.targetError = v.single();
    if (!(r.targetError > 0.f)) v.fail("must be a positive number");
  });
  ifHas(n, "min_spp", [&](const Node& v) { r.minSpp = int(v.integer(1, SceneLimits::kMaxSpp)); });
  ifHas(n, "max_depth", [&](const Node& v) {
    r.maxDepth = int(v.integer(0, 1000000));
    if (r.maxDepth > SceneLimits::kMaxDepth) {
      warnings.add(v.where(),
                   "max_depth " + std::to_string(r.maxDepth) + " clamped to " + std::to_string(SceneLimits::kMaxDepth));
      r.maxDepth = SceneLimits::kMaxDepth;
    }
  });
  ifHas(n, "background", [&](const Node& v) { r.background = v.color(); });
  ifHas(n, "tile_size", [&](const Node& v) { r.tileSize = int(v.integer(1, 4096)); });
}

Light parseLight(const Node& n, const Vec3d& origin) {
  n.expectObject();
  Light l;
  const std::string type = n.has("type") ? n["type"].string() : "point";
  if (type == "point") {
    n.warnUnknownKeys({"type", "position", "color", "intensity", "falloff"});
    ifHas(n, "position", [&](const Node& v) { l.position = Vec3f(v.vec3d() - origin); });
    ifHas(n, "falloff", [&](const Node& v) {
      if (v.value().is_string()) {
        const std::string f = v.string();
        if (f == "none")
          l.falloff = {1, 0, 0};
        else if (f == "linear")
          l.falloff = {0, 1, 0};
        else if (f == "quadratic" || f == "inverse_square")
          l.falloff = {0, 0, 1};
        else
          v.fail("unknown falloff \"" + printable(f) + "\" (none, linear, quadratic, or [c, l, q])");
      } else {
        l.falloff = v.vec3();
        if (l.falloff.x < 0 || l.falloff.y < 0 || l.falloff.z < 0 || l.falloff.x + l.falloff.y + l.falloff.z == 0)
          v.fail("falloff coefficients must be non-negative and not all zero");
      }
    });
  } else if (type == "directional") {
    n.warnUnknownKeys({"type", "direction", "color", "intensity"});
    l.type = LightType::Directional;
    ifHas(n, "direction", [&](const Node& v) {
      const Vec3f d = v.vec3();
      if (dot(d, d) == 0.f) v.fail("direction is zero");
      l.direction = normalize(d);
    });
  } else {
    n["type"].fail("unknown light type \"" + printable(type) + "\" (point, directional)");
  }
  ifHas(n, "color", [&](const Node& v) { l.color = v.color(); });
  ifHas(n, "intensity", [&](const Node& v) { l.intensity = float(v.number(0.0, 1e30)); });
  return l;
}

// A map key's value: a file name, or {"file", "scale": [u,v], "offset": [u,v], "clamp",
// "channel"}. `resolve` checks the name (sandbox, printable) and makes it a path.
template <typename Resolve>
TextureMap parseTextureMap(const Node& v, Resolve&& resolve) {
  TextureMap map;
  if (v.value().is_string()) {
    map.file = resolve(v);
    return map;
  }
  v.expectObject();
  v.warnUnknownKeys({"file", "scale", "offset", "clamp", "channel", "strength"});
  if (!v.has("file")) v.fail("a texture map needs \"file\"");
  map.file = resolve(v["file"]);
  auto pair = [](const Node& n, float* out) {
    if (!n.value().is_array() || n.size() != 2) n.fail("expected an array of 2 numbers");
    out[0] = n[size_t(0)].single();
    out[1] = n[1].single();
  };
  ifHas(v, "scale", [&](const Node& n) { pair(n, map.scale); });
  ifHas(v, "strength", [&](const Node& n) { map.bumpMultiplier = n.single(); });  // MTL -bm
  ifHas(v, "offset", [&](const Node& n) { pair(n, map.offset); });
  ifHas(v, "clamp", [&](const Node& n) {
    if (!n.value().is_boolean()) n.fail("expected true or false");
    map.clamp = n.value().get<bool>();
  });
  ifHas(v, "channel", [&](const Node& n) {
    const std::string c = n.string();
    if (c == "r")
      map.channel = 0;
    else if (c == "g")
      map.channel = 1;
    else if (c == "b")
      map.channel = 2;
    else if (c == "a")
      map.channel = 3;
    else if (c != "luminance")
      n.fail("channel must be r, g, b, a or luminance");
  });
  return map;
}

template <typename Resolve>
Material parseMaterial(const Node& n, const std::string& name, Resolve&& resolve) {
  n.expectObject();
  n.warnUnknownKeys({"ambient", "diffuse", "specular", "shininess", "reflect", "transmit", "ior", "filter", "opacity",
                     "emission", "ambient_map", "diffuse_map", "specular_map", "shininess_map", "opacity_map",
                     "bump_map", "normal_map"});
  Material m;
  m.name = name;
  m.ambient = m.diffuse = Color(0.7f);  // overridden below; ambient follows diffuse by default
  ifHas(n, "diffuse", [&](const Node& v) { m.diffuse = v.color(); });
  m.ambient = m.diffuse;
  ifHas(n, "ambient", [&](const Node& v) { m.ambient = v.color(); });
  ifHas(n, "specular", [&](const Node& v) { m.specular = v.color(); });
  ifHas(n, "shininess", [&](const Node& v) { m.shininess = float(v.number(0.0, 1e6)); });
  ifHas(n, "reflect", [&](const Node& v) { m.reflect = float(v.number(0.0, 1.0)); });
  ifHas(n, "transmit", [&](const Node& v) { m.transmit = float(v.number(0.0, 1.0)); });
  ifHas(n, "ior", [&](const Node& v) { m.ior = float(v.number(1e-3, 100.0)); });
  ifHas(n, "filter", [&](const Node& v) { m.filter = v.color(); });
  ifHas(n, "opacity", [&](const Node& v) { m.opacity = float(v.number(0.0, 1.0)); });
  ifHas(n, "emission", [&](const Node& v) { m.emission = v.color(); });
  const std::pair<const char*, MapSlot> maps[] = {
      {"ambient_map", MapSlot::Ambient},     {"diffuse_map", MapSlot::Diffuse}, {"specular_map", MapSlot::Specular},
      {"shininess_map", MapSlot::Shininess}, {"opacity_map", MapSlot::Opacity}, {"bump_map", MapSlot::Bump},
      {"normal_map", MapSlot::Normal}};
  // Not a structured binding: C++17 lambdas cannot capture one (clang, which builds the
  // fuzzers, refuses it; GCC accepts it as an extension).
  for (const auto& entry : maps) {
    const MapSlot slot = entry.second;
    ifHas(n, entry.first, [&](const Node& v) { m.map(slot) = parseTextureMap(v, resolve); });
  }
  return m;
}

Transform parseMeshTransform(const Node& n) {
  Transform s, r, t;
  ifHas(n, "scale", [&](const Node& v) {
    Vec3f k = v.value().is_array() ? v.vec3() : Vec3f(v.single());
    if (k.x == 0 || k.y == 0 || k.z == 0) v.fail("scale must not be zero");
    s = Transform::scale(Vec3d(k));
  });
  ifHas(n, "rotate", [&](const Node& v) {
    if (!v.value().is_array() || v.size() != 4) v.fail("expected [axis x, axis y, axis z, degrees]");
    const Vec3d axis(v[size_t(0)].number(), v[1].number(), v[2].number());
    if (dot(axis, axis) == 0) v.fail("rotation axis is zero");
    r = Transform::rotate(axis, v[3].number());
  });
  ifHas(n, "translate", [&](const Node& v) { t = Transform::translate(v.vec3d()); });
  return t * r * s;  // scale, then rotate, then translate
}

class SceneParser {
 public:
  SceneParser(const std::string& path, Warnings& warnings, const LoadOptions& options)
      : path_(path), warnings_(warnings), options_(options) {
    baseDir_ = fs::path(path).parent_path();
  }

  Scene parse(const json& root) {
    Node n(root, "", path_, warnings_);
    n.expectObject();
    n.warnUnknownKeys({"comment", "camera", "render", "ambient", "lights", "materials", "objects"});
    Scene scene;
    scene.materials.push_back(defaultMaterial());
    scene.origin = Vec3d(scene.camera.position);  // the default camera's, unless given
    scene.camera.lookAt = Vec3f(Vec3d(scene.camera.lookAt) - scene.origin);
    scene.camera.position = Vec3f(0.f);
    ifHas(n, "camera", [&](const Node& v) {
      scene.camera = Camera{};
      parseCamera(v, scene.camera, scene.origin);
    });
    origin_ = scene.origin;
    ifHas(n, "render", [&](const Node& v) { parseRender(v, scene.render, warnings_); });
    ifHas(n, "ambient", [&](const Node& v) { scene.ambient = v.color(); });
    validateResolution(scene.camera.width, scene.camera.height, path_ + ": /camera");
    ifHas(n, "materials", [&](const Node& v) {
      v.expectObject();
      for (auto it = v.value().begin(); it != v.value().end(); ++it) {
        const std::string name = it.key();
        namedMaterials_[name] = uint32_t(scene.materials.size());
        scene.materials.push_back(parseMaterial(
            v.member(name), name, [&](const Node& f) { return (baseDir_ / fileName(f)).lexically_normal().string(); }));
      }
    });
    if (!n.has("objects")) n.fail("missing \"objects\": a scene needs geometry");
    const Node objects = n["objects"];
    objects.expectArray();
    for (size_t i = 0; i < objects.size(); ++i) parseObject(objects[i], uint32_t(i + 1), scene);
    if (scene.triangleCount() == 0 && scene.spheres.empty() && scene.instances.empty())
      objects.fail("scene has no usable geometry");
    if (n.has("lights")) {
      const Node lights = n["lights"];
      lights.expectArray();
      for (size_t i = 0; i < lights.size(); ++i) scene.lights.push_back(parseLight(lights[i], origin_));
    } else if (!scene.hasEmitters()) {
      scene.lights = defaultLightRig(scene.camera);  // no lights given and none emitted
    }
    return scene;
  }

 private:
  uint32_t materialRef(const Node& obj) {
    if (!obj.has("material")) return 0;
    const Node v = obj["material"];
    const std::string name = v.string();
    auto it = namedMaterials_.find(name);
    if (it == namedMaterials_.end()) v.fail("material \"" + printable(name) + "\" is not defined in /materials");
    return it->second;
  }

  // An OBJ named by the scene: it goes into messages as it is, so it must be printable.
  std::string fileName(const Node& v) const {
    const std::string name = v.string();
    if (printable(name) != name) v.fail("file name \"" + printable(name) + "\" has a control character");
    const std::string refused = sandboxViolation(name, baseDir_, options_.sandboxRoot);
    if (!refused.empty()) v.fail(refused);
    return name;
  }

  void addTriangles(const Node& obj, std::vector<Vec3f> vertices, uint32_t objectId, uint32_t nameId, Scene& scene) {
    Mesh mesh;
    mesh.name = "object " + std::to_string(objectId);
    mesh.nameId = nameId;
    mesh.positions = std::move(vertices);
    for (uint32_t i = 2; i < mesh.positions.size(); ++i) mesh.indices.insert(mesh.indices.end(), {0, i - 1, i});
    mesh.material = materialRef(obj);
    mesh.objectId = objectId;
    if (obj.has("normals")) {
      const Node nv = obj["normals"];
      if (!nv.value().is_array() || nv.size() != mesh.positions.size()) nv.fail("expected one normal per vertex");
      for (size_t k = 0; k < nv.size(); ++k) mesh.normals.push_back(nv[k].vec3());
    }
    if (obj.has("uvs")) {
      const Node uv = obj["uvs"];
      if (!uv.value().is_array() || uv.size() != mesh.positions.size()) uv.fail("expected one [u, v] per vertex");
      for (size_t k = 0; k < uv.size(); ++k) {
        const Node c = uv[k];
        if (!c.value().is_array() || c.size() != 2) c.fail("expected an array of 2 numbers");
        mesh.uvs.push_back({c[size_t(0)].single(), c[1].single()});
      }
    } else if (mesh.positions.size() == 4) {
      mesh.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // a quad's corners, in order: the unit square
    }
    const size_t removed = removeDegenerateTriangles(mesh);
    if (removed) {
      warnings_.add(obj.where(), "zero-area triangle skipped");
      scene.stats.skippedDegenerateTriangles += removed;
    }
    if (mesh.triangleCount()) scene.meshes.push_back(std::move(mesh));
  }

  std::vector<Vec3f> vertexList(const Node& obj, size_t count) {
    if (!obj.has("vertices")) obj.fail("missing \"vertices\"");
    const Node v = obj["vertices"];
    if (!v.value().is_array() || v.size() != count) v.fail("expected an array of " + std::to_string(count) + " points");
    std::vector<Vec3f> pts;
    for (size_t k = 0; k < count; ++k) {
      pts.push_back(Vec3f(v[k].vec3d() - origin_));
      if (!isFinite(pts.back())) v[k].fail("out of single-precision range once relative to the camera");
    }
    return pts;
  }

  // An object's Cryptomatte name: its "name", or by default its OBJ file's stem for
  // meshes and instances and "<type><position>" ("sphere3") for the rest.
  std::string objectName(const Node& obj, const std::string& type, uint32_t objectId) {
    if (obj.has("name")) {
      const std::string name = obj["name"].string();
      if (name.empty()) obj["name"].fail("must not be empty");
      return name;
    }
    if ((type == "mesh" || type == "instances") && obj.has("file"))
      return fs::path(obj["file"].string()).stem().string();
    return type + std::to_string(objectId);
  }

  void parseObject(const Node& obj, uint32_t objectId, Scene& scene) {
    obj.expectObject();
    if (!obj.has("type")) obj.fail("missing \"type\" (sphere, triangle, quad, mesh, instances)");
    const std::string type = obj["type"].string();
    const std::string name = objectName(obj, type, objectId);
    if (type == "sphere") {
      obj.warnUnknownKeys({"type", "name", "center", "radius", "material"});
      Sphere s;
      ifHas(obj, "center", [&](const Node& v) {
        s.center = Vec3f(v.vec3d() - origin_);
        if (!isFinite(s.center)) v.fail("out of single-precision range once relative to the camera");
      });
      ifHas(obj, "radius", [&](const Node& v) {
        s.radius = v.single();
        if (!(s.radius > 0)) v.fail("radius must be positive");
      });
      s.material = materialRef(obj);
      s.objectId = objectId;
      s.nameId = scene.addObjectName(name);
      scene.spheres.push_back(s);
    } else if (type == "triangle") {
      obj.warnUnknownKeys({"type", "name", "vertices", "normals", "uvs", "material"});
      addTriangles(obj, vertexList(obj, 3), objectId, scene.addObjectName(name), scene);
    } else if (type == "quad") {
      obj.warnUnknownKeys({"type", "name", "vertices", "normals", "uvs", "material"});
      addTriangles(obj, vertexList(obj, 4), objectId, scene.addObjectName(name), scene);
    } else if (type == "mesh") {
      obj.warnUnknownKeys({"type", "name", "file", "translate", "scale", "rotate", "material"});
      if (!obj.has("file")) obj.fail("missing \"file\"");
      const fs::path file = baseDir_ / fileName(obj["file"]);
      const Transform xf = parseMeshTransform(obj);
      const std::optional<uint32_t> material =
          obj.has("material") ? std::optional<uint32_t>(materialRef(obj)) : std::nullopt;
      addObjToScene(readObj(file.string(), warnings_, options_), file.string(), name, material, xf, objectId, scene,
                    warnings_);
    } else if (type == "instances") {
      obj.warnUnknownKeys({"type", "name", "file", "material", "transforms", "grid"});
      if (!obj.has("file")) obj.fail("missing \"file\"");
      const fs::path file = baseDir_ / fileName(obj["file"]);
      const std::optional<uint32_t> material =
          obj.has("material") ? std::optional<uint32_t>(materialRef(obj)) : std::nullopt;
      std::vector<Transform> placements;
      if (obj.has("transforms")) {
        const Node list = obj["transforms"];
        list.expectArray();
        for (size_t k = 0; k < list.size(); ++k) {
          list[k].expectObject();
          list[k].warnUnknownKeys({"translate", "scale", "rotate"});
          placements.push_back(parseMeshTransform(list[k]));
        }
      }
      if (obj.has("grid")) {
        const Node g = obj["grid"];
        g.expectObject();
        g.warnUnknownKeys({"count", "spacing", "origin", "rotate_step", "scale"});
        if (!g.has("count")) g.fail("missing \"count\" ([nx, ny, nz])");
        const Node count = g["count"];
        if (!count.value().is_array() || count.size() != 3) count.fail("expected [nx, ny, nz]");
        const long long nx = count[size_t(0)].integer(1, 10000), ny = count[1].integer(1, 10000),
                        nz = count[2].integer(1, 10000);
        if (nx * ny * nz > 1000000) count.fail("more than 1,000,000 instances");
        const Vec3d spacing = g.has("spacing") ? g["spacing"].vec3d() : Vec3d(1.0);
        const Vec3d origin = g.has("origin") ? g["origin"].vec3d() : Vec3d(0.0);
        const double step = g.has("rotate_step") ? g["rotate_step"].number() : 0.0;
        const double scale = g.has("scale") ? g["scale"].number(1e-30, 1e30) : 1.0;
        size_t k = 0;
        for (long long z = 0; z < nz; ++z)
          for (long long y = 0; y < ny; ++y)
            for (long long x = 0; x < nx; ++x, ++k) {
              const Vec3d at = origin + Vec3d(double(x) * spacing.x, double(y) * spacing.y, double(z) * spacing.z);
              placements.push_back(Transform::translate(at) * Transform::rotate({0, 1, 0}, step * double(k)) *
                                   Transform::scale(Vec3d(scale)));
            }
      }
      if (placements.empty()) obj.fail("needs \"transforms\" or \"grid\"");
      ObjData data = readObj(file.string(), warnings_, options_);
      // The prototype stays in its file's coordinates less its anchor; each placement
      // takes it there, to the world and to render space, composed in double.
      for (Transform& t : placements) t = Transform::translate(-origin_) * t * Transform::translate(data.anchor);
      for (const Transform& t : placements) {
        if (t.determinant() == 0) obj.fail("an instance transform is singular (zero scale)");
        for (int r = 0; r < 3; ++r)  // Embree takes the transform in float
          for (int c = 0; c < 4; ++c)
            if (!(std::fabs(t.m[r][c]) <= double(std::numeric_limits<float>::max())))
              obj.fail("an instance transform is out of single-precision range");
      }
      const size_t proto =
          addObjToScene(std::move(data), file.string(), name, material, Transform(), objectId, scene, warnings_, true);
      for (const Transform& t : placements) scene.instances.push_back({uint32_t(proto), t, objectId});
    } else {
      obj["type"].fail("unknown object type \"" + printable(type) + "\" (sphere, triangle, quad, mesh, instances)");
    }
  }

  std::string path_;
  fs::path baseDir_;
  Vec3d origin_{0, 0, 0};  // world position of render space's origin: the camera
  Warnings& warnings_;
  LoadOptions options_;
  std::map<std::string, uint32_t> namedMaterials_;
};

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Scene parseSceneJson(const std::string& text, const std::string& path, Warnings& warnings, const LoadOptions& options) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // Turn the byte offset into a line number for the message.
    const size_t upTo = std::min(text.size(), size_t(e.byte));
    const size_t line = 1 + size_t(std::count(text.begin(), text.begin() + long(upTo), '\n'));
    std::string what = e.what();
    const size_t colon = what.find("error: ");
    what = colon == std::string::npos ? what : what.substr(colon + 7);
    throw InputError(path + ":" + std::to_string(line), "malformed JSON: " + what);
  } catch (const json::exception& e) {  // e.g. number overflow: no position is known
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    throw InputError(path, "malformed JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
  }
  return SceneParser(path, warnings, options).parse(root);
}

Scene loadSceneJson(const std::string& path, Warnings& warnings, const LoadOptions& options) {
  return parseSceneJson(readFile(path), path, warnings, options);
}

}  // namespace lumina
