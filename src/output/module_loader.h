#pragma once
// Lumina's on-demand modules (lumina-oiio.so, lumina-ocio.so): libraries with many or
// heavy dependencies that only some runs need, opened with dlopen on first use so that a
// plain render's start-up never loads them.
#include <string>

namespace lumina {

// Opens module `fileName` and returns what its entry point `symbol` (a function taking
// nothing and returning a pointer to the module's table) returns. Looked for in
// $LUMINA_MODULE_DIR alone when that is set, otherwise beside the running executable,
// then in the build folder it was built in. Throws std::runtime_error saying where it
// looked, or why it could not be opened; `what` names the module in messages.
const void* openModule(const char* fileName, const char* symbol, const std::string& what);

}  // namespace lumina
