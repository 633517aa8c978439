// The review TUI's logic, without a terminal: keys and mouse events become actions, actions change
// the open drives (label edits through the journaled LabelStore, saves, exports) and the views'
// state; the predictions (PredictionState) and the retraining (RetrainFlow) are their own classes,
// started from here and polled by the event loop. The event loop owns ncurses and calls this; the
// tests and the latency benchmark call it directly.
// controller.cpp: keys, actions, edits; controller_commands.cpp: the `:` line and modal keys;
// controller_jobs.cpp: polling the jobs, exports, read-only drives' locks.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "app/tui/config.hpp"
#include "app/tui/export_task.hpp"
#include "app/tui/prediction_state.hpp"
#include "app/tui/retrain_flow.hpp"
#include "app/tui/review_session.hpp"
#include "core/gaze/frame_gaze_stats.hpp"
#include "views/actions.hpp"
#include "views/app_state.hpp"
#include "views/screen.hpp"

namespace gd::app {

struct MouseEvent {
  enum class Kind { click, wheel_up, wheel_down } kind = Kind::click;
  int x = 0, y = 0;
};

class Controller {
 public:
  Controller(ReviewSession& session, ui::AppState& state, ui::Keymap keymap);
  ~Controller();

  // One key from the terminal (ncurses key code or character). Returns false to quit.
  bool on_key(int key);
  // `count` is the typed count prefix (`42G`, `3f`), nullopt when none was typed.
  bool on_action(ui::Action action, std::optional<long> count = std::nullopt);
  void on_mouse(const MouseEvent& e, int screen_w, int screen_h);
  // Advances playback to `now` (seconds on a steady clock); returns true when the frame changed.
  bool on_tick(double now);
  // Seconds until the next playback frame or gaze-statistics slice is due (`now` on the steady
  // clock, in seconds; a long wait when neither is).
  double next_tick_in(double now) const;
  // Computes KL/CC (real vs estimated and vs the centre blob) of the frames of the drive on screen
  // not visited yet, for about budget_s seconds; true when some were filled. Runs on the UI thread (the
  // estimated-gaze source and the calculator are not shared with the MC worker), and only once no
  // key or click came for kIdleBeforeFill seconds, so that typing never waits for a slice.
  bool fill_gaze_stats(double now, double budget_s);
  static constexpr double kIdleBeforeFill = 0.15;
  bool gaze_stats_pending() const;

  const ui::Keymap& keymap() const { return keymap_; }
  bool quit() const { return quit_; }
  // Loads the cursor's frame into the state (image, real gaze map, trail). Called after moves.
  void load_current_frame();

  // Settings from the config file (flag rule, MC passes, export folder); the keymap is given to the
  // constructor.
  void apply_config(const TuiConfig& config);
  // Called (from any thread) when background work has news for the screen.
  void set_wake(std::function<void()> wake) {
    predictions_.set_wake(wake);
    compare_.set_wake(std::move(wake));
  }
  // Loads a driving model for predictions: a background worker on one core computes every drive's
  // MC results (cache first, nearest frames to the cursor next). nullopt: predictions are n/a.
  // Returns false (and says why on the status line) when the model cannot be loaded.
  bool load_model(const std::optional<std::filesystem::path>& model);
  // Loads model B, compared with the current model A on the same frames (its own MC worker, below
  // A's priority, cached as A's); nullopt ends the comparison. False (with the reason on the status
  // line) when it cannot be loaded.
  bool load_compare(const std::optional<std::filesystem::path>& model);
  // Takes finished results and the jobs' progress into the state; true when something changed.
  bool poll_jobs();
  // The jobs that quitting would cancel ("retraining retrained-2.gdm", "an export").
  std::vector<std::string> running_jobs() const;
  // What quitting now leaves undecided (a retrained model neither accepted nor rejected); "" when none.
  std::string undecided_model_note() const { return retrain_.undecided_note(); }
  // The running retraining, if any (for tests and the benchmark).
  const RetrainJob* retrain_job() const { return retrain_.job(); }
  // The executable that :retrain runs (default: this one, /proc/self/exe).
  void set_executable(std::filesystem::path exe) { retrain_.set_executable(std::move(exe)); }

 private:
  void move_to(long frame);
  void compute_gaze_stats(int drive, long frame);
  void set_message(std::string m, bool error = false);
  static bool frameless_action(ui::Action a);
  bool apply_edit(const LabelEdit& e, const std::string& what);
  void save_all();
  void run_command(const std::string& line);
  void run_setting(const std::string& name_value);
  bool handle_command_key(int key);
  bool handle_help_key(int key);
  bool handle_quit_key(int key);
  bool handle_list_key(int key);
  void complete_command();
  void switch_drive(int delta);
  DriveSession& session_drive();
  void sync_labels();
  void jump_to_flagged(int direction, long n);
  void jump_to_segment(int direction, long n);
  // Frames [first, end) from the pending start (`i`) to the cursor, in either order; needs the mark.
  std::pair<long, long> pending_range() const;
  void commit_exclude();
  void split_segment();
  void show_worst(std::size_t n, const std::string& rank);
  void refresh_worst();
  void start_export(bool segment);
  // `:cancel [JOB]`: one job by name (ui::job_names()) or, with "", every running one.
  void cancel_jobs(const std::string& which);
  // The quit prompt's lines: each running job and what quitting does to it.
  std::vector<ui::AppState::QuitJob> quit_effects() const;
  bool recheck_locks();
  void poll_export(std::vector<ui::JobStatus>& jobs, bool& changed);

  ReviewSession& session_;
  ui::AppState& state_;
  ui::Keymap keymap_;
  bool quit_ = false;
  std::vector<std::string> history_;
  std::size_t history_pos_ = 0;
  double play_clock_ = -1;  // steady time of the last playback step
  FrameGazeStatsCalculator gaze_stats_;
  std::vector<long> stats_next_;   // per drive: the next frame fill_gaze_stats computes
  std::vector<long> positions_;    // per drive: the cursor it had when Tab left it
  double last_input_ = -1e9;       // steady seconds of the last key or click
  double last_lock_check_ = -1e9;  // steady seconds of the last retry of the read-only drives' locks
  PredictionState predictions_;    // model A
  PredictionState compare_;        // model B, when one is compared
  RetrainFlow retrain_;
  std::unique_ptr<ExportTask> export_;
};

}  // namespace gd::app
