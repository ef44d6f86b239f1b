#include "util/stats.h"

#include <malloc.h>
#include <sys/resource.h>

#include <fstream>
#include <thread>

#include "util/cpu.h"

namespace lumina {

std::string machineDescription() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line))
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads, " +
         (cpuHasAvx512f() ? "AVX-512 kernels"
          : cpuHasAvx2()  ? "AVX2 kernels (no AVX-512)"
                          : "SSE2 kernels");
}

namespace {
constexpr int kOwnMappingBytes = 128 * 1024;
constexpr int kGlibcDefaultTrimBytes = 128 * 1024;
}  // namespace

void keepLargeAllocationsInTheirOwnMappings() {
  mallopt(M_MMAP_THRESHOLD, kOwnMappingBytes);
}

ReuseFreedBlocks::ReuseFreedBlocks() {
  mallopt(M_MMAP_THRESHOLD, 4 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 64 * 1024 * 1024);
}

ReuseFreedBlocks::~ReuseFreedBlocks() {
  mallopt(M_MMAP_THRESHOLD, kOwnMappingBytes);
  mallopt(M_TRIM_THRESHOLD, kGlibcDefaultTrimBytes);
  malloc_trim(0);
}

uint64_t peakRssBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return uint64_t(usage.ru_maxrss) * 1024u;  // Linux reports kilobytes
}

}  // namespace lumina
