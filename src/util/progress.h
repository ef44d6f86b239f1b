#pragma once
// A progress bar on stderr, drawn by its own thread a few times a second so that the
// render threads only bump one atomic counter per finished tile.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>

namespace lumina {

class ProgressBar {
 public:
  // enabled=false makes every call a no-op (quiet mode, or stderr not a terminal).
  ProgressBar(std::string label, size_t total, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void advance(size_t n = 1) { done_.fetch_add(n, std::memory_order_relaxed); }
  // Raises the count to n (never lowers it): for reporters that give a fraction done.
  void raiseTo(size_t n) {
    size_t cur = done_.load(std::memory_order_relaxed);
    while (cur < n && !done_.compare_exchange_weak(cur, n, std::memory_order_relaxed)) {
    }
  }
  void finish();

  // True when stderr is an interactive terminal.
  static bool stderrIsTerminal();

 private:
  void run();
  void draw(double elapsed, bool final) const;

  std::string label_;
  size_t total_;
  bool enabled_;
  std::atomic<size_t> done_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool drawn_ = false;
  std::thread thread_;
};

}  // namespace lumina
