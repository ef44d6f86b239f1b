#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace lumina {

// "<CPU model>, <N> hardware threads", for reports.
std::string machineDescription();

// Peak resident set size of this process so far, in bytes.
uint64_t peakRssBytes();

// For processes that render many scenes (the CLI, tools/soak): fixes glibc's mmap
// threshold at 128 KB so that large blocks (Embree's BVH nodes, film planes) always get
// mappings of their own that go back to the system when freed. With glibc's default
// sliding threshold, the first such free raises it and later blocks land in the heap,
// which then keeps growing render after render (about 70 KB per showcase render).
void keepLargeAllocationsInTheirOwnMappings();

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace lumina
