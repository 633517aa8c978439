#include "app/tui/review_main.hpp"

#include <curses.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <optional>

#include "app/cli_support.hpp"
#include "app/tui/controller.hpp"
#include "app/tui/terminal.hpp"
#include "core/util/clock.hpp"
#include "views/ncurses_canvas.hpp"
#include "views/screen.hpp"

namespace gd::app {

namespace {

void event_loop(Terminal& term, Controller& ctl, ui::AppState& state) {
  ui::NcursesCanvas canvas(term.caps().unicode, term.caps().colors);
  bool dirty = true;
  while (!ctl.quit() && !Terminal::stop_requested()) {
    if (dirty) {
      erase();
      ui::draw_screen(canvas, state, ctl.keymap());
      refresh();
      dirty = false;
    }
    int timeout = static_cast<int>(ctl.next_tick_in(now_s()) * 1000.0);
    term.wait(std::clamp(timeout, 0, 250));
    wint_t wch;
    // get_wch returns function keys (KEY_CODE_YES) and characters alike in wch.
    while (get_wch(&wch) != ERR) {
      int key = static_cast<int>(wch);
      if (key == KEY_RESIZE) {
        dirty = true;
        continue;
      }
      if (key == KEY_MOUSE) {
        MEVENT m;
        if (getmouse(&m) == OK) {
          MouseEvent e;
          e.x = m.x;
          e.y = m.y;
          if (m.bstate & BUTTON4_PRESSED)
            e.kind = MouseEvent::Kind::wheel_up;
          else if (m.bstate & BUTTON5_PRESSED)
            e.kind = MouseEvent::Kind::wheel_down;
          ctl.on_mouse(e, COLS, LINES);
        }
        dirty = true;
        continue;
      }
      if (key == 12) clearok(curscr, TRUE);  // Ctrl-L: repaint everything
      ctl.on_key(key);
      dirty = true;
      if (ctl.quit()) break;
    }
    if (ctl.on_tick(now_s())) dirty = true;
    if (ctl.poll_jobs()) dirty = true;
    if (ctl.fill_gaze_stats(now_s(), 0.008)) dirty = true;  // short slices: a key waits at most one
  }
}

// Stops the jobs (each within a bounded time; the journal is on disk already). A worker thread stuck
// in a library call cannot be joined: then the process ends with _exit, without running the static
// destructors under it (docs/review-tui.md, "Background jobs").
int finish(std::optional<Controller>& controller, int code) {
  controller.reset();
  if (PredictionWorker::abandoned_threads() > 0 || ExportTask::abandoned_threads() > 0) {
    std::cerr << "gazedrop: a background job did not stop in time; exiting without it\n";
    std::cerr.flush();
    std::fflush(nullptr);
    ::_exit(code);
  }
  return code;
}

}  // namespace

int run_review(const std::vector<std::filesystem::path>& paths, const std::optional<std::filesystem::path>& compare) {
  if (std::string p = terminal_problem(); !p.empty()) {
    std::cerr << "gazedrop: " << p << "\n";
    return exit_failed;
  }
  Problems problems;
  std::optional<ReviewSession> session;
  try {
    session.emplace(ReviewSession::open(paths, problems));
  } catch (const InputError& e) {
    print_problems(e.problems());
    return exit_failed;
  }
  TuiConfig config = load_tui_config(tui_config_path());
  for (const auto& p : config.problems) std::cerr << p << "\n";
  ui::AppState state;
  std::optional<Controller> controller(std::in_place, *session, state, config.keymap);
  Controller& ctl = *controller;
  if (problems.warning_count() > 0)
    state.message = std::to_string(problems.warning_count()) +
                    " warnings while opening (bad frames are marked; the list is printed when you quit)";
  ctl.apply_config(config);
  ctl.set_wake([] { Terminal::wake(); });
  // The model's predictions and MC uncertainty come from a background worker on one core.
  if (session->model_path())
    ctl.load_model(session->model_path());
  else
    state.message = "no model in dataset.json: predictions and uncertainty are n/a (gazedrop train makes one)";
  if (compare) ctl.load_compare(compare);
  // Edits a crash or a quit without saving left in the journals, replayed.
  if (std::string m = session->recovery_message(); !m.empty() && !state.message_is_error) state.message = m;
  // A damaged journal is the loudest news: edits may be missing from what the screen shows.
  for (const DriveSession& d : session->drives())
    if (!d.labels.journal_warning().empty()) {
      state.message = d.drive.folder_name() + ": labels.journal: " + d.labels.journal_warning();
      state.message_is_error = true;
      break;
    }
  if (!config.problems.empty()) {
    state.message =
        config.problems.front() +
        (config.problems.size() > 1 ? " (and " + std::to_string(config.problems.size() - 1) + " more)" : "");
    state.message_is_error = true;
  }
  // The warnings of the open, on stderr once ncurses has ended (the screen hid them).
  auto print_open_warnings = [&] {
    if (problems.empty()) return;
    std::cerr << "gazedrop: " << problems.warning_count() << " warnings while opening:\n";
    print_problems(problems);
  };
  std::string log;
  try {
    Terminal term(config.colors);
    log = term.log_path();
    event_loop(term, ctl, state);
    term.restore();
    // The jobs stop within a bounded time (~Controller); say so rather than leave a blank screen.
    if (const auto jobs = ctl.running_jobs(); !jobs.empty()) {
      std::string list;
      for (const auto& j : jobs) list += (list.empty() ? "" : ", ") + j;
      std::cerr << "gazedrop: stopping " << list << "...\n";
    }
  } catch (const std::exception& e) {
    // The terminal is restored by Terminal's destructor before we print; the journal holds every edit.
    std::cerr << "gazedrop: " << e.what() << "\n";
    if (!log.empty())
      std::cerr << "(library messages are in " << log << "; your edits are in each drive's labels.journal)\n";
    print_open_warnings();
    return finish(controller, exit_failed);
  }
  print_open_warnings();
  long unsaved = 0;
  for (const auto& d : state.drives) unsaved += d.unsaved_edits;
  if (unsaved > 0)
    std::cerr << "gazedrop: " << unsaved << " unsaved edits are kept in labels.journal and come back when you reopen\n";
  if (std::string note = ctl.undecided_model_note(); !note.empty()) std::cerr << "gazedrop: " << note << "\n";
  if (Terminal::stop_requested()) std::cerr << "gazedrop: stopped by a signal; every edit is in the journal\n";
  return finish(controller, exit_ok);
}

}  // namespace gd::app
