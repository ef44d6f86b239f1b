#pragma once
// SIGINT/SIGTERM handling for long renders: the handler only sets a flag that the tile
// loop polls, so a render stops between tiles and nothing half-written is left behind.
#include <atomic>

namespace lumina {

class InterruptFlag {
 public:
  // Installs the handlers; the flag they set is the one process-wide state a signal
  // handler can reach, so it lives here and nowhere else.
  static const std::atomic<bool>& install();
  // The signal that set the flag (SIGINT, SIGTERM), or 0.
  static int signal();
};

}  // namespace lumina
