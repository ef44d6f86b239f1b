// lumina-oiio.so: the only code that includes OpenImageIO. See output/oiio_module.h for
// why it is a module opened on demand rather than a library linked into Lumina.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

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

constexpr lumina::OiioApi kApi{lumina::OiioApi::kVersion, write8, readLinearRgb, colorMap};

}  // namespace

extern "C" __attribute__((visibility("default"))) const lumina::OiioApi* lumina_oiio_api() { return &kApi; }
