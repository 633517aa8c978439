// Exports started from the TUI (e: the frame's overlay, E: the segment's overlays and timeline) run
// on their own thread through core/export, so that a long segment never freezes the screen; the UI
// polls the progress and the outcome.
#pragma once
#include <atomic>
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
  ~ExportTask();  // cancels the export and waits for the frame in progress

  // Stops the export before its next frame (the files written so far stay); done() follows shortly.
  void cancel() { cancel_ = true; }
  bool cancelled() const { return cancel_; }
  bool done() const { return done_; }
  double fraction() const;
  std::string label() const { return label_; }
  std::string detail() const { return detail_; }
  // After done(): the files written, or the error.
  std::vector<std::filesystem::path> files() const;
  std::string error() const;

 private:
  std::string label_, detail_;
  std::atomic<bool> done_{false}, cancel_{false};
  std::atomic<long> progress_{0}, total_{1};
  mutable std::mutex mutex_;
  std::vector<std::filesystem::path> files_;
  std::string error_;
  std::thread thread_;
};

}  // namespace gd::app
