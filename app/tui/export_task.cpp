#include "app/tui/export_task.hpp"

#include <chrono>

namespace gd::app {

struct ExportTask::State {
  std::atomic<bool> done{false}, cancel{false};
  std::atomic<long> progress{0}, total{1};
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::filesystem::path> files;  // guarded by mutex
  std::string error;                         // guarded by mutex
  bool abandoned = false;                    // guarded by mutex: the destructor stopped waiting
};

namespace {
std::atomic<int> g_abandoned{0};
}

int ExportTask::abandoned_threads() { return g_abandoned; }

ExportTask::ExportTask(const Drive& drive, Segments segments, std::vector<FramePrediction> predictions,
                       std::string model_name, std::optional<std::filesystem::path> gaze_model, ExportPlan plan,
                       std::vector<FramePrediction> compare, std::string compare_name) {
  state_ = std::make_shared<State>();
  label_ = "export";
  detail_ = std::to_string(plan.ranges.empty() ? 0 : plan.ranges[0].size()) + " frames into " + plan.out.string();
  thread_ = std::thread([s = state_, &drive, segments = std::move(segments), predictions = std::move(predictions),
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
      c.cancel = &s->cancel;
      auto files = run_export(c, plan, [&s](long d, long t) {
        s->progress = d;
        s->total = t;
      });
      std::lock_guard lock(s->mutex);
      s->files = std::move(files);
    } catch (const ExportCancelled&) {
      std::lock_guard lock(s->mutex);
      s->error = "cancelled";
    } catch (const InputError& e) {
      std::lock_guard lock(s->mutex);
      s->error = e.problems().items().empty() ? e.what() : e.problems().items().front().str();
    } catch (const std::exception& e) {
      std::lock_guard lock(s->mutex);
      s->error = e.what();
    }
    std::lock_guard lock(s->mutex);
    s->done = true;
    if (s->abandoned) --g_abandoned;
    s->cv.notify_all();
  });
}

ExportTask::~ExportTask() {
  std::unique_lock lock(state_->mutex);
  state_->cancel = true;
  const bool stopped =
      state_->cv.wait_for(lock, std::chrono::duration<double>(stop_timeout_s), [&] { return state_->done.load(); });
  if (!stopped) {
    // Stuck in a call that never looks at the flag: the quit goes on without it.
    state_->abandoned = true;
    ++g_abandoned;
  }
  lock.unlock();
  if (stopped)
    thread_.join();
  else
    thread_.detach();
}

void ExportTask::cancel() { state_->cancel = true; }
bool ExportTask::cancelled() const { return state_->cancel; }
bool ExportTask::done() const { return state_->done; }
long ExportTask::files_done() const { return state_->progress; }
long ExportTask::files_total() const { return state_->total; }

double ExportTask::fraction() const {
  const long total = state_->total;
  return total > 0 ? static_cast<double>(state_->progress) / static_cast<double>(total) : 0.0;
}

std::vector<std::filesystem::path> ExportTask::files() const {
  std::lock_guard lock(state_->mutex);
  return state_->files;
}

std::string ExportTask::error() const {
  std::lock_guard lock(state_->mutex);
  return state_->error;
}

}  // namespace gd::app
