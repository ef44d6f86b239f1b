#include "output/image_writer.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "output/atomic_file.h"
#include "util/error.h"

namespace lumina {

namespace fs = std::filesystem;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

ImageFormat formatForPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".exr") return ImageFormat::Exr;
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::Jpeg;
  throw InputError(path, "unknown output format \"" + ext + "\" (use .exr, .png or .jpg)");
}

void checkWritable(const std::string& path) {
  formatForPath(path);
  checkCanCreate(path);
}

float linearToSrgb(float linear) {
  const float c = std::clamp(std::isfinite(linear) ? linear : 0.f, 0.f, 1.f);
  if (c <= 0.0031308f) return 12.92f * c;
  // In float, 1.055 - 0.055 lands one ulp under 1; double keeps white at exactly 1.
  return float(1.055 * std::pow(double(c), 1.0 / 2.4) - 0.055);
}

namespace {

struct Channels {
  std::vector<std::string> names;
  std::vector<TypeDesc> formats;
  void add(const char* name, TypeDesc t) {
    names.emplace_back(name);
    formats.push_back(t);
  }
};

Channels exrChannels(const AovSet& aovs, bool fullFloat, bool partial) {
  const TypeDesc colour = fullFloat ? TypeDesc::FLOAT : TypeDesc::HALF;
  Channels c;
  for (const char* n : {"R", "G", "B", "A"}) c.add(n, colour);
  // Depth and ids need more than half's 11 bits of precision.
  if (aovs.depth) c.add("Z", TypeDesc::FLOAT);
  if (aovs.normal)
    for (const char* n : {"N.X", "N.Y", "N.Z"}) c.add(n, colour);
  if (aovs.albedo)
    for (const char* n : {"albedo.R", "albedo.G", "albedo.B"}) c.add(n, colour);
  if (aovs.object) c.add("object", TypeDesc::FLOAT);
  if (partial) c.add("finished", TypeDesc::HALF);
  return c;
}

std::vector<float> interleaveExr(const Film& film, size_t nchannels, const std::vector<float>* finished) {
  const size_t n = size_t(film.width()) * size_t(film.height());
  std::vector<float> px(n * nchannels);
  const AovSet& a = film.aovs();
  for (size_t i = 0; i < n; ++i) {
    float* o = &px[i * nchannels];
    *o++ = film.color[i].x;
    *o++ = film.color[i].y;
    *o++ = film.color[i].z;
    *o++ = film.alpha[i];
    if (a.depth) *o++ = film.depth[i];
    if (a.normal) {
      *o++ = film.normal[i].x;
      *o++ = film.normal[i].y;
      *o++ = film.normal[i].z;
    }
    if (a.albedo) {
      *o++ = film.albedo[i].x;
      *o++ = film.albedo[i].y;
      *o++ = film.albedo[i].z;
    }
    if (a.object) *o++ = film.objectId[i];
    if (finished) *o++ = (*finished)[i];
  }
  return px;
}

std::vector<uint8_t> previewPixels(const Film& film) {
  const size_t n = size_t(film.width()) * size_t(film.height());
  std::vector<uint8_t> px(n * 3);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) px[3 * i + c] = uint8_t(std::lround(255.f * linearToSrgb(film.color[i][c])));
  return px;
}

}  // namespace

void writeImage(const Film& film, const std::string& path, const WriteOptions& options) {
  const ImageFormat format = formatForPath(path);
  const std::string tmp = temporaryPathFor(path);
  auto out = ImageOutput::create(path);  // format chosen from the final name's extension
  if (!out) throw InputError(path, "cannot create image writer: " + OIIO::geterror());
  bool ok = false;
  if (format == ImageFormat::Exr) {
    const Channels ch = exrChannels(film.aovs(), options.fullFloat, options.finished != nullptr);
    ImageSpec spec(film.width(), film.height(), int(ch.names.size()), TypeDesc::HALF);
    // A crop keeps its place in the frame: data window = the crop, display window = the frame.
    spec.x = film.window().x0;
    spec.y = film.window().y0;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = film.frameWidth();
    spec.full_height = film.frameHeight();
    spec.channelnames = ch.names;
    spec.channelformats = ch.formats;
    spec.alpha_channel = 3;
    spec.z_channel = film.aovs().depth ? 4 : -1;
    spec.attribute("compression", "zip");
    spec.attribute("Software", "Lumina");
    if (options.finished)
      spec.attribute("lumina:partial", std::to_string(options.tilesFinished) + " of " + std::to_string(options.tiles) +
                                           " tiles finished; channel \"finished\" is 1 where a pixel is");
    const std::vector<float> px = interleaveExr(film, ch.names.size(), options.finished);
    ok = out->open(tmp, spec) && out->write_image(TypeDesc::FLOAT, px.data());
  } else {
    ImageSpec spec(film.width(), film.height(), 3, TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (format == ImageFormat::Jpeg) spec.attribute("CompressionQuality", 95);
    const std::vector<uint8_t> px = previewPixels(film);
    ok = out->open(tmp, spec) && out->write_image(TypeDesc::UINT8, px.data());
  }
  ok = out->close() && ok;
  const std::string error = ok ? "" : out->geterror();
  out.reset();
  commitTemporary(tmp, path, ok, error);
}

Film readColorImage(const std::string& path) {
  OIIO::ImageBuf buf(path);
  if (!buf.read(0, 0, true, TypeDesc::FLOAT)) throw InputError(path, "cannot read image: " + buf.geterror());
  const ImageSpec& spec = buf.spec();
  if (spec.nchannels < 3) throw InputError(path, "image has fewer than three channels");
  OIIO::ImageBuf linear = buf;
  if (formatForPath(path) != ImageFormat::Exr) linear = OIIO::ImageBufAlgo::colorconvert(buf, "sRGB", "linear");
  Film film(spec.width, spec.height, {});
  std::vector<float> px(size_t(spec.width) * size_t(spec.height) * 3);
  linear.get_pixels(OIIO::ROI(0, spec.width, 0, spec.height, 0, 1, 0, 3), TypeDesc::FLOAT, px.data());
  for (size_t i = 0; i < film.color.size(); ++i) film.color[i] = {px[3 * i], px[3 * i + 1], px[3 * i + 2]};
  return film;
}

}  // namespace lumina
