#include "scene/sandbox.h"

namespace lumina {

namespace fs = std::filesystem;

std::string sandboxViolation(const std::string& named, const fs::path& base, const fs::path& root) {
  if (root.empty()) return "";
  if (fs::path(named).is_absolute()) return "\"" + named + "\" is an absolute path (--sandbox)";
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(base / named, ec);
  if (ec) return "\"" + named + "\" cannot be resolved (--sandbox): " + ec.message();
  // Component by component, so that /scenes/a-b is not taken to be inside /scenes/a.
  auto r = root.begin();
  auto p = resolved.begin();
  for (; r != root.end(); ++r, ++p)
    if (p == resolved.end() || *p != *r)
      return "\"" + named + "\" leads outside the scene's folder " + root.string() + " (--sandbox)";
  return "";
}

fs::path sandboxRootFor(const std::string& sceneFile) {
  std::error_code ec;
  fs::path dir = fs::path(sceneFile).parent_path();
  if (dir.empty()) dir = ".";
  const fs::path root = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  return root;
}

}  // namespace lumina
