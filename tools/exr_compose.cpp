// tools/exr-compose: what a compositor does with Lumina's EXR, done by the project's own
// code, for docs/compositing.md and for checking a render by hand:
//   exr-compose passes IN.exr -o OUT.png   the beauty rebuilt from its light passes
//   exr-compose matte IN.exr --name NAME -o OUT.png [--layer CryptoMaterial]
//                                          a Cryptomatte matte keyed by name from the manifest
// Both print what they found (the largest difference from the beauty; the matte's area).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "output/exr_file.h"
#include "output/image_writer.h"
#include "util/error.h"

namespace lumina {
namespace {

// The plane of channel `name`, looked up once per image, not per pixel.
const std::vector<float>& plane(const ExrPlanes& exr, const std::string& name) {
  const int c = exr.channelIndex(name);
  if (c < 0) throw InputError(name, "no such channel (render with --aov passes / cryptomatte / all)");
  return exr.planes[size_t(c)];
}

// Sums the passes named in `only` (all of them when empty).
int rebuildFromPasses(const std::string& in, const std::vector<std::string>& only, const std::string& out) {
  const ExrPlanes exr = readExrFile(in);
  std::vector<std::string> used;
  for (size_t p = 0; p < kPasses; ++p)
    if (only.empty() || std::find(only.begin(), only.end(), passName(Pass(p))) != only.end())
      used.push_back(passName(Pass(p)));
  if (used.size() < std::max<size_t>(1, only.size())) throw InputError("--only", "names a pass that does not exist");
  Film film(exr.dataWindow.width(), exr.dataWindow.height(), {});
  double worst = 0;
  for (int c = 0; c < 3; ++c) {
    const std::string rgb(1, "RGB"[c]);
    std::vector<const std::vector<float>*> terms;
    for (const std::string& p : used) terms.push_back(&plane(exr, p + "." + rgb));
    const std::vector<float>& beauty = plane(exr, rgb);
    for (size_t i = 0; i < film.color.size(); ++i) {
      double sum = 0;
      for (const std::vector<float>* t : terms) sum += (*t)[i];
      film.color[i][c] = float(sum);
      worst = std::max(worst, std::fabs(sum - beauty[i]));
    }
  }
  writeImage(film, out);
  std::printf("wrote %s: the sum of %zu light passes; largest difference from R,G,B: %.3g\n", out.c_str(), used.size(),
              worst);
  return 0;
}

int keyMatte(const std::string& in, const std::string& layer, const std::string& name, const std::string& out) {
  const ExrPlanes exr = readExrFile(in);
  std::string manifest;
  for (const ExrAttribute& a : exr.attributes)
    if (a.name.size() > 5 && a.name.compare(a.name.size() - 5, 5, "/name") == 0 && std::get_if<std::string>(&a.value) &&
        *std::get_if<std::string>(&a.value) == layer)
      if (const ExrAttribute* m = findAttribute(exr.attributes, a.name.substr(0, a.name.size() - 4) + "manifest"))
        manifest = std::get<std::string>(m->value);
  if (manifest.empty()) throw InputError(in, "no Cryptomatte layer " + layer + " with a manifest");
  const nlohmann::json names = nlohmann::json::parse(manifest);
  if (!names.contains(name)) throw InputError(in, layer + "'s manifest has no \"" + name + "\"");
  const uint32_t bits = uint32_t(std::stoul(names[name].get<std::string>(), nullptr, 16));
  float id;
  std::memcpy(&id, &bits, sizeof id);
  // The (id, coverage) planes of every rank: R and G, B and A of each numbered group.
  std::vector<std::pair<const std::vector<float>*, const std::vector<float>*>> ranks;
  for (int k = 0;; ++k) {
    const std::string group = layer + (k < 10 ? "0" : "") + std::to_string(k) + ".";
    if (exr.channelIndex(group + "R") < 0) break;
    ranks.emplace_back(&plane(exr, group + "R"), &plane(exr, group + "G"));
    ranks.emplace_back(&plane(exr, group + "B"), &plane(exr, group + "A"));
  }
  Film film(exr.dataWindow.width(), exr.dataWindow.height(), {});
  double area = 0;
  for (size_t i = 0; i < film.color.size(); ++i) {
    // The reference decoders' rule: sum the coverage of every rank holding the id.
    float matte = 0;
    for (const auto& [ids, coverage] : ranks)
      if ((*ids)[i] == id) matte += (*coverage)[i];
    film.color[i] = Color(matte);
    area += matte;
  }
  writeImage(film, out);
  std::printf("keyed \"%s\" (id %s) from %s: %.1f pixels of coverage; wrote %s\n", name.c_str(),
              names[name].get<std::string>().c_str(), layer.c_str(), area, out.c_str());
  return 0;
}

}  // namespace
}  // namespace lumina

int main(int argc, char** argv) {
  CLI::App app("Rebuild a Lumina EXR's beauty from its light passes, or key a Cryptomatte matte");
  app.require_subcommand(1);
  std::string in, out, name, layer = lumina::kCryptoObjectLayer;
  std::vector<std::string> only;
  CLI::App* passes = app.add_subcommand("passes", "Sum the light passes into an image");
  passes->add_option("input", in, "EXR rendered with --aov passes")->required();
  passes->add_option("-o,--output", out, "Image to write (.exr, .png)")->required();
  passes->add_option("--only", only, "Sum only these passes (ambient, diffuse, ...)")->delimiter(',');
  CLI::App* matte = app.add_subcommand("matte", "Key one name's matte from the Cryptomatte manifest");
  matte->add_option("input", in, "EXR rendered with --aov cryptomatte")->required();
  matte->add_option("--name", name, "Object or material name, as in the manifest")->required();
  matte->add_option("--layer", layer, "CryptoObject or CryptoMaterial")->capture_default_str();
  matte->add_option("-o,--output", out, "Image to write (.exr, .png)")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    return passes->parsed() ? lumina::rebuildFromPasses(in, only, out) : lumina::keyMatte(in, layer, name, out);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exr-compose: error: %s\n", e.what());
    return 2;
  }
}
