#pragma once
// Every output is written under a temporary name in its destination folder and renamed
// into place only once complete, so a failed or interrupted write never leaves a
// truncated file or clobbers a good one.
#include <exception>
#include <string>

namespace lumina {

// Checks before any work that `path` could be created: not a folder, its parent folder
// exists and is writable. Throws InputError naming the path.
void checkCanCreate(const std::string& path);

// Writes `text` to `path` through a temporary file; throws InputError on failure.
void writeTextAtomically(const std::string& path, const std::string& text);

// A fresh hidden name beside `path`, keeping its extension (writers pick the format by it).
std::string temporaryPathFor(const std::string& path);

// Renames a finished `tmp` onto `path` when `ok`; otherwise (or if the rename fails)
// removes `tmp` and throws InputError naming `path` with `error`.
void commitTemporary(const std::string& tmp, const std::string& path, bool ok, const std::string& error);

// Runs `write(tmp)` on a temporary name beside `path` and renames it into place only if
// it returned without throwing; otherwise removes it and throws InputError naming `path`
// with the writer's message, leaving `path` as it was.
template <class Write>
void writeThroughTemporary(const std::string& path, Write&& write) {
  const std::string tmp = temporaryPathFor(path);
  std::string error;
  bool ok = true;
  try {
    write(tmp);
  } catch (const std::exception& e) {
    ok = false;
    error = e.what();
  }
  commitTemporary(tmp, path, ok, error);
}

}  // namespace lumina
