#pragma once
// Film -> file. EXR (through OpenEXR) holds linear HDR colour, coverage alpha and the
// requested AOVs; PNG (libpng) and JPEG (OpenImageIO, loaded on demand) hold an sRGB
// 8-bit preview (tone map below). Every file is
// written to a temporary name in the destination folder and renamed into place, so a
// failed or interrupted write never leaves a truncated file or clobbers a good one.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "output/exr_file.h"
#include "output/film.h"

namespace lumina {

enum class ImageFormat { Exr, Png, Jpeg };

struct OcioView;  // output/ocio_module.h

// How the 8-bit preview shows the linear HDR values: scaled by 2^exposure, then through
// a view. "clip" (the default) is the plain sRGB encoding below, over 1.0 clipping;
// "standard" and "filmic" are OpenColorIO's built-in sRGB encoding and the ACES 1.0 SDR
// output transform (highlights roll off); with `config` (an .ocio file), `view` and
// `display` name that config's view (empty: its defaults).
struct PreviewOptions {
  float exposure = 0.f;  // stops
  std::string view = "clip";
  std::string display;
  std::string config;
  // The view as checkPreview resolved it (the config read, its processor built), for
  // the writes to apply; null: each write resolves it again.
  std::shared_ptr<const OcioView> resolved;
  bool plain() const { return config.empty() && view == "clip"; }
};

struct WriteOptions {
  bool fullFloat = false;  // EXR colour/alpha/normal/albedo as 32-bit float instead of half
  // A partial render (--partial): one value per pixel, 1 where the pixel is finished and 0
  // where it is not, written as an extra EXR channel "finished".
  const std::vector<float>* finished = nullptr;
  size_t tilesFinished = 0, tiles = 0;  // recorded in the EXR header of a partial render
  ExrCompression compression = kDefaultCompression;
  int zipLevel = kDefaultZipLevel;
  int threads = 0;         // compression threads; 0 = all cores
  PreviewOptions preview;  // for .png and .jpg
  // Header attributes beyond Lumina's own (the camera's matrices, the render's figures).
  std::vector<ExrAttribute> attributes;
  // Cryptomatte's manifests: every object and material name the scene has.
  std::vector<std::string> cryptoObjectNames, cryptoMaterialNames;
};

// Cryptomatte's two layers, as the EXR names them.
constexpr const char* kCryptoObjectLayer = "CryptoObject";
constexpr const char* kCryptoMaterialLayer = "CryptoMaterial";

// Format from the file extension; throws InputError for an unknown one.
ImageFormat formatForPath(const std::string& path);

// Checks before rendering that `path` can be written: known extension, not a folder,
// existing writable parent folder. Throws InputError naming the path.
void checkWritable(const std::string& path);

// The preview tone map: clamp linear values to [0, 1], apply the sRGB transfer
// function, quantize to 8 bits with rounding. No exposure or curve is applied, so
// what is over 1.0 in the EXR clips in the preview.
float linearToSrgb(float linear);
// lround(255 * linearToSrgb(v)), the 8-bit preview code, without a pow per value: the
// code is monotone in v, so a table of the 255 values where it steps up gives it exactly.
class Srgb8Encoder {
 public:
  Srgb8Encoder();
  uint8_t operator()(float linear) const;

 private:
  float thresholds_[256];  // thresholds_[k]: the least float whose code is at least k
};
// The inverse sRGB transfer function, for 8-bit images read back as linear.
float srgbToLinear(float encoded);

void writeImage(const Film& film, const std::string& path, const WriteOptions& options = {});
// Checks before rendering that a preview view can be used (loads OpenColorIO's module and
// resolves the config, display and view): what it resolved to, e.g. "built-in filmic",
// and the resolved view for PreviewOptions::resolved (null for the plain preview).
// Throws InputError naming `what`.
struct CheckedPreview {
  std::string description;
  std::shared_ptr<const OcioView> resolved;
};
CheckedPreview checkPreview(const PreviewOptions& preview, const std::string& what);
// Writes interleaved 8-bit sRGB RGB pixels as PNG or JPEG (by extension), atomically.
void writeRgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace lumina

namespace lumina {
// Reads an image's colour as linear (EXR's R, G, B as stored; PNG decoded from sRGB;
// other formats through OpenImageIO), for --reference-image comparisons.
Film readColorImage(const std::string& path);
}  // namespace lumina
