#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace lumina {

// "<CPU model>, <N> hardware threads", for reports.
std::string machineDescription();

// Peak resident set size of this process so far, in bytes.
uint64_t peakRssBytes();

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
