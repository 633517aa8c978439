#include "app/tui/export_task.hpp"

namespace gd::app {

ExportTask::ExportTask(const Drive& drive, Segments segments, std::vector<FramePrediction> predictions,
                       std::string model_name, std::optional<std::filesystem::path> gaze_model, ExportPlan plan,
                       std::vector<FramePrediction> compare, std::string compare_name) {
  label_ = "export";
  detail_ = std::to_string(plan.ranges.empty() ? 0 : plan.ranges[0].size()) + " frames into " + plan.out.string();
  thread_ = std::thread([this, &drive, segments = std::move(segments), predictions = std::move(predictions),
                         model_name = std::move(model_name), gaze_model = std::move(gaze_model), plan = std::move(plan),
                         compare = std::move(compare), compare_name = std::move(compare_name)] {
    try {
      // Its own estimated-gaze source: sources are not shared between threads.
      std::unique_ptr<EstimatedGazeSource> estimated = open_estimated_gaze(drive, gaze_model);
      DriveExportContext c;
      c.drive = &drive;
      c.segments = segments;
      c.predictions = predictions;
      c.estimated = estimated.get();
      c.model_name = model_name;
      c.compare_predictions = compare;
      c.compare_name = compare_name;
      c.cancel = &cancel_;
      auto files = run_export(c, plan, [this](long d, long t) {
        progress_ = d;
        total_ = t;
      });
      std::lock_guard lock(mutex_);
      files_ = std::move(files);
    } catch (const ExportCancelled&) {
      std::lock_guard lock(mutex_);
      error_ = "cancelled";
    } catch (const InputError& e) {
      std::lock_guard lock(mutex_);
      error_ = e.problems().items().empty() ? e.what() : e.problems().items().front().str();
    } catch (const std::exception& e) {
      std::lock_guard lock(mutex_);
      error_ = e.what();
    }
    done_ = true;
  });
}

ExportTask::~ExportTask() {
  cancel_ = true;
  thread_.join();
}

double ExportTask::fraction() const {
  return total_ > 0 ? static_cast<double>(progress_) / static_cast<double>(total_) : 0.0;
}

std::vector<std::filesystem::path> ExportTask::files() const {
  std::lock_guard lock(mutex_);
  return files_;
}

std::string ExportTask::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

}  // namespace gd::app
