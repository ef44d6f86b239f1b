#include "output/oiio_module.h"

#include "output/module_loader.h"

namespace lumina {

const OiioApi& oiio() {
  return moduleTable<OiioApi>("lumina-oiio.so", "lumina_oiio_api", "OpenImageIO module");
}

}  // namespace lumina
