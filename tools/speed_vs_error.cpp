// tools/speed-vs-error SCENE: what each setting costs against what it gets right.
// Renders a converged reference (double-precision reference intersector, high spp), then
// sweeps spp, intersector, Embree build quality and max depth; each row is the median
// time of three renders and the error against the reference, and intersector rows add
// the ray-level distance error from the same comparison `lumina check` makes. Writes a
// CSV, docs/speed-vs-error.md and a log-log plot of error against time with the Pareto
// front marked (gnuplot, when installed).
#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "accel/build_intersector.h"
#include "check/compare_rays.h"
#include "check/image_compare.h"
#include "check/recording_accel.h"
#include "render/texture.h"
#include "render/tile_renderer.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "util/format.h"

using namespace lumina;
namespace fs = std::filesystem;

namespace {

struct Config {
  std::string sweep, label;
  int spp, maxDepth;
  IntersectorKind kind;
  bool robust;
  AccelOptions::Quality quality;
  const Textures* textures = nullptr;  // the scene's maps, filtered or point-sampled
  float targetError = 0.f;             // adaptive rows: --target-error (spp is the cap)
  int minSpp = 16;
};

struct Row {
  Config c;
  double seconds = 0;
  ImageDifference err;
  double rayRelP999 = -1, rayRelMax = -1;
  bool pareto = false;
};

template <class Accel>
Film renderOnce(const Scene& s, const Accel& accel, double& seconds, const Textures* textures = nullptr) {
  RenderOptions ro;
  ro.textures = textures;
  RenderResult r = renderFrame(s, accel, ro);
  seconds = r.renderSeconds;
  return std::move(r.film);
}

// Median of three renders, each including the acceleration build (part of the cost of
// choosing an intersector or a build quality).
Film timed(const Scene& s, const Config& c, double& median) {
  std::vector<double> t;
  Film film(1, 1, {});
  for (int k = 0; k < 3; ++k) {
    const Stopwatch clock;
    double renderSeconds = 0;
    AccelOptions o;
    o.robust = c.robust;
    o.quality = c.quality;
    o.cutout = c.textures ? c.textures->cutoutTest() : CutoutTest{};
    withIntersector(c.kind, s, o, [&](const auto& a) { film = renderOnce(s, a, renderSeconds, c.textures); });
    t.push_back(clock.seconds());
  }
  std::sort(t.begin(), t.end());
  median = t[1];
  return film;
}

// Ray-level distance error of an intersector against the double reference, on the rays
// of a 1-spp render.
template <class Accel>
std::pair<double, double> rayError(const Scene& s, const Accel& accel, const Textures* textures) {
  Scene one = s;
  one.render.spp = 1;
  const RecordingAccel<Accel> rec(accel);
  RenderOptions ro;
  ro.textures = textures;
  renderFrame(one, rec, ro);
  ReferenceOptions refOptions;
  refOptions.cutout = textures ? textures->cutoutTest() : CutoutTest{};
  const ReferenceAccel<double> ref(s, refOptions);
  const CrossCheckReport rep = compareRays(s, accel, ref, rec.takeRays(), CheckTolerances{});
  return {rep.distanceRel.p999, rep.distanceRel.max};
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenePath, csv = "docs/speed-vs-error.csv", md = "docs/speed-vs-error.md",
                         png = "docs/images/speed-vs-error.png";
  int width = 320, height = 240, refSpp = 576;
  std::string sweeps = "all";  // or a comma-separated list: spp,adaptive,intersector,...
  CLI::App app{"Speed against error: renders a scene at many settings against a high-spp reference"};
  app.add_option("scene", scenePath, "Scene (.json or .obj); default scenes/showcase.json");
  app.add_option("--width", width, "Image width")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--height", height, "Image height")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--reference-spp", refSpp, "Samples per pixel of the reference")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--csv", csv, "CSV of every row")->capture_default_str();
  app.add_option("--md", md, "Markdown report")->capture_default_str();
  app.add_option("--plot", png, "Plot (PNG, through gnuplot when installed)")->capture_default_str();
  app.add_option("--sweeps", sweeps,
                 "Which sweeps, comma-separated: spp, adaptive, intersector, build quality, max depth, texture "
                 "filtering, or all")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (scenePath.empty()) scenePath = "scenes/showcase.json";
  Warnings w;
  Scene base = loadScene(scenePath, w);
  resizeFrame(base, width, height, "--width/--height");
  const int defaultDepth = base.render.maxDepth;

  std::fprintf(stderr, "speed-vs-error: reference (double Cramer, %d spp)\n", refSpp);
  Scene refScene = base;
  refScene.render.spp = refSpp;
  refScene.render.sampleSeed = 0x5eed;  // samples independent of every row's, so spp rows show their real error
  refScene.render.maxDepth = std::max(defaultDepth, 12);
  // Maps: the reference point-samples them (576 samples a pixel average the map over the
  // pixel, which is what filtering approximates); rows filter them unless they say not.
  Warnings textureWarnings;
  const Textures filtered(base, TextureOptions{512, true}, textureWarnings);
  const Textures point(base, TextureOptions{512, false}, textureWarnings);
  for (const std::string& line : textureWarnings.lines) std::fprintf(stderr, "%s\n", line.c_str());
  const bool textured = filtered.any();
  double refSeconds = 0;
  ReferenceOptions refOptions;
  refOptions.cutout = point.cutoutTest();
  const ReferenceAccel<double> refAccel(refScene, refOptions);
  const Film reference = renderOnce(refScene, refAccel, refSeconds, &point);

  using Q = AccelOptions::Quality;
  const IntersectorKind E = IntersectorKind::Embree;
  std::vector<Config> configs;
  for (int spp : {1, 4, 16, 64, 256})
    configs.push_back({"spp", std::to_string(spp) + " spp", spp, defaultDepth, E, true, Q::Medium});
  configs.push_back({"intersector", "embree (robust)", 16, defaultDepth, E, true, Q::Medium});
  configs.push_back({"intersector", "embree (--no-robust)", 16, defaultDepth, E, false, Q::Medium});
  configs.push_back(
      {"intersector", "reference-float", 16, defaultDepth, IntersectorKind::ReferenceFloat, true, Q::Medium});
  configs.push_back(
      {"intersector", "reference (double)", 16, defaultDepth, IntersectorKind::Reference, true, Q::Medium});
  configs.push_back({"build quality", "low", 16, defaultDepth, E, true, Q::Low});
  configs.push_back({"build quality", "medium", 16, defaultDepth, E, true, Q::Medium});
  configs.push_back({"build quality", "high", 16, defaultDepth, E, true, Q::High});
  for (int d : {0, 1, 2, 3, 5, 8})
    configs.push_back({"max depth", "depth " + std::to_string(d), 16, d, E, true, Q::Medium});
  // Adaptive: the target error swept, spp 256 the cap, rounds of 16.
  for (float e : {0.1f, 0.05f, 0.03f, 0.02f, 0.01f, 0.005f}) {
    Config c{"adaptive", "adaptive E " + formatted("%g", e), 256, defaultDepth, E, true, Q::Medium};
    c.targetError = e;
    configs.push_back(c);
  }
  for (Config& c : configs) c.textures = &filtered;
  if (textured)
    for (int spp : {1, 4, 16, 64}) {
      configs.push_back({"texture filtering", "differentials, " + std::to_string(spp) + " spp", spp, defaultDepth, E,
                         true, Q::Medium, &filtered});
      configs.push_back({"texture filtering", "point, " + std::to_string(spp) + " spp", spp, defaultDepth, E, true,
                         Q::Medium, &point});
    }

  const auto wanted = [&](const std::string& sweep) {
    return sweeps == "all" || ("," + sweeps + ",").find("," + sweep + ",") != std::string::npos;
  };
  configs.erase(std::remove_if(configs.begin(), configs.end(), [&](const Config& c) { return !wanted(c.sweep); }),
                configs.end());
  std::vector<Row> rows;
  for (const Config& c : configs) {
    std::fprintf(stderr, "speed-vs-error: %s: %s\n", c.sweep.c_str(), c.label.c_str());
    Scene s = base;
    s.render.spp = c.spp;
    s.render.maxDepth = c.maxDepth;
    s.render.targetError = c.targetError;
    s.render.minSpp = c.minSpp;
    Row r;
    r.c = c;
    const Film f = timed(s, c, r.seconds);
    r.err = compareFilms(f, reference);
    if (c.sweep == "intersector") {
      std::pair<double, double> e{0, 0};  // the reference itself
      if (c.kind != IntersectorKind::Reference) {
        AccelOptions o;
        o.robust = c.robust;
        o.cutout = filtered.cutoutTest();
        withIntersector(c.kind, s, o, [&](const auto& a) { e = rayError(s, a, &filtered); });
      }
      r.rayRelP999 = e.first;
      r.rayRelMax = e.second;
    }
    rows.push_back(r);
  }
  // A row is dominated by one that is faster and no worse; errors within 1% count as
  // equal (settings that share their samples differ only in the last digits).
  for (Row& r : rows) {
    r.pareto = true;
    for (const Row& o : rows)
      if (&o != &r && o.seconds < r.seconds && o.err.rmse <= r.err.rmse * 1.01) r.pareto = false;
  }

  fs::create_directories(fs::path(csv).parent_path());
  std::ofstream c(csv);
  c << "sweep,setting,spp,max_depth,seconds,rmse,psnr,max_abs,ray_rel_p999,ray_rel_max,pareto\n";
  for (const Row& r : rows)
    c << r.c.sweep << "," << r.c.label << "," << r.c.spp << "," << r.c.maxDepth << "," << r.seconds << "," << r.err.rmse
      << "," << r.err.psnr << "," << r.err.maxAbs << "," << r.rayRelP999 << "," << r.rayRelMax << ","
      << (r.pareto ? 1 : 0) << "\n";
  c.close();

  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  std::ostringstream m;
  m << "# Speed against error\n\nMeasured by `tools/speed-vs-error " << scenePath << "` on " << date << ", at " << width
    << "x" << height << ". The reference is the double-precision reference intersector at " << refSpp
    << " spp, with its own sample positions, and max depth " << refScene.render.maxDepth << " ("
    << formatted("%.1f", refSeconds) << " s); its own sampling noise (about 1/"
    << int(std::lround(std::sqrt(double(refSpp))))
    << " of the 1-spp error) is the floor "
       "under every row. Each row is the median of three renders (acceleration build included) and its error against "
       "the reference: RMSE and PSNR over RGB, the largest channel difference, and for intersector rows the "
       "relative distance error of the ray-level comparison against the double reference (p99.9 / max). Rows "
       "marked * are on the Pareto front (no other row is faster and as close, errors within 1% counting as equal). "
       "Defaults elsewhere: 16 spp, "
       "Embree robust, medium build, max depth "
    << defaultDepth << ".\n\n![speed vs error](images/" << fs::path(png).filename().string() << ")\n\n"
    << "| sweep | setting | seconds | RMSE | PSNR dB | max abs | ray dist err p99.9 / max | Pareto |\n"
    << "|---|---|---:|---:|---:|---:|---|:-:|\n";
  for (const Row& r : rows)
    m << "| " << r.c.sweep << " | " << r.c.label << " | " << formatted("%.3f", r.seconds) << " | "
      << formatted("%.3e", r.err.rmse) << " | " << formatted("%.2f", r.err.psnr) << " | "
      << formatted("%.3e", r.err.maxAbs) << " | "
      << (r.rayRelP999 >= 0 ? formatted("%.2e", r.rayRelP999) + " / " + formatted("%.2e", r.rayRelMax) : "-") << " | "
      << (r.pareto ? "*" : "") << " |\n";
  m << "\nReading it: antialiasing (spp) dominates the error of every other setting here; the intersector "
       "and the build quality change time, not the picture (their image error is the sampling error they "
       "share); max depth below the scene's needs shows as missing reflections and refractions.\n";
  if (textured) {
    auto rowOf = [&](const std::string& label) -> const Row* {
      for (const Row& r : rows)
        if (r.c.sweep == "texture filtering" && r.c.label == label) return &r;
      return nullptr;
    };
    m << "\nTexture filtering: the same renders with the maps filtered over each camera ray's footprint "
         "(ray differentials) and point-sampled (the finest level, bilinear):\n\n| spp | differentials RMSE | "
         "point RMSE | point / differentials | time ratio |\n|---:|---:|---:|---:|---:|\n";
    for (int spp : {1, 4, 16, 64}) {
      const Row* d = rowOf("differentials, " + std::to_string(spp) + " spp");
      const Row* p = rowOf("point, " + std::to_string(spp) + " spp");
      if (!d || !p) continue;
      m << "| " << spp << " | " << formatted("%.3e", d->err.rmse) << " | " << formatted("%.3e", p->err.rmse) << " | "
        << formatted("%.2f", p->err.rmse / d->err.rmse) << " | " << formatted("%.2f", d->seconds / p->seconds)
        << " |\n";
    }
  }
  // Adaptive against uniform: the time uniform spp needs for each adaptive row's error,
  // interpolated log-log between the uniform rows around it.
  std::vector<const Row*> uniform, adaptive;
  for (const Row& r : rows) {
    if (r.c.sweep == "spp") uniform.push_back(&r);
    if (r.c.sweep == "adaptive") adaptive.push_back(&r);
  }
  // Time at which a curve (rows sorted by time, error falling) reaches `rmse`; < 0 outside it.
  const auto timeAt = [](const std::vector<const Row*>& curve, double rmse) {
    for (size_t k = 0; k + 1 < curve.size(); ++k) {
      const double e0 = curve[k]->err.rmse, e1 = curve[k + 1]->err.rmse;
      if ((e0 >= rmse && rmse >= e1) || (e0 <= rmse && rmse <= e1)) {
        const double f = e0 == e1 ? 0.0 : std::log(rmse / e0) / std::log(e1 / e0);
        return std::exp(std::log(curve[k]->seconds) + f * std::log(curve[k + 1]->seconds / curve[k]->seconds));
      }
    }
    return -1.0;
  };
  if (!uniform.empty() && !adaptive.empty()) {
    std::sort(adaptive.begin(), adaptive.end(), [](const Row* a, const Row* b) { return a->seconds < b->seconds; });
    m << "\nAdaptive sampling (`--target-error E --min-spp 16 --spp 256`) against uniform spp: for each "
         "adaptive row, the time uniform sampling needs for the same RMSE (interpolated log-log between the "
         "uniform rows around it) over the adaptive row's time.\n\n| setting | seconds | RMSE | uniform "
         "seconds at that RMSE | speed-up |\n|---|---:|---:|---:|---:|\n";
    for (const Row* r : adaptive) {
      const double t = timeAt(uniform, r->err.rmse);
      m << "| " << r->c.label << " | " << formatted("%.3f", r->seconds) << " | " << formatted("%.3e", r->err.rmse)
        << " | " << (t > 0 ? formatted("%.3f", t) : "outside the uniform rows") << " | "
        << (t > 0 ? formatted("%.2f", t / r->seconds) : "-") << " |\n";
    }
    for (const Row* u : uniform)
      if (u->c.spp == 64) {
        const double t = timeAt(adaptive, u->err.rmse);
        m << "\nTo the RMSE of uniform 64 spp (" << formatted("%.3e", u->err.rmse) << ", "
          << formatted("%.3f", u->seconds) << " s): adaptive "
          << (t > 0 ? "needs " + formatted("%.3f", t) + " s, " + formatted("%.2f", t / u->seconds) + " of the time"
                    : "does not reach it within the targets swept")
          << ".\n";
      }
  }
  std::ofstream(md) << m.str();
  std::printf("%s", m.str().c_str());

  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    const std::string data = (fs::temp_directory_path() / "speed-vs-error.dat").string();
    std::ofstream d(data);
    // Column 4: 0 other settings (in the table, unlabelled here so that labels never pile
    // up), 1 uniform spp, 2 adaptive; only the last two carry labels.
    for (const Row& r : rows)
      d << r.seconds << " " << r.err.rmse << " " << (r.pareto ? 1 : 0) << " "
        << (r.c.sweep == "spp"        ? 1
            : r.c.sweep == "adaptive" ? 2
                                      : 0)
        << " \""
        << (r.c.sweep == "spp"        ? r.c.label
            : r.c.sweep == "adaptive" ? r.c.label.substr(9)
                                      : "")
        << "\"\n";
    d.close();
    const std::string script =
        "set terminal pngcairo size 900,600; set output '" + png +
        "'; set logscale xy; set xlabel 'seconds (median of 3)'; set ylabel 'RMSE vs reference';"
        " set title 'speed against error'; set key top right;"
        " plot '" +
        data +
        "' using ($4==0?$1:1/0):2 with points pt 7 lc rgb 'gray50' title 'other settings (table)',"
        " '' using ($4==1?$1:1/0):2 with linespoints pt 7 lc rgb 'blue' title 'uniform spp',"
        " '' using ($4==2?$1:1/0):2 with linespoints pt 5 lc rgb 'red' title 'adaptive (E)',"
        " '' using ($3==1?$1:1/0):2 with points pt 6 ps 2.5 lc rgb 'black' title 'Pareto front',"
        " '' using ($4==1?$1:1/0):2:5 with labels offset -1.2,-0.8 font ',8' tc rgb 'blue' notitle,"
        " '' using ($4==2?$1:1/0):2:5 with labels offset 1.2,0.8 font ',8' tc rgb 'red' notitle";
    const std::string scriptPath = (fs::temp_directory_path() / "speed-vs-error.gp").string();
    std::ofstream(scriptPath) << script << "\n";
    const std::string cmd = "gnuplot '" + scriptPath + "' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "speed-vs-error: gnuplot failed; no plot\n");
  }
  return 0;
}
