#include "check/image_compare.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "output/image_writer.h"
#include "util/error.h"

namespace lumina {

namespace {
OIIO::ImageBuf toBuf(const Film& f) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(f.width(), f.height(), 3, OIIO::TypeDesc::FLOAT));
  buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, f.color.data());
  return buf;
}
}  // namespace

ImageDifference compareFilms(const Film& a, const Film& b, double threshold) {
  if (a.width() != b.width() || a.height() != b.height()) throw std::invalid_argument("images differ in size");
  const OIIO::ImageBuf ba = toBuf(a), bb = toBuf(b);
  const auto cmp = OIIO::ImageBufAlgo::compare(ba, bb, float(threshold), float(threshold));
  ImageDifference d;
  d.threshold = threshold;
  d.rmse = cmp.rms_error;
  d.psnr = cmp.rms_error > 0 ? 20.0 * std::log10(1.0 / cmp.rms_error) : INFINITY;
  d.maxAbs = cmp.maxerror;
  d.shareOver = double(cmp.nfail) / double(size_t(a.width()) * size_t(a.height()));
  // Checked on the films themselves: ImageBufAlgo::compare's error flag is not about NaN.
  for (size_t i = 0; i < a.color.size() && !d.nonFinite; ++i)
    d.nonFinite = !isFinite(a.color[i]) || !isFinite(b.color[i]);
  return d;
}

void writeDifferencePng(const Film& a, const Film& b, const std::string& path, double scale) {
  checkWritable(path);
  const size_t n = a.color.size();
  Film diff(a.width(), a.height(), {});
  double maxDiff = 0;
  std::vector<float> m(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3f d = vabs(a.color[i] - b.color[i]);
    m[i] = maxComponent(d);
    maxDiff = std::max(maxDiff, double(m[i]));
  }
  const double s = scale > 0 ? scale : (maxDiff > 0 ? maxDiff : 1.0);
  OIIO::ImageBuf grey(OIIO::ImageSpec(a.width(), a.height(), 1, OIIO::TypeDesc::FLOAT));
  for (float& v : m) v = float(std::min(1.0, double(v) / s));
  grey.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, m.data());
  const OIIO::ImageBuf colour = OIIO::ImageBufAlgo::color_map(grey, 0, "inferno");
  if (colour.has_error()) throw std::runtime_error("color_map: " + colour.geterror());
  // The map is display-referred already: store its values as they are (no sRGB curve).
  colour.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, diff.color.data());
  const std::string tmp = path + ".tmp.png";
  OIIO::ImageBuf out(OIIO::ImageSpec(a.width(), a.height(), 3, OIIO::TypeDesc::UINT8));
  out.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, diff.color.data());
  if (!out.write(tmp)) throw InputError(path, "cannot write: " + out.geterror());
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(path, "cannot write difference image");
  }
}

}  // namespace lumina
