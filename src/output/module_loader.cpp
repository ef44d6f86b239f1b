#include "output/module_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace lumina {

namespace {

namespace fs = std::filesystem;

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
