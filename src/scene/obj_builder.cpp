#include "scene/obj_builder.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <charconv>
#include <fstream>
#include <map>
#include <unordered_map>

#include "scene/sandbox.h"

namespace lumina {

namespace {

constexpr uint32_t kNone = ObjCorners::kNone;

std::string at(const std::string& path, size_t line) {
  return path + ":" + std::to_string(line);
}

// One index field ("12", "-3"), resolved against the count seen so far; -1 if absent or
// malformed (the parsers refused malformed ones already).
long long resolvedIndex(const std::string& field, size_t seen) {
  long long i = 0;
  if (field.empty() || std::from_chars(field.data(), field.data() + field.size(), i).ec != std::errc()) return -1;
  return i < 0 ? (long long)seen + i : i - 1;
}

// The error for the first face (of three or more corners, in file order) with an index
// outside [0, count) of its kind: read from the file again, which only a failing load does.
InputError firstOutOfRange(const std::string& path, size_t positions, size_t uvs, size_t normals) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t lineNo = 0, seenV = 0, seenVt = 0, seenVn = 0;
  while (getObjLine(in, line)) {
    ++lineNo;
    std::vector<std::string> tokens;
    for (size_t i = line.find_first_not_of(" \t\r"); i != std::string::npos; i = line.find_first_not_of(" \t\r", i)) {
      const size_t e = std::min(line.find_first_of(" \t\r", i), line.size());
      tokens.push_back(line.substr(i, e - i));
      i = e;
    }
    if (tokens.empty()) continue;
    const std::string& key = tokens[0];
    seenV += key == "v";
    seenVt += key == "vt";
    seenVn += key == "vn";
    if (key != "f" || tokens.size() < 4) continue;
    for (size_t c = 1; c < tokens.size(); ++c) {
      const std::string& t = tokens[c];
      const size_t s1 = t.find('/'), s2 = s1 == std::string::npos ? s1 : t.find('/', s1 + 1);
      const long long v = resolvedIndex(t.substr(0, s1), seenV);
      if (v < 0 || size_t(v) >= positions)
        return InputError(at(path, lineNo),
                          "face refers to vertex out of range (file has " + std::to_string(positions) + " vertices)");
      if (s1 == std::string::npos) continue;
      const std::string vtField = t.substr(s1 + 1, s2 == std::string::npos ? std::string::npos : s2 - s1 - 1);
      const long long vt = vtField.empty() ? 0 : resolvedIndex(vtField, seenVt);
      if (vt < 0 || (!vtField.empty() && size_t(vt) >= uvs))
        return InputError(at(path, lineNo), "face refers to texture coordinate out of range (file has " +
                                                std::to_string(uvs) + " texture coordinates)");
      if (s2 == std::string::npos) continue;
      const long long vn = resolvedIndex(t.substr(s2 + 1), seenVn);
      if (vn < 0 || size_t(vn) >= normals)
        return InputError(at(path, lineNo),
                          "face refers to normal out of range (file has " + std::to_string(normals) + " normals)");
    }
  }
  return InputError(path, "face refers to a vertex out of range");
}

// What one pass over the corners finds: an index out of range, and whether every
// corner names a normal and a texture coordinate.
struct CornerCheck {
  bool outOfRange = false, smooth = false, textured = false;
};

CornerCheck checkCorners(const ObjCorners& c) {
  std::atomic<bool> bad{false}, vnMissing{c.vn.empty() || c.normals.empty()}, vtMissing{c.vt.empty() || c.uvs.empty()};
  const size_t nV = c.positions.size(), nVn = c.normals.size(), nVt = c.uvs.size();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, c.v.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    bool b = false, noVn = false, noVt = false;
    for (size_t k = r.begin(); k != r.end(); ++k) {
      b |= c.v[k] >= nV;
      if (!c.vn.empty()) {
        noVn |= c.vn[k] == kNone;
        b |= c.vn[k] != kNone && c.vn[k] >= nVn;
      }
      if (!c.vt.empty()) {
        noVt |= c.vt[k] == kNone;
        b |= c.vt[k] != kNone && c.vt[k] >= nVt;
      }
    }
    if (b) bad = true;
    if (noVn) vnMissing = true;
    if (noVt) vtMissing = true;
  });
  return {bad, !vnMissing, !vtMissing};
}

// One vertex per distinct (position, normal, uv) corner, in first-use order.
void mergeVertices(const ObjCorners& c, bool smooth, bool textured, Mesh& mesh) {
  auto addVertex = [&](size_t k) {
    mesh.positions.push_back(c.positions[c.v[k]]);
    if (smooth) mesh.normals.push_back(c.normals[c.vn[k]]);
    if (textured) mesh.uvs.push_back(c.uvs[c.vt[k]]);
  };
  mesh.indices.resize(c.v.size());
  if (smooth != textured) {  // a pair: one 64-bit key
    const std::vector<uint32_t>& second = smooth ? c.vn : c.vt;
    std::unordered_map<uint64_t, uint32_t> ids;
    ids.reserve(c.positions.size());
    for (size_t k = 0; k < c.v.size(); ++k) {
      auto [it, inserted] = ids.emplace((uint64_t(c.v[k]) << 32) | second[k], uint32_t(mesh.positions.size()));
      if (inserted) addVertex(k);
      mesh.indices[k] = it->second;
    }
    return;
  }
  struct Key {
    uint32_t v, vt, vn;
    bool operator==(const Key& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const {
      return std::hash<uint64_t>()((uint64_t(k.v) << 32) | k.vn) ^ (uint64_t(k.vt) * 0x9e3779b97f4a7c15ull);
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> ids;
  ids.reserve(c.positions.size());
  for (size_t k = 0; k < c.v.size(); ++k) {
    auto [it, inserted] = ids.emplace(Key{c.v[k], c.vt[k], c.vn[k]}, uint32_t(mesh.positions.size()));
    if (inserted) addVertex(k);
    mesh.indices[k] = it->second;
  }
}

// Per-triangle ids from runs; `idOf` maps a run's name to its id, UINT32_MAX for none.
// `out` stays empty when no triangle gets an id.
template <class IdOf>
void fillRuns(const ObjCorners::Runs& runs, size_t triangles, std::vector<uint32_t>& out, IdOf&& idOf) {
  if (runs.empty()) return;
  out.assign(triangles, UINT32_MAX);
  bool assigned = false;
  for (size_t r = 0; r < runs.size(); ++r) {
    const uint32_t id = idOf(runs[r].second);
    const size_t end = r + 1 < runs.size() ? runs[r + 1].first : triangles;
    for (size_t t = runs[r].first; t < end; ++t) out[t] = id;
    assigned = assigned || (id != UINT32_MAX && end > runs[r].first);
  }
  if (!assigned) out.clear();
}

}  // namespace

MtlLibrary readObjMaterials(const MtllibLines& mtllibs, const std::string& objPath,
                            const std::filesystem::path& sandboxRoot, Warnings& warnings) {
  MtlLibrary lib;
  const std::filesystem::path dir = std::filesystem::path(objPath).parent_path();
  for (const auto& [line, name] : mtllibs) {
    const std::string refused = sandboxViolation(name, dir, sandboxRoot);
    if (!refused.empty()) throw InputError(at(objPath, line), "mtllib " + refused);
    readMtlFile(dir / name, objPath, MtlOptions{sandboxRoot}, lib, warnings);
  }
  return lib;
}

void requireTextObj(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not an OBJ file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  char buf[4096];
  in.read(buf, sizeof buf);
  for (std::streamsize i = 0; i < in.gcount(); ++i)
    if (buf[i] == '\0') throw InputError(path, "not a text OBJ file (binary data)");
}

ObjData buildObjMesh(ObjCorners c, MtlLibrary materials, const std::string& path, Warnings& warnings) {
  const CornerCheck check = checkCorners(c);
  if (check.outOfRange) throw firstOutOfRange(path, c.positions.size(), c.uvs.size(), c.normals.size());

  ObjData out;
  out.anchor = c.anchor;
  Mesh& mesh = out.mesh;
  const size_t triangles = c.v.size() / 3;
  if (!check.smooth && !check.textured) {
    // The file's vertex buffer is the mesh's: no per-corner work at all.
    mesh.positions = std::move(c.positions);
    mesh.indices = std::move(c.v);
  } else {
    mergeVertices(c, check.smooth, check.textured, mesh);
  }

  std::map<std::string, bool> warned;
  fillRuns(c.materialRuns, triangles, mesh.triangleMaterials, [&](const std::string& name) {
    if (name.empty()) return UINT32_MAX;
    const auto it = materials.index.find(name);
    if (it != materials.index.end()) return it->second;
    if (!warned[name]) {
      warned[name] = true;
      warnings.add(path, "material [ '" + name + "' ] not found in .mtl");
    }
    return UINT32_MAX;
  });
  // Part names stay runs (they name long stretches of triangles); UINT32_MAX: no part.
  std::map<std::string, uint32_t> partIds;
  bool named = false;
  mesh.triangleNames.append(0, UINT32_MAX);  // the triangles before the first part (replaced if none)
  for (size_t r = 0; r < c.partRuns.size(); ++r) {
    const auto& [start, name] = c.partRuns[r];
    const size_t end = r + 1 < c.partRuns.size() ? c.partRuns[r + 1].first : triangles;
    if (name.empty() || end <= start) continue;
    const auto [it, inserted] = partIds.emplace(name, uint32_t(out.partNames.size()));
    if (inserted) out.partNames.push_back(name);
    mesh.triangleNames.append(uint32_t(start), it->second);
    if (end < triangles) mesh.triangleNames.append(uint32_t(end), UINT32_MAX);
    named = true;
  }
  if (!named) mesh.triangleNames = {};
  out.materials = std::move(materials.materials);
  return out;
}

}  // namespace lumina
