#include "output/module_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace lumina {

namespace {

namespace fs = std::filesystem;

bool isWithin(const fs::path& file, const fs::path& dir) {
  const auto [d, f] = std::mismatch(dir.begin(), dir.end(), file.begin(), file.end());
  return d == dir.end();
}

std::vector<fs::path> moduleFolders() {
  // An explicit folder is the only place looked in (a test of the module's absence, or
  // modules kept elsewhere). Otherwise beside the executable, then where `cmake
  // --install` puts them relative to it; the build folder only for executables inside it
  // (the tests and tools in its subfolders), so that an installed binary never reads the
  // build tree.
  if (const char* env = std::getenv("LUMINA_MODULE_DIR"); env && *env) return {fs::path(env)};
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return dirs;
  dirs.push_back(exe.parent_path());
  dirs.push_back((exe.parent_path() / LUMINA_INSTALLED_MODULE_DIR).lexically_normal());
#ifdef LUMINA_BUILD_DIR
  if (isWithin(exe, fs::path(LUMINA_BUILD_DIR))) dirs.emplace_back(LUMINA_BUILD_DIR);
#endif
  return dirs;
}

}  // namespace

const void* openModule(const char* fileName, const char* symbol, const std::string& what) {
  std::string tried;
  for (const fs::path& dir : moduleFolders()) {
    const fs::path file = dir / fileName;
    if (!fs::exists(file)) {
      tried += (tried.empty() ? "" : ", ") + file.string();
      continue;
    }
    // RTLD_LOCAL: the module's libraries stay out of the global namespace.
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error(std::string("cannot load ") + file.string() + ": " + dlerror());
    using Entry = const void* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(handle, symbol));
    if (!entry) throw std::runtime_error(file.string() + " is not " + what + " (no " + symbol + ")");
    return entry();  // the handle stays open for the life of the process, on purpose
  }
  throw std::runtime_error(what + " " + fileName + " not found (looked in " + tried + ")");
}

}  // namespace lumina
