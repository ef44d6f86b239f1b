#include "scene/mtl.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "scene/obj_mesh.h"
#include "scene/sandbox.h"

namespace lumina {

namespace {

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

bool parseFloat(const std::string& word, float& out) {
  const char* b = word.data();
  const char* e = b + word.size();
  if (b < e && *b == '+') ++b;  // from_chars takes no leading '+'
  double d = 0;
  const auto r = std::from_chars(b, e, d);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(d)) return false;
  out = float(d);
  return std::isfinite(out);
}

// Texture options and how many numbers each takes (at least, at most).
struct OptionSpec {
  const char* name;
  int minArgs, maxArgs;
  bool numeric;
};
constexpr OptionSpec kOptions[] = {
    {"-blendu", 1, 1, false}, {"-blendv", 1, 1, false},     {"-clamp", 1, 1, false}, {"-cc", 1, 1, false},
    {"-boost", 1, 1, true},   {"-bm", 1, 1, true},          {"-mm", 1, 2, true},     {"-o", 1, 3, true},
    {"-s", 1, 3, true},       {"-t", 1, 3, true},           {"-texres", 1, 1, true}, {"-imfchan", 1, 1, false},
    {"-type", 1, 1, false},   {"-colorspace", 1, 1, false},
};

const OptionSpec* findOption(const std::string& w) {
  for (const OptionSpec& o : kOptions)
    if (w == o.name) return &o;
  return nullptr;
}

bool parseOnOff(const std::string& w, bool& out) {
  if (w == "on") return out = true, true;
  if (w == "off") return out = false, true;
  return false;
}

}  // namespace

const char* mapSlotName(MapSlot slot) {
  switch (slot) {
    case MapSlot::Ambient:
      return "map_Ka";
    case MapSlot::Diffuse:
      return "map_Kd";
    case MapSlot::Specular:
      return "map_Ks";
    case MapSlot::Shininess:
      return "map_Ns";
    case MapSlot::Opacity:
      return "map_d";
    case MapSlot::Bump:
      return "bump";
    case MapSlot::Normal:
      return "norm";
    case MapSlot::Count:
      break;
  }
  return "?";
}

TextureMap parseTextureArguments(const std::string& args, const std::string& where, const std::filesystem::path& dir,
                                 const MtlOptions& options) {
  TextureMap map;
  // Positions of the words in `args`, so that a name keeps its own spacing.
  std::vector<std::pair<size_t, size_t>> spans;
  for (size_t i = args.find_first_not_of(" \t"); i != std::string::npos; i = args.find_first_not_of(" \t", i)) {
    const size_t e = std::min(args.find_first_of(" \t", i), args.size());
    spans.emplace_back(i, e);
    i = e;
  }
  auto word = [&](size_t k) { return args.substr(spans[k].first, spans[k].second - spans[k].first); };
  size_t nameBegin = std::string::npos, nameEnd = 0;
  for (size_t k = 0; k < spans.size();) {
    const std::string w = word(k);
    const OptionSpec* opt = nameBegin == std::string::npos || w[0] == '-' ? findOption(w) : nullptr;
    if (!opt) {
      if (nameBegin == std::string::npos) nameBegin = spans[k].first;
      nameEnd = spans[k].second;
      ++k;
      continue;
    }
    ++k;
    std::vector<float> nums;
    std::string value;
    if (opt->numeric) {
      float f;
      while (k < spans.size() && int(nums.size()) < opt->maxArgs && parseFloat(word(k), f)) {
        nums.push_back(f);
        ++k;
      }
      if (int(nums.size()) < opt->minArgs)
        throw InputError(where, std::string("texture option ") + opt->name + " needs a number");
    } else {
      if (k >= spans.size()) throw InputError(where, std::string("texture option ") + opt->name + " needs a value");
      value = word(k++);
    }
    const std::string name = opt->name;
    if (name == "-clamp" || name == "-blendu" || name == "-blendv" || name == "-cc") {
      bool on = false;
      if (!parseOnOff(value, on))
        throw InputError(where, "texture option " + name + " takes on or off, not \"" + value + "\"");
      if (name == "-clamp") map.clamp = on;
    } else if (name == "-o" || name == "-s") {
      float* target = name == "-o" ? map.offset : map.scale;
      // "-s 2" scales u; v keeps its default unless given (as the MTL specification reads).
      for (size_t i = 0; i < std::min<size_t>(2, nums.size()); ++i) target[i] = nums[i];
    } else if (name == "-bm") {
      map.bumpMultiplier = nums[0];
    } else if (name == "-imfchan") {
      static const std::string kChannels = "rgbmlz";
      if (value.size() != 1 || kChannels.find(value[0]) == std::string::npos)
        throw InputError(where, "texture option -imfchan takes r, g, b, m, l or z, not \"" + value + "\"");
      const char c = value[0];
      map.channel = c == 'r' ? 0 : c == 'g' ? 1 : c == 'b' ? 2 : c == 'm' ? 3 : -1;
    } else if (name == "-texres" && !(nums[0] > 0.f)) {
      throw InputError(where, "texture option -texres needs a positive size");
    }
    // -boost, -mm, -t, -texres, -type and -colorspace are read and have no effect on a
    // Whitted render of a 2D map (docs/scene-format.md).
  }
  if (nameBegin == std::string::npos) throw InputError(where, "texture statement names no file");
  std::string file = args.substr(nameBegin, nameEnd - nameBegin);
  std::replace(file.begin(), file.end(), '\\', '/');  // Windows exports
  const std::string refused = sandboxViolation(file, dir, options.sandboxRoot);
  if (!refused.empty()) throw InputError(where, "texture " + refused);
  const std::filesystem::path p(file);
  map.file = (p.is_absolute() ? p : dir / p).lexically_normal().string();
  return map;
}

namespace {
// illum 4, 6, 7 and 9 are glass (docs/scene-format.md's table).
bool isGlass(int illum) {
  return illum == 4 || illum == 6 || illum == 7 || illum == 9;
}
}  // namespace

Material materialFromMtl(const std::string& name, const MtlValues& v) {
  Material m;
  m.name = name;
  m.ambient = {v.ka[0], v.ka[1], v.ka[2]};
  m.diffuse = {v.kd[0], v.kd[1], v.kd[2]};
  m.specular = {v.ks[0], v.ks[1], v.ks[2]};
  m.shininess = v.ns > 0 ? v.ns : 1.f;
  m.ior = v.ni > 0 ? v.ni : 1.f;
  m.opacity = std::clamp(v.dissolve, 0.f, 1.f);
  m.emission = {std::max(0.f, v.ke[0]), std::max(0.f, v.ke[1]), std::max(0.f, v.ke[2])};
  const float ksMax = std::max(v.ks[0], std::max(v.ks[1], v.ks[2]));
  const bool glass = isGlass(v.illum);
  switch (v.illum) {
    case 0:
      m.unlit = true;
      break;
    case 1:
      m.specular = Color(0.f);
      break;
    case 3:
    case 8:
      m.reflect = ksMax;
      break;  // Ks is the mirror's colour; its largest
    case 4:
    case 6:
      m.reflect = ksMax;
      break;  // component is the (scalar) weight
    case 5:
      m.reflect = 1.f;
      m.fresnelF0 = ksMax;
      break;  // Ks at normal incidence
    case 7: {
      const float r = (m.ior - 1.f) / (m.ior + 1.f);
      m.reflect = 1.f;
      m.fresnelF0 = r * r;
      break;
    }
    default:
      break;  // 2 (and 9's reflection is off; 10 is documented as 2)
  }
  if (glass) {
    m.transmit = v.dissolve < 1.f ? 1.f - m.opacity : 1.f;
    m.filter = {v.tf[0], v.tf[1], v.tf[2]};
  } else if (v.dissolve < 1.f) {
    m.transmit = 1.f - m.opacity;  // d is opacity; what is not opaque transmits
  }
  return m;
}

void parseMtl(std::istream& in, const std::string& file, const std::filesystem::path& dir, const MtlOptions& options,
              MtlLibrary& lib, Warnings& warnings) {
  struct Pending {
    std::string name;
    size_t line = 0;
    MtlValues v;
    bool hasD = false, hasTr = false;
    TextureMap maps[kMapSlots];
  };
  Pending cur;
  bool open = false;
  auto finish = [&] {
    if (!open) return;
    Material m = materialFromMtl(cur.name, cur.v);
    for (size_t i = 0; i < kMapSlots; ++i) m.maps[i] = cur.maps[i];
    const int il = cur.v.illum;
    // With map_d, d scales the map's opacity (a cut-out) instead of making the surface
    // transmit; glass keeps its transmission.
    if (m.cutout() && !isGlass(il)) m.transmit = 0.f;
    const std::string where = file + ":" + std::to_string(cur.line);
    if (cur.v.illum < 0 || cur.v.illum > 10)
      warnings.add(where, "illum " + std::to_string(cur.v.illum) + " is not 0 to 10; shaded as illum 2");
    if (cur.v.illum == 10) warnings.add(where, "illum 10 (shadow matte) is shaded as illum 2");
    if (lib.index.count(cur.name)) {
      warnings.add(where, "material \"" + cur.name + "\" defined again; the first definition is used");
    } else {
      lib.index[cur.name] = uint32_t(lib.materials.size());
      lib.materials.push_back(std::move(m));
    }
    open = false;
  };

  std::string line;
  for (size_t lineNo = 1; getObjLine(in, line); ++lineNo) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    const size_t b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    const size_t ke = std::min(line.find_first_of(" \t", b), line.size());
    const std::string key = line.substr(b, ke - b);
    std::string rest = line.substr(ke);
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.pop_back();
    const std::string where = file + ":" + std::to_string(lineNo);
    if (key == "newmtl") {
      finish();
      cur = Pending{};
      const size_t nb = rest.find_first_not_of(" \t");
      cur.name = nb == std::string::npos ? "" : rest.substr(nb);
      cur.line = lineNo;
      open = true;
      continue;
    }
    if (!open) continue;  // statements before the first newmtl belong to no material
    auto numbers = [&](size_t minCount, size_t maxCount) {
      std::vector<float> out;
      for (const std::string& w : words(rest)) {
        float f;
        if (!parseFloat(w, f)) throw InputError(where, "'" + key + "' value \"" + w + "\" is not a finite number");
        out.push_back(f);
      }
      if (out.size() < minCount || out.size() > maxCount)
        throw InputError(where, "'" + key + "' takes " + std::to_string(minCount) +
                                    (maxCount > minCount ? " to " + std::to_string(maxCount) : "") + " numbers");
      return out;
    };
    auto colour = [&](float* out) {
      const std::vector<std::string> w = words(rest);
      if (!w.empty() && (w[0] == "spectral" || w[0] == "xyz")) {
        warnings.add(where, "'" + key + " " + w[0] + "' is not supported; the statement is ignored");
        return;
      }
      const std::vector<float> c = numbers(1, 3);
      // One number is a grey (the MTL spec: g and b equal r); two say nothing clear.
      if (c.size() == 2) throw InputError(where, "'" + key + "' takes 1 or 3 numbers, not 2");
      for (int i = 0; i < 3; ++i) out[i] = c.size() == 1 ? c[0] : c[size_t(i)];
    };
    auto slotOf = [&](const std::string& k, MapSlot& slot) {
      if (k == "map_Ka")
        slot = MapSlot::Ambient;
      else if (k == "map_Kd")
        slot = MapSlot::Diffuse;
      else if (k == "map_Ks")
        slot = MapSlot::Specular;
      else if (k == "map_Ns")
        slot = MapSlot::Shininess;
      else if (k == "map_d")
        slot = MapSlot::Opacity;
      else if (k == "bump" || k == "map_bump" || k == "map_Bump")
        slot = MapSlot::Bump;
      else if (k == "norm" || k == "map_norm")
        slot = MapSlot::Normal;
      else
        return false;
      return true;
    };
    MapSlot slot;
    if (key == "Ka")
      colour(cur.v.ka);
    else if (key == "Kd")
      colour(cur.v.kd);
    else if (key == "Ks")
      colour(cur.v.ks);
    else if (key == "Tf" || key == "Kt")
      colour(cur.v.tf);
    else if (key == "Ke")
      colour(cur.v.ke);
    else if (key == "Ns")
      cur.v.ns = numbers(1, 1)[0];
    else if (key == "Ni")
      cur.v.ni = numbers(1, 1)[0];
    else if (key == "d") {
      if (cur.hasTr) warnings.add(where, "material \"" + cur.name + "\" gives both d and Tr; d is used");
      cur.v.dissolve = numbers(1, 1)[0];
      cur.hasD = true;
    } else if (key == "Tr") {
      const float tr = numbers(1, 1)[0];
      if (cur.hasD) {
        warnings.add(where, "material \"" + cur.name + "\" gives both d and Tr; d is used");
      } else {
        cur.v.dissolve = 1.f - tr;
        cur.hasTr = true;
      }
    } else if (key == "illum") {
      const std::vector<float> n = numbers(1, 1);
      if (n[0] != std::floor(n[0])) throw InputError(where, "illum must be a whole number");
      cur.v.illum = int(n[0]);
    } else if (slotOf(key, slot)) {
      cur.maps[size_t(slot)] = parseTextureArguments(rest, where, dir, options);
    } else if (key == "map_Tr") {
      warnings.add(where, "map_Tr is read as map_d (opacity); invert the map if it holds transparency");
      cur.maps[size_t(MapSlot::Opacity)] = parseTextureArguments(rest, where, dir, options);
    } else if (key == "disp" || key == "decal" || key == "refl" || key == "map_Ke" || key == "map_Pr" ||
               key == "map_Pm" || key == "map_Ps") {
      (void)parseTextureArguments(rest, where, dir, options);  // checked; not used yet (docs)
    }
    // The PBR extension (Pr, Pm, Ps, Pc, Pcr, aniso, anisor) and anything else: not
    // part of the Whitted model.
  }
  finish();
}

void readMtlFile(const std::filesystem::path& path, const std::string& referencedFrom, const MtlOptions& options,
                 MtlLibrary& lib, Warnings& warnings) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) {
    warnings.add(referencedFrom, "material file \"" + path.filename().string() + "\" not found");
    return;
  }
  parseMtl(in, path.string(), path.parent_path(), options, lib, warnings);
}

}  // namespace lumina
