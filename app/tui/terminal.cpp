#include "app/tui/terminal.hpp"

#include <curses.h>
#include <fcntl.h>
#include <langinfo.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <clocale>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace gd::app {

namespace {
std::atomic<bool> g_stop{false};
int g_wake_pipe[2] = {-1, -1};

void on_signal(int) {
  g_stop = true;
  if (g_wake_pipe[1] >= 0) {
    char c = 's';
    [[maybe_unused]] ssize_t r = ::write(g_wake_pipe[1], &c, 1);
  }
}
}  // namespace

std::string terminal_problem() {
  if (!::isatty(0) || !::isatty(1))
    return "the review TUI needs a terminal (stdin and stdout are not one); for scripts use the headless "
           "subcommands: gazedrop info, export, train, eval (gazedrop --help lists them)";
  const char* term = std::getenv("TERM");
  if (!term || !*term || std::strcmp(term, "dumb") == 0)
    return std::string("TERM=") + (term ? term : "") +
           " cannot move the cursor, which the review TUI needs; run it in a terminal such as xterm or tmux "
           "(TERM=xterm-256color), or use the headless subcommands";
  return "";
}

Terminal::Terminal(bool colors) {
  std::string problem = terminal_problem();
  if (!problem.empty()) throw std::runtime_error(problem);
  std::setlocale(LC_ALL, "");
  caps_.unicode = std::strcmp(nl_langinfo(CODESET), "UTF-8") == 0;

  // Library warnings (libpng, OpenCV) must not scribble over the screen: stderr goes to a log.
  std::error_code ec;
  const char* state_home = std::getenv("XDG_STATE_HOME");
  std::filesystem::path dir = state_home && *state_home ? std::filesystem::path(state_home) / "gazedrop"
                              : std::getenv("HOME")
                                  ? std::filesystem::path(std::getenv("HOME")) / ".local/state/gazedrop"
                                  : std::filesystem::temp_directory_path();
  std::filesystem::create_directories(dir, ec);
  log_path_ = (dir / "tui.log").string();
  int log = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log >= 0) {
    saved_stderr_ = ::dup(2);
    ::dup2(log, 2);
    ::close(log);
  }

  if (g_wake_pipe[0] < 0 && ::pipe2(g_wake_pipe, O_NONBLOCK | O_CLOEXEC) != 0) g_wake_pipe[0] = g_wake_pipe[1] = -1;
  SCREEN* screen = newterm(nullptr, stdout, stdin);
  if (!screen) {
    restore();
    throw std::runtime_error(std::string("cannot start the terminal interface for TERM=") +
                             (std::getenv("TERM") ? std::getenv("TERM") : ""));
  }
  active_ = true;
  raw();
  noecho();
  nonl();
  keypad(stdscr, TRUE);
  nodelay(stdscr, TRUE);
  curs_set(0);
  set_escdelay(25);
  mousemask(BUTTON1_PRESSED | BUTTON1_CLICKED | BUTTON4_PRESSED | BUTTON5_PRESSED, nullptr);
  mouseinterval(0);
  if (colors && has_colors() && !std::getenv("NO_COLOR")) {
    start_color();
    use_default_colors();
    caps_.colors = COLORS >= 256 ? 256 : COLORS >= 8 ? 8 : 0;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

Terminal::~Terminal() { restore(); }

void Terminal::restore() {
  if (active_) {
    endwin();
    active_ = false;
  }
  if (saved_stderr_ >= 0) {
    ::dup2(saved_stderr_, 2);
    ::close(saved_stderr_);
    saved_stderr_ = -1;
  }
}

bool Terminal::wait(int timeout_ms) {
  pollfd fds[2] = {{0, POLLIN, 0}, {g_wake_pipe[0], POLLIN, 0}};
  int n = ::poll(fds, g_wake_pipe[0] >= 0 ? 2 : 1, timeout_ms);
  if (n > 0 && (fds[1].revents & POLLIN)) {
    char buf[64];
    while (::read(g_wake_pipe[0], buf, sizeof buf) > 0) {
    }
  }
  return n > 0 && (fds[0].revents & POLLIN);
}

bool Terminal::stop_requested() { return g_stop; }

void Terminal::wake() {
  if (g_wake_pipe[1] >= 0) {
    char c = 'w';
    [[maybe_unused]] ssize_t r = ::write(g_wake_pipe[1], &c, 1);
  }
}

}  // namespace gd::app
