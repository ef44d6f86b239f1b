#pragma once
// The fuzz targets' bodies (fuzz_targets.cpp, the library lumina_fuzz_targets), shared by
// the libFuzzer entry points (fuzz_*.cpp) and by tests/fuzz/replay_test.cpp, which replays the seed corpus and the
// regression inputs through them in the ordinary (unsanitized) build.
//
// Each body takes one input and returns normally when the loaders either load it or
// refuse it with a lumina::InputError of one line. Anything else escapes: any other
// exception from Lumina, or a fuzz::Finding when an invariant the project documents is
// broken. Under libFuzzer an escaping exception ends the process, which is a finding.
//
// Input layout: files separated by NUL bytes (text files never hold one; the last part
// keeps any further NULs). Scene targets: the JSON scene, then optionally a NUL and the
// OBJ "in.obj" (without one, in.obj is a tetrahedron), then a NUL and the MTL "in.mtl".
// fuzz_obj: the OBJ alone, or an MTL ("in.mtl"), a NUL, then the OBJ. The files are
// written to a per-process temporary folder, rewritten in place for every input and
// removed at exit; nothing else is in it.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

namespace lumina::fuzz {

// A broken invariant (not a bad input): what the fuzzer is looking for.
struct Finding : std::logic_error {
  using std::logic_error::logic_error;
};

// fuzz_scene_json: parseSceneJson (with LoadOptions' default OBJ parser for the OBJs a
// scene names) and the camera-relative rebase every loaded scene gets.
void fuzzSceneJson(const uint8_t* data, size_t size);

// fuzz_obj: both OBJ parsers (readObj with LoadOptions::ObjParser::Fast and ::Tinyobj),
// and Lumina's parser again with 7-byte chunks. Cross-checks, where the project states
// them as invariants:
// - the chunk size never changes the result (obj_parser.h: chunks split at line
//   boundaries; ObjParser.ChunkSizeDoesNotChangeTheResult): the same mesh or the same error;
// - obj_parser.h: the parser "accepts what tinyobjloader accepts for geometry", and the
//   README and ObjParser.MatchesTinyobjloaderOnEveryObjInTheRepository hold the two to the
//   same triangles. Only the triangle count is compared, and only when both accept the
//   file: tinyobjloader accepts much that Lumina's stricter parser refuses, and refusals
//   are not promised to match on arbitrary input.
void fuzzObj(const uint8_t* data, size_t size);

// fuzz_mtl: Lumina's MTL reader (scene/mtl.h) on arbitrary text, sandboxed to the
// fuzz folder. Invariants:
// - it loads, or refuses with a one-line InputError naming "in.mtl:LINE";
// - every map it keeps names a file inside the sandbox (a name never escapes it);
// - reading the same text twice gives the same materials and maps.
void fuzzMtl(const uint8_t* data, size_t size);

// fuzz_render: the whole render path at tiny sizes. The scene is loaded as in
// fuzzSceneJson, clamped to at most 8x8 pixels, 1 spp and depth 3, then rendered on one
// thread with Embree and with the double-precision reference intersector, every AOV on.
// Scenes over kMaxTriangles placed triangles or kMaxInstances instances are skipped (a
// budget, not a finding). Embree's device errors (std::runtime_error) are findings.
void fuzzRender(const uint8_t* data, size_t size);

}  // namespace lumina::fuzz
