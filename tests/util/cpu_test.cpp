// The run-time CPU checks must agree with what the kernel reports for this machine: a
// wrong "yes" runs AVX-512 or F16C code where it faults, a wrong "no" silently gives up
// the faster kernels. /proc/cpuinfo lists a flag only where the CPU has it and the
// kernel enabled its register state.
#include "util/cpu.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace lumina {
namespace {

// Whether the first CPU's "flags" line in /proc/cpuinfo names `flag`.
bool procFlag(const std::string& flag, bool& found) {
  std::ifstream info("/proc/cpuinfo");
  std::string line;
  while (std::getline(info, line)) {
    if (line.rfind("flags", 0) != 0) continue;
    found = true;
    std::istringstream words(line.substr(line.find(':') + 1));
    for (std::string w; words >> w;)
      if (w == flag) return true;
    return false;
  }
  found = false;
  return false;
}

TEST(Cpu, ChecksAgreeWithTheKernelsFlags) {
  bool found = false;
  const bool avx512f = procFlag("avx512f", found);
  if (!found) GTEST_SKIP() << "no flags line in /proc/cpuinfo";
  EXPECT_EQ(cpuHasAvx512f(), avx512f);
  EXPECT_EQ(cpuHasF16c(), procFlag("f16c", found));
}

}  // namespace
}  // namespace lumina
