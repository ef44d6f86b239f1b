#include "util/interrupt.h"

#include <csignal>

namespace lumina {

namespace {
std::atomic<bool> gInterrupted{false};
std::atomic<int> gSignal{0};

extern "C" void onSignal(int sig) {
  gSignal.store(sig);
  gInterrupted.store(true);
}
}  // namespace

const std::atomic<bool>& InterruptFlag::install() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return gInterrupted;
}

int InterruptFlag::signal() {
  return gSignal.load();
}

}  // namespace lumina
