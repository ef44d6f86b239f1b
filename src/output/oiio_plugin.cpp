// lumina-oiio.so: the only code that includes OpenImageIO. See output/oiio_module.h for
// why it is a module opened on demand rather than a library linked into Lumina.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include "output/oiio_module.h"

namespace {

using OIIO::ImageBuf;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

bool write8(const std::string& path, int width, int height, int channels, const uint8_t* px, int quality,
            std::string* error) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    *error = "cannot create image writer: " + OIIO::geterror();
    return false;
  }
  ImageSpec spec(width, height, channels, TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (quality > 0) spec.attribute("CompressionQuality", quality);
  bool ok = out->open(path, spec) && out->write_image(TypeDesc::UINT8, px);
  ok = out->close() && ok;
  if (!ok) *error = out->geterror();
  return ok;
}

bool readLinearRgb(const std::string& path, int* width, int* height, std::vector<float>* rgb, std::string* error) {
  ImageBuf buf(path);
  if (!buf.read(0, 0, true, TypeDesc::FLOAT)) {
    *error = "cannot read image: " + buf.geterror();
    return false;
  }
  const ImageSpec& spec = buf.spec();
  if (spec.nchannels < 3) {
    *error = "image has fewer than three channels";
    return false;
  }
  // 8-bit and 16-bit integer formats hold display-referred sRGB; float formats are linear.
  ImageBuf linear = spec.format.is_floating_point() ? buf : OIIO::ImageBufAlgo::colorconvert(buf, "sRGB", "linear");
  *width = spec.width;
  *height = spec.height;
  rgb->resize(size_t(spec.width) * size_t(spec.height) * 3);
  linear.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, 3), TypeDesc::FLOAT, rgb->data());
  return true;
}

bool colorMap(const std::vector<float>& values, int width, int height, const char* map, std::vector<float>* rgb,
              std::string* error) {
  ImageBuf grey(ImageSpec(width, height, 1, TypeDesc::FLOAT));
  grey.set_pixels(OIIO::ROI::All(), TypeDesc::FLOAT, values.data());
  const ImageBuf colour = OIIO::ImageBufAlgo::color_map(grey, 0, map);
  if (colour.has_error()) {
    *error = "color_map: " + colour.geterror();
    return false;
  }
  rgb->resize(size_t(width) * size_t(height) * 3);
  colour.get_pixels(OIIO::ROI::All(), TypeDesc::FLOAT, rgb->data());
  return true;
}

void* textureSystemCreate(int maxMemoryMB) {
  OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
  ts->attribute("max_memory_MB", float(maxMemoryMB));
  ts->attribute("gray_to_rgb", 1);  // a grey map gives the same value in R, G and B
  ts->attribute("automip", 1);      // plain PNG/JPEG files get MIP levels on load
  ts->attribute("autotile", 64);
  ts->attribute("accept_untiled", 1);
  ts->attribute("max_open_files", 100);
  return ts;
}

void textureSystemDestroy(void* ts) {
  OIIO::TextureSystem::destroy(static_cast<OIIO::TextureSystem*>(ts), false);
}

using Perthread = OIIO::TextureSystem::Perthread;

void* textureThreadCreate(void* ts) {
  return static_cast<OIIO::TextureSystem*>(ts)->create_thread_info();
}

void textureThreadDestroy(void* ts, void* thread) {
  static_cast<OIIO::TextureSystem*>(ts)->destroy_thread_info(static_cast<Perthread*>(thread));
}

void* textureHandle(void* tsPtr, void* thread, const std::string& path, lumina::TextureFileInfo* info,
                    std::string* error) {
  auto* ts = static_cast<OIIO::TextureSystem*>(tsPtr);
  auto* pt = static_cast<Perthread*>(thread);
  OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(OIIO::ustring(path), pt);
  const OIIO::ImageSpec* spec = h ? ts->imagespec(h, pt, 0) : nullptr;
  if (!spec) {
    std::string why = ts->geterror();
    *error = why.empty() ? "cannot read the file" : why.substr(0, why.find('\n'));
    return nullptr;
  }
  info->width = spec->width;
  info->height = spec->height;
  info->channels = spec->nchannels;
  info->integer = !spec->format.is_floating_point();
  int levels = 0;
  ts->get_texture_info(h, pt, 0, OIIO::ustring("miplevels"), OIIO::TypeInt, &levels);
  info->mipmapped = levels > 1;
  return h;
}

bool texture(void* tsPtr, void* thread, void* handle, const lumina::TextureQuery& q, float* out) {
  auto* ts = static_cast<OIIO::TextureSystem*>(tsPtr);
  OIIO::TextureOpt opt;
  opt.firstchannel = q.firstChannel;
  opt.swrap = opt.twrap = q.clamp ? OIIO::TextureOpt::WrapClamp : OIIO::TextureOpt::WrapPeriodic;
  // Bilinear within a level (trilinear across them): a texel's centre gives that texel.
  // OpenImageIO's default, "smart bicubic", blurs a magnified map over 4x4 texels.
  opt.interpmode = OIIO::TextureOpt::InterpBilinear;
  // At most 8 probes along an anisotropic footprint (OpenImageIO's default is 32): on
  // the textured scene at 1 spp, filtered frames took 2.5x the time of point-sampled ones
  // with 32 and 2.2x with 8, for the same error (docs/speed-vs-error-textured.md).
  opt.anisotropic = 8;
  if (q.closest) {
    opt.interpmode = OIIO::TextureOpt::InterpClosest;
    opt.mipmode = OIIO::TextureOpt::MipModeNoMIP;
  }
  return ts->texture(static_cast<OIIO::TextureSystem::TextureHandle*>(handle), static_cast<Perthread*>(thread), opt,
                     q.s, q.t, q.dsdx, q.dtdx, q.dsdy, q.dtdy, q.channels, out);
}

void textureMemory(void* tsPtr, double* usedMB, double* limitMB) {
  auto* ts = static_cast<OIIO::TextureSystem*>(tsPtr);
  long long used = 0;
  float limit = 0.f;
  ts->getattribute("stat:cache_memory_used", OIIO::TypeInt64, &used);  // passed on to its ImageCache
  ts->getattribute("max_memory_MB", OIIO::TypeFloat, &limit);
  *usedMB = double(used) / (1024.0 * 1024.0);
  *limitMB = double(limit);
}

constexpr lumina::OiioApi kApi{lumina::OiioApi::kVersion,
                               write8,
                               readLinearRgb,
                               colorMap,
                               textureSystemCreate,
                               textureSystemDestroy,
                               textureThreadCreate,
                               textureThreadDestroy,
                               textureHandle,
                               texture,
                               textureMemory};

}  // namespace

extern "C" __attribute__((visibility("default"))) const lumina::OiioApi* lumina_oiio_api() {
  return &kApi;
}
