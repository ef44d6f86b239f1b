#include "output/ocio_module.h"

#include <stdexcept>

#include "output/module_loader.h"

namespace lumina {

const OcioApi& ocio() {
  static const OcioApi* const api = [] {
    const auto* table =
        static_cast<const OcioApi*>(openModule("lumina-ocio.so", "lumina_ocio_api", "OpenColorIO module"));
    if (!table || table->version != OcioApi::kVersion)
      throw std::runtime_error("lumina-ocio.so is not this build's OpenColorIO module (rebuild Lumina)");
    return table;
  }();
  return *api;
}

}  // namespace lumina
