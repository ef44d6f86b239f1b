#pragma once
// Film -> file through OpenImageIO. EXR holds linear HDR colour, coverage alpha and the
// requested AOVs; PNG/JPEG hold an sRGB 8-bit preview (tone map below). Every file is
// written to a temporary name in the destination folder and renamed into place, so a
// failed or interrupted write never leaves a truncated file or clobbers a good one.
#include <string>
#include <vector>

#include "output/film.h"

namespace lumina {

enum class ImageFormat { Exr, Png, Jpeg };

struct WriteOptions {
  bool fullFloat = false;  // EXR colour/alpha/normal/albedo as 32-bit float instead of half
  // A partial render (--partial): one value per pixel, 1 where the pixel is finished and 0
  // where it is not, written as an extra EXR channel "finished".
  const std::vector<float>* finished = nullptr;
  size_t tilesFinished = 0, tiles = 0;  // recorded in the EXR header of a partial render
};

// Format from the file extension; throws InputError for an unknown one.
ImageFormat formatForPath(const std::string& path);

// Checks before rendering that `path` can be written: known extension, not a folder,
// existing writable parent folder. Throws InputError naming the path.
void checkWritable(const std::string& path);

// The preview tone map: clamp linear values to [0, 1], apply the sRGB transfer
// function, quantize to 8 bits with rounding. No exposure or curve is applied, so
// what is over 1.0 in the EXR clips in the preview.
float linearToSrgb(float linear);

void writeImage(const Film& film, const std::string& path, const WriteOptions& options = {});

}  // namespace lumina

namespace lumina {
// Reads an image's first three channels as linear colour (EXR as stored; 8-bit formats
// are decoded from sRGB by OpenImageIO), for --reference-image comparisons.
Film readColorImage(const std::string& path);
}  // namespace lumina
