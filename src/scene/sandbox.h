#pragma once
// --sandbox: a scene from an untrusted source may read only files inside the folder of
// the scene file. Scene files and OBJs name other files (meshes, MTL libraries); each
// name is resolved relative to the file that names it, and refused when it is absolute
// or, once `..` and symlinks are resolved, lands outside that folder.
#include <filesystem>
#include <string>

namespace lumina {

// Why `named` (as written in a file in folder `base`) may not be read under a sandbox
// rooted at `root` (a canonical folder), or "" when it may. An empty root: no sandbox.
std::string sandboxViolation(const std::string& named, const std::filesystem::path& base,
                             const std::filesystem::path& root);

// The sandbox root for a scene file: its folder, canonical.
std::filesystem::path sandboxRootFor(const std::string& sceneFile);

}  // namespace lumina
