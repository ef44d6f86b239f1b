#pragma once
// Lumina's on-demand modules (lumina-oiio.so, lumina-ocio.so): libraries with many or
// heavy dependencies that only some runs need, opened with dlopen on first use so that a
// plain render's start-up never loads them.
#include <stdexcept>
#include <string>

namespace lumina {

// Opens module `fileName` and returns what its entry point `symbol` (a function taking
// nothing and returning a pointer to the module's table) returns. Looked for in
// $LUMINA_MODULE_DIR alone when that is set; otherwise beside the running executable,
// then in the installed layout's module folder relative to it (bin/../lib/lumina), then,
// for an executable inside the build folder, in that folder. Throws std::runtime_error saying where it
// looked, or why it could not be opened; `what` names the module in messages.
const void* openModule(const char* fileName, const char* symbol, const std::string& what);

// The table of type Api (with its kVersion and version fields) that module `fileName`
// exports, opened on the first call, read-only from then on. A stale module from another
// build (another version) is an error naming it.
template <class Api>
const Api& moduleTable(const char* fileName, const char* symbol, const std::string& what) {
  static const Api* const api = [&] {
    const auto* table = static_cast<const Api*>(openModule(fileName, symbol, what));
    if (!table || table->version != Api::kVersion)
      throw std::runtime_error(std::string(fileName) + " is not this build's " + what + " (rebuild Lumina)");
    return table;
  }();
  return *api;
}

}  // namespace lumina
