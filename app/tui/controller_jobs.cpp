// The controller's background work: the MC prediction job, exports, retraining and model switches.
#include <curses.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "app/tui/controller.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/drive/dataset.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/input/gaze_provider.hpp"

namespace gd::app {

using ui::Action;

void Controller::apply_prediction(int drive, long frame, const FramePrediction& p) {
  ui::FrameResult& r = state_.drives[static_cast<std::size_t>(drive)].results[static_cast<std::size_t>(frame)];
  r.predicted = p.deterministic;
  r.network = p.network;
  r.mc_mean = p.mc_mean;
  r.mc_var = p.mc_var;
  r.mc_T = p.mc_passes;
  r.drop_rate = p.drop_rate;
  predictions_[static_cast<std::size_t>(drive)][static_cast<std::size_t>(frame)] = p;
}

bool Controller::load_model(const std::optional<std::filesystem::path>& model) {
  worker_.reset();  // the old job stops; what it computed is in the drives' caches
  model_path_ = model;
  model_identity_.clear();
  ++job_id_;
  predictions_.assign(session_.drives().size(), {});
  label_hashes_.assign(session_.drives().size(), "");
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    predictions_[i].assign(static_cast<std::size_t>(session_.drives()[i].drive.frame_count()), FramePrediction{});
    state_.drives[i].model_name = model ? model->filename().string() : "";
    for (auto& r : state_.drives[i].results) {
      r.predicted = r.mc_mean = r.mc_var = r.drop_rate = NAN;
      r.network = -1;
      r.mc_T = 0;
    }
  }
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
    worker_ = std::make_unique<PredictionWorker>(std::move(predictor), wake_);
  } catch (const InputError& e) {
    model_path_.reset();
    for (auto& d : state_.drives) d.model_name.clear();
    set_message("model not loaded: " + (e.problems().items().empty() ? std::string(e.what()) : e.problems().items().front().str()), true);
    return false;
  }
  // The cache makes a reopen instant: everything computed before shows at once.
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    const DriveSession& s = session_.drives()[i];
    DrivePredictionKey key{model_identity_, s.labels.hash()};
    auto cached = load_prediction_cache(s.drive.path(), key.cache_key(worker_->predictor()), s.drive.frame_count());
    for (long f = 0; f < s.drive.frame_count(); ++f)
      if (cached[static_cast<std::size_t>(f)].known()) apply_prediction(static_cast<int>(i), f, cached[static_cast<std::size_t>(f)]);
    label_hashes_[i] = s.labels.hash();
  }
  start_prediction_job();
  return true;
}

void Controller::start_prediction_job() {
  if (!worker_) return;
  const std::size_t a = static_cast<std::size_t>(state_.active);
  const DriveSession& s = session_.drives()[a];
  PredictionJob job;
  job.id = ++job_id_;
  job.drive = state_.active;
  job.source = &s.drive;
  job.segments = s.labels.segments();
  job.cache_key = DrivePredictionKey{model_identity_, s.labels.hash()}.cache_key(worker_->predictor());
  job.save_cache = s.labels.editable();  // read-only means no writes into the drive, the cache included
  job.known = predictions_[a];
  label_hashes_[a] = s.labels.hash();
  // Nearest frames to the cursor first.
  const long n = s.drive.frame_count();
  for (long d = 0; d <= n; ++d) {
    if (state_.cursor + d < n) job.order.push_back(state_.cursor + d);
    if (d > 0 && state_.cursor - d >= 0) job.order.push_back(state_.cursor - d);
  }
  worker_->submit(std::move(job));
}

void Controller::start_export(bool segment) {
  if (export_ && !export_->done()) { set_message("an export is still running", true); return; }
  const DriveSession& s = session_drive();
  ExportPlan plan;
  plan.out = state_.export_dir;
  plan.force = true;  // the TUI's own export folder: a second e on a frame replaces its file
  if (segment) {
    auto seg = segment_at(state_.drive()->segments, state_.cursor);
    if (!seg) { set_message("no segment under the cursor: E exports a segment, e the frame", true); return; }
    plan.ranges = {{seg->start, seg->end - 1}};
    plan.what = {ExportWhat::timeline};
    if (s.drive.has_images()) plan.what.insert(ExportWhat::overlay);
  } else {
    if (!s.drive.has_images()) { set_message("this drive has no images: E exports a segment's timeline", true); return; }
    plan.ranges = {{state_.cursor, state_.cursor}};
    plan.what = {ExportWhat::overlay};
  }
  export_.reset();
  export_ = std::make_unique<ExportTask>(s.drive, s.labels.segments(), predictions_.empty() ? std::vector<FramePrediction>() : predictions_[static_cast<std::size_t>(state_.active)],
                                         state_.drive()->model_name, session_.gaze_model_path(static_cast<std::size_t>(state_.active)), plan);
  set_message("exporting into " + state_.export_dir + "/ ...");
}

void Controller::cancel_jobs() {
  std::vector<std::string> what;
  if (retrain_ && !retrain_->finished()) {
    retrain_->cancel();
    what.push_back("the retraining");
  }
  if (export_ && !export_->done() && !export_->cancelled()) {
    export_->cancel();
    what.push_back("the export");
  }
  if (what.empty()) { set_message("nothing to cancel (no retraining or export is running)", true); return; }
  set_message("cancelling " + (what.size() == 2 ? what[0] + " and " + what[1] : what[0]) + "...");
}

void Controller::poll_export(std::vector<ui::JobStatus>& jobs, bool& changed) {
  if (!export_) return;
  if (!export_->done()) {
    jobs.push_back({export_->label(), export_->fraction(), export_->detail(), true, false});
    return;
  }
  std::string error = export_->error();
  auto files = export_->files();
  export_.reset();
  changed = true;
  if (error == "cancelled") {
    set_message("export cancelled (the files it wrote before stay in " + state_.export_dir + "/)");
    return;
  }
  if (!error.empty()) { set_message("export failed: " + error, true); return; }
  if (files.size() == 1) set_message("wrote " + files[0].string());
  else if (!files.empty()) set_message("wrote " + std::to_string(files.size()) + " files: " + files.front().filename().string() + " ... " + files.back().filename().string() + " in " + state_.export_dir);
}

// Every 2 s: a read-only drive whose other editor has ended becomes editable, and a drive still
// locked names its current holder (never the pid of one that is gone).
bool Controller::recheck_locks() {
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (now - last_lock_check_ < 2.0) return false;
  last_lock_check_ = now;
  bool changed = false;
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    ui::DriveState& d = state_.drives[i];
    if (d.editable) continue;
    const std::string before = d.read_only_reason;
    Problems warnings;
    const bool now_editable = session_.retry_edit(i, warnings);
    if (now_editable && static_cast<int>(i) == state_.active) {
      sync_labels();                       // the other editor may have saved other labels
      if (worker_) start_prediction_job();  // its results are cached from now on
    } else {
      session_.sync_labels(i, d);
    }
    if (now_editable) {
      set_message(d.name + " is editable now: its edit lock is free (the other gazedrop has ended)");
      changed = true;
    } else if (d.read_only_reason != before) {
      if (static_cast<int>(i) == state_.active) set_message("read-only: " + d.read_only_reason, true);
      changed = true;
    }
  }
  return changed;
}

bool Controller::poll_jobs() {
  bool changed = recheck_locks();
  poll_retrain(changed);
  std::vector<ui::JobStatus> export_jobs;
  poll_export(export_jobs, changed);
  if (!worker_) {
    state_.frame.mc_computing = false;
    if (export_jobs.size() != state_.jobs.size()) changed = true;
    if (!export_jobs.empty()) changed = true;
    state_.jobs = std::move(export_jobs);
    return changed;
  }
  for (const auto& r : worker_->take()) {
    if (r.job != job_id_) continue;  // from a job that was replaced (other labels or drive)
    apply_prediction(r.drive, r.frame, r.prediction);
    changed = true;
  }
  PredictionWorker::Status st = worker_->status();
  std::vector<ui::JobStatus> jobs;
  const ui::FrameResult& cur = state_.drive()->results[static_cast<std::size_t>(state_.cursor)];
  bool computing = st.running && std::isnan(cur.mc_var);
  if (st.running || !st.error.empty()) {
    ui::JobStatus j;
    j.name = "MC T=" + std::to_string(worker_->predictor().settings().mc_passes);
    j.fraction = st.total > 0 ? static_cast<double>(st.done) / static_cast<double>(st.total) : 1.0;
    j.detail = st.error.empty() ? std::to_string(st.done) + "/" + std::to_string(st.total) + " frames of " +
                                      state_.drives[static_cast<std::size_t>(std::max(0, st.drive))].name
                                : st.error;
    j.running = st.running;
    j.failed = !st.error.empty();
    jobs.push_back(j);
  }
  for (auto& e : export_jobs) { jobs.push_back(e); changed = true; }
  if (jobs.size() != state_.jobs.size() || computing != state_.frame.mc_computing ||
      (!jobs.empty() && jobs[0].detail != state_.jobs[0].detail))
    changed = true;
  state_.jobs = std::move(jobs);
  state_.frame.mc_computing = computing;
  return changed;
}


// models/retrained-N.gdm with N one above the highest there.
static std::filesystem::path next_retrained_path(const std::filesystem::path& models) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(models, ec)) {
    std::string name = e.path().filename().string();
    if (name.rfind("retrained-", 0) == 0 && name.size() > 14 && name.substr(name.size() - 4) == ".gdm")
      if (auto k = parse_int(name.substr(10, name.size() - 14))) n = std::max(n, static_cast<int>(*k));
  }
  return models / ("retrained-" + std::to_string(n + 1) + ".gdm");
}

void Controller::start_retrain(int epochs) {
  if (retrain_ && !retrain_->finished()) { set_message("a retraining is running (:cancel stops it)", true); return; }
  const DriveSession& s = session_drive();
  if (!s.dataset_dir) { set_message("retraining needs a dataset (a folder with dataset.json) around the drive", true); return; }
  if (!model_path_) { set_message("retraining needs a current model: the dataset names none (gazedrop train makes one)", true); return; }
  save_all();  // the child reads the labels from disk
  if (state_.any_unsaved()) { set_message("labels not saved: not retraining", true); return; }
  std::filesystem::path models = *s.dataset_dir / "models";
  std::error_code ec;
  std::filesystem::create_directories(models, ec);
  std::filesystem::path out = next_retrained_path(models);
  RetrainRequest r;
  r.executable = executable_;
  r.dataset = *s.dataset_dir;
  r.current_model = *model_path_;
  r.out = out;
  r.log = std::filesystem::path(out).replace_extension(".log");
  r.epochs = epochs;
  try {
    retrain_ = std::make_unique<RetrainJob>(r);
  } catch (const IoError& e) {
    set_message(std::string("retraining not started: ") + e.what(), true);
    return;
  }
  state_.retrain = {};
  state_.retrain.visible = true;
  state_.retrain.out = out.filename().string();
  state_.retrain.phase = "training";
  set_message("retraining " + out.filename().string() + " from " + model_path_->filename().string() + " (" + std::to_string(epochs) +
              " epochs, low priority, one core); log in " + r.log.string());
}

void Controller::poll_retrain(bool& changed) {
  if (!retrain_) return;
  if (!retrain_->poll() && !retrain_->finished()) return;
  changed = true;
  ui::RetrainView& v = state_.retrain;
  const RetrainJob& j = *retrain_;
  static const char* phases[] = {"training", "evaluating", "done", "failed", "cancelled"};
  v.phase = phases[static_cast<int>(j.phase())];
  v.network = j.network();
  v.epoch = j.epoch();
  v.epochs = j.epochs_total();
  v.step = j.step();
  v.steps = j.steps();
  v.loss = j.loss();
  v.eta_s = j.eta_s();
  v.fraction = j.phase() == RetrainJob::Phase::evaluating ? 0.97 : j.fraction();
  v.losses.clear();
  v.maes.clear();
  for (const auto& e : j.epochs()) {
    v.losses.push_back(static_cast<float>(e.loss));
    v.maes.push_back(static_cast<float>(e.val_mae));
  }
  v.before_seen = j.before().seen;
  v.before_unseen = j.before().unseen;
  v.after_seen = j.after().seen;
  v.after_unseen = j.after().unseen;
  v.message = j.phase() == RetrainJob::Phase::evaluating ? "measuring validation MAE before and after" : j.message();
  if (j.finished() && !j.child_running()) finish_retrain();  // a cancelled child is reaped (and its file deleted) first
}

void Controller::finish_retrain() {
  std::unique_ptr<RetrainJob> j = std::move(retrain_);
  if (j->phase() == RetrainJob::Phase::failed) {
    set_message("retraining failed: " + j->message() + " (the current model and the labels are unchanged)", true);
    return;
  }
  if (j->phase() == RetrainJob::Phase::cancelled) {
    set_message(j->message());
    return;
  }
  const RetrainRequest& r = j->request();
  if (!set_dataset_model(r.dataset, r.out, true)) return;
  load_model(r.out);
  auto f = [](double x) { return std::isnan(x) ? std::string("n/a") : fixed(x, 4); };
  state_.retrain.message = "now current; :model revert goes back";
  set_message("retrained: validation MAE seen " + f(j->before().seen) + " -> " + f(j->after().seen) + ", unseen " +
              f(j->before().unseen) + " -> " + f(j->after().unseen) + " deg; " + r.out.filename().string() +
              " is the current model (:model revert goes back)");
}

bool Controller::set_dataset_model(const std::filesystem::path& dataset, const std::filesystem::path& model, bool push_history) {
  try {
    Problems p;
    Dataset ds = Dataset::open(dataset, p);
    DatasetMeta m = ds.meta();
    auto rel = std::filesystem::relative(model, dataset).string();
    if (push_history && !m.model.empty()) {
      nlohmann::json& h = m.extra["model_history"];
      if (!h.is_array()) h = nlohmann::json::array();
      h.push_back(m.model);
    }
    m.model = rel;
    m.has_file = true;
    write_dataset_json(dataset, m);
    return true;
  } catch (const std::exception& e) {
    set_message(std::string("dataset.json not updated: ") + e.what(), true);
    return false;
  }
}

void Controller::revert_model() {
  const DriveSession& s = session_drive();
  if (!s.dataset_dir) { set_message("no dataset around this drive", true); return; }
  try {
    Problems p;
    Dataset ds = Dataset::open(*s.dataset_dir, p);
    DatasetMeta m = ds.meta();
    nlohmann::json& h = m.extra["model_history"];
    if (!h.is_array() || h.empty()) { set_message("no previous model to go back to", true); return; }
    std::string previous = h.back().get<std::string>();
    h.erase(h.size() - 1);
    if (h.empty()) m.extra.erase("model_history");
    m.model = previous;
    write_dataset_json(*s.dataset_dir, m);
    load_model(*s.dataset_dir / previous);
    set_message("back to " + previous + " (dataset.json updated; the retrained file is kept)");
  } catch (const std::exception& e) {
    set_message(std::string("not reverted: ") + e.what(), true);
  }
}

}  // namespace gd::app
