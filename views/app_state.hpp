// What the views draw: a plain snapshot of the session that the app keeps up to date. Views read
// it and never change it; the app's controller changes it in response to actions and jobs.
#pragma once
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/gaze/gaze_map.hpp"
#include "core/labels/segments.hpp"

namespace gd::ui {

constexpr float kUnknown = NAN;

// One model's results for a frame; NaN where not (yet) known.
struct ModelResult {
  float predicted = kUnknown;  // deterministic prediction, deg
  int network = -1;            // 0 follow, 1 overtake, -1 unknown
  float mc_mean = kUnknown, mc_var = kUnknown;
  int mc_T = 0;
  float drop_rate = kUnknown;
};

// Per-frame results from the predictor (model A, and model B when one is compared) and the gaze
// statistics; NaN where not (yet) known.
struct FrameResult {
  float predicted = kUnknown;                   // deterministic prediction, deg
  int network = -1;                             // 0 follow, 1 overtake, -1 unknown
  float mc_mean = kUnknown, mc_var = kUnknown;  // deg, deg^2
  int mc_T = 0;
  float drop_rate = kUnknown;
  float kl_est = kUnknown, cc_est = kUnknown, kl_blob = kUnknown, cc_blob = kUnknown;
  ModelResult b;  // the compared model B (`review --compare`, `:compare`); unknown without one

  // A - B of the deterministic predictions, deg (NaN unless both are known).
  float diff() const { return predicted - b.predicted; }
  // Back to "not computed" for model A's fields; B's and the gaze statistics stay.
  void clear_prediction() {
    predicted = mc_mean = mc_var = drop_rate = kUnknown;
    network = -1;
    mc_T = 0;
  }
};

struct DriveState {
  std::string name;  // folder name
  std::string track, split;
  long frames = 0;
  double fps = 10;
  int width = 0, height = 0;  // frame size in pixels
  bool has_images = true;
  bool synthetic_gaze = false;  // gaze laid over these frames from another recording (drive.json's pairing)
  bool editable = true;
  std::string read_only_reason;
  std::vector<double> t;
  std::vector<float> steering;
  Segments segments;
  long unsaved_edits = 0;
  std::vector<FrameResult> results;  // size frames (may be all unknown)
  std::string model_name;            // "" when no model
  // Bad frames (docs/review-tui.md, "Bad data"): frame -> the reader's problem (file:line: field:
  // ...), from the open and from images that failed to decode since.
  std::map<long, std::string> bad_frames;
  // Why the drive could not be opened; empty when it opened. Such a drive has 0 frames.
  std::string open_error;
  const std::string* bad_reason(long frame) const {
    auto it = bad_frames.find(frame);
    return it == bad_frames.end() ? nullptr : &it->second;
  }
};

// The current frame's content, prepared by the app (decoded image, gaze maps, trail).
struct FrameContent {
  long frame = -1;
  cv::Mat image;  // 8-bit gray or BGR; empty when none or failed
  std::string image_error;
  std::string bad_reason;             // the frame is bad: why (empty when it is not)
  cv::Mat real_gaze, estimated_gaze;  // CV_32F maps summing to 1, any size; empty = none
  std::vector<GazePoint> trail;       // the window's samples, oldest first
  double t = 0;
  bool mc_computing = false;    // the current frame's MC passes are running (model A)
  bool mc_b_computing = false;  // the same for model B
};

struct JobStatus {
  std::string name;     // "MC T=50", "retrain"
  double fraction = 0;  // 0..1
  std::string detail;   // "frame 120/250", "epoch 2/5 loss 1.23"
  bool running = false, failed = false;
};

// The retraining panel: progress of the child process, its loss/MAE per epoch, before/after.
struct RetrainView {
  bool visible = false;
  std::string phase;  // "training", "evaluating", "done", "failed", "cancelled"
  std::string out;    // the new model's file name
  std::string network;
  int epoch = 0, epochs = 0;
  long step = 0, steps = 0;
  double loss = NAN, eta_s = NAN, fraction = 0;
  // Loss and validation MAE per finished epoch, one series per network (follow first, then overtake).
  struct NetworkSeries {
    std::string network;
    std::vector<float> losses, maes;
  };
  std::vector<NetworkSeries> series;
  double before_seen = NAN, before_unseen = NAN, after_seen = NAN, after_unseen = NAN;
  std::string message;
  // The retrained model runs as A beside the old one as B until `:model accept` or `:model reject`.
  bool awaiting_decision = false;
};

// A list to pick a frame from (:worst N).
struct FrameList {
  std::string title;
  std::string rank;      // what :worst ranks by ("var", "err", "diff"); the list is refreshed while MC fills
  std::size_t size = 0;  // the N asked for
  std::vector<long> frames;
  std::vector<std::string> lines;
  int selected = 0;
};

// What the frame view draws over the image (m, n, t, <, >).
struct Overlays {
  bool heat = true, outline = true, trail = true;
  double opacity = 1.0;  // the heat map's, 0.25..1 in steps of 0.25
};

enum class Mode { normal, command, help, confirm_quit, list };

struct AppState {
  std::vector<DriveState> drives;
  std::string compare_model;  // model B's file name; "" when no model is compared
  int active = 0;
  long cursor = 0;
  std::optional<long> pending_mark;
  int zoom = 0;  // 0 = whole drive; each step halves the timeline window
  Mode mode = Mode::normal;
  std::string command_line;  // text after ':' while in command mode
  std::string count;         // count prefix being typed ("25")
  std::string message;
  bool message_is_error = false;
  bool playing = false;
  double play_speed = 1.0;
  FrameContent frame;
  Overlays overlays;
  std::vector<JobStatus> jobs;
  std::string export_dir = "gazedrop-export";
  int help_scroll = 0;
  std::string flag_rule = "var>p95";  // f/F: the frames worth a look
  RetrainView retrain;
  FrameList list;
  // The quit prompt: each running job and what quitting does to it.
  struct QuitJob {
    std::string name;    // "an export (12/147 files)"
    std::string effect;  // "stops before its next frame; the files written stay"
  };
  std::vector<QuitJob> quit_jobs;

  const DriveState* drive() const { return drives.empty() ? nullptr : &drives[static_cast<std::size_t>(active)]; }
  DriveState* drive() { return drives.empty() ? nullptr : &drives[static_cast<std::size_t>(active)]; }
  bool any_unsaved() const {
    for (const auto& d : drives)
      if (d.unsaved_edits > 0) return true;
    return false;
  }
};

}  // namespace gd::ui
