#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace lumina {

// "<CPU model>, <N> hardware threads, <which kernels run>", for reports.
std::string machineDescription();

// Peak resident set size of this process so far, in bytes.
uint64_t peakRssBytes();

// For processes that render many scenes (the CLI, tools/soak): fixes glibc's mmap
// threshold at 128 KB so that large blocks (Embree's BVH nodes, film planes) always get
// mappings of their own that go back to the system when freed. With glibc's default
// sliding threshold, the first such free raises it and later blocks land in the heap,
// which then keeps growing render after render (about 70 KB per showcase render).
void keepLargeAllocationsInTheirOwnMappings();

// While it lives, lets freed blocks of up to a few MB stay in the heap for reuse, then
// goes back to keepLargeAllocationsInTheirOwnMappings()'s policy and returns what the heap
// holds free to the system. For the image write, which runs after the render: zlib
// allocates about 300 KB of state for every 16-row block it compresses, and with each
// piece a fresh mapping every page of it faults in again (on this VM the faults cost
// as much as the compression). Only for processes that use the policy above.
class ReuseFreedBlocks {
 public:
  ReuseFreedBlocks();
  ~ReuseFreedBlocks();
  ReuseFreedBlocks(const ReuseFreedBlocks&) = delete;
  ReuseFreedBlocks& operator=(const ReuseFreedBlocks&) = delete;
};

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace lumina
