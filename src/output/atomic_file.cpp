#include "output/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "util/error.h"

namespace lumina {

namespace fs = std::filesystem;

void checkCanCreate(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path, "output path is a folder");
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec)) throw InputError(path, "output folder " + parent.string() + " does not exist");
  if (access(parent.c_str(), W_OK) != 0)
    throw InputError(path, "output folder " + parent.string() + " is not writable");
}

void writeTextAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = temporaryPathFor(path);
  bool ok = false;
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    ok = bool(out);
  }
  commitTemporary(tmp, path, ok, "cannot write file (disk full?)");
}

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
