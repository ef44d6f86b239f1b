#include "util/progress.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>

#include "util/stats.h"

namespace lumina {

namespace {
// Renders shorter than this finish before a bar would be useful, so none is drawn.
constexpr double kShowAfterSeconds = 1.0;
}  // namespace

ProgressBar::ProgressBar(std::string label, size_t total, bool enabled)
    : label_(std::move(label)), total_(total), enabled_(enabled && total > 0) {
  if (enabled_) thread_ = std::thread([this] { run(); });
}

ProgressBar::~ProgressBar() {
  finish();
}

bool ProgressBar::stderrIsTerminal() {
  return isatty(STDERR_FILENO) == 1;
}

void ProgressBar::run() {
  Stopwatch clock;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::milliseconds(200));
    const double elapsed = clock.seconds();
    if (!stop_ && elapsed >= kShowAfterSeconds) {
      draw(elapsed, false);
      drawn_ = true;
    }
  }
  if (drawn_) draw(clock.seconds(), true);
}

void ProgressBar::draw(double elapsed, bool final) const {
  const size_t done = final ? total_ : std::min(done_.load(std::memory_order_relaxed), total_);
  const double fraction = double(done) / double(total_);
  constexpr int kWidth = 30;
  const int filled = int(fraction * kWidth);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
  bar[kWidth] = '\0';
  const double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s [%s] %zu/%zu %5.1f%%  elapsed %.1fs  ETA %.1fs%s", label_.c_str(), bar, done, total_,
               100.0 * fraction, elapsed, eta, final ? "\n" : "");
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

}  // namespace lumina
