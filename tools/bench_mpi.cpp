// tools/bench --mpi: how well one frame spreads over MPI ranks on this machine. Runs the
// lumina binary alone and under mpirun, interleaved round by round so that the shared
// machine's noise hits every configuration alike, and prints medians and efficiencies.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <thread>

#include "bench_process.h"

using namespace lumina;
using namespace lumina::bench;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct Config {
  std::string name;
  int ranks;    // 0: no mpirun at all
  int threads;  // per process
  std::vector<double> render, whole;
  json lastStats;
};

std::vector<std::string> command(const Config& c, const std::vector<std::string>& render, const std::string& stats) {
  std::vector<std::string> argv;
  if (c.ranks > 0) argv = {"mpirun", "--oversubscribe", "--mca", "btl", "self,vader", "-np", std::to_string(c.ranks)};
  argv.push_back("build/lumina");
  argv.insert(argv.end(), render.begin(), render.end());
  for (const std::string& a : {std::string("--threads"), std::to_string(c.threads), std::string("--stats-json"), stats})
    argv.push_back(a);
  return argv;
}

}  // namespace

int main(int argc, char** argv) {
  std::string jsonOut;
  int rounds = 5;
  std::string scene = "scenes/showcase.json", width = "1280", height = "720", spp = "8";
  bool quick = false;
  CLI::App app{"One frame over 1 and 2 MPI ranks (tools/bench --mpi)"};
  app.add_option("--json", jsonOut, "Also write the figures as JSON to this file");
  app.add_option("--rounds", rounds, "Interleaved rounds per configuration")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--quick", quick, "One round at 2 spp");
  CLI11_PARSE(app, argc, argv);
  if (quick) rounds = 1, spp = "2";
  if (sh("command -v mpirun").empty()) {
    std::fprintf(stderr, "bench --mpi: mpirun not found (apt-get install openmpi-bin libopenmpi-dev, rebuild)\n");
    return 2;
  }
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const int cores = int(std::thread::hardware_concurrency());
  const std::string out = (fs::temp_directory_path() / "lumina-bench-mpi.exr").string();
  const std::string stats = (fs::temp_directory_path() / "lumina-bench-mpi.json").string();
  const std::vector<std::string> render = {"render", scene, "--width", width, "--height", height,
                                           "--spp",  spp,   "-q",      "-o",  out};
  std::vector<Config> configs = {{"1 process, 1 thread", 0, 1, {}, {}, {}},
                                 {"mpirun -np 1, 1 thread", 1, 1, {}, {}, {}},
                                 {"mpirun -np 2, 1 thread each", 2, 1, {}, {}, {}},
                                 {"1 process, 2 threads", 0, 2, {}, {}, {}}};
  for (int r = 0; r < rounds + 1; ++r) {  // round 0 warms the page cache and is dropped
    for (Config& c : configs) {
      const ProcessResult p = runProcess(command(c, render, stats));
      if (p.status != 0) {
        std::fprintf(stderr, "bench --mpi: %s failed:\n%s\n", c.name.c_str(), p.output.c_str());
        return 1;
      }
      std::ifstream in(stats);
      c.lastStats = json::parse(in);
      if (r == 0) continue;
      c.render.push_back(c.lastStats["render_seconds"].get<double>());
      c.whole.push_back(p.seconds);
    }
  }
  const double base = median(configs[1].render), baseWhole = median(configs[1].whole);
  std::printf("# tools/bench --mpi: %s %sx%s, %s spp, %d rounds, %s (%d cores)\n\n", scene.c_str(), width.c_str(),
              height.c_str(), spp.c_str(), rounds, machineDescription().c_str(), cores);
  std::printf(
      "| configuration | render s | whole s | Mrays/s | tiles per rank | efficiency (render) | efficiency (whole) |\n");
  std::printf("|---|---:|---:|---:|---|---:|---:|\n");
  json results = json::array();
  for (const Config& c : configs) {
    const double t = median(c.render), w = median(c.whole);
    const int workers = std::max(c.ranks, 1) * c.threads;
    // Efficiency against one rank of one thread: 1.0 means `workers` times as fast.
    const double eff = base / (workers * t), effWhole = baseWhole / (workers * w);
    std::string tiles;
    uint64_t bytes = 0;
    if (c.lastStats.contains("ranks"))
      for (const auto& rk : c.lastStats["ranks"]) {
        tiles += (tiles.empty() ? "" : " / ") + std::to_string(rk["tiles"].get<uint64_t>());
        bytes += rk["bytes_sent"].get<uint64_t>();
      }
    std::printf("| %s | %.3f | %.3f | %.2f | %s | %.3f | %.3f |\n", c.name.c_str(), t, w,
                c.lastStats["mrays_per_second"].get<double>(), tiles.empty() ? "-" : tiles.c_str(), eff, effWhole);
    results.push_back({{"name", c.name},
                       {"ranks", c.ranks},
                       {"threads", c.threads},
                       {"render_seconds", t},
                       {"whole_seconds", w},
                       {"efficiency_render", eff},
                       {"efficiency_whole", effWhole},
                       {"bytes_sent", bytes},
                       {"tiles", c.lastStats["tiles"]}});
  }
  std::printf(
      "\nEfficiency = T(mpirun -np 1, 1 thread) / (ranks x threads x T). *render* is the tile phase from "
      "--stats-json (rank 0's clock); *whole* is the process from launch to exit, mpirun's start-up included.\n");
  if (!jsonOut.empty()) {
    std::ofstream(jsonOut) << json{{"scene", scene},
                                   {"image", width + "x" + height + "x" + spp},
                                   {"rounds", rounds},
                                   {"machine", machineDescription()},
                                   {"results", results}}
                                  .dump(2)
                           << "\n";
  }
  fs::remove(out);
  fs::remove(stats);
  return 0;
}
