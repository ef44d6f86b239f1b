#pragma once
// EXR files through OpenEXR itself, not through OpenImageIO: the render's start-up path
// then loads OpenEXR's small libraries instead of OpenImageIO's ~260. zip, zips and
// uncompressed files go through OpenEXR's core with libdeflate (output/exr_deflate.h),
// the other compressions through OpenEXR's own, on its thread pool.
#include <string>
#include <variant>
#include <vector>

#include "output/film.h"

namespace lumina {

// OpenEXR's compressions, by the names `exrheader` and OpenImageIO use.
enum class ExrCompression { None, Rle, Zips, Zip, Piz, Pxr24, B44, B44a, Dwaa, Dwab };
constexpr ExrCompression kDefaultCompression = ExrCompression::Zip;
// The deflate level for zip and zips. OpenEXR's own default is 6; on a render's pixels 4
// takes 0.8 of its time for a file about 3% larger (docs/benchmarks.md), so Lumina writes 4.
constexpr int kDefaultZipLevel = 4;

// "zip" -> Zip; throws InputError naming `what` for an unknown name.
ExrCompression parseCompression(const std::string& name, const std::string& what);
const char* compressionName(ExrCompression c);
// Every name parseCompression takes, for help texts.
std::vector<std::string> compressionNames();

enum class ExrType { Half, Float };

// A 4x4 matrix as OpenEXR's M44f attributes hold it: row vectors, p' = p M (Imath's
// convention), so the translation is the last row.
struct Matrix44f {
  float m[4][4];
};
// A header attribute of one of the types Lumina writes and reads back.
struct ExrAttribute {
  std::string name;
  std::variant<std::string, int, float, Matrix44f> value;
};
// The attribute named `name`, or null.
const ExrAttribute* findAttribute(const std::vector<ExrAttribute>& list, const std::string& name);

// One channel to write: `base` points at the value of the data window's first pixel,
// `stride` is the distance in floats between two pixels' values (3 for a colour plane).
struct ExrChannel {
  std::string name;
  ExrType type;
  const float* base;
  size_t stride;
};

struct ExrLayout {
  PixelBounds dataWindow;               // in the frame's pixels
  int frameWidth = 0, frameHeight = 0;  // the display window
  ExrCompression compression = kDefaultCompression;
  int zipLevel = kDefaultZipLevel;  // 1 (fastest) to 9 (smallest), for zip and zips
  int threads = 0;                  // threads compressing this write; 0 = all cores
  std::vector<ExrAttribute> attributes;
};

// Writes the channels as one scanline EXR to `path` (the caller handles atomicity).
// Throws InputError naming `path` when OpenEXR fails (disk full, file-size limit).
void writeExrFile(const std::string& path, const ExrLayout& layout, const std::vector<ExrChannel>& channels);

// What an EXR's header says, for reading it.
struct ExrInfo {
  PixelBounds dataWindow;
  int frameWidth = 0, frameHeight = 0;
  bool displayAtOrigin = true;     // the display window starts at (0, 0)
  std::vector<std::string> names;  // OpenEXR's order (sorted by name)
  std::vector<ExrType> types;
  std::vector<ExrAttribute> attributes;  // string, int, float and M44f attributes
  ExrCompression compression = kDefaultCompression;
  int channelIndex(const std::string& name) const;
};

// An EXR read back as float planes, every channel as stored (half widens exactly).
struct ExrPlanes : ExrInfo {
  std::vector<std::vector<float>> planes;  // one per channel, dataWindow.area() values
};

// The header alone (every channel, or with `only`, just those named). Throws InputError
// naming `path`.
ExrInfo readExrInfo(const std::string& path, const std::vector<std::string>& only = {});
// Reads every channel of `info` (which readExrInfo gave for `path`) into planes that may
// be wider than the data window: channel c's first data-window pixel goes to
// planes[c][0], and each row rowFloats values after the one above it.
void readExrChannels(const std::string& path, const ExrInfo& info, const std::vector<float*>& planes, size_t rowFloats);
// Header and pixels, the planes holding just the data window.
ExrPlanes readExrFile(const std::string& path, const std::vector<std::string>& only = {});

}  // namespace lumina
