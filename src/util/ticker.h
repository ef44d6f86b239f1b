#pragma once
// A thread of its own that calls `tick` every `period` for as long as the Ticker lives,
// or until tick returns false; the destructor stops it at once (no waiting out a period).
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace lumina {

class Ticker {
 public:
  Ticker() = default;  // runs nothing
  Ticker(std::chrono::duration<double> period, std::function<bool()> tick)
      : thread_([this, period, tick = std::move(tick)] {
          std::unique_lock<std::mutex> lock(mutex_);
          while (!wake_.wait_for(lock, period, [this] { return stop_; }))
            if (!tick()) return;
        }) {}
  Ticker(const Ticker&) = delete;
  Ticker& operator=(const Ticker&) = delete;
  ~Ticker() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace lumina
