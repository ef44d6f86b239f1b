#include <cstdio>
#include <sstream>

#include "app/commands.h"
#include "output/film.h"
#include "util/error.h"

namespace lumina {

AovSet parseAovList(const std::string& list) {
  AovSet a;
  std::stringstream s(list);
  std::string name;
  while (std::getline(s, name, ',')) {
    if (name.empty()) continue;
    if (name == "depth" || name == "Z") a.depth = true;
    else if (name == "normal" || name == "N") a.normal = true;
    else if (name == "albedo") a.albedo = true;
    else if (name == "object") a.object = true;
    else if (name == "all") a.depth = a.normal = a.albedo = a.object = true;
    else throw InputError("--aov", "unknown AOV \"" + name + "\" (depth, normal, albedo, object, all)");
  }
  return a;
}

int runReportingErrors(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "lumina: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "lumina: error: out of memory\n");
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lumina: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace lumina
