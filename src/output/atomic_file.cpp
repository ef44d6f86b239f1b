#include "output/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <random>

#include "util/error.h"

namespace lumina {

namespace fs = std::filesystem;

std::string temporaryPathFor(const std::string& path) {
  const fs::path p(path);
  std::random_device rd;
  const std::string name = "." + p.filename().string() + ".tmp-" + std::to_string(getpid()) + "-" +
                           std::to_string(rd() & 0xffffff) + p.extension().string();
  return (p.parent_path() / name).string();
}

void commitTemporary(const std::string& tmp, const std::string& path, bool ok, const std::string& error) {
  std::error_code ec;
  std::string why = error;
  if (ok) {
    fs::rename(tmp, path, ec);
    if (!ec) return;
    why = "cannot move finished file into place: " + ec.message();
  }
  fs::remove(tmp, ec);
  throw InputError(path, "cannot write: " + (why.empty() ? std::string("unknown error") : why));
}

}  // namespace lumina
