#include "app/interrupt.hpp"

#include <signal.h>
#include <unistd.h>

namespace gd::app {

namespace {
std::atomic<bool> g_interrupted{false};

void on_interrupt(int sig) {
  if (g_interrupted.exchange(true)) {
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  const char msg[] = "\ngazedrop: stopping after the current step (press Ctrl-C again to quit now)\n";
  [[maybe_unused]] ssize_t r = ::write(2, msg, sizeof msg - 1);
}
}  // namespace

InterruptGuard::InterruptGuard() {
  g_interrupted = false;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

InterruptGuard::~InterruptGuard() {
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>& InterruptGuard::flag() { return g_interrupted; }

}  // namespace gd::app
