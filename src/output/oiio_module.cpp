#include "output/oiio_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace lumina {

namespace {

namespace fs = std::filesystem;
constexpr const char* kModuleName = "lumina-oiio.so";

std::vector<fs::path> moduleFolders() {
  // An explicit folder is the only place looked in (an installation, or a test of the
  // module's absence); otherwise beside the executable, then the build folder.
  if (const char* env = std::getenv("LUMINA_MODULE_DIR"); env && *env) return {fs::path(env)};
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path());
#ifdef LUMINA_MODULE_DIR
  dirs.emplace_back(LUMINA_MODULE_DIR);
#endif
  return dirs;
}

const OiioApi* load() {
  std::string tried;
  for (const fs::path& dir : moduleFolders()) {
    const fs::path file = dir / kModuleName;
    if (!fs::exists(file)) {
      tried += (tried.empty() ? "" : ", ") + file.string();
      continue;
    }
    // RTLD_LOCAL: OpenImageIO's libraries stay out of the global namespace.
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error(std::string("cannot load ") + file.string() + ": " + dlerror());
    using Entry = const OiioApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, "lumina_oiio_api"));
    const OiioApi* api = entry ? entry() : nullptr;
    if (!api || api->version != OiioApi::kVersion)
      throw std::runtime_error(file.string() + " is not this build's OpenImageIO module (rebuild Lumina)");
    return api;  // the handle stays open for the life of the process, on purpose
  }
  throw std::runtime_error(std::string("OpenImageIO module ") + kModuleName + " not found (looked in " + tried + ")");
}

}  // namespace

const OiioApi& oiio() {
  // Loaded once; the table is read-only from then on.
  static const OiioApi* const api = load();
  return *api;
}

}  // namespace lumina
