#include "app/tui/prediction_state.hpp"

#include <cmath>

#include "core/gaze/estimated_gaze.hpp"
#include "core/input/gaze_provider.hpp"

namespace gd::app {

void PredictionState::apply(int drive, long frame, const FramePrediction& p) {
  ui::FrameResult& r = state_.drives[static_cast<std::size_t>(drive)].results[static_cast<std::size_t>(frame)];
  if (slot_ == ModelSlot::a) {
    r.predicted = p.deterministic;
    r.network = p.network;
    r.mc_mean = p.mc_mean;
    r.mc_var = p.mc_var;
    r.mc_T = p.mc_passes;
    r.drop_rate = p.drop_rate;
  } else {
    r.b = {p.deterministic, p.network, p.mc_mean, p.mc_var, p.mc_passes, p.drop_rate};
  }
  predictions_[static_cast<std::size_t>(drive)][static_cast<std::size_t>(frame)] = p;
}

void PredictionState::clear(ui::FrameResult& r) const {
  if (slot_ == ModelSlot::a)
    r.clear_prediction();
  else
    r.b = {};
}

void PredictionState::set_name(const std::string& name) {
  if (slot_ == ModelSlot::b) {
    state_.compare_model = name;
    return;
  }
  for (auto& d : state_.drives) d.model_name = name;
}

std::vector<FramePrediction> PredictionState::of(int drive) const {
  return predictions_.empty() ? std::vector<FramePrediction>() : predictions_[static_cast<std::size_t>(drive)];
}

bool PredictionState::load_model(const std::optional<std::filesystem::path>& model, std::string* why) {
  worker_.reset();  // the old job stops; what it computed is in the drives' caches
  cancelled_ = false;
  model_path_ = model;
  model_identity_.clear();
  ++job_id_;
  predictions_.assign(session_.drives().size(), {});
  label_hashes_.assign(session_.drives().size(), "");
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    predictions_[i].assign(static_cast<std::size_t>(session_.drives()[i].drive.frame_count()), FramePrediction{});
    for (auto& r : state_.drives[i].results) clear(r);
  }
  set_name(model ? model->filename().string() : "");
  if (!model) return true;
  try {
    Problems warnings;
    PredictionSettings ps;
    ps.threads = 1;  // one core: the other stays with the UI (and a retraining child)
    ps.mc_passes = mc_passes_;
    // The estimated variant's maps: each drive's dataset's gaze model (its cache, else run on the frames),
    // else the newest cache; the prediction cache key then names that source too.
    auto predictor = load_predictor(*model, ps, &warnings, estimated_map_fn(std::nullopt));
    model_identity_ = model_identity(*model);
    if (predictor->gaze_variant() == nn::DropoutVariant::estimated && !session_.drives().empty())
      model_identity_ += "+gaze-" + estimated_gaze_identity(session_.drives().front().drive, std::nullopt);
    worker_ = std::make_unique<PredictionWorker>(std::move(predictor), wake_, slot_ == ModelSlot::a ? 10 : 15);
  } catch (const InputError& e) {
    model_path_.reset();
    set_name("");
    if (why) *why = e.problems().items().empty() ? std::string(e.what()) : e.problems().items().front().str();
    return false;
  }
  // The cache makes a reopen instant: everything computed before shows at once.
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    const DriveSession& s = session_.drives()[i];
    DrivePredictionKey key{model_identity_, s.labels.hash()};
    auto cached = load_prediction_cache(s.drive.path(), key.cache_key(worker_->predictor()), s.drive.frame_count());
    for (long f = 0; f < s.drive.frame_count(); ++f)
      if (cached[static_cast<std::size_t>(f)].known())
        apply(static_cast<int>(i), f, cached[static_cast<std::size_t>(f)]);
    label_hashes_[i] = s.labels.hash();
  }
  start_job();
  return true;
}

bool PredictionState::cancel() {
  if (!worker_ || cancelled_ || !worker_->status().running) return false;
  worker_->cancel();
  cancelled_ = true;
  return true;
}

void PredictionState::start_job() {
  if (!worker_ || cancelled_) return;
  const std::size_t a = static_cast<std::size_t>(state_.active);
  const DriveSession& s = session_.drives()[a];
  if (!s.open_error.empty()) {  // no frames: nothing to compute (the previous drive's job stops)
    worker_->cancel();
    return;
  }
  PredictionJob job;
  job.id = ++job_id_;
  job.drive = state_.active;
  job.source = &s.drive;
  job.segments = s.labels.segments();
  job.cache_key = DrivePredictionKey{model_identity_, s.labels.hash()}.cache_key(worker_->predictor());
  job.save_cache = s.labels.editable();  // read-only means no writes into the drive, the cache included
  job.known = predictions_[a];
  label_hashes_[a] = s.labels.hash();
  // Nearest frames to the cursor first; bad frames are skipped (their results stay unknown).
  const long n = s.drive.frame_count();
  const ui::DriveState& view = state_.drives[a];
  auto add = [&](long f) {
    if (!view.bad_reason(f)) job.order.push_back(f);
  };
  for (long d = 0; d <= n; ++d) {
    if (state_.cursor + d < n) add(state_.cursor + d);
    if (d > 0 && state_.cursor - d >= 0) add(state_.cursor - d);
  }
  worker_->submit(std::move(job));
}

void PredictionState::labels_changed() {
  if (!worker_) return;
  // A changed overtake label changes the network of its frames: those predictions are stale.
  const std::size_t a = static_cast<std::size_t>(state_.active);
  const DriveSession& s = session_.drives()[a];
  if (s.labels.hash() == label_hashes_[a]) return;
  const bool two_networks = !worker_->predictor().overtake_served_by_follow();
  auto& preds = predictions_[a];
  for (long f = 0; f < static_cast<long>(preds.size()); ++f) {
    FramePrediction& p = preds[static_cast<std::size_t>(f)];
    if (!p.known() || !two_networks) continue;
    if (p.network != (in_segment(s.labels.segments(), f, SegmentKind::overtake) ? 1 : 0)) {
      p = FramePrediction{};
      clear(state_.drive()->results[static_cast<std::size_t>(f)]);
    }
  }
  start_job();
}

bool PredictionState::poll(std::vector<ui::JobStatus>& jobs) {
  bool& computing = slot_ == ModelSlot::a ? state_.frame.mc_computing : state_.frame.mc_b_computing;
  computing = false;
  if (!worker_) return false;
  bool changed = false;
  for (const auto& r : worker_->take()) {
    if (r.job != job_id_) continue;  // from a job that was replaced (other labels or drive)
    apply(r.drive, r.frame, r.prediction);
    if (!r.skipped.empty()) state_.drives[static_cast<std::size_t>(r.drive)].bad_frames.emplace(r.frame, r.skipped);
    changed = true;
  }
  PredictionWorker::Status st = worker_->status();
  const auto& results = state_.drive()->results;  // empty for a drive that could not be opened
  const bool known_here = state_.cursor < static_cast<long>(results.size());
  const ui::FrameResult* cur = known_here ? &results[static_cast<std::size_t>(state_.cursor)] : nullptr;
  computing = st.running && cur && std::isnan(slot_ == ModelSlot::a ? cur->mc_var : cur->b.mc_var);
  if (st.running || !st.error.empty()) {
    ui::JobStatus j;
    j.name = (slot_ == ModelSlot::a ? "MC T=" : "B MC T=") + std::to_string(worker_->predictor().settings().mc_passes);
    j.fraction = st.total > 0 ? static_cast<double>(st.done) / static_cast<double>(st.total) : 1.0;
    j.detail = st.error.empty() ? std::to_string(st.done) + "/" + std::to_string(st.total) + " frames of " +
                                      state_.drives[static_cast<std::size_t>(std::max(0, st.drive))].name +
                                      (st.skipped > 0 ? ", " + std::to_string(st.skipped) + " bad skipped" : "")
                                : st.error;
    j.running = st.running;
    j.failed = !st.error.empty();
    jobs.push_back(j);
  }
  return changed;
}

}  // namespace gd::app
