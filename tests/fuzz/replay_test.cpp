// The fuzz targets' seed corpus and every regression input they found (tests/fuzz/corpus/
// and tests/fuzz/regressions/, one folder per target) replayed through the same bodies
// the libFuzzer targets run (fuzz/fuzz_targets.h), in this ordinary build: each input
// must load, or be refused with a one-line InputError, and keep the invariants the
// targets check; nothing else may escape.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_targets.h"

namespace lumina {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> inputsOf(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(LUMINA_SOURCE_DIR) / "tests" / "fuzz" / kind / target;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Returns how many inputs were replayed.
size_t replay(const std::string& target, void (*run)(const uint8_t*, size_t)) {
  const std::vector<fs::path> files = inputsOf(target);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped: " << e.what();
    } catch (...) {
      ADD_FAILURE() << "escaped: an exception that is not a std::exception";
    }
  }
  return files.size();
}

TEST(FuzzReplay, SceneJson) {
  EXPECT_GE(replay("fuzz_scene_json", fuzz::fuzzSceneJson), 15u);
}
TEST(FuzzReplay, Obj) {
  EXPECT_GE(replay("fuzz_obj", fuzz::fuzzObj), 15u);
}
TEST(FuzzReplay, Mtl) {
  EXPECT_GE(replay("fuzz_mtl", fuzz::fuzzMtl), 15u);
}
TEST(FuzzReplay, Render) {
  EXPECT_GE(replay("fuzz_render", fuzz::fuzzRender), 15u);
}

}  // namespace
}  // namespace lumina
