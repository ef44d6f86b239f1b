#include "output/image_writer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "output/atomic_file.h"
#include "output/cryptomatte.h"
#include "output/exr_file.h"
#include "output/ocio_module.h"
#include "output/oiio_module.h"
#include "output/png_file.h"
#include "util/error.h"

namespace lumina {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

// The OpenImageIO module for work on `path`; a module that cannot be loaded is an
// InputError naming the file.
const OiioApi& oiioFor(const std::string& path) {
  try {
    return oiio();
  } catch (const std::exception& e) {
    throw InputError(path, e.what());
  }
}

}  // namespace

ImageFormat formatForPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext == ".exr") return ImageFormat::Exr;
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".jpg" || ext == ".jpeg") return ImageFormat::Jpeg;
  throw InputError(path, "unknown output format \"" + ext + "\" (use .exr, .png or .jpg)");
}

void checkWritable(const std::string& path) {
  const ImageFormat format = formatForPath(path);
  checkCanCreate(path);
  // JPEG goes through the OpenImageIO module: load it now, so that a missing module is
  // an error before the render, not after it.
  if (format == ImageFormat::Jpeg) oiioFor(path);
}

float linearToSrgb(float linear) {
  const float c = std::clamp(std::isfinite(linear) ? linear : 0.f, 0.f, 1.f);
  if (c <= 0.0031308f) return 12.92f * c;
  // In float, 1.055 - 0.055 lands one ulp under 1; double keeps white at exactly 1.
  return float(1.055 * std::pow(double(c), 1.0 / 2.4) - 0.055);
}

uint8_t srgb8Exact(float linear) {
  return uint8_t(std::lround(255.f * linearToSrgb(linear)));
}

Srgb8Encoder::Srgb8Encoder() {
  // The code is monotone in the value, so each threshold is found by bisection over the
  // bit patterns of the floats in [0, 1], which are ordered as the floats are.
  thresholds_[0] = 0.f;
  for (int k = 1; k < 256; ++k) {
    uint32_t lo = 0, hi = 0x3f800000u;  // code(lo) < k <= code(hi) = 255
    while (hi - lo > 1) {
      const uint32_t mid = lo + (hi - lo) / 2;
      float v;
      std::memcpy(&v, &mid, sizeof v);
      (srgb8Exact(v) >= k ? hi : lo) = mid;
    }
    std::memcpy(&thresholds_[k], &hi, sizeof(float));
  }
}

uint8_t Srgb8Encoder::operator()(float linear) const {
  if (!(linear > 0.f) || !std::isfinite(linear)) return 0;  // NaN, Inf, negatives: black, as linearToSrgb
  return uint8_t(std::upper_bound(thresholds_ + 1, thresholds_ + 256, linear) - (thresholds_ + 1));
}

float srgbToLinear(float encoded) {
  const double c = encoded;
  return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

namespace {

// Depth, normals, positions and ids need more than half's 11 bits of precision, so
// they are float always.
std::vector<ExrChannel> exrChannels(const Film& film, const WriteOptions& o) {
  const ExrType colour = o.fullFloat ? ExrType::Float : ExrType::Half;
  const AovSet& a = film.aovs();
  std::vector<ExrChannel> c;
  const auto addVec = [&](const char* const(&names)[3], const float* base, ExrType type) {
    for (int k = 0; k < 3; ++k) c.push_back({names[k], type, base + k, 3});
  };
  addVec({"R", "G", "B"}, &film.color[0].x, colour);
  c.push_back({"A", colour, film.alpha.data(), 1});
  if (a.depth) c.push_back({"Z", ExrType::Float, film.depth.data(), 1});
  // Normals and positions are data a compositor computes with (relighting, masks by
  // height): float, as Z.
  if (a.normal) addVec({"N.X", "N.Y", "N.Z"}, &film.normal[0].x, ExrType::Float);
  if (a.albedo) addVec({"albedo.R", "albedo.G", "albedo.B"}, &film.albedo[0].x, colour);
  if (a.object) c.push_back({"object", ExrType::Float, film.objectId.data(), 1});
  if (a.position) addVec({"P.X", "P.Y", "P.Z"}, &film.position[0].x, ExrType::Float);
  if (a.passes)
    for (size_t p = 0; p < kPasses; ++p)
      for (int k = 0; k < 3; ++k)
        c.push_back({std::string(passName(Pass(p))) + "." + "RGB"[k], colour, &film.passes[p][0].x + k, 3});
  // Cryptomatte ids are float bit patterns: they must stay float.
  const auto addCrypto = [&](const char* layer, const std::vector<float>& plane) {
    const size_t stride = size_t(2 * a.cryptoRanks);
    for (int rank = 0; rank < a.cryptoRanks; ++rank)
      for (int k = 0; k < 2; ++k) {
        char name[64];
        std::snprintf(name, sizeof name, "%s%02d.%c", layer, rank / 2, "RGBA"[2 * (rank % 2) + k]);
        c.push_back({name, ExrType::Float, plane.data() + 2 * rank + k, stride});
      }
  };
  if (a.cryptoRanks > 0) {
    addCrypto(kCryptoObjectLayer, film.cryptoObject);
    addCrypto(kCryptoMaterialLayer, film.cryptoMaterial);
  }
  if (a.samples) c.push_back({"samples", ExrType::Float, film.samples.data(), 1});
  if (o.finished) c.push_back({"finished", ExrType::Half, o.finished->data(), 1});
  return c;
}

void writeExr(const Film& film, const std::string& tmp, const WriteOptions& o) {
  ExrLayout layout;
  // A crop keeps its place in the frame: data window = the crop, display window = the frame.
  layout.dataWindow = film.window();
  layout.frameWidth = film.frameWidth();
  layout.frameHeight = film.frameHeight();
  layout.compression = o.compression;
  layout.zipLevel = o.zipLevel;
  layout.threads = o.threads;
  layout.attributes.push_back({"software", std::string("Lumina ") + LUMINA_VERSION});
  if (o.finished)
    layout.attributes.push_back({"lumina:partial", std::to_string(o.tilesFinished) + " of " + std::to_string(o.tiles) +
                                                       " tiles finished; channel \"finished\" is 1 where a pixel is"});
  layout.attributes.insert(layout.attributes.end(), o.attributes.begin(), o.attributes.end());
  if (film.aovs().cryptoRanks > 0) {
    const auto describe = [&](const char* layer, const std::vector<std::string>& names) {
      const std::string prefix = "cryptomatte/" + cryptoKey(layer) + "/";
      layout.attributes.push_back({prefix + "name", std::string(layer)});
      layout.attributes.push_back({prefix + "hash", std::string("MurmurHash3_32")});
      layout.attributes.push_back({prefix + "conversion", std::string("uint32_to_float32")});
      layout.attributes.push_back({prefix + "manifest", cryptoManifest(names)});
    };
    describe(kCryptoObjectLayer, o.cryptoObjectNames);
    describe(kCryptoMaterialLayer, o.cryptoMaterialNames);
  }
  writeExrFile(tmp, layout, exrChannels(film, o));
}

ViewRequest viewRequest(const PreviewOptions& p) {
  return {p.config, p.display, p.view == "clip" ? "" : p.view};
}

const OcioApi& ocioFor(const std::string& what) {
  try {
    return ocio();
  } catch (const std::exception& e) {
    throw InputError(what, e.what());
  }
}

std::vector<uint8_t> previewPixels(const Film& film, const PreviewOptions& o, const std::string& path) {
  const size_t n = size_t(film.width()) * size_t(film.height());
  std::vector<uint8_t> px(n * 3);
  const float scale = std::exp2(o.exposure);  // exactly 1 at 0 stops: today's preview bit for bit
  const auto rows = [n](auto&& body) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  };
  if (o.plain()) {
    const Srgb8Encoder encode;
    rows([&](size_t i) {
      for (int c = 0; c < 3; ++c) px[3 * i + size_t(c)] = encode(film.color[i][c] * scale);
    });
    return px;
  }
  std::vector<float> rgb(n * 3);
  const std::shared_ptr<const OcioView> view = o.resolved ? o.resolved : checkPreview(o, path).resolved;
  const OcioApi& api = ocioFor(path);
  // The view goes over the pixels in chunks on TBB's threads, each chunk right after its
  // values are scaled: OpenColorIO's CPU processor is immutable and safe to share, and it
  // treats each pixel alone (the same bits as one call for the whole image). In one call,
  // ACES's filmic view took longer than the showcase's render (0.11 s).
  bool failed = false;
  std::string error;  // the first chunk's that failed
  std::mutex errorLock;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16384), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i)
      for (int c = 0; c < 3; ++c) {
        const float v = film.color[i][c] * scale;
        rgb[3 * i + size_t(c)] = std::isfinite(v) ? v : 0.f;
      }
    std::string why;
    if (api.apply(view.get(), rgb.data() + 3 * r.begin(), r.size(), &why)) return;
    const std::lock_guard<std::mutex> hold(errorLock);
    if (!failed) error = why;
    failed = true;
  });
  if (failed) throw InputError(path, error);
  // The view's output is display-encoded: quantized as it is, with rounding.
  rows([&](size_t i) {
    for (int c = 0; c < 3; ++c) {
      const float v = rgb[3 * i + size_t(c)];
      px[3 * i + size_t(c)] = uint8_t(std::lround(255.f * std::clamp(std::isfinite(v) ? v : 0.f, 0.f, 1.f)));
    }
  });
  return px;
}

}  // namespace

void writeRgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  const ImageFormat format = formatForPath(path);
  if (format == ImageFormat::Exr) throw InputError(path, "8-bit images must be .png or .jpg");
  writeThroughTemporary(path, [&](const std::string& tmp) {
    if (format == ImageFormat::Png) return writePng8(tmp, width, height, 3, rgb);
    std::string error;
    if (!oiio().write8(tmp, width, height, 3, rgb.data(), 95, &error)) throw std::runtime_error(error);
  });
}

void writeImage(const Film& film, const std::string& path, const WriteOptions& options) {
  if (formatForPath(path) == ImageFormat::Exr)
    writeThroughTemporary(path, [&](const std::string& tmp) { writeExr(film, tmp, options); });
  else
    writeRgb8(path, film.width(), film.height(), previewPixels(film, options.preview, path));
}

CheckedPreview checkPreview(const PreviewOptions& preview, const std::string& what) {
  if (!std::isfinite(preview.exposure) || std::fabs(preview.exposure) > 64.f)
    throw InputError(what, "exposure must be a finite number of stops in [-64, 64]");
  if (preview.plain()) return {"clip (sRGB, values over 1 clip)", nullptr};
  const OcioApi& api = ocioFor(what);
  CheckedPreview checked;
  std::string error;
  OcioView* view = api.resolve(viewRequest(preview), &checked.description, &error);
  if (!view) throw InputError(what, error);
  checked.resolved =
      std::shared_ptr<const OcioView>(view, [&api](const OcioView* v) { api.release(const_cast<OcioView*>(v)); });
  return checked;
}

Film readColorImage(const std::string& path) {
  const std::string ext = lowerExtension(path);
  const auto filmOf = [](int w, int h, auto&& channel) {
    Film film(w, h, {});
    for (size_t i = 0; i < film.color.size(); ++i) film.color[i] = {channel(i, 0), channel(i, 1), channel(i, 2)};
    return film;
  };
  if (ext == ".exr") {
    const ExrPlanes p = readExrFile(path, {"R", "G", "B"});
    const int r = p.channelIndex("R"), g = p.channelIndex("G"), b = p.channelIndex("B");
    if (r < 0 || g < 0 || b < 0) throw InputError(path, "image has no R, G and B channels");
    const int k[3] = {r, g, b};
    return filmOf(p.dataWindow.width(), p.dataWindow.height(),
                  [&](size_t i, int c) { return p.planes[size_t(k[c])][i]; });
  }
  if (ext == ".png") {
    const Rgb8Image img = readPngRgb8(path);
    return filmOf(img.width, img.height,
                  [&](size_t i, int c) { return srgbToLinear(img.rgb[3 * i + size_t(c)] / 255.f); });
  }
  int w = 0, h = 0;
  std::vector<float> rgb;
  std::string error;
  if (!oiioFor(path).readLinearRgb(path, &w, &h, &rgb, &error)) throw InputError(path, error);
  return filmOf(w, h, [&](size_t i, int c) { return rgb[3 * i + size_t(c)]; });
}

}  // namespace lumina
