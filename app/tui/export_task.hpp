// Exports started from the TUI (e: the frame's overlay, E: the segment's overlays and timeline) run
// on their own thread through core/export, so that a long segment never freezes the screen; the UI
// polls the progress and the outcome.
#pragma once
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/export/export_job.hpp"

namespace gd::app {

class ExportTask {
 public:
  // Copies what it needs (segments, predictions); `drive` must outlive the task. `compare` and
  // `compare_name`: a compared model B's predictions and file name ("" = none).
  ExportTask(const Drive& drive, Segments segments, std::vector<FramePrediction> predictions, std::string model_name,
             std::optional<std::filesystem::path> gaze_model, ExportPlan plan,
             std::vector<FramePrediction> compare = {}, std::string compare_name = {});
  // Cancels the export and waits for the frame in progress, at most stop_timeout_s: a frame that
  // does not finish by then (a read that never returns) leaves the thread behind, counted by
  // abandoned_threads(), so that a quit never waits for it (docs/review-tui.md, "Background jobs").
  ~ExportTask();
  ExportTask(const ExportTask&) = delete;
  ExportTask& operator=(const ExportTask&) = delete;

  static constexpr double stop_timeout_s = 2.0;
  // Export threads left behind by a destructor that are still running: exit with _exit then.
  static int abandoned_threads();

  // Stops the export before its next frame (the files written so far stay); done() follows shortly.
  void cancel();
  bool cancelled() const;
  bool done() const;
  double fraction() const;
  long files_done() const;
  long files_total() const;
  std::string label() const { return label_; }
  std::string detail() const { return detail_; }
  // After done(): the files written, or the error.
  std::vector<std::filesystem::path> files() const;
  std::string error() const;

 private:
  struct State;  // what the thread uses; shared with it, so that a thread left behind never dangles
  std::string label_, detail_;
  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace gd::app
