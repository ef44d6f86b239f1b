#include "output/png_file.h"

#include <png.h>

#include <cstring>

#include "util/error.h"

namespace lumina {

void writePng8(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& px) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
  // A preview is written once and looked at: zlib's fast setting, not the smallest file.
  image.flags = PNG_IMAGE_FLAG_FAST;
  const int ok = png_image_write_to_file(&image, path.c_str(), 0, px.data(), 0, nullptr);
  const std::string why = image.message;
  png_image_free(&image);
  if (!ok) throw InputError(path, "cannot write PNG: " + why);
}

Rgb8Image readPngRgb8(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    const std::string why = image.message;
    png_image_free(&image);
    throw InputError(path, "cannot read PNG: " + why);
  }
  image.format = PNG_FORMAT_RGB;
  Rgb8Image out;
  out.width = int(image.width);
  out.height = int(image.height);
  out.rgb.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.rgb.data(), 0, nullptr)) {
    const std::string why = image.message;
    png_image_free(&image);
    throw InputError(path, "cannot read PNG: " + why);
  }
  return out;
}

}  // namespace lumina
