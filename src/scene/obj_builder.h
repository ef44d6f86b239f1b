#pragma once
// The one OBJ core both parsers feed (obj_parser.h, Lumina's own; obj_tinyobj.h, the
// cross-check through tinyobjloader). A parser reads the text into an ObjCorners: the
// attribute arrays, the triangle corners (fanned with fanTriangles) and the runs of
// usemtl and o/g lines. buildObjMesh does everything after that, for both alike: the
// range errors with their file:line, the smooth/textured decision, vertex merging, and
// the materials and part names by their runs. The parsers keep only what their readers
// differ in (chunks and relative indices; tinyobjloader's own checks).
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scene/mtl.h"
#include "scene/obj_mesh.h"

namespace lumina {

struct ObjCorners {
  // A corner that names no normal or texture coordinate.
  static constexpr uint32_t kNone = 0xffffffffu;
  // An index that resolved before the first element (a relative index too far back);
  // above any real count, so buildObjMesh reports it as out of range.
  static constexpr uint32_t kBefore = 0xfffffffeu;

  Vec3d anchor{0, 0, 0};         // the file's first vertex (see ObjData)
  std::vector<Vec3f> positions;  // less the anchor
  std::vector<Vec3f> normals;
  std::vector<Vec2f> uvs;
  // 0-based, 3 per triangle. vn and vt are empty when no corner names one, else parallel
  // to v with kNone where a corner names none. Not yet checked against the counts.
  std::vector<uint32_t> v, vn, vt;
  // (first triangle, name): a usemtl or o/g line holds from that triangle on; "" ends it.
  using Runs = std::vector<std::pair<size_t, std::string>>;
  Runs materialRuns, partRuns;
};

// Appends a, b and c to `out`, one push_back each: insert(end, {a, b, c}) copied its
// initializer list with a call to memmove, a fifth of the 10M-triangle OBJ's parse.
template <class T>
inline void append3(std::vector<T>& out, T a, T b, T c) {
  out.push_back(a);
  out.push_back(b);
  out.push_back(c);
}

// Appends polygon `corners[0..n)` as the fan (0, k, k+1), the triangulation both parsers
// and tinyobjloader use; `out` may be empty to skip (a missing vn or vt array).
inline void fanTriangles(const uint32_t* corners, size_t n, std::vector<uint32_t>& out) {
  for (size_t k = 1; k + 1 < n; ++k) append3(out, corners[0], corners[k], corners[k + 1]);
}

// The mtllib lines of an OBJ, with their 1-based line numbers (for errors).
using MtllibLines = std::vector<std::pair<size_t, std::string>>;

// Reads every library an OBJ names, relative to its folder. Under --sandbox (root not
// empty) a library outside the root is an InputError at its mtllib line; a missing one
// is a warning (scene/mtl.h).
MtlLibrary readObjMaterials(const MtllibLines& mtllibs, const std::string& objPath,
                            const std::filesystem::path& sandboxRoot, Warnings& warnings);

// Throws InputError when `path` is a folder, cannot be opened, or is binary (a NUL in
// its first 4 KiB).
void requireTextObj(const std::string& path);

// Builds the mesh. Throws InputError at the first face (file:line, found by reading
// `path` again) with an index past its array's end.
ObjData buildObjMesh(ObjCorners corners, MtlLibrary materials, const std::string& path, Warnings& warnings);

}  // namespace lumina
