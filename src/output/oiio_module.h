#pragma once
// OpenImageIO, loaded only by the runs that need it. Debian's OpenImageIO pulls in about
// 260 shared libraries (codecs, OpenCV, GDAL's proj, TLS...), and loading them costs
// half a second before main() even starts; a render that writes EXR and PNG needs none
// of them. So everything OpenImageIO does for Lumina (JPEG and other formats, reading
// arbitrary reference images, colour maps) lives in a module of its own, lumina-oiio.so,
// built beside the executable and opened with dlopen on first use.
//
// The module is built from this project by the same compiler, so the table below passes
// C++ types; the version field guards against a stale module from another build.
#include <cstdint>
#include <string>
#include <vector>

namespace lumina {

// One filtered texture lookup (OpenImageIO's TextureSystem): s, t in OpenImageIO's
// convention (t = 0 is the image's top row) with their screen-space derivatives.
struct TextureQuery {
  float s, t, dsdx, dtdx, dsdy, dtdy;
  bool clamp;    // clamp outside [0, 1] instead of repeating
  bool closest;  // one texel of the finest level, unfiltered (cut-out tests)
  int firstChannel, channels;
};

struct TextureFileInfo {
  int width = 0, height = 0, channels = 0;
  bool integer = false;    // stored as integers (8- or 16-bit): display-referred sRGB
  bool mipmapped = false;  // the file has its own MIP levels (maketx); else made on load
};

struct OiioApi {
  static constexpr int kVersion = 3;
  int version;
  // Writes interleaved 8-bit sRGB pixels in the format of `path`'s extension.
  bool (*write8)(const std::string& path, int width, int height, int channels, const uint8_t* px, int quality,
                 std::string* error);
  // Reads an image's first three channels as linear float RGB (EXR as stored, 8-bit
  // formats decoded from sRGB).
  bool (*readLinearRgb)(const std::string& path, int* width, int* height, std::vector<float>* rgb, std::string* error);
  // Maps values in [0, 1] through a named OpenImageIO colour map ("inferno") to RGB.
  bool (*colorMap)(const std::vector<float>& values, int width, int height, const char* map, std::vector<float>* rgb,
                   std::string* error);
  // A TextureSystem of its own (not the shared one) whose cache holds at most
  // maxMemoryMB; destroyed with textureSystemDestroy.
  void* (*textureSystemCreate)(int maxMemoryMB);
  void (*textureSystemDestroy)(void* ts);
  // Per-thread state, made and destroyed explicitly by its one thread's user: with the
  // implicit per-thread state, TBB's long-lived workers kept the tiles of a destroyed
  // TextureSystem alive (and could reuse its stale state on a new one).
  void* (*textureThreadCreate)(void* ts);
  void (*textureThreadDestroy)(void* ts, void* thread);
  // An opened texture's handle (nullptr, with *error, when it cannot be read).
  void* (*textureHandle)(void* ts, void* thread, const std::string& path, TextureFileInfo* info, std::string* error);
  // Filtered values of q.channels channels into out; false on a read error.
  bool (*texture)(void* ts, void* thread, void* handle, const TextureQuery& q, float* out);
  // What the cache holds now and the most it may hold, in MB.
  void (*textureMemory)(void* ts, double* usedMB, double* limitMB);
};

// The module's table, loaded on the first call. Looked for in $LUMINA_MODULE_DIR alone
// when that is set, otherwise beside the running executable, then in the build folder it
// was built in. Throws std::runtime_error saying where it looked when it cannot be loaded.
const OiioApi& oiio();

}  // namespace lumina

// The one symbol the module exports.
extern "C" const lumina::OiioApi* lumina_oiio_api();
