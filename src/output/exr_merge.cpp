#include "output/exr_merge.h"

#include "output/atomic_file.h"
#include "output/exr_file.h"
#include "output/film.h"
#include "output/image_writer.h"
#include "util/error.h"

namespace lumina {

namespace {

// A part's header; its pixels are read only once every part has been checked, straight
// into the merged frame.
struct Part {
  std::string path;
  ExrInfo exr;
  const PixelBounds& window() const { return exr.dataWindow; }
};

std::string describe(const PixelBounds& b) {
  return "x [" + std::to_string(b.x0) + ", " + std::to_string(b.x1) + ") y [" + std::to_string(b.y0) + ", " +
         std::to_string(b.y1) + ")";
}

std::string channelList(const ExrInfo& p) {
  std::string out;
  for (size_t c = 0; c < p.names.size(); ++c)
    out += (c ? "," : "") + p.names[c] + ":" + (p.types[c] == ExrType::Half ? "half" : "float");
  return out;
}

Part openPart(const std::string& path) {
  if (formatForPath(path) != ImageFormat::Exr) throw InputError(path, "parts must be .exr files");
  Part p{path, readExrInfo(path)};
  if (!p.exr.displayAtOrigin) throw InputError(path, "display window does not start at (0, 0)");
  if (!PixelBounds{0, p.exr.frameWidth, 0, p.exr.frameHeight}.contains(p.window()))
    throw InputError(path, "data window " + describe(p.window()) + " lies outside the display window");
  return p;
}

void checkSameFrame(const Part& first, const Part& p) {
  if (p.exr.frameWidth != first.exr.frameWidth || p.exr.frameHeight != first.exr.frameHeight)
    throw InputError(p.path, "frame is " + std::to_string(p.exr.frameWidth) + "x" + std::to_string(p.exr.frameHeight) +
                                 ", " + first.path + "'s is " + std::to_string(first.exr.frameWidth) + "x" +
                                 std::to_string(first.exr.frameHeight));
  if (channelList(p.exr) != channelList(first.exr))
    throw InputError(p.path,
                     "channels " + channelList(p.exr) + " differ from " + first.path + "'s " + channelList(first.exr));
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
      if (parts[i].window().overlaps(parts.back().window()))
        throw InputError(path, "its " + describe(parts.back().window()) + " overlaps " + parts[i].path + "'s " +
                                   describe(parts[i].window()));
  }
  const ExrInfo& first = parts.front().exr;
  const int w = first.frameWidth, h = first.frameHeight;
  const size_t nc = first.names.size();
  size_t covered = 0;
  for (const Part& p : parts) covered += p.window().area();
  if (covered != size_t(w) * size_t(h)) {
    // Parts do not overlap and lie inside the frame, so the area tells; find one hole to name.
    std::vector<bool> hit(size_t(w) * size_t(h), false);
    for (const Part& p : parts)
      for (int y = p.window().y0; y < p.window().y1; ++y)
        for (int x = p.window().x0; x < p.window().x1; ++x) hit[size_t(y) * size_t(w) + size_t(x)] = true;
    size_t hole = 0;
    while (hit[hole]) ++hole;
    throw InputError(output, "the parts cover " + std::to_string(covered) + " of " +
                                 std::to_string(size_t(w) * size_t(h)) + " pixels; pixel (" +
                                 std::to_string(hole % size_t(w)) + ", " + std::to_string(hole / size_t(w)) +
                                 ") is in none");
  }

  // Halves widen to float and narrow back exactly, so every value survives as stored.
  std::vector<std::vector<float>> planes(nc, std::vector<float>(size_t(w) * size_t(h)));
  for (const Part& p : parts) {
    std::vector<float*> at;
    for (std::vector<float>& plane : planes)
      at.push_back(plane.data() + size_t(p.window().y0) * size_t(w) + size_t(p.window().x0));
    readExrChannels(p.path, p.exr, at, size_t(w));
  }

  ExrLayout layout;
  layout.dataWindow = {0, w, 0, h};
  layout.frameWidth = w;
  layout.frameHeight = h;
  layout.compression = first.compression;
  layout.attributes = first.attributes;
  std::vector<ExrChannel> channels;
  for (size_t c = 0; c < nc; ++c) channels.push_back({first.names[c], first.types[c], planes[c].data(), 1});
  writeThroughTemporary(output, [&](const std::string& tmp) { writeExrFile(tmp, layout, channels); });
  return {w, h, nc, parts.size()};
}

}  // namespace lumina
