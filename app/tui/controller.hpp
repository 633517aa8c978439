// The review TUI's logic, without a terminal: keys and mouse events become actions, actions change
// the session (label edits through the journaled LabelStore, saves, exports) and the views' state.
// The event loop owns ncurses and calls this; the tests call it directly.
#pragma once
#include <functional>
#include <string>

#include "app/tui/export_task.hpp"
#include "app/tui/prediction_worker.hpp"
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

  // One key from the terminal (ncurses key code or character). Returns false to quit.
  bool on_key(int key);
  bool on_action(ui::Action action, long count = 1);
  void on_mouse(const MouseEvent& e, int screen_w, int screen_h);
  // Advances playback to `now` (seconds on a steady clock); returns true when the frame changed.
  bool on_tick(double now);
  // Seconds until the next playback frame is due (or a long wait when not playing).
  double next_tick_in(double now) const;

  const ui::Keymap& keymap() const { return keymap_; }
  bool quit() const { return quit_; }
  // Loads the cursor's frame into the state (image, real gaze map, trail). Called after moves.
  void load_current_frame();

  // Predictions: a worker that owns the model's predictor (null = no model: predictions are n/a).
  // Loads each drive's cache and starts the active drive's MC job, nearest frames first.
  void attach_predictions(PredictionWorker* worker, const std::string& model_name, const std::string& model_identity);
  // Takes finished results and the job's progress into the state; true when something changed.
  bool poll_jobs();

 private:
  void move_to(long frame);
  void set_message(std::string m, bool error = false);
  bool apply_edit(const LabelEdit& e, const std::string& what);
  void save_all();
  void run_command(const std::string& line);
  bool handle_command_key(int key);
  bool handle_help_key(int key);
  bool handle_quit_key(int key);
  void switch_drive(int delta);
  DriveSession& session_drive();
  void sync_labels();
  void start_prediction_job();
  void start_export(bool segment);
  void poll_export(std::vector<ui::JobStatus>& jobs, bool& changed);
  void apply_prediction(int drive, long frame, const FramePrediction& p);

  ReviewSession& session_;
  ui::AppState& state_;
  ui::Keymap keymap_;
  bool quit_ = false;
  std::vector<std::string> history_;
  std::size_t history_pos_ = 0;
  double play_clock_ = -1;  // steady time of the last playback step
  FrameGazeStatsCalculator gaze_stats_;
  PredictionWorker* worker_ = nullptr;
  std::string model_identity_;
  long job_id_ = 0;
  std::vector<std::vector<FramePrediction>> predictions_;  // per drive: every frame (unknown where not computed)
  std::vector<std::string> label_hashes_;                   // per drive: the labels the predictions used
  std::unique_ptr<ExportTask> export_;
};

}  // namespace gd::app
