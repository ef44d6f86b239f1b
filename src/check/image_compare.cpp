#include "check/image_compare.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "output/image_writer.h"
#include "output/oiio_module.h"
#include "util/error.h"

namespace lumina {

ImageDifference compareFilms(const Film& a, const Film& b, double threshold) {
  if (a.width() != b.width() || a.height() != b.height()) throw std::invalid_argument("images differ in size");
  ImageDifference d;
  d.threshold = threshold;
  double sumSq = 0;
  size_t over = 0;
  for (size_t i = 0; i < a.color.size(); ++i) {
    d.nonFinite = d.nonFinite || !isFinite(a.color[i]) || !isFinite(b.color[i]);
    bool pixelOver = false;
    for (int c = 0; c < 3; ++c) {
      const double e = std::abs(double(a.color[i][c]) - double(b.color[i][c]));
      if (!std::isfinite(e)) continue;  // reported by nonFinite, kept out of the figures
      sumSq += e * e;
      d.maxAbs = std::max(d.maxAbs, e);
      pixelOver = pixelOver || e > threshold;
    }
    over += pixelOver;
  }
  const double n = double(a.color.size());
  d.rmse = n > 0 ? std::sqrt(sumSq / (3 * n)) : 0;
  d.psnr = d.rmse > 0 ? 20.0 * std::log10(1.0 / d.rmse) : INFINITY;
  d.shareOver = n > 0 ? double(over) / n : 0;
  return d;
}

void writeDifferencePng(const Film& a, const Film& b, const std::string& path, double scale) {
  checkWritable(path);
  const size_t n = a.color.size();
  double maxDiff = 0;
  std::vector<float> m(n);
  for (size_t i = 0; i < n; ++i) {
    m[i] = maxComponent(vabs(a.color[i] - b.color[i]));
    maxDiff = std::max(maxDiff, double(m[i]));
  }
  const double s = scale > 0 ? scale : (maxDiff > 0 ? maxDiff : 1.0);
  for (float& v : m) v = float(std::min(1.0, double(v) / s));
  std::vector<float> colour;
  std::string error;
  if (!oiio().colorMap(m, a.width(), a.height(), "inferno", &colour, &error)) throw std::runtime_error(error);
  // The map is display-referred already: store its values as they are (no sRGB curve).
  std::vector<uint8_t> rgb(colour.size());
  for (size_t i = 0; i < colour.size(); ++i) rgb[i] = uint8_t(std::lround(255.f * std::clamp(colour[i], 0.f, 1.f)));
  writeRgb8(path, a.width(), a.height(), rgb);
}

}  // namespace lumina
