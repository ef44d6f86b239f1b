#include "render/texture.h"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>

#include "output/oiio_module.h"

namespace lumina {

namespace {

bool isColourSlot(MapSlot s) {
  return s == MapSlot::Ambient || s == MapSlot::Diffuse || s == MapSlot::Specular;
}

// The sRGB transfer function's inverse (IEC 61966-2-1), per channel.
float srgbToLinear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

constexpr float kCutoutThreshold = 0.5f;

bool holeAt(const void* context, const Mesh& mesh, uint32_t primId, float u, float v) {
  const auto* t = static_cast<const Textures*>(context);
  const uint32_t m = mesh.materialOf(primId);
  if (!t->cuts(m) || mesh.uvs.empty()) return false;
  return !t->opaque(m, meshUv(mesh, primId, u, v));
}

}  // namespace

struct Textures::ThreadInfos {
  tbb::enumerable_thread_specific<void*> perThread{nullptr};
};

void* Textures::threadInfo() const {
  void*& info = threads_->perThread.local();
  if (!info) info = api_->textureThreadCreate(system_);
  return info;
}

Textures::Textures(const Scene& scene, const TextureOptions& options, Warnings& warnings)
    : scene_(scene), maxMemoryMB_(options.maxMemoryMB), filter_(options.filter) {
  slots_.resize(scene.materials.size());
  flags_.assign(scene.materials.size(), 0);
  bool anyMap = false;
  for (const Material& m : scene.materials)
    for (const TextureMap& map : m.maps) anyMap = anyMap || !map.empty();
  if (!anyMap) return;
  try {
    api_ = &oiio();
  } catch (const std::exception& e) {
    warnings.add("textures", std::string(e.what()) + "; every material keeps its plain colour");
    return;
  }
  system_ = api_->textureSystemCreate(options.maxMemoryMB);
  threads_ = std::make_unique<ThreadInfos>();
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    for (size_t k = 0; k < kMapSlots; ++k) {
      const TextureMap& map = m.maps[k];
      if (map.empty()) continue;
      const MapSlot slot = MapSlot(k);
      TextureFileInfo info;
      std::string error;
      void* h = api_->textureHandle(system_, threadInfo(), map.file, &info, &error);
      const std::string what = std::string(mapSlotName(slot)) + " of material \"" + m.name + "\"";
      if (!h) {
        warnings.add(map.file, what + ": " + error + "; the plain colour is used");
        continue;
      }
      Slot& s = slots_[i][k];
      s.handle = h;
      s.map = &map;
      s.srgb = isColourSlot(slot) && info.integer;
      int channel = map.channel;
      if (channel >= info.channels) {
        warnings.add(map.file, what + ": has no channel " + std::to_string(channel) + "; its first is used");
        channel = 0;
      }
      if (isColourSlot(slot)) {
        s.firstChannel = channel >= 0 ? channel : 0;  // one channel: grey_to_rgb repeats it
      } else if (channel >= 0) {
        s.firstChannel = channel;
      } else if (slot == MapSlot::Opacity && (info.channels == 2 || info.channels == 4)) {
        s.firstChannel = info.channels - 1;  // the alpha channel
      } else {
        s.luminance = info.channels >= 3;
      }
      s.texel[0] = 1.f / float(std::max(1, info.width));
      s.texel[1] = 1.f / float(std::max(1, info.height));
      if (slot == MapSlot::Normal || slot == MapSlot::Bump) {
        s.firstChannel = std::max(0, map.channel);
        s.normals = slot == MapSlot::Normal || (info.channels >= 3 && map.channel < 0 && looksLikeNormalMap(s));
        if (s.normals && info.channels < 3) {
          warnings.add(map.file, what + ": a normal map needs three channels; not used");
          s = Slot{};
          continue;
        }
        s.luminance = !s.normals && info.channels >= 3 && map.channel < 0;
      }
      // Exporters often give map_Ka the map_Kd file: look it up once.
      for (size_t j = 0; j < k && isColourSlot(slot); ++j) {
        const Slot& o = slots_[i][j];
        const TextureMap& om = m.maps[j];
        if (o.handle == h && isColourSlot(MapSlot(j)) && om.scale[0] == map.scale[0] && om.scale[1] == map.scale[1] &&
            om.offset[0] == map.offset[0] && om.offset[1] == map.offset[1] && om.clamp == map.clamp &&
            om.channel == map.channel) {
          s.sameAs = int(j);
          break;
        }
      }
      flags_[i] |= slot == MapSlot::Opacity                           ? kCuts
                   : slot == MapSlot::Bump || slot == MapSlot::Normal ? kBends
                                                                      : kShades;
      ++usable_;
    }
  }
}

Textures::~Textures() {
  if (!system_) return;
  for (void* info : threads_->perThread)
    if (info) api_->textureThreadDestroy(system_, info);
  api_->textureSystemDestroy(system_);
}

bool Textures::lookup(const Slot& s, Vec2f uv, const UvFootprint& fp, bool closest, int channels, float* out) const {
  const TextureMap& map = *s.map;
  TextureQuery q;
  q.s = uv.u * map.scale[0] + map.offset[0];
  q.t = 1.f - (uv.v * map.scale[1] + map.offset[1]);  // vt has v up; t = 0 is the top row
  q.dsdx = fp.dudx * map.scale[0];
  q.dsdy = fp.dudy * map.scale[0];
  q.dtdx = -fp.dvdx * map.scale[1];
  q.dtdy = -fp.dvdy * map.scale[1];
  q.clamp = map.clamp;
  q.closest = closest;
  q.firstChannel = s.firstChannel;
  q.channels = channels;
  return api_->texture(system_, threadInfo(), s.handle, q, out);
}

float Textures::scalar(const Slot& s, Vec2f uv, const UvFootprint& fp, bool closest) const {
  float c[3] = {0.f, 0.f, 0.f};
  if (!lookup(s, uv, fp, closest, s.luminance ? 3 : 1, c)) return 1.f;
  return s.luminance ? 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2] : c[0];
}

void Textures::shade(uint32_t m, Vec2f uv, const UvFootprint& fp, ShadingValues& out) const {
  const Material& mat = scene_.materials[m];
  out = mat;
  const auto& slots = slots_[m];
  Color looked[3];  // per colour slot, once looked up (decoded)
  auto colour = [&](MapSlot slot, Color& target) {
    const Slot& s = slots[size_t(slot)];
    if (!s.handle) return;
    Color& value = looked[size_t(slot)];
    if (s.sameAs >= 0) {
      value = looked[size_t(s.sameAs)];
    } else {
      float c[3];
      if (!lookup(s, uv, fp, false, 3, c)) c[0] = c[1] = c[2] = 1.f;  // a read error: the plain colour
      if (s.map->channel >= 0) c[1] = c[2] = c[0];                    // -imfchan: one channel as grey
      if (s.srgb)
        for (float& x : c) x = srgbToLinear(std::clamp(x, 0.f, 1.f));
      value = {c[0], c[1], c[2]};
    }
    target = target * value;
  };
  colour(MapSlot::Ambient, out.ambient);
  colour(MapSlot::Diffuse, out.diffuse);
  colour(MapSlot::Specular, out.specular);
  if (const Slot& s = slots[size_t(MapSlot::Shininess)]; s.handle)
    out.shininess = std::max(0.f, mat.shininess * scalar(s, uv, fp, false));
}

bool Textures::looksLikeNormalMap(const Slot& s) const {
  // An 8 x 8 grid of texels: a tangent-space normal map averages about (0.5, 0.5, 1) and
  // is far from grey; a height map is grey (or one channel).
  double sum[3] = {0, 0, 0}, chroma = 0;
  const int n = 8;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float c[3] = {0, 0, 0};
      if (!lookup(s, {(x + 0.5f) / n, (y + 0.5f) / n}, UvFootprint{}, true, 3, c)) return false;
      for (int k = 0; k < 3; ++k) sum[k] += c[k];
      chroma += std::max(c[0], std::max(c[1], c[2])) - std::min(c[0], std::min(c[1], c[2]));
    }
  const double count = n * n;
  const double r = sum[0] / count, g = sum[1] / count, b = sum[2] / count;
  return b > 0.7 && std::fabs(r - 0.5) < 0.15 && std::fabs(g - 0.5) < 0.15 && chroma / count > 0.15;
}

bool Textures::bumpIsNormalMap(uint32_t m) const {
  return m < slots_.size() && slots_[m][size_t(MapSlot::Bump)].handle && slots_[m][size_t(MapSlot::Bump)].normals;
}

void Textures::bend(uint32_t m, Vec2f uv, const UvFootprint& fp, const Vec3f& dpdu, const Vec3f& dpdv, Vec3f& n) const {
  const Slot& normal = slots_[m][size_t(MapSlot::Normal)];
  const Slot& bump = slots_[m][size_t(MapSlot::Bump)];
  const Slot& s = normal.handle ? normal : bump;
  if (!s.handle) return;
  const float strength = s.map->bumpMultiplier;
  if (s.normals) {
    float c[3];
    if (!lookup(s, uv, fp, false, 3, c)) return;
    // The tangent frame: T along dp/du made orthogonal to n, B completing it on dp/dv's side.
    const Vec3f t0 = dpdu - n * dot(n, dpdu);
    const float tl = length(t0);
    if (!(tl > 0.f) || !std::isfinite(tl)) return;
    const Vec3f t = t0 / tl;
    Vec3f b = cross(n, t);
    if (dot(b, dpdv) < 0.f) b = -b;
    const Vec3f local((2.f * c[0] - 1.f) * strength, (2.f * c[1] - 1.f) * strength, 2.f * c[2] - 1.f);
    const Vec3f bent = t * local.x + b * local.y + n * local.z;
    const float len = length(bent);
    if (len > 0.f && std::isfinite(len)) n = bent / len;
    return;
  }
  // Height: finite differences over the footprint (at least a texel), as pbrt does.
  const float du = std::max(0.5f * (std::fabs(fp.dudx) + std::fabs(fp.dudy)), s.texel[0]);
  const float dv = std::max(0.5f * (std::fabs(fp.dvdx) + std::fabs(fp.dvdy)), s.texel[1]);
  const float h = scalar(s, uv, fp, false);
  const float dhdu = (scalar(s, {uv.u + du, uv.v}, fp, false) - h) / du * strength;
  const float dhdv = (scalar(s, {uv.u, uv.v + dv}, fp, false) - h) / dv * strength;
  const Vec3f pu = dpdu + n * dhdu, pv = dpdv + n * dhdv;
  Vec3f bent = cross(pu, pv);
  const float len = length(bent);
  if (!(len > 0.f) || !std::isfinite(len)) return;
  bent = bent / len;
  n = dot(bent, n) >= 0.f ? bent : -bent;
}

bool Textures::opaque(uint32_t m, Vec2f uv) const {
  const Slot& s = slots_[m][size_t(MapSlot::Opacity)];
  if (!s.handle) return true;
  return scene_.materials[m].opacity * scalar(s, uv, UvFootprint{}, true) >= kCutoutThreshold;
}

CutoutTest Textures::cutoutTest() const {
  for (uint8_t f : flags_)
    if (f & kCuts) return CutoutTest{this, holeAt};
  return {};
}

Textures::Memory Textures::memory() const {
  Memory m;
  m.limitMB = maxMemoryMB_;
  if (system_) api_->textureMemory(system_, &m.usedMB, &m.limitMB);
  return m;
}

Vec2f meshUv(const Mesh& mesh, uint32_t primId, float u, float v) {
  const uint32_t* idx = &mesh.indices[3 * size_t(primId)];
  const Vec2f& a = mesh.uvs[idx[0]];
  const Vec2f& b = mesh.uvs[idx[1]];
  const Vec2f& c = mesh.uvs[idx[2]];
  const float w = 1.f - u - v;
  return {a.u * w + b.u * u + c.u * v, a.v * w + b.v * u + c.v * v};
}

bool surfaceUv(const Scene& scene, const Hit& hit, const Vec3f& p, Vec2f& uv, Vec3f& dpdu, Vec3f& dpdv) {
  if (hit.geomId == scene.sphereGeom()) {
    // Longitude around +y from +x, latitude from the south pole: v = 1 at the top, as a
    // map's top row.
    const Sphere& s = scene.spheres[hit.primId];
    const Vec3f d = p - s.center;
    const float r = s.radius;
    const float rho = std::sqrt(d.x * d.x + d.z * d.z);
    const float phi = std::atan2(d.z, d.x);
    const float theta = std::acos(std::clamp(d.y / r, -1.f, 1.f));
    uv = {float(phi / (2.0 * M_PI) + 0.5), float(1.0 - theta / M_PI)};
    const float twoPi = float(2.0 * M_PI), pi = float(M_PI);
    dpdu = Vec3f(-d.z, 0.f, d.x) * twoPi;
    // dp/dtheta = (y x / rho, -rho, y z / rho); v = 1 - theta / pi.
    dpdv = rho > 0.f ? Vec3f(d.y * d.x / rho, -rho, d.y * d.z / rho) * -pi : Vec3f(0.f);
    return true;
  }
  const Mesh& mesh = scene.meshOf(hit.geomId);
  if (mesh.uvs.empty()) return false;
  const uint32_t* idx = &mesh.indices[3 * size_t(hit.primId)];
  const Vec2f& a = mesh.uvs[idx[0]];
  const Vec2f& b = mesh.uvs[idx[1]];
  const Vec2f& c = mesh.uvs[idx[2]];
  uv = meshUv(mesh, hit.primId, hit.u, hit.v);
  Vec3f v[3];
  scene.triangle(hit.geomId, hit.primId, v);
  // dp = dpdu du + dpdv dv along two edges (pbrt's triangle derivatives).
  const float du02 = a.u - c.u, dv02 = a.v - c.v, du12 = b.u - c.u, dv12 = b.v - c.v;
  const Vec3f dp02 = v[0] - v[2], dp12 = v[1] - v[2];
  const float det = du02 * dv12 - dv02 * du12;
  if (!(std::fabs(det) > 1e-12f)) {
    dpdu = dpdv = Vec3f(0.f);  // degenerate uvs: no footprint
    return true;
  }
  const float inv = 1.f / det;
  dpdu = (dp02 * dv12 - dp12 * dv02) * inv;
  dpdv = (dp12 * du02 - dp02 * du12) * inv;
  return true;
}

UvFootprint uvFootprint(const Vec3f& dpdu, const Vec3f& dpdv, const Vec3f& dpdx, const Vec3f& dpdy) {
  const float a00 = dot(dpdu, dpdu), a01 = dot(dpdu, dpdv), a11 = dot(dpdv, dpdv);
  const float det = a00 * a11 - a01 * a01;
  UvFootprint f;
  if (!(det > 0.f) || !std::isfinite(det)) return f;
  const float inv = 1.f / det;
  const float bx0 = dot(dpdu, dpdx), bx1 = dot(dpdv, dpdx), by0 = dot(dpdu, dpdy), by1 = dot(dpdv, dpdy);
  f.dudx = (a11 * bx0 - a01 * bx1) * inv;
  f.dvdx = (a00 * bx1 - a01 * bx0) * inv;
  f.dudy = (a11 * by0 - a01 * by1) * inv;
  f.dvdy = (a00 * by1 - a01 * by0) * inv;
  // A footprint beyond the whole map is as good as the whole map.
  auto bound = [](float& x) { x = std::isfinite(x) ? std::clamp(x, -1e3f, 1e3f) : 0.f; };
  bound(f.dudx);
  bound(f.dvdx);
  bound(f.dudy);
  bound(f.dvdy);
  return f;
}

}  // namespace lumina
