// lumina-ocio.so: the only code that includes OpenColorIO (see output/ocio_module.h).
#include <OpenColorIO/OpenColorIO.h>

#include <memory>

#include "output/ocio_module.h"

namespace {

namespace OCIO = OCIO_NAMESPACE;

// Linear Rec.709 (D65) to CIE XYZ (D65), ITU-R BT.709 primaries: the render's colours
// into the space OpenColorIO's built-in display transforms start from.
constexpr double kRec709ToXyz[16] = {0.4123907993,
                                     0.3575843394,
                                     0.1804807884,
                                     0,
                                     0.2126390059,
                                     0.7151686788,
                                     0.0721923154,
                                     0,
                                     0.0193308187,
                                     0.1191947798,
                                     0.9505321522,
                                     0,
                                     0,
                                     0,
                                     0,
                                     1};

OCIO::TransformRcPtr builtin(const char* style, OCIO::TransformDirection direction = OCIO::TRANSFORM_DIR_FORWARD) {
  auto t = OCIO::BuiltinTransform::Create();
  t->setStyle(style);
  t->setDirection(direction);
  return t;
}

// Lumina's built-in views, made of OpenColorIO's built-in transforms (no config file):
// "standard", the sRGB display encoding of the linear values (values over 1 clip, as in
// the plain preview, but through OpenColorIO); "filmic", the ACES 1.0 output transform
// (RRT and the SDR video ODT) for an sRGB display: highlights roll off instead of clipping.
OCIO::ConstProcessorRcPtr builtinView(const std::string& view, std::string* error) {
  auto group = OCIO::GroupTransform::Create();
  auto toXyz = OCIO::MatrixTransform::Create();
  toXyz->setMatrix(kRec709ToXyz);
  group->appendTransform(toXyz);
  if (view == "filmic") {
    group->appendTransform(builtin("UTILITY - ACES-AP0_to_CIE-XYZ-D65_BFD", OCIO::TRANSFORM_DIR_INVERSE));
    group->appendTransform(builtin("ACES-OUTPUT - ACES2065-1_to_CIE-XYZ-D65 - SDR-VIDEO_1.0"));
  } else if (view != "standard") {
    *error = "unknown built-in view \"" + view + "\" (standard, filmic; or name an OCIO config)";
    return nullptr;
  }
  group->appendTransform(builtin("DISPLAY - CIE-XYZ-D65_to_sRGB"));
  return OCIO::Config::CreateRaw()->getProcessor(group);
}

struct Resolved {
  OCIO::ConstProcessorRcPtr processor;
  std::string description;
};

bool resolve(const lumina::ViewRequest& r, Resolved& out, std::string* error) {
  try {
    if (r.config.empty()) {
      out.processor = builtinView(r.view, error);
      out.description = "built-in " + r.view;
      return out.processor != nullptr;
    }
    const OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(r.config.c_str());
    const std::string display = r.display.empty() ? config->getDefaultDisplay() : r.display;
    bool known = false;
    for (int i = 0; i < config->getNumDisplays(); ++i) known = known || display == config->getDisplay(i);
    if (!known) {
      *error = r.config + ": no display \"" + display + "\"";
      return false;
    }
    const std::string view = r.view.empty() ? config->getDefaultView(display.c_str()) : r.view;
    known = false;
    for (int i = 0; i < config->getNumViews(display.c_str()); ++i)
      known = known || view == config->getView(display.c_str(), i);
    if (!known) {
      *error = r.config + ": display \"" + display + "\" has no view \"" + view + "\"";
      return false;
    }
    auto t = OCIO::DisplayViewTransform::Create();
    t->setSrc(OCIO::ROLE_SCENE_LINEAR);
    t->setDisplay(display.c_str());
    t->setView(view.c_str());
    out.processor = config->getProcessor(t);
    out.description = display + " / " + view + " (" + r.config + ")";
    return true;
  } catch (const OCIO::Exception& e) {
    *error = (r.config.empty() ? std::string("OpenColorIO") : r.config) + ": " + e.what();
    return false;
  }
}

}  // namespace

struct lumina::OcioView {
  OCIO::ConstCPUProcessorRcPtr cpu;
};

namespace {

lumina::OcioView* resolveView(const lumina::ViewRequest& request, std::string* resolved, std::string* error) {
  Resolved r;
  if (!resolve(request, r, error)) return nullptr;
  try {
    auto view = std::make_unique<lumina::OcioView>();
    view->cpu = r.processor->getDefaultCPUProcessor();
    *resolved = r.description;
    return view.release();
  } catch (const OCIO::Exception& e) {
    *error = std::string("OpenColorIO: ") + e.what();
    return nullptr;
  }
}

bool apply(const lumina::OcioView* view, float* rgb, size_t pixels, std::string* error) {
  try {
    OCIO::PackedImageDesc image(rgb, long(pixels), 1, 3);
    view->cpu->apply(image);
    return true;
  } catch (const OCIO::Exception& e) {
    *error = std::string("OpenColorIO: ") + e.what();
    return false;
  }
}

void release(lumina::OcioView* view) {
  delete view;
}

constexpr lumina::OcioApi kApi{lumina::OcioApi::kVersion, resolveView, apply, release};

}  // namespace

extern "C" __attribute__((visibility("default"))) const lumina::OcioApi* lumina_ocio_api() {
  return &kApi;
}
