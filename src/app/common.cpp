#include <cstdio>
#include <sstream>

#include "app/commands.h"
#include "output/film.h"
#include "render/memory_estimate.h"
#include "util/error.h"

namespace lumina {

AovSet parseAovList(const std::string& list) {
  AovSet a;
  std::stringstream s(list);
  std::string name;
  while (std::getline(s, name, ',')) {
    if (name.empty()) continue;
    if (name == "depth" || name == "Z")
      a.depth = true;
    else if (name == "normal" || name == "N")
      a.normal = true;
    else if (name == "albedo")
      a.albedo = true;
    else if (name == "object")
      a.object = true;
    else if (name == "position" || name == "P")
      a.position = true;
    else if (name == "passes")
      a.passes = true;
    else if (name == "cryptomatte")
      a.cryptoRanks = kDefaultCryptoRanks;
    else if (name == "samples")
      a.samples = true;
    else if (name == "all") {
      a.depth = a.normal = a.albedo = a.object = a.position = a.passes = true;
      a.cryptoRanks = kDefaultCryptoRanks;
    } else
      throw InputError("--aov", "unknown AOV \"" + name +
                                    "\" (depth, normal, albedo, object, position, passes, cryptomatte, samples, all)");
  }
  return a;
}

Cluster::Failure failureOf(const std::function<void()>& body) {
  try {
    body();
    return {};
  } catch (const InputError& e) {
    return {e.what(), 2};
  } catch (const std::bad_alloc&) {
    return {"out of memory", 3};
  } catch (const MemoryLimitError& e) {
    return {e.what(), 3};
  } catch (const std::exception& e) {
    return {e.what(), 1};
  }
}

int runReportingErrors(const std::function<int()>& body) {
  int code = 0;
  const Cluster::Failure f = failureOf([&] { code = body(); });
  if (f.message.empty()) return code;
  std::fprintf(stderr, "lumina: error: %s\n", f.message.c_str());
  return f.exitCode;
}

}  // namespace lumina
