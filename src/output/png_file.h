#pragma once
// 8-bit PNG through libpng's simplified API: the preview format a render writes most,
// kept off OpenImageIO so that writing one does not load ~260 libraries.
#include <cstdint>
#include <string>
#include <vector>

namespace lumina {

// Writes width x height pixels of `channels` (3 = RGB, 4 = RGBA) interleaved 8-bit sRGB
// values to `path`, favouring speed over size (a preview). Throws InputError naming `path`.
void writePng8(const std::string& path, int width, int height, int channels, const std::vector<uint8_t>& px);

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // interleaved, top row first
};
// Reads any PNG as 8-bit RGB (grey expanded, alpha dropped, 16-bit reduced).
Rgb8Image readPngRgb8(const std::string& path);

}  // namespace lumina
