#include "fuzz_targets.h"

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stack>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "render/memory_estimate.h"
#include "render/renderer.h"
#include "scene/mtl.h"
#include "scene/obj_mesh.h"
#include "scene/obj_parser.h"
#include "scene/scene_json.h"
#include "util/error.h"

namespace lumina::fuzz {

namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "lumina-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const fs::path& tempDir() {
  static const TempDir dir;
  return dir.path();
}

void writeFile(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void removeFile(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

// The input cut at its first maxParts - 1 NULs.
std::vector<std::string_view> split(const uint8_t* data, size_t size, size_t maxParts) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < maxParts) {
    const size_t nul = rest.find('\0');
    if (nul == std::string_view::npos) break;
    parts.push_back(rest.substr(0, nul));
    rest = rest.substr(nul + 1);
  }
  parts.push_back(rest);
  return parts;
}

// LUMINA_FUZZ_VERBOSE=1: print what the loaders said (to look at one input by hand:
// LUMINA_FUZZ_VERBOSE=1 build-fuzz/fuzz/fuzz_obj FILE).
bool verbose() {
  static const bool on = std::getenv("LUMINA_FUZZ_VERBOSE") != nullptr;
  return on;
}

// README: "Every bad input gets one line on stderr naming the file and the line (OBJ,
// malformed JSON) or the JSON path". Errors and warnings that span lines are findings.
void expectOneLine(const std::string& text, const char* what) {
  if (text.find_first_of("\n\r") != std::string::npos)
    throw Finding(std::string(what) + " spans more than one line: " + text);
}
void expectOneLine(const Warnings& w) {
  for (const std::string& line : w.lines) expectOneLine(line, "warning");
}

// Runs a loader: its result, or the InputError's message (checked to be one line).
template <class T>
struct Outcome {
  std::optional<T> value;
  std::string error;
};
template <class F>
auto attempt(F&& load) -> Outcome<decltype(load())> {
  Outcome<decltype(load())> r;
  try {
    r.value = load();
  } catch (const InputError& e) {
    r.error = e.what();
    if (verbose()) std::fprintf(stderr, "%s\n", e.what());
    expectOneLine(r.error, "error message");
  }
  return r;
}

// A tetrahedron: the OBJ a scene's "file" names when the input carries none.
constexpr const char* kDefaultObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

// Scene files name OBJs and texture maps relative to their folder. An absolute name or one with ".."
// would make the loader read files outside the temporary folder (the scene format
// allows both); such inputs are skipped so that only the files written here are read.
bool namesOnlyLocalFiles(std::string_view text) {
  const nlohmann::json root = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (root.is_discarded()) return true;  // malformed: the loader refuses it before reading files
  std::stack<const nlohmann::json*> todo;
  todo.push(&root);
  while (!todo.empty()) {
    const nlohmann::json* v = todo.top();
    todo.pop();
    if (v->is_object()) {
      for (auto it = v->begin(); it != v->end(); ++it) {
        const bool mapKey = it.key().size() > 4 && it.key().compare(it.key().size() - 4, 4, "_map") == 0;
        if ((it.key() == "file" || mapKey) && it->is_string()) {  // mesh files and texture maps
          const std::string name = it->get<std::string>();
          if (fs::path(name).is_absolute() || name.find("..") != std::string::npos) return false;
        }
        todo.push(&*it);
      }
    } else if (v->is_array()) {
      for (const auto& e : *v) todo.push(&e);
    }
  }
  return true;
}

// Same for an OBJ's mtllib names: any '/' or '\' on a line naming an mtllib skips the
// input (a name without one stays in the OBJ's folder).
bool mtllibsAreLocal(std::string_view obj) {
  for (size_t at = 0; (at = obj.find("mtllib", at)) != std::string_view::npos; at += 6) {
    const size_t bol = obj.rfind('\n', at);
    const size_t from = bol == std::string_view::npos ? 0 : bol + 1;
    const std::string_view line = obj.substr(from, obj.find('\n', at) - from);
    if (line.find_first_of("/\\") != std::string_view::npos) return false;
  }
  return true;
}

// Writes a scene input's OBJ and MTL; returns the JSON text, or nothing for an input
// that would read files outside the temporary folder.
std::optional<std::string> sceneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string_view> parts = split(data, size, 3);
  const std::string_view obj = parts.size() > 1 ? parts[1] : std::string_view(kDefaultObj);
  if (!namesOnlyLocalFiles(parts[0]) || !mtllibsAreLocal(obj)) return std::nullopt;
  writeFile(tempDir() / "in.obj", obj);
  if (parts.size() > 2)
    writeFile(tempDir() / "in.mtl", parts[2]);
  else
    removeFile(tempDir() / "in.mtl");
  return std::string(parts[0]);
}

}  // namespace

void fuzzSceneJson(const uint8_t* data, size_t size) {
  const std::optional<std::string> json = sceneInput(data, size);
  if (!json) return;
  Warnings warnings;
  attempt([&] {
    Scene scene = parseSceneJson(*json, (tempDir() / "scene.json").string(), warnings);
    rebaseNearCamera(scene);
    return true;
  });
  expectOneLine(warnings);
}

void fuzzObj(const uint8_t* data, size_t size) {
  const std::vector<std::string_view> parts = split(data, size, 2);
  const std::string_view obj = parts.back();
  if (!mtllibsAreLocal(obj)) return;
  const std::string path = (tempDir() / "in.obj").string();
  writeFile(path, obj);
  if (parts.size() == 2)
    writeFile(tempDir() / "in.mtl", parts[0]);
  else
    removeFile(tempDir() / "in.mtl");

  Warnings w1, w2, w3;
  LoadOptions fastOptions, tinyOptions;
  fastOptions.objParser = LoadOptions::ObjParser::Fast;
  tinyOptions.objParser = LoadOptions::ObjParser::Tinyobj;
  ObjParserOptions small;
  small.chunkBytes = 7;
  const auto fast = attempt([&] { return readObj(path, w1, fastOptions); });
  const auto tiny = attempt([&] { return readObj(path, w2, tinyOptions); });
  const auto chunked = attempt([&] { return parseObjParallel(path, w3, small); });
  for (const Warnings* w : {&w1, &w2, &w3}) expectOneLine(*w);

  auto said = [](const Outcome<ObjData>& r) {
    return r.value ? std::to_string(r.value->mesh.triangleCount()) + " triangles" : r.error;
  };
  if (verbose())
    std::fprintf(stderr, "fast: %s\ntinyobj: %s\nfast, 7-byte chunks: %s\n", said(fast).c_str(), said(tiny).c_str(),
                 said(chunked).c_str());
  if (fast.value.has_value() != chunked.value.has_value() || fast.error != chunked.error ||
      (fast.value && (fast.value->mesh.indices != chunked.value->mesh.indices ||
                      fast.value->mesh.positions.size() != chunked.value->mesh.positions.size())))
    throw Finding("the chunk size changed the result: 8 MB chunks: " + said(fast) +
                  "; 7-byte chunks: " + said(chunked));
  if (fast.value && tiny.value && fast.value->mesh.triangleCount() != tiny.value->mesh.triangleCount())
    throw Finding("both parsers accept the file but disagree: fast: " + said(fast) + "; tinyobjloader: " + said(tiny));
}

void fuzzMtl(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto parse = [&](Warnings& w) {
    std::istringstream in(text);
    MtlLibrary lib;
    parseMtl(in, "in.mtl", tempDir(), MtlOptions{fs::canonical(tempDir())}, lib, w);
    return lib;
  };
  Warnings w1, w2;
  const auto first = attempt([&] { return parse(w1); });
  const auto second = attempt([&] { return parse(w2); });
  expectOneLine(w1);
  if (first.error != second.error) throw Finding("the same MTL read twice gave different errors");
  if (!first.value) {
    if (first.error.rfind("in.mtl", 0) != 0) throw Finding("an MTL error that does not name in.mtl: " + first.error);
    return;
  }
  const std::string root = fs::canonical(tempDir()).string();
  for (size_t i = 0; i < first.value->materials.size(); ++i) {
    const Material& m = first.value->materials[i];
    for (size_t k = 0; k < kMapSlots; ++k) {
      const TextureMap& map = m.maps[k];
      if (map.file != second.value->materials[i].maps[k].file) throw Finding("the same MTL read twice differs");
      if (!map.empty() && fs::path(map.file).lexically_normal().string().rfind(root, 0) != 0 &&
          fs::path(map.file).lexically_normal().string().rfind(tempDir().string(), 0) != 0)
        throw Finding("a texture name escaped the sandbox: " + map.file);
    }
  }
}

constexpr size_t kMaxTriangles = 10000;
constexpr size_t kMaxInstances = 64;
void fuzzRender(const uint8_t* data, size_t size) {
  const std::optional<std::string> json = sceneInput(data, size);
  if (!json) return;
  Warnings warnings;
  std::optional<Scene> scene =
      attempt([&] { return parseSceneJson(*json, (tempDir() / "scene.json").string(), warnings); }).value;
  expectOneLine(warnings);
  if (!scene) return;
  rebaseNearCamera(*scene);
  if (scene->triangleCount() + scene->instancedTriangleCount() > kMaxTriangles) return;
  if (scene->instances.size() > kMaxInstances) return;
  scene->camera.width = std::min(scene->camera.width, 8);
  scene->camera.height = std::min(scene->camera.height, 8);
  scene->render.spp = 1;
  scene->render.minSpp = 1;  // a scene's target_error then runs the adaptive path too
  scene->render.maxDepth = std::min(scene->render.maxDepth, 3);

  // One thread, capped once for the process: a per-render thread count would give every
  // render a TBB arena of its own, and oneTBB keeps a few KB of each (see render()).
  static const tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
  RenderOptions options;
  options.aovs.depth = options.aovs.normal = options.aovs.albedo = options.aovs.object = true;
  options.aovs.position = options.aovs.passes = options.aovs.samples = true;
  options.aovs.cryptoRanks = 2;
  for (IntersectorKind kind : {IntersectorKind::Embree, IntersectorKind::Reference}) {
    options.intersector = kind;
    attempt([&] {
      try {
        render(*scene, options);
      } catch (const MemoryLimitError&) {
        // A documented refusal (exit 3 in the CLI), not a finding.
      }
      return true;
    });
  }
}

}  // namespace lumina::fuzz
