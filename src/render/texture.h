#pragma once
// Texture lookups for shading and cut-outs, through OpenImageIO's TextureSystem: tiled,
// MIP-mapped, cached, with a bounded cache. OpenImageIO lives in the lumina-oiio module
// (output/oiio_module.h), so only scenes with maps load it.
//
// Conventions: OBJ's vt has v up, so the image's top row is v = 1 (OpenImageIO's t is
// 1 - v). Colour maps stored as integers (8- and 16-bit PNG, JPEG...) hold sRGB and are
// decoded to linear after filtering; float maps (EXR, HDR) and data maps (map_d, map_Ns)
// are used as stored.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "accel/intersector.h"
#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

struct OiioApi;

// How uv changes from one pixel to the next (from the camera ray's differentials); all
// zero gives unfiltered lookups of the finest level.
struct UvFootprint {
  float dudx = 0.f, dvdx = 0.f, dudy = 0.f, dvdy = 0.f;
};

struct TextureOptions {
  int maxMemoryMB = 512;  // OpenImageIO's max_memory_MB: the most the tile cache holds
  // Filter over each camera ray's footprint (ray differentials); false: point lookups
  // of the finest level, for comparison (speed-vs-error).
  bool filter = true;
};

class Textures {
 public:
  // Opens every map of every material (headers only: texels are read when first looked
  // up). A map that is missing or unreadable is one warning naming the file and the
  // material; that slot then keeps the plain colour. Loads the module only if some
  // material has a map.
  Textures(const Scene& scene, const TextureOptions& options, Warnings& warnings);
  ~Textures();
  Textures(const Textures&) = delete;
  Textures& operator=(const Textures&) = delete;

  bool any() const { return usable_ > 0; }
  size_t usableMaps() const { return usable_; }
  // Material `m` has a usable map that changes its shading values / its opacity.
  bool shades(uint32_t m) const { return m < flags_.size() && (flags_[m] & kShades); }
  bool cuts(uint32_t m) const { return m < flags_.size() && (flags_[m] & kCuts); }
  bool bends(uint32_t m) const { return m < flags_.size() && (flags_[m] & kBends); }

  // Material m's values at uv (its own where a slot has no usable map).
  void shade(uint32_t m, Vec2f uv, const UvFootprint& fp, ShadingValues& out) const;
  // The unit shading normal n bent by material m's bump or normal map at uv (dpdu, dpdv:
  // the surface's derivatives along u and v). A normal map is tangent space, OpenGL's
  // convention (green is +v); a height map displaces the surface along n by height x -bm
  // in scene units (pbrt's bump mapping), differentiated over the footprint. A "bump" file
  // whose content is a normal map (bluish, R and G around 0.5: many exporters write
  // map_bump for _ddn maps) is used as one.
  void bend(uint32_t m, Vec2f uv, const UvFootprint& fp, const Vec3f& dpdu, const Vec3f& dpdv, Vec3f& n) const;
  // Whether material m's bump map was found to hold normals (for `lumina info` and tests).
  bool bumpIsNormalMap(uint32_t m) const;

  // Material m's opacity at uv from its finest level's nearest texel, the cheapest
  // lookup that decides a cut-out: a point is a hole when opacity * d < 0.5.
  bool opaque(uint32_t m, Vec2f uv) const;

  // The cut-out test the intersectors call for hits on meshes with cut-out materials
  // (accel/intersector.h); empty when no material cuts.
  CutoutTest cutoutTest() const;

  struct Memory {
    double usedMB = 0, limitMB = 0;
  };
  Memory memory() const;
  int maxMemoryMB() const { return maxMemoryMB_; }
  bool filters() const { return filter_; }

 private:
  struct Slot {
    void* handle = nullptr;
    const TextureMap* map = nullptr;
    bool srgb = false;            // decode after filtering
    int firstChannel = 0;         // colour: 3 channels from here; scalar: see `luminance`
    bool luminance = false;       // scalar from an RGB map: Rec. 709 luminance of its colour
    bool normals = false;         // holds tangent-space normals (norm, or a bump file that does)
    float texel[2] = {0.f, 0.f};  // one texel in u and v
    int sameAs = -1;              // an earlier colour slot with the same map and options: its value
  };
  enum : uint8_t { kShades = 1, kCuts = 2, kBends = 4 };
  bool looksLikeNormalMap(const Slot& s) const;

  void* threadInfo() const;  // this thread's OpenImageIO state, made on first use
  bool lookup(const Slot& s, Vec2f uv, const UvFootprint& fp, bool closest, int channels, float* out) const;
  float scalar(const Slot& s, Vec2f uv, const UvFootprint& fp, bool closest) const;

  const Scene& scene_;
  const OiioApi* api_ = nullptr;
  void* system_ = nullptr;
  struct ThreadInfos;
  std::unique_ptr<ThreadInfos> threads_;
  std::vector<std::array<Slot, kMapSlots>> slots_;  // per material
  std::vector<uint8_t> flags_;
  size_t usable_ = 0;
  int maxMemoryMB_ = 0;
  bool filter_ = true;
};

// A mesh triangle's uv at barycentric weights (u, v) of its 2nd and 3rd vertex (the mesh
// must have uvs).
Vec2f meshUv(const Mesh& mesh, uint32_t primId, float u, float v);

// The texture coordinates of a hit (its mesh's uvs, or a sphere's longitude and
// latitude) and their derivatives along the surface; false when the surface has none.
bool surfaceUv(const Scene& scene, const Hit& hit, const Vec3f& p, Vec2f& uv, Vec3f& dpdu, Vec3f& dpdv);

// uv's change per pixel from how the hit point moves per pixel (dpdx, dpdy): the least
// squares solution of dp = dpdu du + dpdv dv (pbrt-v4's approach).
UvFootprint uvFootprint(const Vec3f& dpdu, const Vec3f& dpdv, const Vec3f& dpdx, const Vec3f& dpdy);

}  // namespace lumina
