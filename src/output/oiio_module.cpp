#include "output/oiio_module.h"

#include <stdexcept>

#include "output/module_loader.h"

namespace lumina {

const OiioApi& oiio() {
  // Loaded once; the table is read-only from then on.
  static const OiioApi* const api = [] {
    const auto* table =
        static_cast<const OiioApi*>(openModule("lumina-oiio.so", "lumina_oiio_api", "OpenImageIO module"));
    if (!table || table->version != OiioApi::kVersion)
      throw std::runtime_error("lumina-oiio.so is not this build's OpenImageIO module (rebuild Lumina)");
    return table;
  }();
  return *api;
}

}  // namespace lumina
