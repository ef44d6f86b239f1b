// tools/stability-report: runs the hard-case suite, prints the table and writes it to
// docs/stability.md with the date and machine.
#include <sys/utsname.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include "check/stability.h"

namespace {
std::string machine() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line))
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  utsname u{};
  uname(&u);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads, " + u.sysname + " " + u.release;
}
}  // namespace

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
  const std::string md = lumina::stabilityMarkdown(cases, date, machine());
  std::printf("%s", md.c_str());
  std::ofstream(out) << md;
  std::fprintf(stderr, "wrote %s in %.1f s\n", out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}
