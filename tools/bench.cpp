// tools/bench: Lumina's speed, side by side with the raw limit of the machine and with
// Embree's own viewer. Prints a table, writes docs/benchmarks.md (date, machine, commit,
// previous headline figures beside the new ones) and, with --json, the headline figures.
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "accel/embree_accel.h"
#include "bench_povray.h"
#include "bench_process.h"
#include "check/recording_accel.h"
#include "render/tile_renderer.h"
#include "scene/bare_obj.h"
#include "scene/load_scene.h"
#include "util/format.h"
#include "util/stats.h"

using namespace lumina;
namespace fs = std::filesystem;
using nlohmann::json;

using namespace lumina::bench;

namespace {

struct Args {
  std::string json, out = "docs/benchmarks.md", large = "out/large.obj", lumina = "build/lumina";
  std::string floor = "build/startup-floor";
  bool quick = false, viewer = true, povray = true;
};

uint64_t sceneFileBytes(const std::string& path) {
  uint64_t bytes = fs::file_size(path);
  if (fs::path(path).extension() == ".json") {
    // Count the meshes the scene names, which is what parsing is about.
    std::ifstream in(path);
    try {
      const json j = json::parse(in);
      for (const auto& o : j.value("objects", json::array()))
        if (o.value("type", "") == "mesh")
          bytes += fs::file_size(fs::path(path).parent_path() / o["file"].get<std::string>());
    } catch (...) {
    }
  }
  return bytes;
}

struct SceneSpec {
  std::string name, path;
  int width = 0, height = 0;  // 0: the scene's own
};

struct SceneFigures {
  std::string name;
  size_t triangles = 0, spheres = 0;
  int width = 0, height = 0, spp = 0;
  double parseSeconds = 0, parseMBps = 0, buildSeconds = 0, buildMtris = 0;
  double renderSeconds = 0, mrays = 0, rawMrays = 0, rawFraction = 0;
  RayCounts rays;
  uint64_t peakRss = 0;
  double bytesPerTriangle = 0, wholeSeconds = 0;
  std::vector<std::pair<int, double>> scaling;  // threads -> Mrays/s
  double efficiencyN = 0;
  std::string stages, bvhQuality;
  double aovCostSeconds = 0;
  double passesCostSeconds = 0, cryptoCostSeconds = 0;  // light passes; Cryptomatte (6 ranks)
};

template <class Accel>
double renderSeconds(const Scene& s, const Accel& accel, int frames, RayCounts* rays = nullptr, AovSet aovs = {}) {
  std::vector<double> t;
  for (int f = 0; f < frames + 1; ++f) {  // the first frame warms caches and threads
    RenderOptions ro;
    ro.aovs = aovs;
    const RenderResult r = renderFrame(s, accel, ro);
    if (f > 0) t.push_back(r.renderSeconds);
    if (rays) *rays = r.rays;
  }
  return median(t);
}

// The same rays the render traced, through the same Embree calls (packets where the
// render used packets, single rays elsewhere), in the order each thread traced them:
// no camera, shading, film or tile scheduling, only a parallel loop over the threads'
// call logs. Packets are laid out in Embree's form before the clock starts, as the
// render writes them in place, so the loop times the traversal alone.
struct RawCall {
  // RayPacket's first nine arrays (org, tnear, dir, time, tfar), copied into a packet
  // per call: a memcpy of 576 bytes against a traversal of thousands of cycles.
  static constexpr size_t kBytes = offsetof(RayPacket, tfar) + sizeof(RayPacket::tfar);
  alignas(64) unsigned char rays[kBytes];
  LaneMask valid;
  bool occlusion;
};
std::vector<std::vector<RawCall>> rawPackets(const std::vector<RecordedRays>& logs) {
  std::vector<std::vector<RawCall>> out(logs.size());
  RayPacket packet;
  for (size_t li = 0; li < logs.size(); ++li)
    for (const RecordedCall& call : logs[li].calls) {
      if (!call.batch) continue;
      for (uint32_t base = 0; base < call.count; base += kPacketLanes) {
        RawCall& c = out[li].emplace_back();
        c.occlusion = call.occlusion;
        for (int k = 0; k < kPacketLanes; ++k) {
          const bool on = base + uint32_t(k) < call.count;
          c.valid[k] = on ? -1 : 0;
          // Lanes past the call repeat its last ray, as the render's packets hold sane rays.
          packet.setRay(k, logs[li].rays[call.first + std::min(base + uint32_t(k), call.count - 1)]);
        }
        std::memcpy(c.rays, &packet, RawCall::kBytes);
      }
    }
  return out;
}

// One bare replay of the logs (`packets`: rawPackets(logs)), in seconds.
double rawSeconds(const EmbreeAccel& accel, const std::vector<RecordedRays>& logs,
                  const std::vector<std::vector<RawCall>>& packets) {
  const Stopwatch clock;
  tbb::parallel_for(size_t(0), logs.size(), [&](size_t li) {
    const RecordedRays& log = logs[li];
    // Split each thread's log in slices, so that more threads than logs stay busy.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, log.calls.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      size_t sink = 0;
      Hit hit;
      for (size_t c = r.begin(); c != r.end(); ++c) {
        const RecordedCall& call = log.calls[c];
        if (call.batch) continue;
        const Ray& ray = log.rays[call.first];
        sink += call.occlusion ? accel.occluded(ray) : accel.intersect(ray, hit);
      }
      if (sink == size_t(-1)) std::abort();  // keeps the loop from being optimized away
    });
    const std::vector<RawCall>& calls = packets[li];
    tbb::parallel_for(tbb::blocked_range<size_t>(0, calls.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      size_t sink = 0;
      RayPacket packet;
      for (size_t c = r.begin(); c != r.end(); ++c) {
        std::memcpy(static_cast<void*>(&packet), calls[c].rays, RawCall::kBytes);
        if (calls[c].occlusion)
          accel.occludedPacket(packet, calls[c].valid);
        else
          accel.intersectPacket(packet, calls[c].valid);
        sink += packet.geomId[0] + (packet.tfar[0] < 0.f);
      }
      if (sink == size_t(-1)) std::abort();
    });
  });
  return clock.seconds();
}

std::string tempFile(const std::string& name) {
  return (fs::temp_directory_path() / name).string();
}

// An image the report shows, in images/ beside the report (`--out`), which links it
// there: a report written elsewhere leaves docs/images as it is.
std::string reportImage(const Args& args, const std::string& name) {
  const fs::path dir = fs::path(args.out).parent_path() / "images";
  fs::create_directories(dir);
  return (dir / name).string();
}

// A whole lumina process (the command plus -q and --stats-json): its summary, and its
// wall time in `wall` when asked.
json runLuminaStats(const std::vector<std::string>& cmd, double* wall = nullptr) {
  std::vector<std::string> full = cmd;
  full.insert(full.end(), {"-q", "--stats-json", tempFile("lumina-bench-stats.json")});
  const ProcessResult r = runProcess(full);
  if (r.status != 0) throw std::runtime_error("lumina failed: " + r.output);
  if (wall) *wall = r.seconds;
  std::ifstream in(tempFile("lumina-bench-stats.json"));
  return json::parse(in);
}

SceneFigures measure(const SceneSpec& spec, const Args& args, int maxThreads) {
  SceneFigures f;
  f.name = spec.name;
  // Whole process, as a user runs it: parse, build, render, write.
  std::vector<std::string> cmd = {args.lumina, "render", spec.path, "-o", tempFile("lumina-bench.exr")};
  if (spec.width)
    cmd.insert(cmd.end(), {"--width", std::to_string(spec.width), "--height", std::to_string(spec.height)});
  const json stats = runLuminaStats(cmd, &f.wholeSeconds);
  f.peakRss = stats["peak_rss_bytes"].get<uint64_t>();
  f.parseSeconds = stats["load_seconds"].get<double>();
  f.parseMBps = double(sceneFileBytes(spec.path)) / 1e6 / f.parseSeconds;

  Warnings w;
  Scene s = loadScene(spec.path, w);
  if (spec.width) resizeFrame(s, spec.width, spec.height, spec.path);
  f.triangles = s.triangleCount();
  f.spheres = s.spheres.size();
  f.width = s.camera.width;
  f.height = s.camera.height;
  f.spp = s.render.spp;
  f.bytesPerTriangle = f.triangles ? double(f.peakRss) / double(f.triangles) : 0;
  const bool large = f.triangles > 1000000;
  const int frames = args.quick || large ? 2 : 7;

  // The BVH the CLI would build for this frame (its default, --bvh-quality auto).
  RenderOptions autoQuality;
  autoQuality.accel.quality = AccelOptions::Quality::Auto;
  AccelOptions accelOptions;
  accelOptions.quality = resolveBuildQuality(s, autoQuality);
  f.bvhQuality = buildQualityName(accelOptions.quality);
  std::vector<double> builds;
  for (int k = 0; k < (large ? 1 : 3); ++k) {
    const Stopwatch clock;
    const EmbreeAccel probe(s, accelOptions);
    builds.push_back(clock.seconds());
  }
  f.buildSeconds = median(builds);
  f.buildMtris = double(f.triangles) / 1e6 / f.buildSeconds;
  const EmbreeAccel accel(s, accelOptions);

  const Features feats = analyzeFeatures(s, {});
  f.stages = std::string("primary") + (feats.shadows() ? ", shadow" : "") + (feats.reflection ? ", reflection" : "") +
             (feats.refraction ? ", refraction" : "");

  // Thread scaling, 1 .. all cores; the all-core figure is the headline. The thread counts
  // take turns frame by frame (the first round warms caches and threads), so that the
  // machine's drift hits them alike: measured a minute apart, one- and two-thread figures
  // of the same binary were up to a third apart.
  std::vector<int> counts;
  for (int t = 1; t <= maxThreads; t = (t == maxThreads ? t + 1 : std::min(maxThreads, t * 2))) counts.push_back(t);
  std::vector<std::vector<double>> times(counts.size());
  RayCounts rays;
  for (int frame = 0; frame < frames + 1; ++frame)
    for (size_t i = 0; i < counts.size(); ++i) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(counts[i]));
      const RenderResult r = renderFrame(s, accel, RenderOptions{});
      if (frame > 0) times[i].push_back(r.renderSeconds);
      rays = r.rays;
    }
  for (size_t i = 0; i < counts.size(); ++i)
    f.scaling.emplace_back(counts[i], double(rays.total()) / median(times[i]) / 1e6);
  f.renderSeconds = median(times.back());
  f.rays = rays;
  f.mrays = f.scaling.back().second;
  const double one = f.scaling.front().second;
  f.efficiencyN = f.mrays / (one * maxThreads);

  // The raw limit: the render's own rays, recorded, then traced bare, in rounds that
  // alternate a bare replay with a frame of the render, so that the machine's load hits
  // both alike (measured minutes apart, under a neighbour's load, the two moved apart by
  // a quarter); the fraction is the median of the rounds' own ratios.
  {
    const RecordingAccel<EmbreeAccel> recorder(accel);
    renderFrame(s, recorder, RenderOptions{});
    const std::vector<RecordedRays> logs = recorder.takeCalls();
    const std::vector<std::vector<RawCall>> packets = rawPackets(logs);
    size_t count = 0;
    for (const RecordedRays& l : logs) count += l.rays.size();
    std::vector<double> raw, ratio;
    for (int round = 0; round < (large ? 2 : frames) + 1; ++round) {  // the first warms up
      const double bare = rawSeconds(accel, logs, packets);
      const RenderResult r = renderFrame(s, accel, RenderOptions{});
      if (round == 0) continue;
      raw.push_back(bare);
      ratio.push_back((double(r.rays.total()) / r.renderSeconds) / (double(count) / bare));
    }
    f.rawMrays = double(count) / median(raw) / 1e6;
    f.rawFraction = median(ratio);
  }
  if (!large) {
    AovSet all;
    all.depth = all.normal = all.albedo = all.object = true;
    f.aovCostSeconds = renderSeconds(s, accel, frames, nullptr, all) - f.renderSeconds;
    AovSet passes, crypto;
    passes.passes = true;
    crypto.cryptoRanks = kDefaultCryptoRanks;
    f.passesCostSeconds = renderSeconds(s, accel, frames, nullptr, passes) - f.renderSeconds;
    f.cryptoCostSeconds = renderSeconds(s, accel, frames, nullptr, crypto) - f.renderSeconds;
  }
  return f;
}

// Embree's viewer on the same OBJ, camera and resolution (the caller checks that it is
// installed).
double viewerMrays(const Scene& s, const std::string& obj, int width, int height) {
  const Vec3d p = Vec3d(s.camera.position) + s.origin, l = Vec3d(s.camera.lookAt) + s.origin;
  auto v3 = [](const Vec3d& v) {
    return std::vector<std::string>{formatted("%.9g", v.x), formatted("%.9g", v.y), formatted("%.9g", v.z)};
  };
  std::vector<std::string> cmd = {"viewer", "-i", obj, "--size", std::to_string(width), std::to_string(height), "--vp"};
  for (auto& x : v3(p)) cmd.push_back(x);
  cmd.push_back("--vi");
  for (auto& x : v3(l)) cmd.push_back(x);
  cmd.push_back("--vu");
  for (auto& x : v3(Vec3d(s.camera.up))) cmd.push_back(x);
  cmd.insert(cmd.end(), {"--fov", formatted("%.9g", s.camera.fovDegrees), "--benchmark", "5", "20"});
  const ProcessResult r = runProcess(cmd);
  const size_t at = r.output.find("BENCHMARK_RENDER_MRAYPS_AVG ");
  return at == std::string::npos ? 0 : std::stod(r.output.substr(at + 28));
}

// A tiny frame as a whole process against the floor program (tools/startup_floor.cpp):
// the cost of starting Lumina, beyond what Embree, TBB and OpenEXR cost anyway.
struct StartupFigures {
  double lumina = 0, floor = 0, help = 0;
};
StartupFigures measureStartup(const Args& args, int rounds) {
  std::vector<double> lum, flo, help;
  for (int k = 0; k < rounds; ++k) {  // interleaved, so that load on the machine hits both alike
    lum.push_back(runProcess({args.lumina, "render", "scenes/fig2-triangle.json", "--width", "16", "--height", "16",
                              "-q", "-o", tempFile("lumina-bench-tiny.exr")})
                      .seconds);
    flo.push_back(runProcess({args.floor, tempFile("lumina-bench-floor.exr")}).seconds);
    help.push_back(runProcess({args.lumina, "--help"}).seconds);
  }
  return {median(lum), median(flo), median(help)};
}

// The write against the render, from the summary of whole runs of the showcase.
struct WriteFigures {
  double fraction = 0, fractionAll = 0, fractionAllZip = 0, fractionEverything = 0;
};
WriteFigures measureWrites(const Args& args, int rounds) {
  std::vector<double> f, fa, fz, fe;
  // Each run writes a new file, as a farm writes frames: the previous one is removed
  // first, outside the timing. Replacing a file makes the rename free the old one's
  // pages, which the kernel does there and then: about 0.1 ms for the default output,
  // 4-20 ms for the 23 MB 12-channel one and 20 ms for 115 MB on this machine, whatever
  // wrote it (docs/benchmarks.md).
  const auto one = [&](const char* name, std::vector<std::string> extra, std::vector<double>& frac) {
    const std::string out = tempFile(std::string("lumina-bench-write-") + name + ".exr");
    std::error_code ec;
    fs::remove(out, ec);
    std::vector<std::string> cmd = {args.lumina, "render", "scenes/showcase.json", "-o", out};
    cmd.insert(cmd.end(), extra.begin(), extra.end());
    const json j = runLuminaStats(cmd);
    frac.push_back(j["write_seconds"].get<double>() / j["render_seconds"].get<double>());
  };
  for (int k = 0; k < rounds; ++k) {
    one("default", {}, f);
    // The 12 channels issue 10's targets were set on (RGBA, Z, N, albedo, object); `all`
    // has since grown to 60 (P, light passes, Cryptomatte), reported apart.
    one("all12", {"--aov", "depth,normal,albedo,object", "--float", "--compression", "none"}, fa);
    one("all12-zip", {"--aov", "depth,normal,albedo,object", "--float"}, fz);
    one("all60", {"--aov", "all", "--float", "--compression", "none"}, fe);
  }
  return {median(f), median(fa), median(fz), median(fe)};
}

// POV-Ray 3.7 and Lumina on the same Whitted frame (the showcase at 1024x768, 1 spp,
// depth 5), written by this tool for both, same thread count.
struct PovFigures {
  bool ran = false;
  std::string why;  // why not, when it did not run
  double povTrace = 0, povWall = 0;  // POV-Ray's medians
  // Medians of each round's own ratio (the two renderers run back to back in a round), so
  // that a change of the machine's load between rounds hits both sides of a ratio alike.
  double renderRatio = 0, wallRatio = 0;
};
PovFigures measurePovray(const Args& args, int threads, int rounds) {
  PovFigures p;
  if (!args.povray) return p.why = "--no-povray", p;
  if (sh("command -v povray").empty()) return p.why = "povray is not installed (apt-get install povray)", p;
  const std::string sceneJson = "scenes/showcase.json", pov = tempFile("lumina-bench-match.pov");
  Warnings w;
  Scene s = loadScene(sceneJson, w);
  s.camera.width = 1024;
  s.camera.height = 768;
  s.render.spp = 1;
  s.render.maxDepth = 5;
  if (const std::string why = povUnsupported(s); !why.empty()) return p.why = "the scene has " + why, p;
  writePovScene(s, pov);
  const std::string lumPng = reportImage(args, "povray-match-lumina.png"),
                    povPng = reportImage(args, "povray-match-povray.png");
  std::vector<double> pt, pw, renderRatios, wallRatios;
  // Round 0 warms both (file cache, the first run's page faults) and is not counted.
  for (int k = 0; k <= rounds; ++k) {
    const ProcessResult r = runProcess({"povray", "+I" + pov, "+O" + povPng, "+W1024", "+H768", "-D", "-V", "+FN8",
                                        "-A", "+WT" + std::to_string(threads), "File_Gamma=sRGB"});
    const double trace = povTraceSeconds(r.output);
    if (r.status != 0 || trace < 0) return p.why = "povray failed: " + r.output.substr(0, 400), p;
    double wall = 0;
    const json j = runLuminaStats(
        {args.lumina, "render", sceneJson, "--width", "1024", "--height", "768", "--spp", "1", "--max-depth", "5",
         "--threads", std::to_string(threads), "-o", tempFile("lumina-bench-match.exr"), "--preview", lumPng},
        &wall);
    if (k == 0) continue;
    pt.push_back(trace);
    pw.push_back(r.seconds);
    renderRatios.push_back(trace / j["render_seconds"].get<double>());
    wallRatios.push_back(r.seconds / wall);
  }
  p.ran = true;
  p.povTrace = median(pt);
  p.povWall = median(pw);
  p.renderRatio = median(renderRatios);
  p.wallRatio = median(wallRatios);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  CLI::App app{"Lumina's benchmarks side by side with Embree's viewer and POV-Ray; regenerates docs/benchmarks.md"};
  app.add_flag("--quick", args.quick, "Fewer frames and runs (a smoke test, not figures to quote)");
  app.add_flag("!--no-viewer", args.viewer, "Leave Embree's viewer out");
  app.add_flag("!--no-povray", args.povray, "Leave POV-Ray out");
  app.add_option("--json", args.json, "Also write the headline figures as JSON to this file");
  app.add_option("--out", args.out, "Markdown report to write")->capture_default_str();
  app.add_option("--large", args.large, "The large OBJ (tools/make-large-scene), when it exists")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const int threads = int(std::thread::hardware_concurrency());
  std::vector<SceneSpec> specs = {{"showcase", "scenes/showcase.json"},
                                  {"bunny (bare OBJ)", "scenes/models/bunny.obj", 1024, 768},
                                  {"instances (1000 bunnies)", "scenes/instances.json"}};
  for (const auto& e : fs::directory_iterator("scenes/stability"))
    if (e.path().extension() == ".json") specs.push_back({"stability/" + e.path().stem().string(), e.path().string()});
  std::sort(specs.begin() + 3, specs.end(), [](const SceneSpec& a, const SceneSpec& b) { return a.name < b.name; });
  const bool haveLarge = fs::exists(args.large);
  if (haveLarge) specs.push_back({"large (" + fs::path(args.large).filename().string() + ")", args.large, 1920, 1080});

  std::vector<SceneFigures> figs;
  for (const SceneSpec& spec : specs) {
    std::fprintf(stderr, "bench: %s\n", spec.name.c_str());
    figs.push_back(measure(spec, args, threads));
  }

  json head;
  head["raw_fraction"] = figs[0].rawFraction;
  head["thread_efficiency_2"] =
      figs[0].scaling.size() > 1 ? figs[0].scaling[1].second / (2 * figs[0].scaling[0].second) : 1.0;
  // Embree's viewer on the bare bunny, same camera and size, side by side with Lumina's
  // frames of it: rounds alternate the two, so that the machine's load (which moved the
  // two apart by a third when they were measured minutes apart) hits both alike.
  double viewer = 0, viewerLumina = 0;
  if (args.viewer && !sh("command -v viewer").empty()) {
    Warnings w;
    Scene bunny = loadScene("scenes/models/bunny.obj", w);
    resizeFrame(bunny, 1024, 768, "bunny.obj");
    const EmbreeAccel accel(bunny);
    std::vector<double> v, l;
    for (int k = 0; k < (args.quick ? 1 : 5); ++k) {
      v.push_back(viewerMrays(bunny, "scenes/models/bunny.obj", 1024, 768));
      RayCounts rays;
      const double sec = renderSeconds(bunny, accel, args.quick ? 2 : 7, &rays);
      l.push_back(double(rays.total()) / sec / 1e6);
    }
    viewer = median(v);
    viewerLumina = median(l);
  }
  head["viewer_mrays"] = viewer;
  head["viewer_lumina_mrays"] = viewerLumina;
  head["viewer_ratio"] = viewer > 0 ? viewerLumina / viewer : 0.0;
  // The large OBJ, whole process at 640x360, against the viewer doing the same.
  double largeLumina = 0, largeViewer = 0, largeBytes = 0;
  uint64_t largeViewerRss = 0;
  if (haveLarge) {
    const ProcessResult l = runProcess({args.lumina, "render", args.large, "--width", "640", "--height", "360", "-q",
                                        "-o", (fs::temp_directory_path() / "lumina-large.exr").string()});
    largeLumina = l.seconds;
    largeBytes = double(l.peakRss) / double(figs.back().triangles);
    if (args.viewer && !sh("command -v viewer").empty()) {
      const ProcessResult v = runProcess({"viewer", "-i", args.large, "--size", "640", "360", "-o",
                                          (fs::temp_directory_path() / "lumina-large-viewer.tga").string()});
      largeViewer = v.seconds;
      largeViewerRss = v.peakRss;
    }
  }
  head["large_seconds"] = largeLumina;
  head["large_viewer_seconds"] = largeViewer;
  head["large_viewer_ratio"] = largeLumina > 0 && largeViewer > 0 ? largeViewer / largeLumina : 0.0;
  head["large_bytes_per_triangle"] = largeBytes;
  head["large_viewer_bytes_per_triangle"] = haveLarge ? double(largeViewerRss) / double(figs.back().triangles) : 0.0;

  std::fprintf(stderr, "bench: start-up, writes, POV-Ray\n");
  const StartupFigures startup = measureStartup(args, args.quick ? 7 : 21);
  head["startup_seconds"] = startup.lumina;
  head["startup_floor_seconds"] = startup.floor;
  head["startup_help_seconds"] = startup.help;
  head["startup_ratio"] = startup.lumina / startup.floor;
  const WriteFigures writes = measureWrites(args, args.quick ? 3 : 5);
  head["write_fraction"] = writes.fraction;
  head["write_fraction_all"] = writes.fractionAll;
  head["write_fraction_all_zip"] = writes.fractionAllZip;
  head["write_fraction_all60"] = writes.fractionEverything;
  const PovFigures pov = measurePovray(args, threads, args.quick ? 1 : 7);
  head["povray_render_ratio"] = pov.ran ? pov.renderRatio : 0.0;
  head["povray_wall_ratio"] = pov.ran ? pov.wallRatio : 0.0;
  head["povray_trace_seconds"] = pov.povTrace;
  head["povray_wall_seconds"] = pov.povWall;

  // Previous headline figures, for the side-by-side column.
  json previous;
  const std::string prevPath = fs::path(args.out).replace_extension(".json").string();
  if (fs::exists(prevPath)) {
    std::ifstream in(prevPath);
    try {
      previous = json::parse(in);
    } catch (...) {
    }
  }
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  const std::string commit = sh("git rev-parse --short HEAD 2>/dev/null");

  std::ostringstream md;
  md << "# Benchmarks\n\n"
     << "Measured by `tools/bench` on " << date << ", " << machineDescription() << ", commit " << commit
     << ". Medians of repeated frames in one process (a warm-up frame first), except *whole* (one run "
        "of the lumina binary: parse, build, render, write). The machine is shared: compare figures "
        "measured side by side in one run.\n\n## Headline\n\n| figure | now | previous | target "
        "|\n|---|---:|---:|---:|\n";
  auto row = [&](const char* key, int decimals, const char* target) {
    const std::string prev = previous.contains("headline") && previous["headline"].contains(key)
                                 ? formatted("%.*f", decimals, previous["headline"][key].get<double>())
                                 : "-";
    md << "| `" << key << "` | " << formatted("%.*f", decimals, head[key].get<double>()) << " | " << prev << " | "
       << target << " |\n";
  };
  row("startup_ratio", 2, "<= 3");
  row("startup_seconds", 3, "");
  row("startup_floor_seconds", 3, "");
  row("startup_help_seconds", 3, "");
  row("write_fraction", 3, "<= 0.15");
  row("write_fraction_all", 3, "<= 0.15");
  row("write_fraction_all_zip", 3, "");
  row("write_fraction_all60", 3, "");
  row("povray_render_ratio", 2, ">= 10");
  row("povray_wall_ratio", 2, ">= 5");
  row("povray_trace_seconds", 3, "");
  row("povray_wall_seconds", 3, "");
  row("raw_fraction", 3, ">= 0.8");
  row("viewer_ratio", 3, ">= 1.2");
  row("viewer_mrays", 1, "");
  row("viewer_lumina_mrays", 1, "");
  row("thread_efficiency_2", 3, ">= 0.9");
  row("large_seconds", 2, "");
  row("large_viewer_seconds", 2, "");
  row("large_viewer_ratio", 2, ">= 4");
  row("large_bytes_per_triangle", 1, "<= 80");
  row("large_viewer_bytes_per_triangle", 1, "");
  md << "\n## Per scene\n\n| scene | triangles | spheres | image | parse s | parse MB/s | BVH | build s | build Mtri/s "
        "| "
        "render s | primary | shadow | reflection | refraction | Mrays/s | raw Mrays/s | raw fraction | "
        "efficiency "
     << threads
     << " thr | whole s | peak MB | bytes/tri | stages | AOV cost s | passes cost s | "
        "Cryptomatte cost s |\n"
     << "|---|---:|---:|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---"
        ":|--"
        "-:|---:|\n";
  json scenes = json::array();
  for (const SceneFigures& f : figs) {
    md << "| " << f.name << " | " << f.triangles << " | " << f.spheres << " | " << f.width << "x" << f.height << "x"
       << f.spp << " | " << formatted("%.3f", f.parseSeconds) << " | " << formatted("%.0f", f.parseMBps) << " | "
       << f.bvhQuality << " | " << formatted("%.3f", f.buildSeconds) << " | " << formatted("%.1f", f.buildMtris)
       << " | " << formatted("%.3f", f.renderSeconds) << " | " << f.rays[RayKind::Primary] << " | "
       << f.rays[RayKind::Shadow] << " | " << f.rays[RayKind::Reflection] << " | " << f.rays[RayKind::Refraction]
       << " | " << formatted("%.1f", f.mrays) << " | " << formatted("%.1f", f.rawMrays) << " | "
       << formatted("%.3f", f.rawFraction) << " | " << formatted("%.3f", f.efficiencyN) << " | "
       << formatted("%.2f", f.wholeSeconds) << " | " << formatted("%.0f", double(f.peakRss) / 1e6) << " | "
       << (f.triangles >= 1000 ? formatted("%.0f", f.bytesPerTriangle) : "-") << " | " << f.stages << " | "
       << (f.aovCostSeconds != 0 ? formatted("%+.3f", f.aovCostSeconds) : "-") << " | "
       << (f.passesCostSeconds != 0 ? formatted("%+.3f", f.passesCostSeconds) : "-") << " | "
       << (f.cryptoCostSeconds != 0 ? formatted("%+.3f", f.cryptoCostSeconds) : "-") << " |\n";
    json sc = {{"name", f.name},
               {"triangles", f.triangles},
               {"mrays_per_second", f.mrays},
               {"raw_mrays_per_second", f.rawMrays},
               {"raw_fraction", f.rawFraction},
               {"render_seconds", f.renderSeconds},
               {"parse_seconds", f.parseSeconds},
               {"build_seconds", f.buildSeconds},
               {"bvh_quality", f.bvhQuality},
               {"peak_rss_bytes", f.peakRss},
               {"whole_seconds", f.wholeSeconds}};
    json scaling = json::array();
    for (auto [t, m] : f.scaling) scaling.push_back({{"threads", t}, {"mrays_per_second", m}});
    sc["scaling"] = scaling;
    scenes.push_back(sc);
  }
  md << "\nColumns: *image* is width x height x spp; *raw Mrays/s* traces the rays the render traced (recorded, "
        "in the order each thread traced them) straight through Embree with the same calls (the "
        "render's packets through the same packet calls, single rays where it traced single rays) in a "
        "parallel loop and nothing else: the limit of this machine for that work, and *raw fraction* is the "
        "render's Mrays/s over it, the median of rounds that alternate one replay with one frame of the render. *BVH* "
        "is the build quality `--bvh-quality auto` picks for the frame (low where "
        "it would trace under 8 rays per triangle), which every figure of the row uses. "
        "*efficiency* is Mrays/s at all threads over (threads x Mrays/s at one thread). *peak MB* and "
        "*bytes/tri* are the whole process's peak RSS. *AOV cost* is the extra render time with depth, "
        "normal, albedo and object on (the buffers exist only when asked for); *passes cost* the same for the "
        "light passes alone, *Cryptomatte cost* for Cryptomatte alone (6 ranks). *stages* are those the scene needs "
        "(lumina info); "
        "the others were not set up at all.\n\n"
        "The viewer figures are Embree's `viewer` (embree-tools) on the same OBJ, camera and size, "
        "`--benchmark 5 20`, which traces primary rays only with its default eyelight shading; Lumina's "
        "Mrays/s counts all its rays (primary and shadow rays for the two lights of a bare OBJ). *viewer_ratio* is "
        "*viewer_lumina_mrays* over *viewer_mrays*: medians of 5 rounds that alternate a viewer run with 7 Lumina "
        "frames of the bunny (in this process), so both see the same load. The large "
        "scene is `tools/make-large-scene` (about 10M triangles); *large_seconds* is the whole lumina "
        "process at 640x360 and *large_viewer_seconds* the viewer rendering the same file to an image with `-o`.\n\n"
        "*startup_seconds* is a whole `lumina render scenes/fig2-triangle.json --width 16 --height 16` process, "
        "*startup_floor_seconds* the floor program `build/startup-floor` (Embree device, one triangle, 16x16 rays in a "
        "TBB loop, a 16x16 half RGBA EXR through OpenEXR), medians of interleaved runs; *startup_ratio* is the first "
        "over the second. *write_fraction* is the showcase's `write_seconds` over its `render_seconds` (default "
        "output: half RGBA, ZIP); *write_fraction_all* the same with `--aov depth,normal,albedo,object --float "
        "--compression none` (the fastest; the 12 channels `all` meant when the target was set), "
        "*write_fraction_all_zip* with the default ZIP, *write_fraction_all60* with today's `--aov all` (60 "
        "channels: P, light passes and Cryptomatte too), uncompressed. The POV-Ray figures are POV-Ray 3.7 and Lumina "
        "on "
        "the showcase at 1024x768, 1 spp, depth 5, written by tools/bench for both (tools/bench_povray.h maps the "
        "models), with the same thread count: *povray_render_ratio* is POV-Ray's own Trace Time over Lumina's "
        "render_seconds, *povray_wall_ratio* the whole processes' wall times, each the median of 7 rounds' own "
        "ratios (1 with --quick; a round runs POV-Ray, then Lumina), after a warm-up round of each that is not "
        "counted; *povray_trace_seconds* and *povray_wall_seconds* are POV-Ray's medians.\n";
  if (pov.ran)
    md << "\n| Lumina | POV-Ray 3.7 |\n|---|---|\n| ![Lumina](images/povray-match-lumina.png) | "
          "![POV-Ray](images/povray-match-povray.png) |\n";
  else
    md << "\nPOV-Ray was not run: " << pov.why << ".\n";
  // Mrays/s against threads, one line per scene (gnuplot, when installed).
  if (!sh("command -v gnuplot").empty()) {
    const std::string dat = (fs::temp_directory_path() / "lumina-threads.dat").string();
    std::ofstream d(dat);
    std::string plot = "set terminal pngcairo size 900,600; set output '" + reportImage(args, "threads.png") +
                       "'; set xlabel 'threads'; set ylabel 'Mrays/s (all rays)'; set title 'Lumina: Mrays/s against "
                       "threads'; set key top left; set xtics 1; plot ";
    for (size_t i = 0; i < figs.size(); ++i) {
      for (auto [t, m] : figs[i].scaling) d << t << " " << m << "\n";
      d << "\n\n";
      plot += std::string(i ? ", " : "") + "'" + dat + "' index " + std::to_string(i) + " with linespoints title '" +
              figs[i].name + "'";
    }
    d.close();
    const std::string gp = (fs::temp_directory_path() / "lumina-threads.gp").string();
    std::ofstream(gp) << plot << "\n";
    if (std::system(("gnuplot '" + gp + "' 2>/dev/null").c_str()) == 0)
      md << "\n![Mrays/s against threads](images/threads.png)\n";
  }
  // The hand-written part: what the figures mean, the profile and what changed, and the
  // floor program's source, so that a reader can rerun it.
  if (std::ifstream notes("tools/bench_notes.md"); notes) md << "\n" << notes.rdbuf();
  if (std::ifstream floorSource("tools/startup_floor.cpp"); floorSource)
    md << "\n## The start-up floor program (tools/startup_floor.cpp)\n\n```cpp\n" << floorSource.rdbuf() << "```\n";
  json all = {
      {"date", date}, {"commit", commit}, {"machine", machineDescription()}, {"headline", head}, {"scenes", scenes}};
  std::printf("%s", md.str().c_str());
  std::ofstream(args.out) << md.str();
  std::ofstream(prevPath) << all.dump(2) << "\n";
  if (!args.json.empty()) std::ofstream(args.json) << head.dump(2) << "\n";
  return 0;
}
