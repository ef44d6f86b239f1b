#pragma once
// OpenColorIO's view transforms for the 8-bit preview, in a module of its own
// (lumina-ocio.so, see output/module_loader.h): only a preview through a view transform
// loads OpenColorIO and its libraries.
#include <cstddef>
#include <string>
#include <vector>

namespace lumina {

// Where a view transform comes from: Lumina's built-in views (config empty), or an
// OpenColorIO config file whose display and view are named (empty: the config's
// defaults).
struct ViewRequest {
  std::string config;   // a .ocio file; empty: the built-in views
  std::string display;  // the config's display; empty: its default
  std::string view;     // built-in: "standard" or "filmic"; config: its view (empty: default)
};

// A request resolved by the module: its config read and its processor built, once for
// every image it is applied to. Defined in the module alone.
struct OcioView;

struct OcioApi {
  static constexpr int kVersion = 2;
  int version;
  // Resolves a request, with *resolved naming the display and view it gives ("sRGB /
  // ACES 1.0 SDR-video"); null, with *error, for a config, display or view that cannot
  // be used. The caller releases it.
  OcioView* (*resolve)(const ViewRequest& request, std::string* resolved, std::string* error);
  // Applies the view to `pixels` interleaved linear RGB values in place (the render's
  // scene-linear Rec.709, the config's scene_linear role), leaving display-encoded values.
  bool (*apply)(const OcioView* view, float* rgb, size_t pixels, std::string* error);
  void (*release)(OcioView* view);
};

// The module's table, loaded on first use; throws std::runtime_error when it cannot be.
const OcioApi& ocio();

}  // namespace lumina

extern "C" const lumina::OcioApi* lumina_ocio_api();
