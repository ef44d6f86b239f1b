#include "output/exr_file.h"

#include <ImfChannelList.h>
#include <ImfCompressionAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfIntAttribute.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <thread>

#include "output/exr_deflate.h"
#include "util/error.h"
#include "util/memory.h"

namespace lumina {

namespace {

// Index = the enum's value, which is also OpenEXR's Imf::Compression value.
constexpr const char* kCompressionNames[] = {"none",  "rle", "zips", "zip",  "piz",
                                             "pxr24", "b44", "b44a", "dwaa", "dwab"};
static_assert(int(Imf::DWAB_COMPRESSION) == int(ExrCompression::Dwab), "enum mirrors Imf::Compression");

Imath::Box2i box(const PixelBounds& b) {
  return Imath::Box2i({b.x0, b.y0}, {b.x1 - 1, b.y1 - 1});
}

Imf::PixelType pixelType(ExrType t) {
  return t == ExrType::Half ? Imf::HALF : Imf::FLOAT;
}

// OpenEXR runs its compression tasks on one process-wide pool; size it for this write.
// The pool keeps its threads between writes, so a second write costs no thread start.
void usePoolOf(int threads) {
  const int n = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  if (Imf::globalThreadCount() != n) Imf::setGlobalThreadCount(n);
}

// Rows per band: whole compression blocks, enough of them to keep every pool thread busy.
int rowsPerBand(ExrCompression c, int threads) {
  const int block =
      c == ExrCompression::Dwab ? 256
      : c == ExrCompression::Piz || c == ExrCompression::B44 || c == ExrCompression::B44a || c == ExrCompression::Dwaa
          ? 32
      : c == ExrCompression::Pxr24 ? 16  // zip, zips and none go through exr_deflate.cpp
                                   : 1;
  return std::max(64, block * 4 * std::max(1, threads));
}

}  // namespace

ExrCompression parseCompression(const std::string& name, const std::string& what) {
  for (size_t i = 0; i < std::size(kCompressionNames); ++i)
    if (name == kCompressionNames[i]) return ExrCompression(i);
  std::string list;
  for (const char* n : kCompressionNames) list += (list.empty() ? "" : ", ") + std::string(n);
  throw InputError(what, "unknown EXR compression \"" + name + "\" (use " + list + ")");
}

const char* compressionName(ExrCompression c) {
  return kCompressionNames[size_t(c)];
}

std::vector<std::string> compressionNames() {
  return {std::begin(kCompressionNames), std::end(kCompressionNames)};
}

const ExrAttribute* findAttribute(const std::vector<ExrAttribute>& list, const std::string& name) {
  for (const ExrAttribute& a : list)
    if (a.name == name) return &a;
  return nullptr;
}

namespace {

void insertAttribute(Imf::Header& header, const ExrAttribute& a) {
  struct Insert {
    Imf::Header& h;
    const std::string& name;
    void operator()(const std::string& v) const { h.insert(name, Imf::StringAttribute(v)); }
    void operator()(int v) const { h.insert(name, Imf::IntAttribute(v)); }
    void operator()(float v) const { h.insert(name, Imf::FloatAttribute(v)); }
    void operator()(const Matrix44f& v) const {
      const auto& m = v.m;
      h.insert(name,
               Imf::M44fAttribute(Imath::M44f(m[0][0], m[0][1], m[0][2], m[0][3], m[1][0], m[1][1], m[1][2], m[1][3],
                                              m[2][0], m[2][1], m[2][2], m[2][3], m[3][0], m[3][1], m[3][2], m[3][3])));
    }
  };
  std::visit(Insert{header, a.name}, a.value);
}

std::optional<ExrAttribute> readAttribute(const char* name, const Imf::Attribute& a) {
  if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a)) return ExrAttribute{name, s->value()};
  if (const auto* i = dynamic_cast<const Imf::IntAttribute*>(&a)) return ExrAttribute{name, i->value()};
  if (const auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a)) return ExrAttribute{name, f->value()};
  if (const auto* m = dynamic_cast<const Imf::M44fAttribute*>(&a)) {
    Matrix44f out;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) out.m[r][c] = m->value()[r][c];
    return ExrAttribute{name, out};
  }
  return std::nullopt;
}

}  // namespace

void writeExrFile(const std::string& path, const ExrLayout& layout, const std::vector<ExrChannel>& channels) {
  if (deflateWrites(layout.compression)) return writeExrDeflate(path, layout, channels);
  try {
    Imf::Header header(box({0, layout.frameWidth, 0, layout.frameHeight}), box(layout.dataWindow), 1.f,
                       Imath::V2f(0, 0), 1.f, Imf::INCREASING_Y, Imf::Compression(layout.compression));
    for (const ExrAttribute& a : layout.attributes) insertAttribute(header, a);
    header.zipCompressionLevel() = layout.zipLevel;
    size_t halfChannels = 0;
    for (const ExrChannel& c : channels) {
      header.channels().insert(c.name, Imf::Channel(pixelType(c.type)));
      halfChannels += c.type == ExrType::Half;
    }
    usePoolOf(layout.threads);
    Imf::OutputFile out(path.c_str(), header, Imf::globalThreadCount());
    // OpenEXR writes a channel only from a slice of its own type, so half channels are
    // narrowed first, a band of rows at a time into one buffer reused for every band:
    // a whole-frame copy would cost a page fault per 4 KB, which on this VM is as
    // expensive as the compression itself.
    const PixelBounds& dw = layout.dataWindow;
    const size_t w = size_t(dw.width());
    const int bandRows = std::min(dw.height(), rowsPerBand(layout.compression, Imf::globalThreadCount()));
    const size_t bandValues = size_t(bandRows) * w * std::max<size_t>(halfChannels, 1);
    std::unique_ptr<half[]> band(new half[bandValues]);
    populateForWrite(band.get(), bandValues * sizeof(half));
    for (int y0 = dw.y0; y0 < dw.y1; y0 += bandRows) {
      const int rows = std::min(bandRows, dw.y1 - y0);
      const size_t skip = size_t(y0 - dw.y0) * w;  // pixels of the data window above the band
      const Imath::V2i origin(dw.x0, y0);
      Imf::FrameBuffer fb;
      size_t h = 0;
      for (const ExrChannel& c : channels) {
        const float* src = c.base + skip * c.stride;
        if (c.type == ExrType::Float) {
          const size_t xs = c.stride * sizeof(float);
          fb.insert(c.name, Imf::Slice::Make(Imf::FLOAT, src, origin, int64_t(w), rows, xs, xs * w));
          continue;
        }
        half* dst = band.get() + h++;
        const size_t n = size_t(rows) * w;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
          for (size_t i = r.begin(); i != r.end(); ++i) dst[i * halfChannels] = half(src[i * c.stride]);
        });
        const size_t xs = halfChannels * sizeof(half);
        fb.insert(c.name, Imf::Slice::Make(Imf::HALF, dst, origin, int64_t(w), rows, xs, xs * w));
      }
      out.setFrameBuffer(fb);
      out.writePixels(rows);
    }
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot write EXR: ") + e.what());
  }
}

int ExrInfo::channelIndex(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

namespace {

// Runs `read` and turns OpenEXR's exceptions into one InputError naming `path`.
template <class Read>
auto readingExr(const std::string& path, Read&& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path, std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace

ExrInfo readExrInfo(const std::string& path, const std::vector<std::string>& only) {
  return readingExr(path, [&] {
    const Imf::InputFile in(path.c_str());
    const Imf::Header& h = in.header();
    const Imath::Box2i dw = h.dataWindow(), disp = h.displayWindow();
    ExrInfo info;
    info.dataWindow = {dw.min.x, dw.max.x + 1, dw.min.y, dw.max.y + 1};
    info.frameWidth = disp.max.x - disp.min.x + 1;
    info.frameHeight = disp.max.y - disp.min.y + 1;
    info.displayAtOrigin = disp.min.x == 0 && disp.min.y == 0;
    info.compression = ExrCompression(std::min(int(h.compression()), int(ExrCompression::Dwab)));
    for (auto a = h.begin(); a != h.end(); ++a)
      if (std::optional<ExrAttribute> kept = readAttribute(a.name(), a.attribute())) info.attributes.push_back(*kept);
    for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
      if (!only.empty() && std::find(only.begin(), only.end(), c.name()) == only.end()) continue;
      if (c.channel().type == Imf::UINT)
        throw InputError(path, std::string("channel ") + c.name() + " is unsigned int");
      info.names.emplace_back(c.name());
      info.types.push_back(c.channel().type == Imf::HALF ? ExrType::Half : ExrType::Float);
    }
    return info;
  });
}

void readExrChannels(const std::string& path, const ExrInfo& info, const std::vector<float*>& planes,
                     size_t rowFloats) {
  readingExr(path, [&] {
    Imf::InputFile in(path.c_str(), Imf::globalThreadCount());
    Imf::FrameBuffer fb;
    const PixelBounds& dw = info.dataWindow;
    for (size_t c = 0; c < info.names.size(); ++c)
      fb.insert(info.names[c], Imf::Slice::Make(Imf::FLOAT, planes[c], Imath::V2i(dw.x0, dw.y0), dw.width(),
                                                dw.height(), sizeof(float), sizeof(float) * rowFloats));
    in.setFrameBuffer(fb);
    in.readPixels(info.dataWindow.y0, info.dataWindow.y1 - 1);
    return 0;
  });
}

ExrPlanes readExrFile(const std::string& path, const std::vector<std::string>& only) {
  ExrPlanes p;
  static_cast<ExrInfo&>(p) = readExrInfo(path, only);
  const PixelBounds& dw = p.dataWindow;
  std::vector<float*> planes;
  for (size_t c = 0; c < p.names.size(); ++c) planes.push_back(p.planes.emplace_back(dw.area()).data());
  readExrChannels(path, p, planes, size_t(dw.width()));
  return p;
}

}  // namespace lumina
