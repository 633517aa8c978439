// Ctrl-C for long headless commands: the first SIGINT/SIGTERM sets a flag that the work polls and
// stops cleanly on (keeping what is done); a second one ends the process at once.
#pragma once
#include <atomic>

namespace gd::app {

class InterruptGuard {
 public:
  InterruptGuard();   // installs the handlers
  ~InterruptGuard();  // restores the defaults
  static const std::atomic<bool>& flag();
};

}  // namespace gd::app
