#include "output/exr_merge.h"

#include <OpenImageIO/imageio.h>

#include "output/atomic_file.h"
#include "output/film.h"
#include "output/image_writer.h"
#include "util/error.h"

namespace lumina {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {

struct Part {
  std::string path;
  ImageSpec spec;
  PixelBounds window;
};

std::string describe(const PixelBounds& b) {
  return "x [" + std::to_string(b.x0) + ", " + std::to_string(b.x1) + ") y [" + std::to_string(b.y0) + ", " +
         std::to_string(b.y1) + ")";
}

std::string channelList(const ImageSpec& s) {
  std::string out;
  for (int c = 0; c < s.nchannels; ++c) out += (c ? "," : "") + s.channelnames[size_t(c)] + ":" + s.channelformat(c).c_str();
  return out;
}

Part openPart(const std::string& path) {
  if (formatForPath(path) != ImageFormat::Exr) throw InputError(path, "parts must be .exr files");
  auto in = ImageInput::open(path);
  if (!in) throw InputError(path, "cannot read: " + OIIO::geterror());
  Part p{path, in->spec(), {}};
  p.window = {p.spec.x, p.spec.x + p.spec.width, p.spec.y, p.spec.y + p.spec.height};
  if (p.spec.full_x != 0 || p.spec.full_y != 0) throw InputError(path, "display window does not start at (0, 0)");
  if (!PixelBounds{0, p.spec.full_width, 0, p.spec.full_height}.contains(p.window))
    throw InputError(path, "data window " + describe(p.window) + " lies outside the display window");
  return p;
}

void checkSameFrame(const Part& first, const Part& p) {
  if (p.spec.full_width != first.spec.full_width || p.spec.full_height != first.spec.full_height)
    throw InputError(p.path, "frame is " + std::to_string(p.spec.full_width) + "x" + std::to_string(p.spec.full_height) +
                                 ", " + first.path + "'s is " + std::to_string(first.spec.full_width) + "x" +
                                 std::to_string(first.spec.full_height));
  if (channelList(p.spec) != channelList(first.spec))
    throw InputError(p.path, "channels " + channelList(p.spec) + " differ from " + first.path + "'s " +
                                 channelList(first.spec));
}

}  // namespace

MergeSummary mergeExrParts(const std::vector<std::string>& paths, const std::string& output) {
  if (paths.empty()) throw InputError("merge", "no parts given");
  if (formatForPath(output) != ImageFormat::Exr) throw InputError(output, "merged output must be .exr");
  checkWritable(output);
  std::vector<Part> parts;
  for (const std::string& path : paths) {
    parts.push_back(openPart(path));
    checkSameFrame(parts.front(), parts.back());
    for (size_t i = 0; i + 1 < parts.size(); ++i)
      if (parts[i].window.overlaps(parts.back().window))
        throw InputError(path, "its " + describe(parts.back().window) + " overlaps " + parts[i].path + "'s " +
                                   describe(parts[i].window));
  }
  const ImageSpec& first = parts.front().spec;
  const int w = first.full_width, h = first.full_height, nc = first.nchannels;
  size_t covered = 0;
  for (const Part& p : parts) covered += p.window.area();
  if (covered != size_t(w) * size_t(h)) {
    // Parts do not overlap and lie inside the frame, so the area tells; find one hole to name.
    std::vector<bool> hit(size_t(w) * size_t(h), false);
    for (const Part& p : parts)
      for (int y = p.window.y0; y < p.window.y1; ++y)
        for (int x = p.window.x0; x < p.window.x1; ++x) hit[size_t(y) * size_t(w) + size_t(x)] = true;
    size_t hole = 0;
    while (hit[hole]) ++hole;
    throw InputError(output, "the parts cover " + std::to_string(covered) + " of " + std::to_string(size_t(w) * size_t(h)) +
                                 " pixels; pixel (" + std::to_string(hole % size_t(w)) + ", " +
                                 std::to_string(hole / size_t(w)) + ") is in none");
  }

  // Halves widen to float and narrow back exactly, so every value survives as stored.
  std::vector<float> px(size_t(w) * size_t(h) * size_t(nc));
  const OIIO::stride_t xstride = OIIO::stride_t(nc * sizeof(float)), ystride = xstride * w;
  for (const Part& p : parts) {
    auto in = ImageInput::open(p.path);
    float* at = px.data() + (size_t(p.window.y0) * size_t(w) + size_t(p.window.x0)) * size_t(nc);
    if (!in || !in->read_image(0, 0, 0, nc, TypeDesc::FLOAT, at, xstride, ystride))
      throw InputError(p.path, "cannot read pixels: " + (in ? in->geterror() : OIIO::geterror()));
  }

  ImageSpec spec = first;
  spec.x = spec.y = 0;
  spec.width = w;
  spec.height = h;
  spec.tile_width = spec.tile_height = 0;  // scanlines, as Lumina writes
  const std::string tmp = temporaryPathFor(output);
  auto out = ImageOutput::create(output);
  if (!out) throw InputError(output, "cannot create image writer: " + OIIO::geterror());
  bool ok = out->open(tmp, spec) && out->write_image(TypeDesc::FLOAT, px.data());
  ok = out->close() && ok;
  const std::string error = ok ? "" : out->geterror();
  out.reset();
  commitTemporary(tmp, output, ok, error);
  return {w, h, size_t(nc), parts.size()};
}

}  // namespace lumina
