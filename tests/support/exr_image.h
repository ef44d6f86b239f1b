#pragma once
// Reads every channel of an image as floats, with its data and display windows, so tests
// can compare renders value for value.
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <string>
#include <vector>

namespace lumina::test {

struct ExrImage {
  OIIO::ImageSpec spec;
  std::vector<float> px;  // spec.width x spec.height x spec.nchannels, the data window
  bool ok = false;
  // Channel c of frame pixel (x, y), which must lie inside the data window.
  const float& at(int x, int y, int c) const {
    return px[(size_t(y - spec.y) * size_t(spec.width) + size_t(x - spec.x)) * size_t(spec.nchannels) + size_t(c)];
  }
};

inline ExrImage readExr(const std::string& path) {
  ExrImage img;
  auto in = OIIO::ImageInput::open(path);
  if (!in) return img;
  img.spec = in->spec();
  img.px.resize(size_t(img.spec.width) * size_t(img.spec.height) * size_t(img.spec.nchannels));
  img.ok = in->read_image(0, 0, 0, img.spec.nchannels, OIIO::TypeDesc::FLOAT, img.px.data());
  return img;
}

// How many values of `part` differ from the same pixels of `whole` (bit for bit);
// -1 when the channel lists differ.
inline long differingValues(const ExrImage& part, const ExrImage& whole) {
  if (part.spec.channelnames != whole.spec.channelnames) return -1;
  long n = 0;
  for (int y = part.spec.y; y < part.spec.y + part.spec.height; ++y)
    for (int x = part.spec.x; x < part.spec.x + part.spec.width; ++x)
      for (int c = 0; c < part.spec.nchannels; ++c)
        if (std::memcmp(&part.at(x, y, c), &whole.at(x, y, c), sizeof(float)) != 0) ++n;
  return n;
}

}  // namespace lumina::test
