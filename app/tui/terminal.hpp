// The terminal session of the review TUI: checks that there is a usable terminal, sets ncurses
// up (UTF-8, 256 colours with extended pairs, mouse, raw keys), keeps stderr away from the screen,
// and restores everything on exit, on signals and on exceptions.
#pragma once
#include <string>

namespace gd::app {

struct TerminalCaps {
  bool unicode = false;
  int colors = 0;  // 256, 8 or 0
};

class Terminal {
 public:
  // Throws std::runtime_error with a message for the user when the TUI cannot run here.
  explicit Terminal(bool colors = true);
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  const TerminalCaps& caps() const { return caps_; }
  // Waits up to timeout_ms for input, a signal or a wake-up; returns true when input may be ready.
  bool wait(int timeout_ms);
  // Set by SIGINT/SIGTERM/SIGHUP.
  static bool stop_requested();
  // Wakes wait() from another thread (background jobs publishing progress).
  static void wake();
  void restore();  // idempotent
  const std::string& log_path() const { return log_path_; }

 private:
  TerminalCaps caps_;
  bool active_ = false;
  int saved_stderr_ = -1;
  std::string log_path_;
};

// "the review TUI needs a terminal..." when stdin/stdout are not TTYs; empty when fine.
std::string terminal_problem();

}  // namespace gd::app
