// The review TUI's predictions: the driving model in use, the background MC worker that computes
// every frame of the drive on screen (cache first, nearest frames to the cursor next), the results
// per drive and the labels they were computed with. Results go into the views' FrameResults as they
// come; a label change that moves a frame to the other network discards that frame's prediction.
// The review holds two: model A (the current model) and model B (a compared model, `:compare`),
// which writes into FrameResult::b and runs below A's priority.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/tui/prediction_worker.hpp"
#include "app/tui/review_session.hpp"
#include "views/app_state.hpp"

namespace gd::app {

enum class ModelSlot { a, b };

class PredictionState {
 public:
  PredictionState(ReviewSession& session, ui::AppState& state, ModelSlot slot = ModelSlot::a)
      : session_(session), state_(state), slot_(slot) {}

  // Called (from the worker's thread) when results are ready.
  void set_wake(std::function<void()> wake) { wake_ = std::move(wake); }
  void set_mc_passes(int passes) { mc_passes_ = passes; }
  // Loads a driving model (nullopt: predictions are n/a) and starts the worker on the drive on
  // screen. The previous results are cleared first; a cached result shows at once. Returns false,
  // with the reason in `why`, when the model cannot be loaded (predictions are n/a then).
  bool load_model(const std::optional<std::filesystem::path>& model, std::string* why = nullptr);
  // Reloads the current model (after a change of the MC passes).
  void reload() { load_model(std::optional<std::filesystem::path>(model_path_)); }
  // Stops the worker (what it computed is in the drives' caches).
  void stop() { worker_.reset(); }
  // `:cancel mc`: stops the running job (what it computed stays, cached); no job starts again, on
  // any drive, until the model is loaded again (`:set mc=T`). False when no job was running.
  bool cancel();
  int mc_passes() const { return mc_passes_; }
  // Stops the worker and forgets the model and its results (`:compare off`).
  void unload() { load_model(std::nullopt); }

  bool active() const { return worker_ != nullptr; }
  const std::optional<std::filesystem::path>& model_path() const { return model_path_; }
  // One per frame of drive `drive` (unknown where not computed); empty without a model.
  std::vector<FramePrediction> of(int drive) const;

  // (Re)starts the worker on the drive on screen, nearest frames to the cursor first.
  void start_job();
  void prioritise(long frame) {
    if (worker_) worker_->prioritise(frame);
  }
  // After an edit of the active drive's labels: discards the predictions whose network the labels
  // changed and restarts the job with the new labels.
  void labels_changed();
  // Takes the worker's results into the state; appends the MC job's status to `jobs` and sets the
  // frame's `mc_computing` (B: `mc_b_computing`) while its passes run. True when results came.
  bool poll(std::vector<ui::JobStatus>& jobs);

 private:
  void apply(int drive, long frame, const FramePrediction& p);
  void clear(ui::FrameResult& r) const;
  void set_name(const std::string& name);

  ReviewSession& session_;
  ui::AppState& state_;
  ModelSlot slot_;
  std::function<void()> wake_;
  int mc_passes_ = 50;
  std::optional<std::filesystem::path> model_path_;
  std::unique_ptr<PredictionWorker> worker_;
  bool cancelled_ = false;  // by cancel(), until load_model
  std::string model_identity_;
  long job_id_ = 0;
  std::vector<std::vector<FramePrediction>> predictions_;  // per drive: every frame (unknown where not computed)
  std::vector<std::string> label_hashes_;                  // per drive: the labels the predictions used
};

}  // namespace gd::app
