#include "output/ocio_module.h"

#include "output/module_loader.h"

namespace lumina {

const OcioApi& ocio() {
  return moduleTable<OcioApi>("lumina-ocio.so", "lumina_ocio_api", "OpenColorIO module");
}

}  // namespace lumina
