// tools/stability-report: runs the hard-case suite, prints the table and writes it to
// docs/stability.md with the date and machine.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include "check/stability.h"
#include "util/stats.h"


int main(int argc, char** argv) {
  lumina::StabilityOptions o;
  o.modelsDir = "scenes/models";
  std::string out = "docs/stability.md";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--effort" && i + 1 < argc) o.effort = std::stod(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--models" && i + 1 < argc) o.modelsDir = argv[++i];
    else {
      std::fprintf(stderr, "usage: stability-report [--effort X] [--out FILE] [--models DIR]\n");
      return 2;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const auto cases = lumina::runStabilitySuite(o);
  char date[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  const std::string md = lumina::stabilityMarkdown(cases, date, lumina::machineDescription());
  std::printf("%s", md.c_str());
  std::ofstream(out) << md;
  std::fprintf(stderr, "wrote %s in %.1f s\n", out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}
