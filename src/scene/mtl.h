#pragma once
// MTL material libraries, read by Lumina itself (both OBJ parsers use this): colours,
// illum models, texture maps with their options, and errors that name file:line.
// tinyobjloader reads a map's name to the end of its line (so "-bm 1.5" after a name
// became part of it), keeps no line numbers and lets malformed numbers pass as 0.
#include <filesystem>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "util/error.h"

namespace lumina {

struct MtlLibrary {
  std::vector<Material> materials;        // in file order, first definition of each name
  std::map<std::string, uint32_t> index;  // name -> position in materials
};

struct MtlOptions {
  std::filesystem::path sandboxRoot;  // --sandbox: texture files must lie in it (empty: anywhere)
};

// Reads one .mtl stream; `file` names it in messages, texture names resolve against
// `dir`. Appends to `lib` (a name already defined keeps its first definition, with a
// warning). Throws InputError naming file:line for malformed values and options.
void parseMtl(std::istream& in, const std::string& file, const std::filesystem::path& dir, const MtlOptions& options,
              MtlLibrary& lib, Warnings& warnings);

// Opens and parses a library; a missing one is a warning naming it, as before.
void readMtlFile(const std::filesystem::path& path, const std::string& referencedFrom, const MtlOptions& options,
                 MtlLibrary& lib, Warnings& warnings);

// The numbers of one MTL material, before they are mapped onto Lumina's model.
struct MtlValues {
  float ka[3] = {0, 0, 0}, kd[3] = {0, 0, 0}, ks[3] = {0, 0, 0}, tf[3] = {1, 1, 1}, ke[3] = {0, 0, 0};
  float ns = 0.f, ni = 1.f, dissolve = 1.f;
  int illum = 2;
};
// Maps one MTL material onto Lumina's Blinn-Phong + Whitted model: the illum table in
// docs/scene-format.md.
Material materialFromMtl(const std::string& name, const MtlValues& v);

// One texture statement's arguments ("-s 2 2 -clamp on dir\\wood grain.png"): options in
// any position, the remaining words the file name (spaces kept, backslashes read as
// folder separators). Throws InputError(where, ...) for a malformed option.
TextureMap parseTextureArguments(const std::string& args, const std::string& where, const std::filesystem::path& dir,
                                 const MtlOptions& options);

}  // namespace lumina
